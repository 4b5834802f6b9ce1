// The push-grasp of one perturbed part simulated in MuJoCo (2.2.2), independently of the
// model in core/: an extruded prism on a table, two kinematically driven jaws with Coulomb
// friction mu, jaw 1 pushing along the grasp's approach direction quasi-statically, then
// jaw 2 closing with a force, then a force-closure test. docs/model.md "Validation in a
// physics engine" states the setup, the success criterion and the calibration.
//
// Frames and units. The world frame is the perturbed part's frame P scaled to metres:
// x_world = scale * x_P with scale = part_size_m / diameter (the part's largest vertex
// distance becomes part_size_m); z is up, the table top is z = 0. Poses reported back
// (SimOutcome) are in part units and radians: the part's rigid motion since the start, i.e.
// the displacement of frame P.
//
// Model (MJCF, built as a string and loaded from a MuJoCo VFS):
//  - part: one free body; collision for the jaws is the union of convex prisms of
//    ConvexPieces (sim/convex_pieces.h), height `thickness`; mass `mass` at (C, thickness/2)
//    with the polygon's own inertia about C (set explicitly); support on the table through a
//    grid of small spheres under the outline (the pressure distribution is then decided by
//    the rigid-body moment balance about C, as for a real flat part), friction mu_support.
//  - gripper: a mocap body translated along the approach a; jaw 1 is `segments` boxes side by
//    side over the jaw face [0, w] (MuJoCo gives one contact per convex pair, so a face is a
//    row of boxes to give a flush contact a distributed patch), friction mu; jaw 2 is the same
//    row on a child body, on a slide joint closing along -a, driven by a constant force with
//    joint damping (closing speed close_speed).
//  - solver: elliptic cones, condim 3, noslip iterations (no creep in sticking contacts),
//    impratio, small timestep; see SimOptions.
// Phases: (1) push: the gripper moves along a at push_speed from a little before f_C's
//  contact until the part's rotation has settled (or max_push_diameters); (2) close: jaw 2 is
//  placed just beyond the part and closes with squeeze force F; (3) hold: gravity and the
//  table are removed and small in-plane test wrenches are applied one at a time.
// Success ("held"): after the squeeze both jaws touch the part, the jaws are apart by more
// than min_gap (the part was not squeezed out) and no test wrench moves any part vertex by
// more than hold_tolerance (relative to the gripper).
#pragma once

#include <string>
#include <vector>

#include "core/grasp.h"
#include "core/gripper.h"
#include "core/perturbation.h"
#include "core/vec2.h"

