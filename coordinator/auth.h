// Client authentication by bearer token. The coordinator's --tokens FILE lists who may call it,
// one line per client:
//     NAME SHA256HEX [admin]
// (the SHA-256 of the token, 64 hex digits, as printed by `printf %s "$TOKEN" | sha256sum`;
// '#' starts a comment). A client sends "authorization: Bearer TOKEN" metadata
// (`tolgrasp --token-file`). The presented token is hashed and compared with every entry in
// constant time, so neither the tokens nor their hashes leak through timing, and the file
// holds no secret that would let its reader call the coordinator.
//
// Each job is owned by the NAME that submitted it: only that name, or an admin, may watch,
// fetch, cancel, delete or list it. Without --tokens authentication is off: every caller is
// an admin with the empty name (the loopback development setup).
//
// Thread safety: immutable after Load; every method may be called from any thread.
#pragma once

#include <grpcpp/grpcpp.h>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/status.h"

namespace tolgrasp::coordinator {

struct Caller {
  std::string name;  // "" when authentication is off
  bool admin = false;
};

class Authenticator {
 public:
  // Authentication off.
  Authenticator() = default;
  // Parses a tokens file; errors name the file, line and what is wrong.
  static Result<Authenticator> Load(const std::string& path);

  bool enabled() const { return enabled_; }
  std::size_t size() const { return entries_.size(); }
  // OK and *caller set, or UNAUTHENTICATED naming what is missing or wrong.
  grpc::Status Authenticate(const grpc::ServerContextBase& context, Caller* caller) const;
  // Whether `caller` may see or change a job owned by `owner`.
  static bool MayAccess(const Caller& caller, const std::string& owner) {
    return caller.admin || caller.name == owner;
  }

 private:
  struct Entry {
    std::string name;
    std::array<std::uint8_t, 32> digest{};
    bool admin = false;
  };
  bool enabled_ = false;
  std::vector<Entry> entries_;
};

// SHA-256 of `data` (OpenSSL).
std::array<std::uint8_t, 32> Sha256(const std::string& data);

}  // namespace tolgrasp::coordinator
