// The content name of a job on the wire (ShardRequest.job_hash, docs/formats.md "Shards name
// their job"): SHA-256 of the deterministic serialization of the JobSpec a shard evaluates.
// The coordinator computes it once per job; a worker computes it of every spec it is given and
// keys its resolved-job cache by it, so a cache entry is always a pure function of its name and
// no request can make a name stand for another spec.
#pragma once

#include <string>
#include <string_view>

#include "proto/tolgrasp.pb.h"

namespace tolgrasp {

inline constexpr std::size_t kJobDigestBytes = 32;  // SHA-256

// SHA-256 of `bytes`, 32 raw bytes.
std::string Sha256(std::string_view bytes);
// The job's name: Sha256 of its deterministic serialization (field order by number, no map
// reordering), so the same spec has the same name in every process of one schema version.
std::string JobDigest(const v1::JobSpec& job);
// A cache key for a shard of the older protocol that carries its own candidate list: the job
// and the candidates, length-prefixed and domain-separated from every JobDigest.
std::string JobWithCandidatesDigest(const v1::JobSpec& job,
                                    const google::protobuf::RepeatedPtrField<v1::GraspPose>& poses);
// Lower-case hex, for messages ("job unknown: <hex>").
std::string DigestHex(std::string_view digest);

}  // namespace tolgrasp