namespace tolgrasp::sim {

struct SimOptions {
  double part_size_m = 0.1;         // the part's diameter in metres (sets `scale`)
  double thickness_m = 0.004;       // prism height
  double jaw_z_lo_m = 0.0005;       // jaws touch the part between these heights (low, so the
  double jaw_z_hi_m = 0.002;        //   pushing force's tipping moment stays small)
  double mass_kg = 0.1;
  double mu_support = 0.3;          // part-table Coulomb friction
  double push_speed = 0.05;         // m/s (quasi-static: tested that halving it changes nothing)
  double close_speed = 0.05;        // m/s, jaw 2's free closing speed
  double squeeze_force = 5.0;       // N, jaw 2 (about 5x the part's weight)
  double timestep = 0.002;          // s
  int noslip_iterations = 10;
  double impratio = 10;
  int segments = 10;                // boxes per jaw face (not converged on marginal pairs: a
                                    //   vertex sliding over the seams between boxes can catch;
                                    //   39, 40, 41 boxes flip some outcomes; docs/model.md 8)
  int support_grid = 5;             // support spheres on a grid of about this many per side
  double max_push_diameters = 2.0;  // push travel limit after first contact, in diameters
  double settle_diameters = 0.05;   // rotation must be settled over this travel to stop
  double settle_angle = 2e-4;       // rad: "settled" = turned less than this over that travel
  double test_force = 0.05;         // test wrench: this x mu x F along the jaws, x F across,
  double test_torque = 0.02;        //   and this x mu x F x (jaw gap) about z
  double small_test_scale = 0.2;    // a second, smaller test first: this x the wrenches above
                                    //   (0.01 mu F along the jaws); SimOutcome.held_small_wrench
  double hold_tolerance = 0.01;     // max vertex displacement under the test, x diameter
  double min_gap = 0.01;            // jaws closer than this x diameter: squeezed out
  int record_every = 20;            // trajectory sample every this many steps
  // Sim geometry only (an artefact probe, 0 = off): every convex vertex with an interior
  // angle below 60 degrees is cut by a chamfer this x diameter long along each edge.
  double vertex_chamfer = 0;
  // Fidelity probes (bench/sim_one): MuJoCo's pyramidal friction cones instead of elliptic, and
  // the contacts' time constant solref[0] as this multiple of the timestep.
  bool pyramidal_cone = false;
  bool capsule_jaw = false;  // jaws as overlapping collinear capsules (no seams), not boxes
  double solref_steps = 2;
};

// One recorded instant: the part's pose (frame P's displacement, part units / rad) and the
// gripper's travel along a (part units, 0 at the start of the push) and jaw 2's opening.
struct SimSample {
  double time = 0;
  int phase = 0;          // 1 push, 2 close, 3 hold
  Vec2 p = Vec2::Zero();  // translation of frame P's origin
  double theta = 0;       // rotation of P, CCW
  double gripper_travel = 0;
  double jaw2_opening = 0;  // distance of jaw 2's face from jaw 1's, part units
};

struct SimOutcome {
  bool success = false;
  // "held"; or why not: "no_contact" (the jaw misses the part), "push_not_settled",
  // "jaw1_lost" / "jaw2_lost" (no contact with that jaw after the squeeze), "squeezed_out",
  // "moved_under_test" (a test wrench moved the part), "unstable" (the simulation diverged).
  std::string reason;
  double push_rotation = 0;      // rad, part rotation during the push
  double push_travel = 0;        // part units of gripper travel after first contact
  double test_displacement = 0;  // largest vertex displacement under the test, part units
  // The same criterion under the small test (small_test_scale x the wrenches), run first.
  bool held_small_wrench = false;
  double test_displacement_small = 0;
  // Jaw 1's corner (u = 0 on the jaw face) in the part frame P when the push first made
  // contact and when it ended: equal for a sticking pivot, apart for a slip.
  Vec2 corner_at_contact_P = Vec2::Zero();
  Vec2 corner_at_end_P = Vec2::Zero();
  // Lateral shift of the part relative to the gripper during the close (part units, along
  // LeftPerp(a)): jaw 2's slide on a steep edge moves the part along the jaws.
  double close_shift = 0;
  std::vector<SimSample> trajectory;
  Vec2 a_P = Vec2::UnitX();      // approach and jaw geometry, for drawing
  Vec2 corner_start_P = Vec2::Zero();  // jaw 1's corner at the start of the push
  int side = 1;
  double width = 0;
  double scale = 1;              // metres per part unit
};

// Simulates grasp `grasp` with `gripper` (width w, friction mu; the model selector is
// ignored) on `part` (a valid perturbation: simple CCW polygon, C inside its hull).
// Deterministic. Thread-safe (loading serialised internally; each call owns its model and
// data). Throws std::runtime_error if MuJoCo refuses the model (message included).
SimOutcome SimulatePushGrasp(const PerturbedPart& part, const Grasp& grasp,
                             const Gripper& gripper, const SimOptions& options = {});

// The MJCF text SimulatePushGrasp loads (for inspection and tests).
std::string PushGraspMjcf(const PerturbedPart& part, const Grasp& grasp, const Gripper& gripper,
                          const SimOptions& options);

}  // namespace tolgrasp::sim
