// Structured logs of the servers (coordinator, worker): one line per event on stderr, never
// more, whatever the values contain.
//   text (default):  2026-12-15T16:40:00.123Z coordinator: accepted job=job-3f.. part="a b"
//   json:            {"ts":"2026-12-15T16:40:00.123Z","program":"coordinator",
//                     "msg":"accepted","job":"job-3f..","part":"a b"}
// The text form is "PROGRAM: MESSAGE" followed by key=value fields, so `grep job=ID` tells a
// job's story. Values from clients (part names, client names, error text) are escaped: control
// characters and newlines become \n, \t, \xNN, so no value can forge a line or a field.
//
// Thread safety: Event may be called from any thread (each line is written with one call).
#pragma once

#include <initializer_list>
#include <string>
#include <string_view>

#include "core/status.h"

namespace tolgrasp::log {

enum class Format { kText, kJson };

// "text" or "json"; errors name --log-format and the value.
Status SetFormat(const std::string& name);
Format CurrentFormat();

struct Field {
  std::string_view key;
  std::string value;
};

// One event: `message` is fixed text chosen by the program (escaped all the same).
void Event(std::string_view program, std::string_view message,
           std::initializer_list<Field> fields = {});

// Control characters (< 0x20, 0x7f) as \n \r \t \xNN, backslash and double quote escaped.
std::string Escape(std::string_view text);
// For terminal tables: every control character (ESC of ANSI sequences included) and invalid
// byte below 0x20 or 0x7f becomes '?', so a name cannot move the cursor or change colours.
std::string TerminalSafe(std::string_view text);

}  // namespace tolgrasp::log
