// Frame-range arithmetic (curation/core/frame_ranges.h): hand-derived cases, and random masks
// against a brute-force per-frame computation of each function (mask in, mask out).
#include "curation/core/frame_ranges.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

namespace ikeer::curation {
namespace {

std::string Str(const std::vector<FrameRange>& rs) {
  std::string s;
  for (const FrameRange& r : rs) {
    s += (s.empty() ? "" : " ") + std::string("[") + std::to_string(r.begin) + "," +
         std::to_string(r.end) + ")";
  }
  return s;
}

std::vector<bool> Mask(const std::string& bits) {
  std::vector<bool> m;
  for (char c : bits) m.push_back(c == '1');
  return m;
}

TEST(FrameRanges, RangesOfHandCases) {
  EXPECT_EQ(Str(RangesOf({})), "");
  EXPECT_EQ(Str(RangesOf(Mask("0000"))), "");
  EXPECT_EQ(Str(RangesOf(Mask("1111"))), "[0,4)");
  EXPECT_EQ(Str(RangesOf(Mask("0110"))), "[1,3)");
  EXPECT_EQ(Str(RangesOf(Mask("1001"))), "[0,1) [3,4)");
  EXPECT_EQ(Str(RangesOf(Mask("1101011"))), "[0,2) [3,4) [5,7)");
}

TEST(FrameRanges, DilateHandCases) {
  EXPECT_EQ(Str(Dilate({}, 3, 10)), "");
  EXPECT_EQ(Str(Dilate({{4, 5}}, 0, 10)), "[4,5)");
  EXPECT_EQ(Str(Dilate({{4, 5}}, 2, 10)), "[2,7)");
  EXPECT_EQ(Str(Dilate({{1, 2}, {8, 9}}, 2, 10)), "[0,4) [6,10)");  // clipped at both ends
  EXPECT_EQ(Str(Dilate({{2, 3}, {6, 7}}, 1, 10)), "[1,4) [5,8)");   // 1 frame apart: kept apart
  EXPECT_EQ(Str(Dilate({{2, 3}, {5, 6}}, 1, 10)), "[1,7)");         // touching: merged
  EXPECT_EQ(Str(Dilate({{2, 3}, {4, 5}, {9, 10}}, 1, 10)), "[1,6) [8,10)");
  EXPECT_EQ(Str(Dilate({{0, 10}}, 5, 10)), "[0,10)");
}

TEST(FrameRanges, CleanPiecesHandCases) {
  EXPECT_EQ(Str(CleanPieces({}, 10, 1)), "[0,10)");
  EXPECT_EQ(Str(CleanPieces({}, 10, 11)), "");
  EXPECT_EQ(Str(CleanPieces({{0, 10}}, 10, 1)), "");
  EXPECT_EQ(Str(CleanPieces({{3, 5}}, 10, 1)), "[0,3) [5,10)");
  EXPECT_EQ(Str(CleanPieces({{3, 5}}, 10, 4)), "[5,10)");  // [0,3) is too short
  EXPECT_EQ(Str(CleanPieces({{0, 2}, {8, 10}}, 10, 6)), "[2,8)");
  EXPECT_EQ(Str(CleanPieces({{2, 4}, {5, 6}}, 10, 1)), "[0,2) [4,5) [6,10)");
  EXPECT_EQ(Str(CleanPieces({{2, 4}}, 10, 0)), "[0,2) [4,10)");  // min_length 0 acts as 1
}

// Brute force: per-frame masks.
std::vector<bool> MaskOf(const std::vector<FrameRange>& rs, int frames) {
  std::vector<bool> m(frames, false);
  for (const FrameRange& r : rs) {
    for (int t = r.begin; t < r.end; ++t) m[t] = true;
  }
  return m;
}

// Sorted, disjoint, non-empty, and not touching (RangesOf/Dilate merge touching ranges).
::testing::AssertionResult Canonical(const std::vector<FrameRange>& rs, int frames) {
  for (size_t i = 0; i < rs.size(); ++i) {
    if (rs[i].begin < 0 || rs[i].end > frames || rs[i].end <= rs[i].begin) {
      return ::testing::AssertionFailure() << "bad range " << Str({rs[i]}) << " in " << Str(rs);
    }
    if (i > 0 && rs[i].begin <= rs[i - 1].end) {
      return ::testing::AssertionFailure() << "not disjoint/separated: " << Str(rs);
    }
  }
  return ::testing::AssertionSuccess();
}

TEST(FrameRanges, RandomMasksMatchBruteForce) {
  std::mt19937_64 rng(424242);
  for (int trial = 0; trial < 2000; ++trial) {
    const int frames = static_cast<int>(rng() % 60);
    const double p = (rng() % 100) / 100.0;
    std::vector<bool> mask(frames);
    for (int t = 0; t < frames; ++t) mask[t] = (rng() % 1000) / 1000.0 < p;

    const std::vector<FrameRange> ranges = RangesOf(mask);
    ASSERT_TRUE(Canonical(ranges, frames));
    ASSERT_EQ(MaskOf(ranges, frames), mask) << Str(ranges);

    // Dilate: frame t is covered iff some bad frame lies within `margin` of it.
    const int margin = static_cast<int>(rng() % 5);
    const std::vector<FrameRange> wide = Dilate(ranges, margin, frames);
    ASSERT_TRUE(Canonical(wide, frames));
    std::vector<bool> want(frames, false);
    for (int t = 0; t < frames; ++t) {
      for (int u = std::max(0, t - margin); u <= std::min(frames - 1, t + margin); ++u) {
        if (mask[u]) want[t] = true;
      }
    }
    ASSERT_EQ(MaskOf(wide, frames), want) << Str(ranges) << " margin " << margin;

    // CleanPieces: the maximal runs of good frames, those of at least min_length.
    const int min_length = static_cast<int>(rng() % 8);
    const std::vector<FrameRange> pieces = CleanPieces(wide, frames, min_length);
    std::vector<FrameRange> runs;
    std::vector<bool> good(frames);
    for (int t = 0; t < frames; ++t) good[t] = !want[t];
    for (const FrameRange& r : RangesOf(good)) {  // RangesOf itself checked above
      if (r.size() >= std::max(1, min_length)) runs.push_back(r);
    }
    ASSERT_EQ(Str(pieces), Str(runs)) << "bad " << Str(wide) << " min " << min_length;
    for (const FrameRange& piece : pieces) {
      for (int t = piece.begin; t < piece.end; ++t) ASSERT_FALSE(want[t]);
    }
  }
}

TEST(FrameRanges, CleanPiecesToleratesOverlappingInput) {
  // Ranges straight from several checks may overlap; the pieces are still the uncovered parts.
  EXPECT_EQ(Str(CleanPieces({{2, 6}, {4, 5}, {5, 8}}, 12, 1)), "[0,2) [8,12)");
  EXPECT_EQ(Str(CleanPieces({{2, 6}, {3, 4}}, 8, 1)), "[0,2) [6,8)");
}

}  // namespace
}  // namespace ikeer::curation
