// Shared by the analysis tests: example parts as base jobs, transformed copies of them, and a
// local runner.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "analysis/job_runner.h"
#include "proto/convert.h"

namespace tolgrasp::analysis::testing {

inline v1::JobSpec ExampleJob(const std::string& part, std::uint32_t perturbations = 400) {
  const std::string path = std::string(TOLGRASP_SOURCE_DIR) + "/examples/parts/" + part + ".json";
  Result<std::string> text = ReadTextFile(path);
  EXPECT_TRUE(text.ok()) << text.status().message();
  Result<v1::Part> parsed = ParsePartJson(*text, path);
  EXPECT_TRUE(parsed.ok()) << parsed.status().message();
  v1::JobSpec job;
  *job.mutable_part() = *parsed;
  job.mutable_candidates()->set_density(1.5);
  job.mutable_candidates()->set_angle_count(5);
  job.set_perturbations(perturbations);
  return job;
}

// x -> scale * R(quarter_turns * 90 deg) x + offset on every vertex and the centre of mass;
// sigmas and an explicit gripper width scale with the part. Quarter turns and powers of two
// are exact in floating point.
inline v1::JobSpec Transformed(v1::JobSpec job, int quarter_turns, double scale, double dx,
                               double dy) {
  auto apply = [&](v1::Point2* p) {
    double x = p->x(), y = p->y();
    for (int i = 0; i < ((quarter_turns % 4) + 4) % 4; ++i) {
      const double t = x;
      x = -y;
      y = t;
    }
    p->set_x(scale * x + dx);
    p->set_y(scale * y + dy);
  };
  v1::Part* part = job.mutable_part();
  for (v1::Point2& v : *part->mutable_vertices()) apply(&v);
  if (part->has_center_of_mass()) apply(part->mutable_center_of_mass());
  v1::Tolerance* t = part->mutable_tolerance();
  t->set_vertex_sigma(t->vertex_sigma() * scale);
  t->set_com_sigma(t->com_sigma() * scale);
  for (v1::VertexTolerance& o : *t->mutable_vertex_overrides()) o.set_sigma(o.sigma() * scale);
  if (job.gripper().has_width()) job.mutable_gripper()->set_width(job.gripper().width() * scale);
  return job;
}

}  // namespace tolgrasp::analysis::testing
