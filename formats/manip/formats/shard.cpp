#include "manip/formats/shard.hpp"

#include <charconv>
#include <cstdint>
#include <cstdio>

#include "manip/error.hpp"

namespace manip::formats {

Shard parse_shard(std::string_view text, const std::string& what) {
  const auto fail = [&]() -> Shard {
    throw InvalidInput(what + ": expected K/N with 1 <= K <= N (e.g. 2/8), got '" + std::string(text) + "'");
  };
  const auto slash = text.find('/');
  if (slash == std::string_view::npos) return fail();
  const auto integer = [&](std::string_view s, std::size_t& value) {
    const auto [end, error] = std::from_chars(s.data(), s.data() + s.size(), value);
    return !s.empty() && error == std::errc() && end == s.data() + s.size();
  };
  Shard shard;
  if (!integer(text.substr(0, slash), shard.index) || !integer(text.substr(slash + 1), shard.count) ||
      shard.index < 1 || shard.index > shard.count)
    return fail();
  return shard;
}

std::string shard_text(Shard shard) {
  return std::to_string(shard.index) + "/" + std::to_string(shard.count);
}

CaseRange shard_range(std::size_t cases, Shard shard) {
  if (shard.index < 1 || shard.index > shard.count)
    throw InvalidInput("shard " + shard_text(shard) + ": expected 1 <= K <= N");
  if (shard.count > cases)
    throw InvalidInput("shard " + shard_text(shard) + ": the batch has " + std::to_string(cases) +
                       " case(s), fewer than " + std::to_string(shard.count) + " shards");
  const std::size_t base = cases / shard.count, longer = cases % shard.count, k = shard.index - 1;
  CaseRange range;
  range.begin = k * base + (k < longer ? k : longer);
  range.end = range.begin + base + (k < longer ? 1 : 0);
  return range;
}

std::string batch_digest(std::string_view text) {
  std::uint64_t hash = 14695981039346656037ull;
  for (const char c : text) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 1099511628211ull;
  }
  char buffer[17];
  std::snprintf(buffer, sizeof buffer, "%016llx", static_cast<unsigned long long>(hash));
  return buffer;
}

}  // namespace manip::formats
