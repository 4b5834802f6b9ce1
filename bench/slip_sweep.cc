// Slip-closure sweep (issue 7, rule 2b): jaw 2's corner on a steep chamfer of angle alpha,
// jaw 1 flush, over alpha x mu; prints the model's verdicts (default, paper) and the MuJoCo
// simulation's. docs/model.md "Rule 2b" reads the result. Usage:
//   slip_sweep [corner_fraction] [height]   (defaults 0.5 and 20)
// Part: a stepped plate, top h = height for x <= x0, a chamfer of angle alpha down to
// (x0 + run, height - 5), then flat to x = 40; jaw 1 flush on the bottom over x in [26, 36]
// with C = (31, 7) above it; jaw 2's left corner at x = 26 lies corner_fraction along the
// chamfer (from its upper end).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>

#include "core/grasp_evaluator.h"
#include "sim/push_grasp_sim.h"

using namespace tolgrasp;

int main(int argc, char** argv) {
  const double fraction = argc > 1 ? std::atof(argv[1]) : 0.5;
  const double height = argc > 2 ? std::atof(argv[2]) : 20;
  const double deg = std::numbers::pi / 180;
  std::printf("alpha_deg\tmu\tatan_mu_deg\tdefault\tpaper\tdefault_verdict\tsim\tsim_reason\tclose_shift\tclose_turn_deg\n");
  for (const double mu : {0.3, 0.5, 0.7, 1.0}) {
    for (double alpha = 15; alpha <= 80.1; alpha += 5) {
      const double run = 5 / std::tan(alpha * deg);
      const double x0 = 26 - fraction * run;
      PerturbedPart part;
      part.v_P = {{0, 0}, {40, 0}, {40, height - 5}, {x0 + run, height - 5}, {x0, height}, {0, height}};
      part.p_PC = {31, 7};
      Grasp g;
      g.p_P = {36, 0};
      g.a_P = {0, 1};
      g.phi = 0;
      g.side = +1;
      const Gripper def{10, mu, MechanicsModel::kDefault};
      const Gripper pap{10, mu, MechanicsModel::kPaper};
      const GraspTrace trace = ExplainGrasp(part, g, def);
      const bool paper_ok = GraspSucceedsReference(part, g, pap);
      const sim::SimOutcome o = sim::SimulatePushGrasp(part, g, def);
      double lo = 0, hi = 0;
      for (const sim::SimSample& s : o.trajectory) {
        if (s.phase != 2) continue;
        lo = std::min(lo, s.theta);
        hi = std::max(hi, s.theta);
      }
      std::printf("%.0f\t%.1f\t%.1f\t%d\t%d\t%s\t%d\t%s\t%.2f\t%.2f\n", alpha, mu,
                  std::atan(mu) / deg, trace.success, paper_ok, trace.verdict.c_str(), o.success,
                  o.reason.c_str(), o.close_shift, (hi - lo) / deg);
      std::fflush(stdout);
    }
  }
}
