// The partition of a batch into shards (formats/shard.hpp): contiguous blocks that cover every case once,
// the K/N syntax and its refusals, and the batch digest (FNV-1a, golden values).

#include <gtest/gtest.h>

#include "manip/error.hpp"
#include "manip/formats/shard.hpp"
#include "scratch.hpp"

namespace manip::formats {
namespace {

using test::error_of;

TEST(Shard, BlocksPartitionTheCasesInOrderWithSizesDifferingByAtMostOne) {
  for (std::size_t cases = 1; cases <= 40; ++cases)
    for (std::size_t n = 1; n <= cases; ++n) {
      std::size_t next = 0, smallest = cases, largest = 0;
      for (std::size_t k = 1; k <= n; ++k) {
        const CaseRange r = shard_range(cases, {k, n});
        ASSERT_EQ(r.begin, next) << k << "/" << n << " of " << cases;
        ASSERT_GT(r.end, r.begin) << k << "/" << n << " of " << cases;
        smallest = std::min(smallest, r.size());
        largest = std::max(largest, r.size());
        next = r.end;
      }
      EXPECT_EQ(next, cases) << n << " shards of " << cases;
      EXPECT_LE(largest - smallest, 1u) << n << " shards of " << cases;
    }
}

TEST(Shard, TheFirstBlocksTakeTheRemainder) {
  const std::pair<std::size_t, std::size_t> expected[] = {{0, 3}, {3, 6}, {6, 8}, {8, 10}};
  for (std::size_t k = 1; k <= 4; ++k) {
    const CaseRange r = shard_range(10, {k, 4});
    EXPECT_EQ(std::make_pair(r.begin, r.end), expected[k - 1]) << k;
  }
}

TEST(Shard, MoreShardsThanCasesAreRefused) {
  EXPECT_EQ(error_of<InvalidInput>([] {
              shard_range(3, {1, 4});
            }),
            "shard 1/4: the batch has 3 case(s), fewer than 4 shards");
}

TEST(Shard, ParsesKOverN) {
  EXPECT_EQ(parse_shard("2/8", "--shard"), (Shard{2, 8}));
  EXPECT_EQ(parse_shard("1/1", "--shard"), (Shard{1, 1}));
  EXPECT_EQ(shard_text({3, 12}), "3/12");
}

TEST(Shard, RefusesEverythingButKOverNWithKInOneToN) {
  for (const char* text : {"0/0", "3/2", "0/3", "x", "", "1/", "/2", "1/2/3", " 1/2", "1/2 ", "-1/2", "1/-2",
                           "+1/2", "1.0/2", "99999999999999999999/1"})
    EXPECT_EQ(error_of<InvalidInput>([&] { parse_shard(text, "--shard"); }),
              std::string("--shard: expected K/N with 1 <= K <= N (e.g. 2/8), got '") + text + "'")
        << text;
}

TEST(Shard, BatchDigestIsFnv1a64) {
  // Golden values of the 64-bit FNV-1a hash (offset basis, and one byte).
  EXPECT_EQ(batch_digest(""), "cbf29ce484222325");
  EXPECT_EQ(batch_digest("a"), "af63dc4c8601ec8c");
  EXPECT_NE(batch_digest("[{\"q0\":\"0.1\"}]"), batch_digest("[{\"q0\":\"0.2\"}]"));
}

}  // namespace
}  // namespace manip::formats
