// Half widths of the symmetric frame windows the retargeting targets use (the contact ramp, the
// root-orientation low-pass): a window of `seconds` at `fps` spans 2h + 1 frames with
// h = round(seconds · fps / 2), so 0.2 s at 30 fps is ±3 frames.
#pragma once

#include <cmath>
#include <string>

#include "io/error.h"

namespace ikeer::retarget {

// h for `seconds` at `fps`; `what` names the window in the Error for negative seconds or
// fps <= 0.
inline int HalfWidthFrames(double seconds, double fps, const std::string& what) {
  if (!(seconds >= 0.0) || !(fps > 0.0)) {
    throw Error(what + ": " + std::to_string(seconds) + " s at " + std::to_string(fps) +
                " fps (need seconds >= 0 and fps > 0)");
  }
  return static_cast<int>(std::lround(seconds * fps / 2.0));
}

}  // namespace ikeer::retarget
