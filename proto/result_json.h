// Result files without protobuf's JSON printer: a hand-written streaming writer for PlanResult
// in protobuf's JSON mapping, and the binary form (`.pb`, the serialized message).
//
// The JSON is what ToJson(result) means, field for field: the .proto field names, every field
// including defaults (repeated ones as []), 64-bit integers as strings, enums as names, doubles
// in the shortest text that reads back to the same value (non-finite ones as "NaN",
// "Infinity", "-Infinity", as protobuf writes them), unset message fields omitted. Fields are
// written in field-number order. ParseResultJson reads it back into a message equal to the
// input (tests/proto/result_json_test.cc). The nested `job` is one small message and goes
// through protobuf's printer, except its `grasps`, which can be as many as the candidates and
// are streamed like them.
//
// Layout: one top-level field per line; every candidate, trace point and index range on one
// line of its own. Memory: a fixed 64 KiB buffer plus the printed job, whatever the candidate
// count (protobuf's printer needs ~7 KB per candidate).
#pragma once

#include <ostream>
#include <string>
#include <string_view>

#include "core/status.h"
#include "proto/tolgrasp.pb.h"

namespace tolgrasp {

// Streams `result` as JSON to `out` (buffered; `out` sees 64 KiB writes). Check out's state
// afterwards for I/O errors.
void WriteResultJson(const v1::PlanResult& result, std::ostream& out);
// The same text as a string (tests, small results).
std::string ResultToJson(const v1::PlanResult& result);

// True when `path` names a binary result file (ends in ".pb"): the serialized PlanResult.
bool IsBinaryResultPath(std::string_view path);

// The bytes of a result file, by `path`'s extension: binary for ".pb", JSON otherwise. The
// error names `path`.
Result<v1::PlanResult> ParseResultFile(std::string_view bytes, std::string_view path);

}  // namespace tolgrasp
