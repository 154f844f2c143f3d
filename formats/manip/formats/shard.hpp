#pragma once
// Shards of a batch (issue 19): `--shard K/N` of manip-track and manip-compare keeps block K of N
// contiguous blocks of the case list, so that a shard file's runs carry their global case indices as names
// and manip-merge joins the shard files by concatenation (formats/README.md, "Shard files").

#include <cstddef>
#include <string>
#include <string_view>

namespace manip::formats {

/// Shard `index` of `count` (1 <= index <= count), written K/N.
struct Shard {
  std::size_t index = 1, count = 1;
  bool operator==(const Shard&) const = default;
};

/// Parses "K/N" (decimal integers, 1 <= K <= N); throws InvalidInput "<what>: expected K/N with
/// 1 <= K <= N (e.g. 2/8), got '...'".
Shard parse_shard(std::string_view text, const std::string& what);

/// "K/N".
std::string shard_text(Shard shard);

/// Cases [begin, end) of a batch.
struct CaseRange {
  std::size_t begin = 0, end = 0;
  std::size_t size() const { return end - begin; }
};

/// The cases of `shard` among `cases`: contiguous blocks in case order whose sizes differ by at most one,
/// the first cases % N blocks one case longer; the N blocks partition 0..cases-1. Throws InvalidInput
/// when N > cases (a shard would hold no run; a trajectory file holds at least one).
CaseRange shard_range(std::size_t cases, Shard shard);

/// What a shard file records of its batch (root attributes `shard`, `cases`, `batch`).
struct ShardInfo {
  Shard shard;
  std::size_t cases = 0;  ///< cases of the whole batch
  std::string batch;      ///< digest of the whole batch's resolved settings (batch_digest)
  bool operator==(const ShardInfo&) const = default;
};

/// 64-bit FNV-1a digest of `text` as 16 hex digits: the `batch` of the shards of one batch, equal on
/// every machine for the same resolved settings.
std::string batch_digest(std::string_view text);

}  // namespace manip::formats
