#include "core/grasp_evaluator.h"

#include <algorithm>
#include <cmath>

#include "core/format.h"

namespace tolgrasp {

const char* ToString(GraspTrace::Stage stage) {
  switch (stage) {
    case GraspTrace::Stage::kFirstContact: return "first_contact";
    case GraspTrace::Stage::kPush: return "push";
    case GraspTrace::Stage::kClosure: return "closure";
    case GraspTrace::Stage::kSuccess: return "success";
  }
  return "unknown";
}

GraspTrace ExplainGrasp(const PerturbedPart& part, const Grasp& grasp, const Gripper& gripper) {
  GraspTrace trace;
  trace.first_contact = FindFirstContact(part.v_P, grasp, gripper.width);
  if (trace.first_contact.kind == FirstContact::Kind::kNone) {
    trace.stage = GraspTrace::Stage::kFirstContact;
    trace.push.failure = PushFailure::kNoContact;
    trace.verdict = "no contact: the jaw misses the part";
    return trace;
  }
  trace.push = Push(part, grasp, trace.first_contact, gripper);
  if (!trace.push.ok) {
    trace.stage = GraspTrace::Stage::kPush;
    trace.verdict = std::string("push failed: ") + ToString(trace.push.failure);
    return trace;
  }
  ClosureGeometry geometry;
  geometry.Reset(part.v_P, trace.push.jaw, gripper);
  std::vector<double> points, scratch;
  const bool closes = ClosureHoldsOverRange(geometry, trace.push.jaw.t_lo, trace.push.jaw.t_hi,
                                            &trace.closure, &points, &scratch);
  for (std::size_t k = 0; k < trace.closure.size(); ++k) {
    if (!trace.closure[k].closure.ok()) {
      trace.failing_sample = static_cast<int>(k);
      break;
    }
  }
  if (!closes) {
    trace.stage = GraspTrace::Stage::kClosure;
    const GraspTrace::ClosureSample& bad =
        trace.closure[static_cast<std::size_t>(trace.failing_sample)];
    trace.verdict = std::string("no closure at t = ") + FormatDouble(bad.t) + ": " +
                    ToString(bad.closure.failure);
    return trace;
  }
  trace.stage = GraspTrace::Stage::kSuccess;
  trace.success = true;
  // Name the modes that closed, in order of first appearance.
  std::string modes;
  for (const auto& sample : trace.closure) {
    const std::string mode = ToString(sample.closure.mode);
    if (modes.find(mode) == std::string::npos) modes += (modes.empty() ? "" : ", ") + mode;
  }
  trace.verdict = std::string("success: ") + (trace.push.slip ? "slip" : "zero-slip") +
                  " push, closure by " + modes;
  return trace;
}

bool GraspSucceedsReference(const PerturbedPart& part, const Grasp& grasp,
                            const Gripper& gripper) {
  return ExplainGrasp(part, grasp, gripper).success;
}

bool OnBoundary(const PerturbedPart& part, const Grasp& grasp, const Gripper& gripper) {
  const bool verdict = GraspSucceedsReference(part, grasp, gripper);
  const double delta = kBoundaryShift * gripper.width;
  for (const double sign : {+1.0, -1.0}) {
    Grasp shifted = grasp;
    shifted.p_P = grasp.p_P + sign * delta * grasp.jaw_dir_P();
    if (GraspSucceedsReference(part, shifted, gripper) != verdict) return true;
    Grasp turned = grasp;
    const double angle = sign * kBoundaryShift;  // delta / w radians
    const double c = std::cos(angle), s = std::sin(angle);
    turned.a_P = Vec2(c * grasp.a_P.x() - s * grasp.a_P.y(), s * grasp.a_P.x() + c * grasp.a_P.y());
    if (GraspSucceedsReference(part, turned, gripper) != verdict) return true;
  }
  // Directions 2 pi frac(i phi + variant sqrt(2)): spread over the circle, fixed.
  constexpr double kGolden = 0.6180339887498949, kSilver = 0.41421356237309515;
  constexpr double kTwoPi = 6.283185307179586;
  PerturbedPart moved;
  for (int variant = 1; variant <= 4; ++variant) {
    const auto offset = [&](std::size_t i) {
      const double x = static_cast<double>(i + 1) * kGolden + variant * kSilver;
      const double theta = kTwoPi * (x - std::floor(x));
      return Vec2(delta * std::cos(theta), delta * std::sin(theta));
    };
    moved.v_P.resize(part.v_P.size());
    for (std::size_t i = 0; i < part.v_P.size(); ++i) moved.v_P[i] = part.v_P[i] + offset(i);
    moved.p_PC = part.p_PC + offset(part.v_P.size());
    if (GraspSucceedsReference(moved, grasp, gripper) != verdict) return true;
  }
  return false;
}

GraspEvaluator::GraspEvaluator(const Gripper& gripper, bool boundary_boxes)
    : gripper_(gripper), use_boxes_(boundary_boxes), vertex_line_cache_(kVertexLineSlots) {}

FirstContact GraspEvaluator::FirstContactOf(const Grasp& grasp) {
  return boxes_ready_ ? FindFirstContact(boxes_, grasp, gripper_.width)
                      : FindFirstContact(part_->v_P, grasp, gripper_.width);
}

void GraspEvaluator::Reset(const PerturbedPart& part) {
  part_ = &part;
  ++generation_;
  if (edge_cache_.size() < part.v_P.size()) edge_cache_.resize(part.v_P.size());
  boxes_ready_ = use_boxes_ && part.v_P.size() >= BoundaryBoxes::kMinVertices;
  if (boxes_ready_) {
    boxes_.Build(part.v_P);
    ++boxes_built_;
  }
}

bool GraspEvaluator::ClosesDirectly(const AlignedJaw& jaw) {
  ++direct_evaluations_;
  geometry_.Reset(part_->v_P, jaw, gripper_);
  return ClosureHoldsOverRange(geometry_, jaw.t_lo, jaw.t_hi, nullptr, &points_, &scratch_);
}

namespace {
bool SameLine(const AlignedJaw& a, const AlignedJaw& b) {
  return a.o_P == b.o_P && a.u_P == b.u_P && a.contact_lo == b.contact_lo &&
         a.contact_hi == b.contact_hi;
}
}  // namespace

bool GraspEvaluator::Succeeds(const Grasp& grasp) {
  const FirstContact contact = FirstContactOf(grasp);
  if (contact.kind == FirstContact::Kind::kNone) return false;
  const PushOutcome push = Push(*part_, grasp, contact, gripper_, boxes_ready_ ? &boxes_ : nullptr);
  if (!push.ok) return false;
  const AlignedJaw& jaw = push.jaw;
  if (jaw.edge < 0 || static_cast<std::size_t>(jaw.edge) >= part_->v_P.size()) {
    // First sight of a line: evaluate directly and remember it; second sight: prepare its
    // interval set (many such lines are met only once, where preparing would cost more).
    for (EdgeCache& line : vertex_line_cache_) {
      if (line.generation == generation_ && SameLine(line.key, jaw)) {
        if (!line.prepared) {
          line.geometry.Reset(part_->v_P, jaw, gripper_);
          line.intervals.Prepare(line.geometry);
          line.prepared = true;
          ++intervals_built_;
        }
        return line.intervals.Contains(jaw.t_lo, jaw.t_hi);
      }
    }
    EdgeCache& line = vertex_line_cache_[vertex_line_next_];
    vertex_line_next_ = (vertex_line_next_ + 1) % kVertexLineSlots;
    line.key = jaw;
    line.generation = generation_;
    line.prepared = false;
    return ClosesDirectly(jaw);
  }
  EdgeCache& cache = edge_cache_[static_cast<std::size_t>(jaw.edge)];
  if (cache.generation != generation_) {
    cache.geometry.Reset(part_->v_P, jaw, gripper_);
    cache.intervals.Prepare(cache.geometry);
    cache.key = jaw;
    cache.generation = generation_;
    ++intervals_built_;
  } else if (!SameLine(cache.key, jaw)) {
    return ClosesDirectly(jaw);
  }
  return cache.intervals.Contains(jaw.t_lo, jaw.t_hi);
}

}  // namespace tolgrasp
