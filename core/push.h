// f_alpha (Section IV-A1, Figs. 4-5, MECHANICS.md section 4): does the first jaw's push,
// starting from the first contact f_C found, rotate the part into a stable aligned push, and
// where along the part can the aligned jaw end up?
//
// Quasi-static planar pushing, Coulomb friction mu at the jaw, friction cone half-angle
// atan(mu). All quantities in the perturbed part's frame P, lengths in part units. Q is a
// lower bound: every case the model cannot vouch for is a failure.
//
// Notation. Contact point q, approach a (jaw normal into the part), C = part.p_PC.
// The "C side" of the jaw is the half of the jaw face, from the contact, on C's side of the
// push line {q + lambda a}: j = +-d_P with (C - q).j > 0, reach R = jaw length on that side.
//
// M1 Contact normal. Corner-on-edge: the contacted edge's inward normal n_e. Vertex-on-face:
//    the jaw normal a. The contact sticks (zero slip) iff C lies in the friction cone about
//    the normal at q: corner-on-edge |D| <= mu r, with r = (C - q).n_e the distance of C from
//    the edge line and D the offset of q from the foot of C along the edge; vertex-on-face
//    |l| <= mu h with h = (C - q).a, l = (C - q).d_P. C must lie strictly on the part side of
//    the normal's base line (r > 0, h > 0), else no push can be vouched for (kComBehindContact).
// M2 Rotation sense. The part turns so that the side of the contact toward C lags. This is
//    Mason's voting theorem: when C is outside the friction cone both cone edges pass on the
//    same side of C and fix the sense (C's side of the normal line, i.e. of the foot of C on
//    the edge); when C is inside the cone (sticking) they disagree and the push line decides
//    (C's side of the line {q + lambda a}). Alignment needs the jaw body on the lagging side:
//      corner-on-edge: the jaw body extends from q towards the foot of C (D > 0, measured in
//      the jaw body direction) and, when sticking, (C - q).j > 0 as well; otherwise
//      kRotatesAway (Fig. 4 centre, right), or kSlipsAwayFromCom when sliding (Fig. 4 left).
//      vertex-on-face: the jaw extends beyond q on C's side (R > 0, else kRotatesAway);
//      l = 0 exactly gives no rotation sense (kComOnPushLine). The edge to align is the
//      vertex's adjacent edge leaving q towards C's side of the push line that the pivot
//      brings down first (smallest angle to the jaw); none on that side -> kRotatesAway.
// M3 Zero-slip pivot. With a sticking contact q is fixed on both part and jaw; the part
//    rotates about q and, relative to the part, the C-side half of the jaw (length R) sweeps
//    from its initial direction towards the part. The first thing it meets ends the pivot:
//      - the edge to be aligned lying flush (the contacted edge, or for vertex-on-face the
//        vertex's adjacent edge on C's side) -> aligned on that edge;
//      - another polygon vertex within the reach R -> the jaw rests on q and that vertex
//        (AlignedJaw::edge = -1, second_vertex set);
//      - the jaw's far end (at distance R) meeting an edge e2 ("the gripper jaw contacts
//        another edge", Section IV-A1): credited as a second support, like a vertex, only if
//        e2 lies within the friction angle of the jaw (|sin| <= mu |cos| of their angle), so
//        that the far corner can push along the jaw normal without sliding; the jaw then
//        rests on q and that corner point (edge = -1, far_end_edge set). A steeper e2 would
//        let the corner slide along it and the pose is unknown: kFarEndContact.
//    Near-ties (angles within kPivotTieTol, push.cc) resolve to the aligning edge: its flush
//    support is then a subset of the true one, so coverage can only get stricter.
//    Only features turned by < 90 degrees can be met before the aligning edge (which is at
//    < 90 degrees by construction). Corner-on-edge: the cone is fixed in
//    the part, so sticking at the start means sticking throughout. Vertex-on-face: the cone
//    turns with the jaw; the pivot is exact only if C is still inside the cone about the
//    FINAL jaw normal (the angle between q->C and the jaw normal grows monotonically), else
//    the push is analysed as a slip push (M5), whose range contains every outcome.
// M4 Coverage. The aligned push is stable iff the foot of C on the jaw line lies strictly
//    inside the support: between q and the second vertex, or inside the flush contact section
//    (edge intersected with the jaw) -- by more than kCoverageTol * w -- and C is strictly on
//    the part side (kComNotCovered otherwise).
// M5 Conservative slip (Fig. 5). Configuration space of the edge e that will align: sigma =
//    position along e's line of the jaw's end on the far side from C (measured towards the
//    foot of C, sigma_f the foot), and the angle theta between jaw and e. Outside the sticking
//    band the contact slides towards the foot and theta only decreases; the motion ends no
//    later than entering the band |sigma_f - sigma| <= mu r. So the aligned jaw covers
//    [sigma, sigma + w] along e for some sigma in
//      corner-on-edge:  [0, sigma_hi],       sigma = 0 at the corner q,
//      vertex-on-face:  [-(w - R), sigma_hi], sigma = 0 at the vertex q,
//    with sigma_hi = max(0, sigma_f - mu r)
//        (the vertex slides along the jaw away from C, or sticks, until the jaw's end reaches
//        it; from then on the jaw corner slides on e as in the corner-on-edge case). Where C is
//        outside the cone the only motions consistent with Coulomb friction and a centre of
//        rotation on the far side of C from the force line are: stick, or slide in the
//        direction stated (corner towards the foot, vertex away from C); both stay in range.
//    The push counts only if every sigma in the range aligns and covers C:
//      - the push must keep turning e onto the jaw after entering the sticking band, where the
//        push line takes over the vote (M2): the offset from the foot at entry,
//        min(sigma_f - (start of the corner phase), mu r), must exceed r tan(theta') for every
//        angle theta' <= theta reached; we require it for theta (else kSlipNotGuaranteed).
//        For the corner-on-edge case this is tan(theta) < mu;
//      - the sliding corner never leaves e before the band (else kSlipLeavesEdge);
//      - nothing but e can touch the jaw on the way: the polygon does not meet the convex
//        quadrilateral B = {0 <= s <= sigma_hi + w, 0 < h <= min(w sin theta, s tan theta)}
//        (h = height above e's line, outside the part) that contains every intermediate jaw
//        (else kSlipObstructed; no second-vertex contact is credited while slipping);
//      - the foot of C is strictly inside jaw intersected with e for every sigma: sigma_hi <
//        sigma_f < min(sigma_lo + w, end of e) (else kSlipRangeFails).
//    With mu = 0 nothing sticks and the entry test fails, so every corner or vertex push fails
//    (the corner may reach the foot, where the torque vanishes, before e is aligned); only a
//    flush first contact (M6) can succeed.
//    The placement range is exact for this model: the aligned pose is known only to lie in it.
// M6 Flush first contact: already aligned, no rotation; success iff M4 holds on the flush
//    section.
// Rules that differ by model (Gripper::model; docs/model.md "Rule 2c" and "Rule 2d"):
// M1' (2c) Tilted sticking. theta = the angle between the push direction a and the contact
//    normal: for a corner on edge e the angle between the jaw and e (sin_t, cos_t of M5);
//    for a vertex on the face 0 (the normal is the jaw's own). Default: a corner sticks only
//    if C is in the cone AND tan(theta) < mu (strict); otherwise it may slide (the pusher's
//    velocity can leave the limit-surface motion cone for tan(theta) > mu (1 + r^2/c^2)) and
//    M5 decides. Paper: C in the cone sticks. The far-end support of M3 uses the same test:
//    default tan < mu, paper tan <= mu. Because M2 already requires (C - q).j > 0, i.e.
//    tan(theta) < D / r <= mu, for a sticking corner, 2c changes only failure reasons
//    (rotates-away -> slip-not-guaranteed / slips-away-from-com) and exact ties at the far end.
// M7 (2d) Two-support end of a corner pivot. Jaw 1 rests on its corner q (on e) and a second
//    support p2; with no internal force along the jaw line each support carries its share of
//    the push along a, so q's share must lie in e's friction cone: tan(theta_f) < mu with
//    theta_f the angle left between the final jaw line and e (end_tilt). Default only, else
//    kFirstContactSlides. theta_f < theta and M2 give tan(theta_f) < mu whenever this point
//    is reached, so the check is a guard that no push has failed (docs/model.md).
#pragma once

