// Frame-range arithmetic for filters and the trim policy: a per-frame "bad" mask becomes
// sorted, disjoint [begin, end) ranges; ranges are widened by a margin, and the clean pieces
// between them that are long enough are what a trimmed sequence keeps.
//
//   std::vector<bool> bad(T);  ... bad[t] = foot_height(t) > limit ...
//   StageResult::Drop("floating", details, m).WithBadFrames(RangesOf(bad));
#pragma once

#include <vector>

#include "curation/core/sequence.h"

namespace ikeer::curation {

// The maximal runs of true in `mask`, in order.
std::vector<FrameRange> RangesOf(const std::vector<bool>& mask);

// Each range widened by `margin` frames on both sides, clipped to [0, frames), overlapping or
// touching ranges merged. Input must be sorted by begin.
std::vector<FrameRange> Dilate(const std::vector<FrameRange>& ranges, int margin, int frames);

// The parts of [0, frames) not covered by `bad` (sorted, disjoint) that are at least
// `min_length` frames long.
std::vector<FrameRange> CleanPieces(const std::vector<FrameRange>& bad, int frames, int min_length);

}  // namespace ikeer::curation
