// One push-grasp in MuJoCo from numbers (issue 7 diagnostics; docs/model.md section 8):
//   sim_one MU W SIDE PX PY AX AY CX CY X0 Y0 X1 Y1 ...  [--segments N] [--chamfer F]
//           [--timestep S] [--speed M_PER_S] [--noslip N] [--impratio R] [--support-grid N]
//           [--squeeze NEWTON] [--pyramidal] [--solref-steps K] [--capsule]   (fidelity probes: SimOptions fields)
// (grasp contact point P, approach A, centre of mass C, vertices CCW; `tolgrasp explain` prints
// them). Prints the outcome and jaw 1's corner in the part frame at contact and after the push.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <numbers>
#include <vector>

#include "sim/push_grasp_sim.h"

using namespace tolgrasp;

int main(int argc, char** argv) {
  std::vector<double> x;
  sim::SimOptions o;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--segments") == 0 && i + 1 < argc) {
      o.segments = std::atoi(argv[++i]);
    } else if (std::strcmp(argv[i], "--chamfer") == 0 && i + 1 < argc) {
      o.vertex_chamfer = std::atof(argv[++i]);
    } else if (std::strcmp(argv[i], "--timestep") == 0 && i + 1 < argc) {
      o.timestep = std::atof(argv[++i]);
    } else if (std::strcmp(argv[i], "--speed") == 0 && i + 1 < argc) {
      o.push_speed = std::atof(argv[++i]);
    } else if (std::strcmp(argv[i], "--noslip") == 0 && i + 1 < argc) {
      o.noslip_iterations = std::atoi(argv[++i]);
    } else if (std::strcmp(argv[i], "--impratio") == 0 && i + 1 < argc) {
      o.impratio = std::atof(argv[++i]);
    } else if (std::strcmp(argv[i], "--support-grid") == 0 && i + 1 < argc) {
      o.support_grid = std::atoi(argv[++i]);
    } else if (std::strcmp(argv[i], "--capsule") == 0) {
      o.capsule_jaw = true;
    } else if (std::strcmp(argv[i], "--pyramidal") == 0) {
      o.pyramidal_cone = true;
    } else if (std::strcmp(argv[i], "--solref-steps") == 0 && i + 1 < argc) {
      o.solref_steps = std::atof(argv[++i]);
    } else if (std::strcmp(argv[i], "--squeeze") == 0 && i + 1 < argc) {
      o.squeeze_force = std::atof(argv[++i]);
    } else {
      x.push_back(std::atof(argv[i]));
    }
  }
  if (x.size() < 15 || (x.size() - 9) % 2 != 0) {
    std::fprintf(stderr, "usage: sim_one MU W SIDE PX PY AX AY CX CY X0 Y0 X1 Y1 X2 Y2 ...\n");
    return 2;
  }
  const Gripper gripper{x[1], x[0], MechanicsModel::kDefault};
  Grasp g;
  g.side = x[2] < 0 ? -1 : +1;
  g.p_P = {x[3], x[4]};
  g.a_P = Vec2(x[5], x[6]).normalized();
  PerturbedPart part;
  part.p_PC = {x[7], x[8]};
  for (std::size_t i = 9; i + 1 < x.size(); i += 2) part.v_P.emplace_back(x[i], x[i + 1]);
  const sim::SimOutcome out = sim::SimulatePushGrasp(part, g, gripper, o);
  double lo = 0, hi = 0;
  bool first = true;
  for (const sim::SimSample& s : out.trajectory) {
    if (s.phase != 2) continue;
    lo = first ? s.theta : std::min(lo, s.theta);
    hi = first ? s.theta : std::max(hi, s.theta);
    first = false;
  }
  const double deg = 180 / std::numbers::pi;
  std::printf("success %d reason %s push_rotation %.3f deg close_turn %.3f deg close_shift %.3f "
              "corner_at_contact (%.4f, %.4f) corner_at_end (%.4f, %.4f) test_disp %.3f small %d\n",
              out.success, out.reason.c_str(), out.push_rotation * deg, (hi - lo) * deg,
              out.close_shift, out.corner_at_contact_P.x(), out.corner_at_contact_P.y(),
              out.corner_at_end_P.x(), out.corner_at_end_P.y(), out.test_displacement,
              out.held_small_wrench);
}
