#include "coordinator/auth.h"

#include <openssl/crypto.h>
#include <openssl/evp.h>

#include <fstream>
#include <sstream>

namespace tolgrasp::coordinator {
namespace {

int HexDigit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

}  // namespace

std::array<std::uint8_t, 32> Sha256(const std::string& data) {
  std::array<std::uint8_t, 32> digest{};
  unsigned int size = 0;
  EVP_Digest(data.data(), data.size(), digest.data(), &size, EVP_sha256(), nullptr);
  return digest;
}

Result<Authenticator> Authenticator::Load(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Status::InvalidArgument("--tokens: cannot read '" + path + "'");
  Authenticator auth;
  auth.enabled_ = true;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (const std::size_t hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::istringstream words(line);
    std::string name, hex, flag, extra;
    if (!(words >> name)) continue;  // blank or comment
    const std::string where = "--tokens: " + path + " line " + std::to_string(number) + ": ";
    if (!(words >> hex)) return Status::InvalidArgument(where + "expected NAME SHA256HEX [admin]");
    if (words >> flag && flag != "admin") {
      return Status::InvalidArgument(where + "expected 'admin' or nothing after the hash, got '" +
                                     flag + "'");
    }
    if (words >> extra) return Status::InvalidArgument(where + "unexpected '" + extra + "'");
    if (hex.size() != 64) {
      return Status::InvalidArgument(where + "the SHA-256 must be 64 hex digits, got " +
                                     std::to_string(hex.size()) + " characters");
    }
    Entry entry;
    entry.name = name;
    entry.admin = flag == "admin";
    for (std::size_t i = 0; i < 32; ++i) {
      const int hi = HexDigit(hex[2 * i]), lo = HexDigit(hex[2 * i + 1]);
      if (hi < 0 || lo < 0) return Status::InvalidArgument(where + "not a hex digit in the hash");
      entry.digest[i] = static_cast<std::uint8_t>(hi * 16 + lo);
    }
    for (const Entry& e : auth.entries_) {
      if (e.name == name) return Status::InvalidArgument(where + "name '" + name + "' repeated");
    }
    auth.entries_.push_back(entry);
  }
  if (auth.entries_.empty()) {
    return Status::InvalidArgument("--tokens: " + path + " lists no token");
  }
  return auth;
}

grpc::Status Authenticator::Authenticate(const grpc::ServerContextBase& context,
                                         Caller* caller) const {
  if (!enabled_) {
    *caller = Caller{"", true};
    return grpc::Status::OK;
  }
  const auto& metadata = context.client_metadata();
  const auto it = metadata.find("authorization");
  if (it == metadata.end()) {
    return {grpc::StatusCode::UNAUTHENTICATED,
            "no bearer token: this coordinator requires 'authorization: Bearer TOKEN' "
            "(tolgrasp --token-file FILE)"};
  }
  const std::string value(it->second.data(), it->second.size());
  constexpr std::string_view kBearer = "Bearer ";
  if (!value.starts_with(kBearer) || value.size() == kBearer.size()) {
    return {grpc::StatusCode::UNAUTHENTICATED, "authorization: expected 'Bearer TOKEN'"};
  }
  const std::array<std::uint8_t, 32> digest = Sha256(value.substr(kBearer.size()));
  // Every entry is compared, in constant time, whatever matched before.
  const Entry* match = nullptr;
  for (const Entry& e : entries_) {
    const bool equal = CRYPTO_memcmp(e.digest.data(), digest.data(), digest.size()) == 0;
    if (equal) match = &e;
  }
  if (match == nullptr) {
    return {grpc::StatusCode::UNAUTHENTICATED, "the bearer token is not valid here"};
  }
  *caller = Caller{match->name, match->admin};
  return grpc::Status::OK;
}

}  // namespace tolgrasp::coordinator
