#include "proto/log.h"

#include <atomic>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <iostream>

namespace tolgrasp::log {
namespace {

std::atomic<Format> g_format{Format::kText};

std::string Timestamp() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t t = std::chrono::system_clock::to_time_t(now);
  const auto ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()) % 1000;
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buffer[40];
  std::strftime(buffer, sizeof(buffer), "%Y-%m-%dT%H:%M:%S", &tm);
  char out[48];
  std::snprintf(out, sizeof(out), "%s.%03dZ", buffer, static_cast<int>(ms.count()));
  return out;
}

bool NeedsQuotes(std::string_view value) {
  if (value.empty()) return true;
  for (char c : value) {
    const auto u = static_cast<unsigned char>(c);
    if (c == ' ' || c == '"' || c == '=' || c == '\\' || u < 0x20 || u == 0x7f) return true;
  }
  return false;
}

}  // namespace

Status SetFormat(const std::string& name) {
  if (name == "text") {
    g_format = Format::kText;
  } else if (name == "json") {
    g_format = Format::kJson;
  } else {
    return Status::InvalidArgument("--log-format: expected text or json, got '" + name + "'");
  }
  return Status::Ok();
}

Format CurrentFormat() { return g_format.load(); }

std::string Escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    const auto u = static_cast<unsigned char>(c);
    switch (c) {
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '"':
        out += "\\\"";
        break;
      default:
        if (u < 0x20 || u == 0x7f) {
          char hex[8];
          std::snprintf(hex, sizeof(hex), "\\x%02x", u);
          out += hex;  // JSON has no \x: \u00NN in the JSON form below
        } else {
          out.push_back(c);
        }
    }
  }
  return out;
}

std::string TerminalSafe(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    const auto u = static_cast<unsigned char>(c);
    out.push_back(u < 0x20 || u == 0x7f ? '?' : c);
  }
  return out;
}

namespace {

// JSON string escaping: \uNNNN for control characters.
std::string JsonString(std::string_view text) {
  std::string out = "\"";
  for (char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out.push_back('\\');
      out.push_back(c);
    } else if (u < 0x20 || u == 0x7f) {
      char hex[8];
      std::snprintf(hex, sizeof(hex), "\\u%04x", u);
      out += hex;
    } else {
      out.push_back(c);
    }
  }
  out.push_back('"');
  return out;
}

}  // namespace

void Event(std::string_view program, std::string_view message,
           std::initializer_list<Field> fields) {
  std::string line;
  if (g_format.load() == Format::kJson) {
    line = "{\"ts\":" + JsonString(Timestamp()) + ",\"program\":" + JsonString(program) +
           ",\"msg\":" + JsonString(message);
    for (const Field& f : fields) {
      line.append(",").append(JsonString(f.key)).append(":").append(JsonString(f.value));
    }
    line += "}\n";
  } else {
    line = Timestamp();
    line.append(" ").append(program).append(": ").append(Escape(message));
    for (const Field& f : fields) {
      line.append(" ").append(f.key).append("=");
      if (NeedsQuotes(f.value)) {
        line.append("\"").append(Escape(f.value)).append("\"");
      } else {
        line.append(f.value);
      }
    }
    line += "\n";
  }
  std::cerr << line << std::flush;
}

}  // namespace tolgrasp::log