#include "core/aligned_jaw.h"
#include "core/first_contact.h"
#include "core/grasp.h"
#include "core/gripper.h"
#include "core/boundary_boxes.h"
#include "core/perturbation.h"

namespace tolgrasp {

// Coverage and obstruction margins, relative to the jaw width w (scale-free). Failing inside
// the margin is the conservative side; 1e-9 w is far below any tolerance a part is made to
// and far above the rounding of the dot products that produce the compared values.
inline constexpr double kCoverageTol = 1e-9;     // foot of C must be this far inside
inline constexpr double kObstructionTol = 1e-9;  // heights above e's line below this are e itself
// Default model (issue 7, docs/model.md "Slide overshoot"): a slipping corner's slide (M5) may
// end up to this fraction of the sticking band's half-width mu r inside the band, not only at
// its edge. M5's "the contact sticks once C is inside the cone" is not exact under the part's
// limit surface (rule 2c); in MuJoCo the corner slid 0.11-0.16 mu r (up to 9% of w) past M5's
// end. 0.5: three times the largest overshoot seen, and still short of the foot of C (1.0),
// where the jaw would no longer cover C and every slip push would fail.
inline constexpr double kSlideOvershoot = 0.5;
// Default model (issue 7, docs/model.md "Sticking slide"): a sticking corner (M1, C in the cone)
// whose pivot ends flush on e may end anywhere from the corner q up to kStickSlide x r x theta
// along e towards the foot of C (r: C's distance from e's line; theta: the pivot angle, rad).
// In MuJoCo such corners slid 0.35-0.73 r theta, and up to 1.11 r theta where C lies near the
// push line (D close to r tan theta), robustly under every fidelity change (the rigid
// quasi-static analysis says they stick); 1.5 covers them with a margin of 1.35. M2 gives only
// r tan theta < D, so a slide of 1.5 r theta may reach the foot of C: then the jaw's end can
// stop at or past the foot and M4 fails (com_not_covered), as the simulation's corner did.
inline constexpr double kStickSlide = 1.5;

enum class PushFailure {
  kNone,               // success
  kNoContact,          // f_C found no contact: the jaw misses the part
  kComBehindContact,   // C not strictly on the part side of the contact normal's base line
                       // (r <= 0 or h <= 0): no push about this contact can be vouched for
  kComOnPushLine,      // vertex-on-face with C exactly on the push line: no rotation sense
  kRotatesAway,        // sticking, but the part turns the contacted edge away from the jaw
                       // (jaw body on the side away from C; Fig. 4 centre/right), or the jaw
                       // has no length on C's side, or no adjacent edge on C's side to align
  kSlipsAwayFromCom,   // contact outside the friction cone and the jaw body extends away from
                       // the foot of C: the contact slides off towards C and the edge lifts
                       // (Fig. 4 left)
  kFarEndContact,      // zero-slip pivot: the jaw's far end meets an edge too steep for
                       // friction first (M3; default model: tan >= mu, paper: tan > mu)
  kFirstContactSlides, // default model, rule 2d: a corner pivot ends on two supports with
                       // the corner tilted from its edge by tan(theta_f) >= mu (M7)
  kComNotCovered,      // aligned, but the foot of C is not strictly inside the support
  kSlipLeavesEdge,     // slip: the sliding corner could run off the aligning edge's end
  kSlipObstructed,     // slip: another feature could touch the jaw before alignment
  kSlipRangeFails,     // slip: some placement in the range does not cover C
  kSlipNotGuaranteed,  // slip: the model cannot vouch for alignment: entering the sticking
                       // band the push line could turn the edge away (tan(theta) >= mu for a
                       // corner, always with mu = 0), or a degenerate zero angle
};
const char* ToString(PushFailure failure);

struct PushOutcome {
  bool ok = false;
  PushFailure failure = PushFailure::kNoContact;
  bool slip = false;        // the push went through the conservative-slip analysis (M5)
  AlignedJaw jaw;           // valid when ok; jaw.slip == slip
  int second_vertex = -1;   // vertex that became the second contact, -1 if flush on an edge
                            // or resting on the jaw's far end
  int far_end_edge = -1;    // edge met by the jaw's far end in the pivot (M3), -1 if none
  // Explanation (valid from the point the analysis reached; NaN-free defaults otherwise):
  int aligned_edge = -1;    // edge analysed for alignment (the contacted edge, or the C-side
                            // adjacent edge for vertex-on-face), -1 if none
  double r = 0;             // distance of C from the aligned line (part side positive)
  double foot_s = 0;        // foot of C on the aligned line, in jaw.o_P/u_P's s coordinate
  double stick_lo = 0;      // sticking band of the aligning edge in s: [foot - mu r, foot + mu r]
  double stick_hi = 0;
  double pivot_angle = 0;   // angle (rad) the part turns relative to the jaw until aligned
  bool tilt_slips = false;  // corner-on-edge: C in the cone but tan(theta) >= mu, so the
                            // default model ran the slip analysis (rule 2c, M1)
  double end_tilt = 0;      // corner pivot ending on two supports: angle (rad) left between
                            // the final jaw line and the contacted edge (rule 2d, M7)
};

// REQUIRES: contact == FindFirstContact(part.v_P, grasp, gripper.width); gripper valid.
// Allocation-free. `boxes`, if given, are the BoundaryBoxes of part.v_P: the pivot sweep (M3)
// and the slip obstruction test (M5) then visit only the boundary chunks whose box can hold
// what they look for (the others provably cannot), with the same result as without them.
PushOutcome Push(const PerturbedPart& part, const Grasp& grasp, const FirstContact& contact,
                 const Gripper& gripper, const BoundaryBoxes* boxes = nullptr);

}  // namespace tolgrasp
