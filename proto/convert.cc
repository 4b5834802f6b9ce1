// proto <-> core: file reading, protobuf JSON, and the validation of a JobSpec into core types.
// Every user-facing error is "<field path>: <problem>, got <value>" with the field path as it
// appears in a job file ("part.tolerance.vertex_overrides[2].vertex"), so the CLI, the worker
// and the coordinator all report the same text.
#include "proto/convert.h"

#include <google/protobuf/util/json_util.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <sstream>
#include <system_error>
#include <utility>

#include "core/drafting_tolerance.h"
#include "core/format.h"
#include "core/gripper.h"
#include "core/length_unit.h"
#include "core/part.h"
#include "core/tolerance.h"

namespace tolgrasp {
namespace {

// Largest file ReadTextFile accepts. A result with the candidate limit (200,000) is about
// 100 MB of JSON; anything much larger is not a tolgrasp file.
constexpr std::uintmax_t kMaxFileBytes = 512ull << 20;

// A covariance [[xx, xy], [xy, yy]] is PSD when xx, yy >= 0 and xx * yy - xy^2 >= 0. The
// determinant of a covariance typed as decimal text, or computed from sigmas, carries rounding
// of a few ulps of xx * yy; this relative slack accepts exactly-singular ones (xy^2 = xx*yy,
// perfectly correlated) without accepting anything measurably indefinite.
constexpr double kPsdRelativeSlack = 1e-12;

// A GraspPose's approach must be a unit vector; JSON printing round-trips doubles exactly, so
// this only absorbs hand-written files with ~10 significant digits.
constexpr double kUnitVectorTolerance = 1e-9;

// Tolerance.scale above this is a typo, not a tolerance: at 1000x the paper's sigmas every
// sample is a self-intersecting scribble.
constexpr double kMaxToleranceScale = 1000.0;
// An explicit grasp's contact lies on its edge within this fraction of the part's diameter: a
// pose copied from a result file is exact to ~1e-16; a contact off its edge is a wrong edge.
constexpr double kContactOnEdgeTolerance = 1e-9;
constexpr double kMaxAngleRangeDeg = 89.0;  // |phi| < 90 keeps the jaw approaching the edge

std::string Num(double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}
std::string Num(std::uint64_t value) { return std::to_string(value); }
std::string Num(std::uint32_t value) { return std::to_string(value); }
std::string Num(std::int32_t value) { return std::to_string(value); }

std::string Indexed(std::string_view field, std::size_t i) {
  return std::string(field) + "[" + std::to_string(i) + "]";
}

Status Invalid(std::string_view field, std::string_view problem, std::string_view got) {
  return Status::InvalidArgument(std::string(field) + ": " + std::string(problem) + ", got " +
                                 std::string(got));
}
Status Exhausted(std::string_view field, std::string_view problem, std::string_view got) {
  return Status::ResourceExhausted(std::string(field) + ": " + std::string(problem) + ", got " +
                                   std::string(got));
}

std::string FormatCovariance(const v1::Covariance2& c) {
  return "{xx: " + Num(c.xx()) + ", xy: " + Num(c.xy()) + ", yy: " + Num(c.yy()) + "}";
}

Status CheckSigma(std::string_view field, double sigma) {
  // The variance sigma^2 must be finite too (sigma up to ~1e154).
  if (!std::isfinite(sigma) || sigma < 0 || !std::isfinite(sigma * sigma)) {
    return Invalid(field, "must be a finite standard deviation >= 0 (part units)", Num(sigma));
  }
  return Status::Ok();
}

Result<Mat2> CheckCovariance(std::string_view field, const v1::Covariance2& c) {
  if (!std::isfinite(c.xx()) || !std::isfinite(c.xy()) || !std::isfinite(c.yy())) {
    return Invalid(field, "every entry must be finite", FormatCovariance(c));
  }
  if (c.xx() < 0 || c.yy() < 0) {
    return Invalid(field, "variances xx and yy must be >= 0 (squared part units)",
                   FormatCovariance(c));
  }
  const double scale = std::max(c.xx(), c.yy());
  if (!std::isfinite(scale * scale) || !std::isfinite(c.xy() * c.xy())) {
    return Invalid(field, "entries too large (their squares overflow)", FormatCovariance(c));
  }
  if (c.xx() * c.yy() - c.xy() * c.xy() < -kPsdRelativeSlack * scale * scale) {
    return Invalid(field, "not positive semi-definite (needs xy^2 <= xx * yy)",
                   FormatCovariance(c));
  }
  Mat2 m;
  m << c.xx(), c.xy(), c.xy(), c.yy();
  return m;
}

Status CheckFinitePoint(std::string_view field, const v1::Point2& p) {
  if (!std::isfinite(p.x())) return Invalid(std::string(field) + ".x", "must be finite", Num(p.x()));
  if (!std::isfinite(p.y())) return Invalid(std::string(field) + ".y", "must be finite", Num(p.y()));
  return Status::Ok();
}

std::string JsonError(std::string_view source, std::string_view what,
                      const google::protobuf::util::Status& status) {
  // protobuf appends a context line and a caret under it: keep the first line only.
  std::string text(status.message());
  text = text.substr(0, text.find('\n'));
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return std::string(source) + ": not a valid " + std::string(what) + " (protobuf JSON), got " +
         text;
}

template <typename Message>
Result<Message> ParseJson(std::string_view json, std::string_view source, std::string_view what) {
  Message message;
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = false;
  const auto status = google::protobuf::util::JsonStringToMessage(
      google::protobuf::StringPiece(json.data(), json.size()), &message, options);
  if (!status.ok()) return Status::InvalidArgument(JsonError(source, what, status));
  return message;
}

// Degrees at the edge, radians in core. No pair of conversions between double degrees and
// double radians is exact both ways (where degrees are the sparser doubles some radian values
// have no preimage, where they are the denser several degree values share one radian value),
// so: DegToRad is one rounded multiplication, and RadToDeg searches the doubles around the
// rounded inverse for one that DegToRad maps back to phi exactly, falling back to the rounded
// inverse. Either direction is exact or off by one ulp, and a pose that has been through core
// once is a fixed point. phi is informational in core: the mechanics use a_P, which (with
// p_P, side and edges) is carried exactly.
constexpr double kRadPerDeg = std::numbers::pi / 180.0;
constexpr double kDegPerRad = 180.0 / std::numbers::pi;
constexpr int kRoundTripSearchSteps = 64;

double DegToRad(double degrees) { return degrees * kRadPerDeg; }

double RadToDeg(double radians) {
  double degrees = radians * kDegPerRad;
  if (!std::isfinite(degrees)) return degrees;
  for (int step = 0; step < kRoundTripSearchSteps; ++step) {
    const double back = DegToRad(degrees);
    if (back == radians) return degrees;
    degrees = std::nextafter(degrees, back < radians ? std::numeric_limits<double>::infinity()
                                                     : -std::numeric_limits<double>::infinity());
  }
  return radians * kDegPerRad;  // no exact preimage (not seen in practice): nearest value
}

const char* PresetName(v1::Tolerance::Preset preset) {
  switch (preset) {
    case v1::Tolerance::PRESET_PAPER: return "PRESET_PAPER";
    case v1::Tolerance::PRESET_NONE: return "PRESET_NONE";
    default: return "PRESET_UNSPECIFIED";
  }
}

// --------------------------------------------------------------------------- the part

Result<Part> ResolvePart(v1::Part* part, const JobLimits& limits) {
  const std::size_t n = static_cast<std::size_t>(part->vertices_size());
  if (n == 0) {
    return Invalid("part.vertices",
                   "a part needs at least 3 vertices (give PART.json or a job file with a part)",
                   "none");
  }
  if (n > limits.max_vertices) {
    return Exhausted("part.vertices",
                     "exceeds the limit of " + std::to_string(limits.max_vertices) + " vertices",
                     std::to_string(n) + " vertices");
  }
  std::vector<Vec2> vertices;
  vertices.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const v1::Point2& p = part->vertices(static_cast<int>(i));
    Status status = CheckFinitePoint(Indexed("part.vertices", i), p);
    if (!status.ok()) return status;
    vertices.emplace_back(p.x(), p.y());
  }
  std::optional<Vec2> com;
  if (part->has_center_of_mass()) {
    Status status = CheckFinitePoint("part.center_of_mass", part->center_of_mass());
    if (!status.ok()) return status;
    com = Vec2(part->center_of_mass().x(), part->center_of_mass().y());
  }
  PolygonLimits polygon_limits;
  polygon_limits.max_vertices = limits.max_vertices;
  Result<Part> made = MakePart(part->name(), std::move(vertices), com, polygon_limits);
  if (!made.ok()) return made.status();
  if (!part->has_center_of_mass()) {
    // Record the centroid that was used, so the result file states the model completely.
    part->mutable_center_of_mass()->set_x(made->p_PC.x());
    part->mutable_center_of_mass()->set_y(made->p_PC.y());
  }
  return made;
}

// --------------------------------------------------------------------------- the tolerance

const char* Iso2768Name(v1::Tolerance::Iso2768 c) {
  switch (c) {
    case v1::Tolerance::ISO2768_F: return "ISO2768_F";
    case v1::Tolerance::ISO2768_M: return "ISO2768_M";
    case v1::Tolerance::ISO2768_C: return "ISO2768_C";
    case v1::Tolerance::ISO2768_V: return "ISO2768_V";
    default: return "ISO2768_UNSPECIFIED";
  }
}

// Tolerance.iso2768 / profile_tolerance -> one covariance per outline vertex (core's
// drafting_tolerance.h does the geometry; this names the fields and reads the unit).
Result<std::vector<Mat2>> DraftedCovariances(const v1::Tolerance& tol, const Part& part,
                                             std::string_view unit) {
  const std::size_t n = part.outline.size();
  if (tol.has_profile_tolerance()) {
    const double zone = tol.profile_tolerance();
    if (!std::isfinite(zone) || zone < 0 || !std::isfinite(zone * zone)) {
      return Invalid("part.tolerance.profile_tolerance",
                     "must be a finite zone width >= 0 (part units)", Num(zone));
    }
    return ProfileCovariances(part.outline, zone);
  }
  const std::optional<double> mm_per_unit = MillimetresPerUnit(unit);
  if (!mm_per_unit) {
    return Invalid("part.tolerance.iso2768",
                   "ISO 2768-1 is in mm: needs part.unit to be one of " + KnownLengthUnits() +
                       " (tolgrasp import --unit, or the part file's \"unit\")",
                   std::string(Iso2768Name(tol.iso2768())) + " with unit \"" +
                       std::string(unit) + "\"");
  }
  const double size_mm = part.outline.Diameter() * *mm_per_unit;
  const Iso2768Class c = tol.iso2768() == v1::Tolerance::ISO2768_F   ? Iso2768Class::kFine
                         : tol.iso2768() == v1::Tolerance::ISO2768_M ? Iso2768Class::kMedium
                         : tol.iso2768() == v1::Tolerance::ISO2768_C ? Iso2768Class::kCoarse
                                                                      : Iso2768Class::kVeryCoarse;
  const std::optional<double> deviation_mm = Iso2768Deviation(c, size_mm);
  if (!deviation_mm) {
    return Invalid("part.tolerance.iso2768",
                   "ISO 2768-1 Table 1 gives no deviation for this class at the part's diameter "
                   "of " + Num(size_mm) + " mm (f: 0.5 to 2000 mm, m and c: 0.5 to 4000 mm, "
                   "v: over 3 to 4000 mm)",
                   Iso2768Name(tol.iso2768()));
  }
  const double sigma = *deviation_mm / kSigmasPerLimit / *mm_per_unit;
  return std::vector<Mat2>(n, sigma * sigma * Mat2::Identity());
}

Result<ToleranceModel> ResolveTolerance(v1::Tolerance* tol, const Part& part,
                                        std::size_t file_vertices, std::string_view unit) {
  const std::size_t n = part.outline.size();
  if (!v1::Tolerance::Preset_IsValid(tol->preset())) {
    return Invalid("part.tolerance.preset", "unknown preset (PRESET_PAPER or PRESET_NONE)",
                   Num(static_cast<std::int32_t>(tol->preset())));
  }
  if (!v1::Tolerance::Iso2768_IsValid(tol->iso2768())) {
    return Invalid("part.tolerance.iso2768",
                   "unknown class (ISO2768_F, ISO2768_M, ISO2768_C or ISO2768_V)",
                   Num(static_cast<std::int32_t>(tol->iso2768())));
  }
  const bool iso = tol->iso2768() != v1::Tolerance::ISO2768_UNSPECIFIED;
  const bool drafted = iso || tol->has_profile_tolerance();
  if (iso && tol->has_profile_tolerance()) {
    return Invalid("part.tolerance.profile_tolerance",
                   std::string("cannot be combined with iso2768 ") + Iso2768Name(tol->iso2768()) +
                       " (give one of the two)",
                   Num(tol->profile_tolerance()));
  }
  const char* drafted_field = iso ? "part.tolerance.iso2768" : "part.tolerance.profile_tolerance";
  const std::string drafted_value =
      iso ? std::string(Iso2768Name(tol->iso2768())) : Num(tol->profile_tolerance());
  if (drafted && tol->preset() != v1::Tolerance::PRESET_UNSPECIFIED) {
    return Invalid(drafted_field,
                   std::string("cannot be combined with preset ") + PresetName(tol->preset()) +
                       " (give a preset or a drafted tolerance, not both)",
                   drafted_value);
  }
  if (drafted && (tol->vertex_sigma() != 0 || tol->has_vertex_covariance())) {
    return Invalid(drafted_field,
                   std::string("cannot be combined with ") +
                       (tol->vertex_sigma() != 0 ? "vertex_sigma" : "vertex_covariance") +
                       " (both set every vertex's tolerance; give one)",
                   drafted_value);
  }
  const bool vertex_spread =
      tol->vertex_sigma() != 0 || tol->has_vertex_covariance() || drafted;
  const bool com_spread = tol->com_sigma() != 0 || tol->has_com_covariance();
  if (tol->preset() != v1::Tolerance::PRESET_UNSPECIFIED && (vertex_spread || com_spread)) {
    const char* field = tol->vertex_sigma() != 0          ? "part.tolerance.vertex_sigma"
                        : tol->has_vertex_covariance()    ? "part.tolerance.vertex_covariance"
                        : tol->com_sigma() != 0           ? "part.tolerance.com_sigma"
                                                          : "part.tolerance.com_covariance";
    return Invalid(field,
                   std::string("cannot be combined with preset ") + PresetName(tol->preset()) +
                       " (give a preset or sigmas, not both)",
                   field == std::string_view("part.tolerance.vertex_sigma")
                       ? Num(tol->vertex_sigma())
                   : field == std::string_view("part.tolerance.com_sigma")
                       ? Num(tol->com_sigma())
                       : std::string("a covariance"));
  }
  // A tolerance that names no spread at all gets the paper's preset (Section V's default).
  if (tol->preset() == v1::Tolerance::PRESET_UNSPECIFIED && !vertex_spread && !com_spread &&
      tol->vertex_overrides_size() == 0) {
    tol->set_preset(v1::Tolerance::PRESET_PAPER);
  }
  if (tol->com_at_centroid() && com_spread) {
    return Invalid(tol->com_sigma() != 0 ? "part.tolerance.com_sigma" : "part.tolerance.com_covariance",
                   "has no effect with com_at_centroid (the centre of mass is each "
                   "perturbation's centroid); remove one of them",
                   tol->com_sigma() != 0 ? Num(tol->com_sigma()) : "a covariance");
  }

  ToleranceModel model;
  switch (tol->preset()) {
    case v1::Tolerance::PRESET_PAPER:
      model = ToleranceModel::PaperPreset(n, part.outline.MaxRadius());
      break;
    case v1::Tolerance::PRESET_NONE:
      model = ToleranceModel::Isotropic(n, 0.0, 0.0);
      break;
    default: {
      Status status = CheckSigma("part.tolerance.vertex_sigma", tol->vertex_sigma());
      if (!status.ok()) return status;
      status = CheckSigma("part.tolerance.com_sigma", tol->com_sigma());
      if (!status.ok()) return status;
      model = ToleranceModel::Isotropic(n, tol->vertex_sigma(), tol->com_sigma());
      if (tol->has_vertex_covariance()) {
        Result<Mat2> c = CheckCovariance("part.tolerance.vertex_covariance", tol->vertex_covariance());
        if (!c.ok()) return c.status();
        std::fill(model.vertex_covariance.begin(), model.vertex_covariance.end(), *c);
      }
      if (drafted) {
        Result<std::vector<Mat2>> covariances = DraftedCovariances(*tol, part, unit);
        if (!covariances.ok()) return covariances.status();
        model.vertex_covariance = std::move(covariances).value();
      }
      if (tol->has_com_covariance()) {
        Result<Mat2> c = CheckCovariance("part.tolerance.com_covariance", tol->com_covariance());
        if (!c.ok()) return c.status();
        model.com_covariance = *c;
      }
    }
  }
  model.com_at_centroid = tol->com_at_centroid();

  // Overrides index the part file's vertices; map them onto the outline. A vertex merged away
  // as collinear has no outline vertex: its override is dropped (docs/formats.md).
  std::vector<int> outline_of_file(file_vertices, -1);
  for (std::size_t i = 0; i < part.input_index.size(); ++i) {
    const int file_index = part.input_index[i];
    if (file_index >= 0 && static_cast<std::size_t>(file_index) < file_vertices) {
      outline_of_file[static_cast<std::size_t>(file_index)] = static_cast<int>(i);
    }
  }
  std::map<std::uint32_t, std::size_t> seen;
  for (int j = 0; j < tol->vertex_overrides_size(); ++j) {
    const v1::VertexTolerance& o = tol->vertex_overrides(j);
    const std::string field = Indexed("part.tolerance.vertex_overrides", static_cast<std::size_t>(j));
    if (o.vertex() >= file_vertices) {
      return Invalid(field + ".vertex",
                     "out of range (the part file has " + std::to_string(file_vertices) +
                         " vertices, indexed from 0)",
                     Num(o.vertex()));
    }
    if (auto [it, inserted] = seen.emplace(o.vertex(), static_cast<std::size_t>(j)); !inserted) {
      return Invalid(field + ".vertex",
                     "repeats the vertex of vertex_overrides[" + std::to_string(it->second) + "]",
                     Num(o.vertex()));
    }
    if (part.closing_duplicate_dropped && o.vertex() + 1 == file_vertices) {
      return Invalid(field + ".vertex",
                     "is the closing duplicate of vertex 0 (dropped); put the override on "
                     "vertex 0",
                     Num(o.vertex()));
    }
    Mat2 covariance;
    switch (o.spread_case()) {
      case v1::VertexTolerance::kSigma: {
        Status status = CheckSigma(field + ".sigma", o.sigma());
        if (!status.ok()) return status;
        covariance = o.sigma() * o.sigma() * Mat2::Identity();
        break;
      }
      case v1::VertexTolerance::kCovariance: {
        Result<Mat2> c = CheckCovariance(field + ".covariance", o.covariance());
        if (!c.ok()) return c.status();
        covariance = *c;
        break;
      }
      default:
        return Invalid(field, "needs a sigma or a covariance", "neither");
    }
    const int outline_index = outline_of_file[o.vertex()];
    if (outline_index >= 0) model.vertex_covariance[static_cast<std::size_t>(outline_index)] = covariance;
  }
  // The scale multiplies every standard deviation, so covariances by scale^2; the draws z of
  // a perturbation do not depend on it (common random numbers across scales).
  if (!tol->has_scale()) tol->set_scale(1.0);
  if (!std::isfinite(tol->scale()) || tol->scale() < 0 || tol->scale() > kMaxToleranceScale) {
    return Invalid("part.tolerance.scale",
                   "must be a finite factor in [0, " + Num(kMaxToleranceScale) +
                       "] on every standard deviation",
                   Num(tol->scale()));
  }
  if (tol->scale() != 1.0) {
    const double variance_factor = tol->scale() * tol->scale();
    for (Mat2& c : model.vertex_covariance) c *= variance_factor;
    model.com_covariance *= variance_factor;
  }
  Status status = ValidateTolerance(model, n);
  if (!status.ok()) return status;
  return model;
}

// --------------------------------------------------------------------------- gripper, candidates

Result<Gripper> ResolveGripper(v1::Gripper* g, const Part& part) {
  Gripper gripper;
  if (g->has_width()) {
    if (!std::isfinite(g->width()) || g->width() <= 0) {
      return Invalid("gripper.width", "must be a finite jaw width > 0 (part units)", Num(g->width()));
    }
    gripper.width = g->width();
  } else {
    gripper.width = DefaultGripperWidth(part.outline.Diameter());
    g->set_width(gripper.width);
  }
  if (g->has_friction()) {
    if (!std::isfinite(g->friction()) || g->friction() < 0) {
      return Invalid("gripper.friction", "must be a finite friction coefficient >= 0",
                     Num(g->friction()));
    }
    gripper.mu = g->friction();
  } else {
    gripper.mu = kDefaultFriction;
    g->set_friction(gripper.mu);
  }
  Status status = ValidateGripper(gripper);
  if (!status.ok()) return status;
  return gripper;
}

Result<CandidateParams> ResolveCandidateParams(v1::CandidateOptions* c, const JobLimits& limits) {
  CandidateParams params;
  if (!c->has_filter()) c->set_filter(0.0);
  if (!std::isfinite(c->filter()) || c->filter() < 0 || c->filter() >= 1) {
    return Invalid("candidates.filter", "must be in [0, 1) (a fraction of r_max)", Num(c->filter()));
  }
  params.filter_fraction = c->filter();

  if (!c->has_density()) c->set_density(kDefaultDensity);
  if (!std::isfinite(c->density()) || c->density() <= 0) {
    return Invalid("candidates.density", "must be > 0 (contact points per mean edge length)",
                   Num(c->density()));
  }
  // The longest edge alone gets round(density * len / mean_len) >= density - 0.5 points.
  // (Raw poses, before the reachability filter: the candidate limit itself applies to the
  // reachable ones, GenerateCandidates.)
  const std::size_t raw_limit = kRawPosesPerCandidate * limits.max_candidates;
  if (c->density() - 0.5 > static_cast<double>(raw_limit)) {
    return Exhausted("candidates.density",
                     "would exceed the limit of " + std::to_string(raw_limit) +
                         " poses examined (" + std::to_string(kRawPosesPerCandidate) +
                         " x the candidate limit " + std::to_string(limits.max_candidates) + ")",
                     Num(c->density()));
  }
  params.density = c->density();
  params.both_sides_at_zero = c->both_sides_at_zero();

  if (c->angles_size() > 0) {
    if (static_cast<std::size_t>(c->angles_size()) > raw_limit) {
      return Exhausted("candidates.angles",
                       "would exceed the limit of " + std::to_string(raw_limit) +
                           " poses examined (" + std::to_string(kRawPosesPerCandidate) +
                           " x the candidate limit " + std::to_string(limits.max_candidates) +
                           ")",
                       std::to_string(c->angles_size()) + " angles");
    }
    std::map<double, int> seen;
    for (int i = 0; i < c->angles_size(); ++i) {
      const double a = c->angles(i);
      const std::string field = Indexed("candidates.angles", static_cast<std::size_t>(i));
      if (!std::isfinite(a) || a <= -90 || a >= 90) {
        return Invalid(field, "must be in (-90, 90) degrees", Num(a));
      }
      if (auto [it, inserted] = seen.emplace(a, i); !inserted) {
        return Invalid(field, "repeats candidates.angles[" + std::to_string(it->second) + "]", Num(a));
      }
      params.angles.push_back(DegToRad(a));
    }
  } else {
    if (!c->has_angle_count()) c->set_angle_count(kDefaultAngleCount);
    if (!c->has_angle_range()) c->set_angle_range(kDefaultAngleRangeDeg);
  }
  // Validated even when explicit angles override them, so a typo never goes unnoticed.
  if (c->has_angle_count()) {
    if (c->angle_count() < 1 || c->angle_count() % 2 == 0) {
      return Invalid("candidates.angle_count", "must be odd and >= 1 (so 0 degrees is included)",
                     Num(c->angle_count()));
    }
    if (c->angle_count() > raw_limit) {
      return Exhausted("candidates.angle_count",
                       "would exceed the limit of " + std::to_string(raw_limit) +
                           " poses examined (" + std::to_string(kRawPosesPerCandidate) +
                           " x the candidate limit " + std::to_string(limits.max_candidates) +
                           ")",
                       Num(c->angle_count()));
    }
  }
  if (c->has_angle_range()) {
    if (!std::isfinite(c->angle_range()) || c->angle_range() < 0 ||
        c->angle_range() > kMaxAngleRangeDeg) {
      return Invalid("candidates.angle_range", "must be in [0, 89] degrees", Num(c->angle_range()));
    }
    if (c->angles_size() == 0 && c->angle_range() == 0 && c->angle_count() > 1) {
      return Invalid("candidates.angle_range",
                     "must be > 0 when angle_count > 1 (the angles would all be 0)",
                     Num(c->angle_range()));
    }
  }
  if (c->angles_size() == 0) {
    params.angles = EvenAngles(static_cast<int>(c->angle_count()), DegToRad(c->angle_range()));
  }
  return params;
}

// --------------------------------------------------------------------------- the schedule

Result<ScheduleOptions> ResolveSchedule(v1::JobSpec* spec, const JobLimits& limits) {
  ScheduleOptions schedule;
  if (spec->perturbations_per_round_size() > 0) {
    const std::size_t rounds = static_cast<std::size_t>(spec->perturbations_per_round_size());
    if (rounds > limits.max_rounds) {
      return Exhausted("perturbations_per_round",
                       "exceeds the limit of " + std::to_string(limits.max_rounds) + " rounds",
                       std::to_string(rounds) + " rounds");
    }
    std::uint64_t sum = 0;
    for (std::size_t i = 0; i < rounds; ++i) {
      const std::uint64_t m = spec->perturbations_per_round(static_cast<int>(i));
      if (m == 0) return Invalid(Indexed("perturbations_per_round", i), "must be > 0", "0");
      if (m > limits.max_perturbations - sum) {
        return Exhausted("perturbations_per_round",
                         "the sum exceeds the limit of " + std::to_string(limits.max_perturbations) +
                             " perturbations",
                         "more than " + std::to_string(limits.max_perturbations));
      }
      sum += m;
      schedule.perturbations_per_round.push_back(m);
    }
    if (spec->has_perturbations() && spec->perturbations() != sum) {
      return Invalid("perturbations",
                     "must be absent or equal the sum of perturbations_per_round (" +
                         std::to_string(sum) + ")",
                     Num(static_cast<std::uint64_t>(spec->perturbations())));
    }
    if (sum > std::numeric_limits<std::uint32_t>::max()) {
      return Exhausted("perturbations", "does not fit the result's 32-bit count", Num(sum));
    }
    spec->set_perturbations(static_cast<std::uint32_t>(sum));
  } else {
    if (!spec->has_perturbations()) spec->set_perturbations(static_cast<std::uint32_t>(kDefaultPerturbations));
    const std::uint64_t n = spec->perturbations();
    if (n == 0) return Invalid("perturbations", "must be > 0", "0");
    if (n > limits.max_perturbations) {
      return Exhausted("perturbations",
                       "exceeds the limit of " + std::to_string(limits.max_perturbations), Num(n));
    }
    schedule.perturbations_per_round.push_back(n);
    spec->add_perturbations_per_round(static_cast<std::uint32_t>(n));
  }

  if (!spec->has_keep_fraction()) spec->set_keep_fraction(kDefaultKeepFraction);
  if (!std::isfinite(spec->keep_fraction()) || spec->keep_fraction() <= 0 ||
      spec->keep_fraction() > 1) {
    return Invalid("keep_fraction", "must be in (0, 1] (fraction of candidates kept per round)",
                   Num(spec->keep_fraction()));
  }
  schedule.keep_fraction = spec->keep_fraction();

  if (!spec->has_seed()) spec->set_seed(kDefaultSeed);
  schedule.tie_seed = spec->seed();

  if (!spec->has_confidence()) spec->set_confidence(kDefaultConfidence);
  if (!std::isfinite(spec->confidence()) || spec->confidence() <= 0.5 || spec->confidence() >= 1) {
    return Invalid("confidence", "must be in (0.5, 1)", Num(spec->confidence()));
  }
  schedule.confidence = spec->confidence();

  v1::Convergence* conv = spec->mutable_convergence();
  const ConvergenceOptions defaults;
  if (!conv->has_window()) conv->set_window(defaults.window);
  if (!conv->has_tolerance()) conv->set_tolerance(defaults.tolerance);
  if (!conv->has_check_every()) conv->set_check_every(defaults.check_every);
  if (conv->window() < 1) {
    return Invalid("convergence.window", "must be >= 1 perturbation", Num(conv->window()));
  }
  if (conv->check_every() < 1) {
    return Invalid("convergence.check_every", "must be >= 1 perturbation", Num(conv->check_every()));
  }
  // The window only matters to the convergence stop; a trace alone may use any block size.
  if (conv->enabled() && conv->check_every() > conv->window()) {
    return Invalid("convergence.check_every",
                   "must be <= convergence.window (" + Num(conv->window()) + ")",
                   Num(conv->check_every()));
  }
  if (!std::isfinite(conv->tolerance()) || conv->tolerance() < 0 || conv->tolerance() >= 1) {
    return Invalid("convergence.tolerance", "must be in [0, 1) (absolute change in Q*)",
                   Num(conv->tolerance()));
  }
  schedule.convergence.enabled = conv->enabled();
  schedule.convergence.window = conv->window();
  schedule.convergence.tolerance = conv->tolerance();
  schedule.convergence.check_every = conv->check_every();

  schedule.trace = spec->trace();
  if (schedule.trace) {
    const std::uint64_t points =
        (static_cast<std::uint64_t>(spec->perturbations()) + conv->check_every() - 1) /
        conv->check_every();
    if (points > limits.max_trace_points) {
      return Exhausted("convergence.check_every",
                       "with trace, N / check_every exceeds the limit of " +
                           std::to_string(limits.max_trace_points) + " trace points",
                       Num(conv->check_every()));
    }
  }

  v1::Confirmation* confirm = spec->mutable_confirmation();
  if (!confirm->has_perturbations()) confirm->set_perturbations(kDefaultConfirmationPerturbations);
  if (!confirm->has_top()) confirm->set_top(kDefaultConfirmationTop);
  if (confirm->perturbations() > limits.max_perturbations) {
    return Exhausted("confirmation.perturbations",
                     "exceeds the limit of " + std::to_string(limits.max_perturbations),
                     Num(confirm->perturbations()));
  }
  if (confirm->top() < 1) {
    return Invalid("confirmation.top", "must be >= 1 (g* is always confirmed)", Num(confirm->top()));
  }
  schedule.confirmation.perturbations = confirm->perturbations();
  schedule.confirmation.top = confirm->top();

  // Bandit schedules: the message is only touched when given, so a rounds job's result is
  // unchanged.
  if (spec->has_bandit()) {
    v1::BanditSchedule* bandit = spec->mutable_bandit();
    const std::string& name = bandit->schedule();
    if (name.empty() || name == "rounds") {
      bandit->set_schedule("rounds");
    } else if (name == "thompson" || name == "lucb" || name == "top-two") {
      BanditOptions& options = schedule.bandit;
      options.kind = name == "thompson" ? ScheduleKind::kThompson
                     : name == "lucb"   ? ScheduleKind::kLucb
                                        : ScheduleKind::kTopTwo;
      const BanditOptions bandit_defaults;
      if (!bandit->has_batch()) bandit->set_batch(bandit_defaults.batch);
      if (!bandit->has_block()) bandit->set_block(static_cast<std::uint32_t>(bandit_defaults.block));
      if (!bandit->has_initial()) bandit->set_initial(static_cast<std::uint32_t>(bandit_defaults.initial));
      if (!bandit->has_delta()) bandit->set_delta(bandit_defaults.delta);
      if (!bandit->has_epsilon()) bandit->set_epsilon(bandit_defaults.epsilon);
      if (!bandit->has_max_evaluations()) bandit->set_max_evaluations(bandit_defaults.max_evaluations);
      if (!bandit->has_epsilon_relative()) bandit->set_epsilon_relative(bandit_defaults.epsilon_relative);
      if (bandit->bound().empty()) bandit->set_bound(BanditBoundName(bandit_defaults.bound));
      if (bandit->exploration().empty()) {
        bandit->set_exploration(BanditExplorationName(bandit_defaults.exploration));
      }
      if (bandit->batch() < 1) return Invalid("bandit.batch", "must be >= 1 candidate", Num(bandit->batch()));
      if (bandit->block() < 1) {
        return Invalid("bandit.block", "must be >= 1 perturbation", Num(bandit->block()));
      }
      if (bandit->initial() < 1) {
        return Invalid("bandit.initial", "must be >= 1 perturbation (every candidate's warm-up)",
                       Num(bandit->initial()));
      }
      if (!std::isfinite(bandit->delta()) || bandit->delta() <= 0 || bandit->delta() >= 1) {
        return Invalid("bandit.delta", "must be in (0, 1) (error probability of the stop)",
                       Num(bandit->delta()));
      }
      if (!std::isfinite(bandit->epsilon()) || bandit->epsilon() < 0 || bandit->epsilon() >= 1) {
        return Invalid("bandit.epsilon", "must be in [0, 1) (tolerance on Q of the stop)",
                       Num(bandit->epsilon()));
      }
      if (!std::isfinite(bandit->epsilon_relative()) || bandit->epsilon_relative() < 0 ||
          bandit->epsilon_relative() >= 1) {
        return Invalid("bandit.epsilon_relative",
                       "must be in [0, 1) (tolerance of the stop relative to Q)",
                       Num(bandit->epsilon_relative()));
      }
      if (bandit->bound() != "population" && bandit->bound() != "full-run") {
        return Invalid("bandit.bound", "must be population or full-run",
                       "\"" + bandit->bound() + "\"");
      }
      if (bandit->exploration() != "union" && bandit->exploration() != "heuristic") {
        return Invalid("bandit.exploration", "must be union or heuristic",
                       "\"" + bandit->exploration() + "\"");
      }
      if (schedule.perturbations_per_round.size() != 1) {
        return Invalid("perturbations_per_round",
                       "must be absent with bandit.schedule " + name +
                           " (N is `perturbations`; the bandit makes its own steps)",
                       std::to_string(schedule.perturbations_per_round.size()) + " rounds");
      }
      if (conv->enabled()) {
        return Invalid("convergence.enabled",
                       "cannot be combined with bandit.schedule " + name +
                           " (it has its own stopping rule)",
                       "true");
      }
      options.batch = bandit->batch();
      options.block = bandit->block();
      options.initial = bandit->initial();
      options.delta = bandit->delta();
      options.epsilon = bandit->epsilon();
      options.max_evaluations = bandit->max_evaluations();
      options.epsilon_relative = bandit->epsilon_relative();
      options.bound = bandit->bound() == "full-run" ? BanditBound::kFullRun : BanditBound::kPopulation;
      options.exploration = bandit->exploration() == "heuristic" ? BanditExploration::kHeuristic
                                                                 : BanditExploration::kUnion;
    } else {
      return Invalid("bandit.schedule", "must be rounds, thompson, lucb or top-two",
                     "\"" + name + "\"");
    }
  }

  Status status = ValidateSchedule(schedule);
  if (!status.ok()) return status;
  return schedule;
}

// --------------------------------------------------------------------------- candidates

// G_1: the explicit `grasps` when given (re-indexed from 0, their edge checked against the
// outline), else the generated candidates.
Result<std::vector<Grasp>> ResolveCandidates(v1::JobSpec* spec, const Part& part,
                                             const CandidateParams& params,
                                             const JobLimits& limits) {
  if (spec->grasps_size() > 0) {
    const std::size_t count = static_cast<std::size_t>(spec->grasps_size());
    if (count > limits.max_candidates) {
      return Exhausted("grasps", "exceeds the limit of " + std::to_string(limits.max_candidates) +
                                     " candidates",
                       std::to_string(count) + " grasps");
    }
    std::vector<Grasp> grasps;
    grasps.reserve(count);
    for (std::size_t i = 0; i < count; ++i) {
      const std::string field = Indexed("grasps", i);
      v1::GraspPose* pose = spec->mutable_grasps(static_cast<int>(i));
      Result<Grasp> grasp = FromProto(*pose, field);
      if (!grasp.ok()) return grasp.status();
      const std::size_t n = part.outline.size();
      if (static_cast<std::size_t>(grasp->edge) >= n) {
        return Invalid(field + ".edge",
                       "must index an outline edge (the outline has " + std::to_string(n) +
                           " edges)",
                       Num(pose->edge()));
      }
      // The contact must lie on that edge: the studies take the edge's ends as the grasp's
      // near-edge vertices, so a wrong (or omitted, 0) edge would silently bound the wrong ones.
      auto distance_to_edge = [&](std::size_t e) {
        const Vec2 a = part.outline.vertex(e), b = part.outline.vertex(e + 1);
        const Vec2 ab = b - a;
        const double t = std::clamp((grasp->p_P - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
        return (grasp->p_P - (a + t * ab)).norm();
      };
      const double slack = kContactOnEdgeTolerance * part.outline.Diameter();
      if (distance_to_edge(static_cast<std::size_t>(grasp->edge)) > slack) {
        std::string hint = "no outline edge";
        for (std::size_t e = 0; e < n; ++e) {
          if (distance_to_edge(e) <= slack) {
            hint = "outline edge " + std::to_string(e);
            break;
          }
        }
        return Invalid(field + ".edge",
                       "must be the outline edge the contact lies on (the contact (" +
                           Num(grasp->p_P.x()) + ", " + Num(grasp->p_P.y()) + ") is on " + hint +
                           "; outline edges are numbered after the collinear merge and the "
                           "counter-clockwise normalisation, as in a result file's poses)",
                       Num(pose->edge()));
      }
      pose->set_index(static_cast<std::uint32_t>(i));
      grasps.push_back(*grasp);
    }
    return grasps;
  }
  CandidateLimits candidate_limits;
  candidate_limits.max_candidates = limits.max_candidates;
  Result<std::vector<Grasp>> candidates = GenerateCandidates(part, params, candidate_limits);
  if (!candidates.ok()) return candidates.status();
  if (candidates->empty()) {
    // Say why: with reachability on, count the poses it dropped (every one of them lands on
    // another feature first, e.g. the tips of a star or the rim of deep notches).
    if (params.reachable_width > 0) {
      CandidateParams unfiltered = params;
      unfiltered.reachable_width = 0;
      Result<std::vector<Grasp>> raw = GenerateCandidates(part, unfiltered, candidate_limits);
      if (raw.ok() && !raw->empty()) {
        return Invalid("candidates",
                       "no candidate grasp is reachable: on every one of the " +
                           std::to_string(raw->size()) + " poses a jaw of width " +
                           Num(params.reachable_width) +
                           " first touches another feature of the part (its contact point "
                           "lies in a notch or between spikes); a narrower gripper.width, a "
                           "larger candidates.angle_range or a higher candidates.density may "
                           "reach some",
                       "0 of " + std::to_string(raw->size()) + " poses reachable");
      }
    }
    return Invalid("candidates", "no candidate grasps were generated", "0 candidates");
  }
  return candidates;
}

}  // namespace

// --------------------------------------------------------------------------- public API

Result<std::string> ReadTextFile(const std::string& path) {
  std::error_code error;
  const auto status = std::filesystem::status(path, error);
  if (error || !std::filesystem::exists(status)) {
    return Status::InvalidArgument(path + ": cannot read, got no such file");
  }
  if (std::filesystem::is_directory(status)) {
    return Status::InvalidArgument(path + ": cannot read, got a directory");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::InvalidArgument(path + ": cannot read, got permission denied or I/O error");
  std::string text;
  char buffer[1 << 16];
  while (in.read(buffer, sizeof(buffer)) || in.gcount() > 0) {
    text.append(buffer, static_cast<std::size_t>(in.gcount()));
    if (text.size() > kMaxFileBytes) {
      return Status::ResourceExhausted(path + ": exceeds the file size limit of " +
                                       std::to_string(kMaxFileBytes >> 20) + " MiB, got more");
    }
  }
  if (in.bad()) return Status::InvalidArgument(path + ": cannot read, got an I/O error");
  return text;
}

Result<v1::Part> ParsePartJson(std::string_view json, std::string_view source) {
  return ParseJson<v1::Part>(json, source, "part file");
}

Result<v1::JobSpec> ParseJobJson(std::string_view json, std::string_view source) {
  return ParseJson<v1::JobSpec>(json, source, "job file");
}

Result<v1::PlanResult> ParseResultJson(std::string_view json, std::string_view source) {
  return ParseJson<v1::PlanResult>(json, source, "result file");
}

std::string ToJson(const google::protobuf::Message& message) {
  google::protobuf::util::JsonPrintOptions options;
  options.preserve_proto_field_names = true;
  options.always_print_primitive_fields = true;
  options.add_whitespace = true;
  std::string json;
  // Printing a valid in-memory message cannot fail (no Any fields in the schema).
  (void)google::protobuf::util::MessageToJsonString(message, &json, options);
  return json;
}

Result<ResolvedJob> ResolveJob(const v1::JobSpec& spec_in, const JobLimits& limits) {
  v1::JobSpec spec = spec_in;

  Result<Part> part = ResolvePart(spec.mutable_part(), limits);
  if (!part.ok()) return part.status();
  const std::size_t file_vertices = static_cast<std::size_t>(spec.part().vertices_size());

  Result<ToleranceModel> tolerance =
      ResolveTolerance(spec.mutable_part()->mutable_tolerance(), *part, file_vertices,
                       spec.part().unit());
  if (!tolerance.ok()) return tolerance.status();

  Result<Gripper> resolved_gripper = ResolveGripper(spec.mutable_gripper(), *part);
  if (!resolved_gripper.ok()) return resolved_gripper.status();
  Gripper gripper_value = *resolved_gripper;
  const Gripper* gripper = &gripper_value;
  if (spec.model().empty() || spec.model() == "default") {
    gripper_value.model = MechanicsModel::kDefault;
  } else if (spec.model() == "paper") {
    gripper_value.model = MechanicsModel::kPaper;
  } else {
    return Invalid("model", "must be default or paper", "\"" + spec.model() + "\"");
  }
  spec.set_model(ToString(gripper->model));

  Result<CandidateParams> params = ResolveCandidateParams(spec.mutable_candidates(), limits);
  if (!params.ok()) return params.status();

  Result<ScheduleOptions> schedule = ResolveSchedule(&spec, limits);
  if (!schedule.ok()) return schedule.status();

  params.value().reachable_width = gripper->width;
  Result<std::vector<Grasp>> candidates = ResolveCandidates(&spec, *part, *params, limits);
  if (!candidates.ok()) return candidates.status();

  JobModel model{std::move(part).value(), std::move(tolerance).value(), *gripper,
                 std::move(candidates).value(), spec.seed()};
  ResolvedJob out{std::move(spec), std::move(model), std::move(schedule).value(),
                  std::move(params).value()};
  return out;
}

std::vector<std::string> PartNotes(const v1::Part& part) {
  std::vector<std::string> notes;
  std::vector<Vec2> vertices;
  vertices.reserve(static_cast<std::size_t>(part.vertices_size()));
  for (const v1::Point2& p : part.vertices()) vertices.emplace_back(p.x(), p.y());
  const std::size_t n = vertices.size();
  Result<Part> made = MakePart(part.name(), vertices, std::nullopt);
  if (!made.ok()) return notes;
  if (made->closing_duplicate_dropped) {
    notes.push_back(Indexed("part.vertices", n - 1) + ": " + FormatPoint(vertices.back()) +
                    " closes the outline on vertex 0 " + FormatPoint(vertices.front()) +
                    "; dropped as its closing duplicate (" + std::to_string(n - 1) +
                    " vertices remain)");
  }
  const std::size_t kept_from_file = n - (made->closing_duplicate_dropped ? 1 : 0);
  if (made->outline.size() < kept_from_file) {
    std::vector<bool> kept(n, false);
    for (int i : made->input_index) kept[static_cast<std::size_t>(i)] = true;
    std::string merged;
    for (std::size_t i = 0; i < kept_from_file; ++i) {
      if (kept[i]) continue;
      merged += (merged.empty() ? "" : ", ") + std::to_string(i);
    }
    notes.push_back("part.vertices: " + std::to_string(kept_from_file - made->outline.size()) +
                    " collinear vertices merged away (" + merged + ")");
  }
  return notes;
}

v1::GraspPose ToProto(const Grasp& grasp, std::uint32_t index) {
  v1::GraspPose pose;
  pose.set_index(index);
  // + 0.0 turns -0 into +0: proto3 JSON does not carry the sign of zero, and the same pose
  // must come back from a file as from the wire.
  pose.mutable_contact()->set_x(grasp.p_P.x() + 0.0);
  pose.mutable_contact()->set_y(grasp.p_P.y() + 0.0);
  pose.mutable_approach()->set_x(grasp.a_P.x() + 0.0);
  pose.mutable_approach()->set_y(grasp.a_P.y() + 0.0);
  pose.set_angle(RadToDeg(grasp.phi) + 0.0);
  pose.set_side(grasp.side);
  pose.set_edge_filtered(static_cast<std::uint32_t>(std::max(grasp.edge_filtered, 0)));
  pose.set_edge(static_cast<std::uint32_t>(std::max(grasp.edge, 0)));
  return pose;
}

Result<Grasp> FromProto(const v1::GraspPose& pose, std::string_view field) {
  const std::string f(field);
  Status status = CheckFinitePoint(f + ".contact", pose.contact());
  if (!status.ok()) return status;
  status = CheckFinitePoint(f + ".approach", pose.approach());
  if (!status.ok()) return status;
  const Vec2 a(pose.approach().x(), pose.approach().y());
  if (std::abs(a.norm() - 1.0) > kUnitVectorTolerance) {
    return Invalid(f + ".approach", "must be a unit vector",
                   "(" + Num(a.x()) + ", " + Num(a.y()) + ")");
  }
  if (!std::isfinite(pose.angle()) || pose.angle() <= -90 || pose.angle() >= 90) {
    return Invalid(f + ".angle", "must be in (-90, 90) degrees", Num(pose.angle()));
  }
  if (pose.side() != 1 && pose.side() != -1) {
    return Invalid(f + ".side", "must be +1 or -1", Num(pose.side()));
  }
  constexpr auto kMaxIndex = static_cast<std::uint32_t>(std::numeric_limits<int>::max());
  if (pose.edge() > kMaxIndex) return Invalid(f + ".edge", "out of range", Num(pose.edge()));
  if (pose.edge_filtered() > kMaxIndex) {
    return Invalid(f + ".edge_filtered", "out of range", Num(pose.edge_filtered()));
  }
  Grasp grasp;
  grasp.p_P = Vec2(pose.contact().x(), pose.contact().y());
  grasp.a_P = a;
  grasp.phi = DegToRad(pose.angle());
  grasp.side = pose.side();
  grasp.edge = static_cast<int>(pose.edge());
  grasp.edge_filtered = static_cast<int>(pose.edge_filtered());
  return grasp;
}

v1::PlanResult MakePlanResult(const ResolvedJob& job, const PlanSummary& summary,
                              double wall_time_seconds, std::string_view collection) {
  v1::PlanResult result;
  result.set_part_name(job.spec.part().name());
  *result.mutable_job() = job.spec;
  const std::size_t n = job.model.candidates.size();
  const std::vector<bool> boundary = BoundaryCandidates(job.model);
  std::uint32_t boundary_count = 0;
  for (std::size_t i = 0; i < n; ++i) {
    v1::CandidateResult* c = result.add_candidates();
    *c->mutable_pose() = ToProto(job.model.candidates[i], static_cast<std::uint32_t>(i));
    c->set_boundary(boundary[i]);
    boundary_count += boundary[i] ? 1u : 0u;
    if (i < summary.tallies.size()) {
      c->set_successes(summary.tallies[i].successes);
      c->set_trials(summary.tallies[i].trials);
      c->set_eliminated_round(summary.tallies[i].eliminated_round);
    }
    if (i < summary.q.size()) c->set_q(summary.q[i]);
    if (i < summary.q_lower.size()) c->set_q_lower(summary.q_lower[i]);
    if (i < summary.rank.size()) c->set_rank(summary.rank[i]);
  }
  result.set_boundary_candidates(boundary_count);
  for (const ConfirmationTally& t : summary.confirmation) {
    if (t.candidate >= n) continue;
    v1::CandidateResult* c = result.mutable_candidates(static_cast<int>(t.candidate));
    c->set_confirmed(true);
    c->set_confirmation_successes(t.successes);
    c->set_confirmation_trials(t.trials);
    c->set_confirmation_q(t.q);
    c->set_confirmation_q_lower(t.q_lower);
  }
  result.set_best(summary.best);
  result.set_q_star(summary.q_star);
  result.set_q_star_lower(summary.q_star_lower);
  result.set_q_star_selection(summary.q_star_selection);
  result.set_q_star_selection_lower(summary.q_star_selection_lower);
  result.set_confirmed(summary.confirmed);
  if (summary.confirmation_range.size() > 0 && summary.confirmation_perturbations_evaluated > 0) {
    // Local and synchronous: the consecutive fresh indices [N, N + evaluated); first-k
    // replaces this with the ranges it reduced, as for perturbations_used.
    v1::IndexRange* held_out = result.add_confirmation_used();
    held_out->set_begin(summary.confirmation_range.begin);
    held_out->set_end(summary.confirmation_range.begin +
                      summary.confirmation_perturbations_evaluated);
  }
  result.set_confirmation_perturbations_evaluated(summary.confirmation_perturbations_evaluated);
  result.set_confirmation_perturbations_rejected(summary.confirmation_perturbations_rejected);
  result.set_confirmation_evaluations(summary.confirmation_evaluations);
  result.set_confirmation_valid_evaluations(summary.confirmation_valid_evaluations);
  for (const TracePoint& p : summary.trace) {
    v1::TracePoint* point = result.add_trace();
    point->set_perturbations(p.perturbations);
    point->set_q_star(p.q_star);
    point->set_q_star_lower(p.q_star_lower);
    point->set_best(p.best);
    point->set_active(p.active);
  }
  result.set_settled_at(summary.trace_settled_at);
  if (summary.bandit) {
    for (std::size_t i = 0; i < n && i < summary.pulls.size(); ++i) {
      v1::CandidateResult* c = result.mutable_candidates(static_cast<int>(i));
      c->set_pulls(summary.pulls[i]);
      c->set_bandit_lower(summary.bandit_lower[i]);
      c->set_bandit_upper(summary.bandit_upper[i]);
    }
    v1::BanditReport* report = result.mutable_bandit();
    report->set_schedule(job.spec.bandit().schedule());
    report->set_steps(summary.rounds);
    report->set_stopped_confident(summary.stopped_confident);
    report->set_leader_lower(summary.leader_lower);
    report->set_challenger_upper(summary.challenger_upper);
    if (job.spec.trace()) {
      for (const BanditPoint& p : summary.bandit_points) {
        v1::BanditStep* step = report->add_steps_trace();
        step->set_evaluations(p.evaluations);
        step->set_perturbations(p.perturbations);
        step->set_leader(p.leader);
        step->set_chosen(p.chosen);
      }
    }
  }
  result.set_evaluations(summary.evaluations);
  result.set_valid_evaluations(summary.valid_evaluations);
  result.set_perturbations_evaluated(summary.perturbations_evaluated);
  result.set_perturbations_rejected(summary.perturbations_rejected);
  result.set_eta_hat(summary.eta_hat);
  result.set_seed(job.spec.seed());
  result.set_wall_time_seconds(wall_time_seconds);
  result.set_rounds(summary.rounds);
  result.set_converged_early(summary.converged_early);
  // Local and synchronous plans use the consecutive indices [0, evaluated); first-k-of-n
  // collection replaces this with the indices it actually used.
  v1::IndexRange* used = result.add_perturbations_used();
  used->set_begin(0);
  used->set_end(summary.perturbations_evaluated);
  result.set_collection(std::string(collection));
  result.set_grasp_evaluations_per_second(
      wall_time_seconds > 0 ? static_cast<double>(summary.evaluations) / wall_time_seconds : 0.0);
  result.set_valid_evaluations_per_second(
      wall_time_seconds > 0 ? static_cast<double>(summary.valid_evaluations) / wall_time_seconds
                            : 0.0);
  return result;
}

}  // namespace tolgrasp
