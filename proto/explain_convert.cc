// GraspTrace (core/grasp_evaluator.h) -> v1::GraspExplanation, for `tolgrasp explain`.
#include <numbers>

#include "core/grasp_evaluator.h"
#include "core/perturbation.h"
#include "proto/convert.h"

namespace tolgrasp {
namespace {

void SetPoint(v1::Point2* out, const Vec2& p) {
  out->set_x(p.x());
  out->set_y(p.y());
}

const char* StatusName(PerturbationStatus status) {
  switch (status) {
    case PerturbationStatus::kValid: return "valid";
    case PerturbationStatus::kNotSimple: return "not_simple";
    case PerturbationStatus::kComOutsideHull: return "com_outside_hull";
  }
  return "unknown";
}

void Convert(const JawTwoContact& c, v1::JawTwoContactTrace* out) {
  out->set_kind(ToString(c.kind));
  out->set_feature(c.feature);
  out->set_band_end(c.band_end);
  out->set_s(c.s);
  out->set_h(c.h);
  SetPoint(out->mutable_point(), c.p_P);
}

}  // namespace

v1::GraspExplanation MakeGraspExplanation(const ResolvedJob& job, std::uint32_t grasp,
                                          std::uint64_t perturbation, bool nominal,
                                          PerturbationStatus status, const PerturbedPart& part,
                                          const GraspTrace* trace) {
  v1::GraspExplanation out;
  out.set_grasp(grasp);
  out.set_perturbation(perturbation);
  out.set_nominal(nominal);
  out.set_perturbation_status(StatusName(status));
  if (grasp < job.model.candidates.size()) {
    *out.mutable_pose() = ToProto(job.model.candidates[grasp], grasp);
  }
  for (const Vec2& v : part.v_P) SetPoint(out.add_vertices(), v);
  SetPoint(out.mutable_center_of_mass(), part.p_PC);
  out.set_gripper_width(job.model.gripper.width);
  out.set_friction(job.model.gripper.mu);
  if (trace == nullptr) {
    out.set_stage("perturbation");
    out.set_success(false);
    out.set_failing_sample(-1);
    out.set_verdict(std::string("perturbation rejected (") + ToString(status) +
                    "): counted as a failure for every grasp");
    return out;
  }

  const FirstContact& fc = trace->first_contact;
  v1::FirstContactTrace* first = out.mutable_first_contact();
  first->set_kind(ToString(fc.kind));
  first->set_edge(fc.edge);
  first->set_vertex(fc.vertex);
  SetPoint(first->mutable_point(), fc.q_P);
  first->set_travel(fc.travel);
  first->set_u(fc.u);
  first->set_u_lo(fc.u_lo);
  first->set_u_hi(fc.u_hi);

  const PushOutcome& push = trace->push;
  v1::PushTrace* p = out.mutable_push();
  p->set_ok(push.ok);
  p->set_failure(ToString(push.failure));
  p->set_slip(push.slip);
  v1::AlignedJawTrace* jaw = p->mutable_jaw();
  SetPoint(jaw->mutable_origin(), push.jaw.o_P);
  SetPoint(jaw->mutable_direction(), push.jaw.u_P);
  jaw->set_contact_lo(push.jaw.contact_lo);
  jaw->set_contact_hi(push.jaw.contact_hi);
  jaw->set_t_lo(push.jaw.t_lo);
  jaw->set_t_hi(push.jaw.t_hi);
  jaw->set_edge(push.jaw.edge);
  jaw->set_slip(push.jaw.slip);
  p->set_second_vertex(push.second_vertex);
  p->set_aligned_edge(push.aligned_edge);
  p->set_r(push.r);
  p->set_foot_s(push.foot_s);
  p->set_stick_lo(push.stick_lo);
  p->set_stick_hi(push.stick_hi);
  p->set_pivot_angle(push.pivot_angle * 180.0 / std::numbers::pi);

  for (const GraspTrace::ClosureSample& sample : trace->closure) {
    v1::ClosureSampleTrace* s = out.add_closure();
    s->set_t(sample.t);
    s->set_mode(ToString(sample.closure.mode));
    s->set_failure(ToString(sample.closure.failure));
    Convert(sample.closure.contact, s->mutable_contact());
    s->set_contact_count(sample.closure.contact_count);
    s->set_slip_end_t(sample.closure.slip_end_t);
    Convert(sample.closure.slip_end_contact, s->mutable_slip_end_contact());
    s->set_slip_end_mode(ToString(sample.closure.slip_end_mode));
    s->set_slip_end_failure(ToString(sample.closure.slip_end_failure));
  }
  out.set_failing_sample(trace->failing_sample);
  out.set_stage(ToString(trace->stage));
  out.set_success(trace->success);
  out.set_verdict(trace->verdict);
  return out;
}

}  // namespace tolgrasp
