#include "proto/result_json.h"

#include <google/protobuf/util/json_util.h>

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <sstream>

#include "proto/convert.h"

namespace tolgrasp {
namespace {

// Output is collected here and handed to the stream in writes of about this size: large
// enough that the stream's own overhead per write vanishes, small against any result.
constexpr std::size_t kBufferBytes = 64 << 10;
// Room every number needs: a shortest double is at most 24 characters ("-2.2250738585072014e-308"),
// a uint64 20, plus quotes.
constexpr std::size_t kNumberRoom = 32;

class JsonWriter {
 public:
  explicit JsonWriter(std::ostream& out) : out_(out) {}
  JsonWriter(const JsonWriter&) = delete;
  JsonWriter& operator=(const JsonWriter&) = delete;
  ~JsonWriter() { Flush(); }

  void Flush() {
    if (size_ > 0) out_.write(buffer_, static_cast<std::streamsize>(size_));
    size_ = 0;
  }

  void Raw(std::string_view text) {
    if (text.size() > kBufferBytes - size_) {
      Flush();
      if (text.size() > kBufferBytes) {
        out_.write(text.data(), static_cast<std::streamsize>(text.size()));
        return;
      }
    }
    std::memcpy(buffer_ + size_, text.data(), text.size());
    size_ += text.size();
  }
  void Char(char c) {
    if (size_ == kBufferBytes) Flush();
    buffer_[size_++] = c;
  }

  // `"name": ` preceded by `separator` unless it is the object's first field.
  void Key(bool* first, std::string_view separator, std::string_view name) {
    if (!*first) Raw(separator);
    *first = false;
    Char('"');
    Raw(name);
    Raw("\": ");
  }

  void Double(double value) {
    if (!std::isfinite(value)) {
      Raw(std::isnan(value) ? "\"NaN\"" : value > 0 ? "\"Infinity\"" : "\"-Infinity\"");
      return;
    }
    if (value == 0 && std::signbit(value)) {
      Raw("-0.0");  // "-0" would read back as +0 (protobuf parses it as an integer)
      return;
    }
    Room();
    size_ = static_cast<std::size_t>(
        std::to_chars(buffer_ + size_, buffer_ + kBufferBytes, value).ptr - buffer_);
  }
  // proto3 JSON: 64-bit integers are strings (they do not fit a JSON number's double).
  void U64(std::uint64_t value) {
    Room();
    buffer_[size_++] = '"';
    size_ = static_cast<std::size_t>(
        std::to_chars(buffer_ + size_, buffer_ + kBufferBytes, value).ptr - buffer_);
    buffer_[size_++] = '"';
  }
  template <typename Integer>
  void Int(Integer value) {
    Room();
    size_ = static_cast<std::size_t>(
        std::to_chars(buffer_ + size_, buffer_ + kBufferBytes, value).ptr - buffer_);
  }
  void Bool(bool value) { Raw(value ? "true" : "false"); }

  // A JSON string: quote, backslash and control characters escaped, other bytes (UTF-8) as
  // they are, which is what protobuf's parser reads back into the same bytes.
  void String(std::string_view text) {
    Char('"');
    std::size_t run = 0;  // start of the current unescaped run
    for (std::size_t i = 0; i < text.size(); ++i) {
      const auto c = static_cast<unsigned char>(text[i]);
      if (c >= 0x20 && c != '"' && c != '\\') continue;
      Raw(text.substr(run, i - run));
      run = i + 1;
      switch (c) {
        case '"': Raw("\\\""); break;
        case '\\': Raw("\\\\"); break;
        case '\n': Raw("\\n"); break;
        case '\t': Raw("\\t"); break;
        case '\r': Raw("\\r"); break;
        default: {
          static constexpr char kHex[] = "0123456789abcdef";
          const char escaped[6] = {'\\', 'u', '0', '0', kHex[c >> 4], kHex[c & 15]};
          Raw(std::string_view(escaped, 6));
        }
      }
    }
    Raw(text.substr(run));
    Char('"');
  }

 private:
  void Room() {
    if (kBufferBytes - size_ < kNumberRoom) Flush();
  }

