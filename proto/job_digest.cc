#include "proto/job_digest.h"

#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>
#include <openssl/sha.h>

namespace tolgrasp {
namespace {

std::string Deterministic(const google::protobuf::Message& message) {
  std::string bytes;
  {
    google::protobuf::io::StringOutputStream stream(&bytes);
    google::protobuf::io::CodedOutputStream out(&stream);
    out.SetSerializationDeterministic(true);
    message.SerializeWithCachedSizes(&out);  // ByteSizeLong below sets the cached sizes
  }
  return bytes;
}

std::string DeterministicBytes(const google::protobuf::Message& message) {
  (void)message.ByteSizeLong();
  return Deterministic(message);
}

}  // namespace

std::string Sha256(std::string_view bytes) {
  unsigned char digest[SHA256_DIGEST_LENGTH];
  SHA256(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size(), digest);
  return std::string(reinterpret_cast<const char*>(digest), sizeof(digest));
}

std::string JobDigest(const v1::JobSpec& job) { return Sha256(DeterministicBytes(job)); }

std::string JobWithCandidatesDigest(
    const v1::JobSpec& job, const google::protobuf::RepeatedPtrField<v1::GraspPose>& poses) {
  std::string key = "tolgrasp job with candidates";
  key.push_back('\0');
  const auto append = [&key](const std::string& bytes) {
    key.append(std::to_string(bytes.size())).push_back(':');
    key.append(bytes);
  };
  append(DeterministicBytes(job));
  for (const v1::GraspPose& pose : poses) append(DeterministicBytes(pose));
  return Sha256(key);
}

std::string DigestHex(std::string_view digest) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string hex;
  hex.reserve(digest.size() * 2);
  for (const char c : digest) {
    const auto b = static_cast<unsigned char>(c);
    hex.push_back(kHex[b >> 4]);
    hex.push_back(kHex[b & 15]);
  }
  return hex;
}

}  // namespace tolgrasp
