#include "curation/core/frame_ranges.h"

#include <algorithm>

namespace ikeer::curation {

std::vector<FrameRange> RangesOf(const std::vector<bool>& mask) {
  std::vector<FrameRange> out;
  const int n = static_cast<int>(mask.size());
  for (int t = 0; t < n;) {
    if (!mask[static_cast<size_t>(t)]) {
      ++t;
      continue;
    }
    const int b = t;
    while (t < n && mask[static_cast<size_t>(t)]) ++t;
    out.push_back({b, t});
  }
  return out;
}

std::vector<FrameRange> Dilate(const std::vector<FrameRange>& ranges, int margin, int frames) {
  std::vector<FrameRange> out;
  for (const FrameRange& r : ranges) {
    FrameRange w{std::max(0, r.begin - margin), std::min(frames, r.end + margin)};
    if (w.end <= w.begin) continue;
    if (!out.empty() && w.begin <= out.back().end) {
      out.back().end = std::max(out.back().end, w.end);
    } else {
      out.push_back(w);
    }
  }
  return out;
}

std::vector<FrameRange> CleanPieces(const std::vector<FrameRange>& bad, int frames,
                                    int min_length) {
  std::vector<FrameRange> out;
  int cursor = 0;
  auto emit = [&](int b, int e) {
    if (e - b >= std::max(1, min_length)) out.push_back({b, e});
  };
  for (const FrameRange& r : bad) {
    emit(cursor, std::min(frames, std::max(cursor, r.begin)));
    cursor = std::max(cursor, r.end);
  }
  emit(cursor, frames);
  return out;
}

}  // namespace ikeer::curation