  std::ostream& out_;
  std::size_t size_ = 0;
  char buffer_[kBufferBytes];
};

// Compact objects on one line.
constexpr std::string_view kInline = ", ";

void WritePoint(JsonWriter& w, const v1::Point2& p) {
  bool first = true;
  w.Char('{');
  w.Key(&first, kInline, "x");
  w.Double(p.x());
  w.Key(&first, kInline, "y");
  w.Double(p.y());
  w.Char('}');
}

void WritePose(JsonWriter& w, const v1::GraspPose& p) {
  bool first = true;
  w.Char('{');
  w.Key(&first, kInline, "index");
  w.Int(p.index());
  if (p.has_contact()) {
    w.Key(&first, kInline, "contact");
    WritePoint(w, p.contact());
  }
  if (p.has_approach()) {
    w.Key(&first, kInline, "approach");
    WritePoint(w, p.approach());
  }
  w.Key(&first, kInline, "angle");
  w.Double(p.angle());
  w.Key(&first, kInline, "side");
  w.Int(p.side());
  w.Key(&first, kInline, "edge_filtered");
  w.Int(p.edge_filtered());
  w.Key(&first, kInline, "edge");
  w.Int(p.edge());
  w.Char('}');
}

void WriteCandidate(JsonWriter& w, const v1::CandidateResult& c) {
  bool first = true;
  w.Char('{');
  if (c.has_pose()) {
    w.Key(&first, kInline, "pose");
    WritePose(w, c.pose());
  }
  w.Key(&first, kInline, "q");
  w.Double(c.q());
  w.Key(&first, kInline, "q_lower");
  w.Double(c.q_lower());
  w.Key(&first, kInline, "successes");
  w.U64(c.successes());
  w.Key(&first, kInline, "trials");
  w.U64(c.trials());
  w.Key(&first, kInline, "rank");
  w.Int(c.rank());
  w.Key(&first, kInline, "eliminated_round");
  w.Int(c.eliminated_round());
  w.Key(&first, kInline, "confirmed");
  w.Bool(c.confirmed());
  w.Key(&first, kInline, "confirmation_successes");
  w.U64(c.confirmation_successes());
  w.Key(&first, kInline, "confirmation_trials");
  w.U64(c.confirmation_trials());
  w.Key(&first, kInline, "confirmation_q");
  w.Double(c.confirmation_q());
  w.Key(&first, kInline, "confirmation_q_lower");
  w.Double(c.confirmation_q_lower());
  w.Key(&first, kInline, "boundary");
  w.Bool(c.boundary());
  w.Key(&first, kInline, "pulls");
  w.Int(c.pulls());
  w.Key(&first, kInline, "bandit_lower");
  w.Double(c.bandit_lower());
  w.Key(&first, kInline, "bandit_upper");
  w.Double(c.bandit_upper());
  w.Char('}');
}

void WriteRange(JsonWriter& w, const v1::IndexRange& r) {
  bool first = true;
  w.Char('{');
  w.Key(&first, kInline, "begin");
  w.U64(r.begin());
  w.Key(&first, kInline, "end");
  w.U64(r.end());
  w.Char('}');
}

void WriteTracePoint(JsonWriter& w, const v1::TracePoint& p) {
  bool first = true;
  w.Char('{');
  w.Key(&first, kInline, "perturbations");
  w.U64(p.perturbations());
  w.Key(&first, kInline, "q_star");
  w.Double(p.q_star());
  w.Key(&first, kInline, "q_star_lower");
  w.Double(p.q_star_lower());
  w.Key(&first, kInline, "best");
  w.Int(p.best());
  w.Key(&first, kInline, "active");
  w.Int(p.active());
  w.Char('}');
}

void WriteBanditStep(JsonWriter& w, const v1::BanditStep& p) {
  bool first = true;
  w.Char('{');
  w.Key(&first, kInline, "evaluations");
  w.U64(p.evaluations());
  w.Key(&first, kInline, "perturbations");
  w.U64(p.perturbations());
  w.Key(&first, kInline, "leader");
  w.Int(p.leader());
  w.Key(&first, kInline, "chosen");
  w.Int(p.chosen());
  w.Char('}');
}

// A repeated field, one element per line at `indent`.
template <typename Items, typename WriteItem>
void WriteList(JsonWriter& w, const Items& items, std::string_view indent, WriteItem write) {
  if (items.empty()) {
    w.Raw("[]");
    return;
  }
  w.Raw("[\n");
  bool first = true;
  for (const auto& item : items) {
    if (!first) w.Raw(",\n");
    first = false;
    w.Raw(indent);
    write(w, item);
  }
  w.Char('\n');
  w.Raw(indent.substr(0, indent.size() - 2));
  w.Char(']');
}

// The job through protobuf's printer (one small message), indented under the result, with its
// `grasps` (as many as the candidates when explicit) streamed by hand.
void WriteJob(JsonWriter& w, const v1::JobSpec& job) {
  google::protobuf::util::JsonPrintOptions options;
  options.preserve_proto_field_names = true;
  options.always_print_primitive_fields = true;
  options.add_whitespace = true;
  std::string text;
  if (job.grasps_size() == 0) {
    (void)google::protobuf::util::MessageToJsonString(job, &text, options);
  } else {
    v1::JobSpec rest = job;
    rest.clear_grasps();
    (void)google::protobuf::util::MessageToJsonString(rest, &text, options);
  }
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
  if (job.grasps_size() > 0) {
    // "{ ... }" -> "{ ..., "grasps": [...] }". The printer writes "grasps": [] for the empty
    // field (always_print_primitive_fields); that key is replaced, never duplicated.
    const std::string empty_key = "\"grasps\": []";
    if (const std::size_t at = text.find(empty_key); at != std::string::npos) {
      std::size_t begin = at, end = at + empty_key.size();
      // Remove the key with one adjacent comma.
      std::size_t after = end;
      while (after < text.size() && std::isspace(static_cast<unsigned char>(text[after]))) ++after;
      if (after < text.size() && text[after] == ',') {
        end = after + 1;
      } else {
        std::size_t before = begin;
        while (before > 0 && std::isspace(static_cast<unsigned char>(text[before - 1]))) --before;
        if (before > 0 && text[before - 1] == ',') begin = before - 1;
      }
      text.erase(begin, end - begin);
    }
    text.pop_back();  // the closing brace
    while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
  }
  // Indent the printer's lines to sit under the result's top level.
  std::size_t from = 0;
  for (std::size_t nl = text.find('\n'); nl != std::string::npos; nl = text.find('\n', from)) {
    w.Raw(std::string_view(text).substr(from, nl + 1 - from));
    w.Raw("  ");
    from = nl + 1;
  }
  w.Raw(std::string_view(text).substr(from));
  if (job.grasps_size() > 0) {
    if (text.back() != '{') w.Char(',');
    w.Raw("\n   \"grasps\": ");
    WriteList(w, job.grasps(), "     ",
              [](JsonWriter& out, const v1::GraspPose& p) { WritePose(out, p); });
    w.Raw("\n  }");
  }
}

}  // namespace

void WriteResultJson(const v1::PlanResult& r, std::ostream& out) {
  JsonWriter w(out);
  constexpr std::string_view kTop = ",\n  ";
  constexpr std::string_view kItems = "    ";
  bool first = true;
  w.Raw("{\n  ");
  w.Key(&first, kTop, "part_name");
  w.String(r.part_name());
  if (r.has_job()) {
    w.Key(&first, kTop, "job");
    WriteJob(w, r.job());
  }
  w.Key(&first, kTop, "candidates");
  WriteList(w, r.candidates(), kItems, WriteCandidate);
  w.Key(&first, kTop, "best");
  w.Int(r.best());
  w.Key(&first, kTop, "q_star");
  w.Double(r.q_star());
  w.Key(&first, kTop, "q_star_lower");
  w.Double(r.q_star_lower());
  w.Key(&first, kTop, "evaluations");
  w.U64(r.evaluations());
  w.Key(&first, kTop, "perturbations_evaluated");
  w.U64(r.perturbations_evaluated());
  w.Key(&first, kTop, "perturbations_rejected");
  w.U64(r.perturbations_rejected());
  w.Key(&first, kTop, "eta_hat");
  w.Double(r.eta_hat());
  w.Key(&first, kTop, "seed");
  w.U64(r.seed());
  w.Key(&first, kTop, "wall_time_seconds");
  w.Double(r.wall_time_seconds());
  w.Key(&first, kTop, "rounds");
  w.Int(r.rounds());
  w.Key(&first, kTop, "converged_early");
  w.Bool(r.converged_early());
  w.Key(&first, kTop, "perturbations_used");
  WriteList(w, r.perturbations_used(), kItems, WriteRange);
  w.Key(&first, kTop, "collection");
  w.String(r.collection());
  w.Key(&first, kTop, "grasp_evaluations_per_second");
  w.Double(r.grasp_evaluations_per_second());
  w.Key(&first, kTop, "threads");
  w.Int(r.threads());
  w.Key(&first, kTop, "workers");
  w.Int(r.workers());
  w.Key(&first, kTop, "q_star_selection");
  w.Double(r.q_star_selection());
  w.Key(&first, kTop, "q_star_selection_lower");
  w.Double(r.q_star_selection_lower());
  w.Key(&first, kTop, "confirmed");
  w.Bool(r.confirmed());
  w.Key(&first, kTop, "confirmation_used");
  WriteList(w, r.confirmation_used(), kItems, WriteRange);
  w.Key(&first, kTop, "confirmation_perturbations_evaluated");
  w.U64(r.confirmation_perturbations_evaluated());
  w.Key(&first, kTop, "confirmation_perturbations_rejected");
  w.U64(r.confirmation_perturbations_rejected());
  w.Key(&first, kTop, "confirmation_evaluations");
  w.U64(r.confirmation_evaluations());
  w.Key(&first, kTop, "trace");
  WriteList(w, r.trace(), kItems, WriteTracePoint);
  w.Key(&first, kTop, "settled_at");
  w.U64(r.settled_at());
  w.Key(&first, kTop, "boundary_candidates");
  w.Int(r.boundary_candidates());
  w.Key(&first, kTop, "valid_evaluations");
  w.U64(r.valid_evaluations());
  w.Key(&first, kTop, "valid_evaluations_per_second");
  w.Double(r.valid_evaluations_per_second());
  w.Key(&first, kTop, "confirmation_valid_evaluations");
  w.U64(r.confirmation_valid_evaluations());
  if (r.has_bandit()) {
    const v1::BanditReport& b = r.bandit();
    w.Key(&first, kTop, "bandit");
    bool inner = true;
    constexpr std::string_view kBandit = ",\n    ";
    w.Raw("{\n    ");
    w.Key(&inner, kBandit, "schedule");
    w.String(b.schedule());
    w.Key(&inner, kBandit, "steps");
    w.Int(b.steps());
    w.Key(&inner, kBandit, "stopped_confident");
    w.Bool(b.stopped_confident());
    w.Key(&inner, kBandit, "leader_lower");
    w.Double(b.leader_lower());
    w.Key(&inner, kBandit, "challenger_upper");
    w.Double(b.challenger_upper());
    w.Key(&inner, kBandit, "steps_trace");
    WriteList(w, b.steps_trace(), "      ", WriteBanditStep);
    w.Raw("\n  }");
  }
  w.Raw("\n}\n");
}

std::string ResultToJson(const v1::PlanResult& result) {
  std::ostringstream out;
  WriteResultJson(result, out);
  return std::move(out).str();
}

bool IsBinaryResultPath(std::string_view path) {
  return path.size() >= 3 && path.substr(path.size() - 3) == ".pb";
}

Result<v1::PlanResult> ParseResultFile(std::string_view bytes, std::string_view path) {
  if (!IsBinaryResultPath(path)) return ParseResultJson(bytes, path);
  v1::PlanResult result;
  if (bytes.size() > static_cast<std::size_t>(std::numeric_limits<int>::max()) ||
      !result.ParseFromArray(bytes.data(), static_cast<int>(bytes.size()))) {
    return Status::InvalidArgument(std::string(path) +
                                   ": not a valid result file (binary PlanResult), got " +
                                   std::to_string(bytes.size()) + " unreadable bytes");
  }
  return result;
}

}  // namespace tolgrasp
