// The deliberate defects of the demo corpus: what each kind does to a clean sequence and the
// truth record written to defects.json. The vocabulary and the magnitudes are documented in
// demo_corpus.h (the filter stages' tests key on those strings).
//
// Motion-level kinds change the SmplxMotion (poses / trans) after it was built; file-level kinds
// (truncated_npz, missing_audio, length_mismatch) leave the motion clean and change what is
// written to disk.
#pragma once

#include <string>
#include <vector>

#include "io/audio.h"
#include "io/smplx_motion.h"
#include "tools/ikeer/demo_corpus.h"

namespace ikeer::demo {

enum class DefectKind {
  kFloating,
  kGroundPenetration,
  kTwistedLimb,
  kNanFrames,
  kRootTeleport,
  kTruncatedNpz,
  kMissingAudio,
  kLengthMismatch,
};
inline constexpr int kNumDefectKinds = 8;

// "floating", "ground_penetration", ... (demo_corpus.h).
const char* DefectName(DefectKind kind);
// All kinds in assignment order.
std::vector<DefectKind> AllDefectKinds();
bool IsFileLevelDefect(DefectKind kind);

struct DefectRecord {
  DefectKind kind = DefectKind::kFloating;
  int frame_start = 0;  // first frame where the defect is fully in effect
  int frame_end = 0;    // one past the last
  double ramp_s = 0.0;  // blend-in/out time outside [frame_start, frame_end)
  double magnitude = 0.0;
  std::string magnitude_unit;
  std::string limb;    // twisted_limb: elbow_backwards / knee_backwards / arm_axial_twist
  std::string detail;  // one human-readable sentence
};

// Applies a motion-level defect in place. `variant` picks the twisted_limb sub-kind (cycling
// elbow_backwards, knee_backwards, arm_axial_twist); ignored by the others. Throws Error for a
// file-level kind or a motion shorter than 6 s.
DefectRecord ApplyMotionDefect(DefectKind kind, int variant, io::SmplxMotion* motion,
                               DemoRandom& rng);

// What is written for one sequence; file-level defects edit it.
struct SequenceFiles {
  std::string npz_bytes;  // the complete archive (SerializeNpz)
  io::Audio audio;
  bool write_audio = true;
};

// Applies a file-level defect to `files` for a motion of `frames` frames at `fps`. Throws Error
// for a motion-level kind.
DefectRecord ApplyFileDefect(DefectKind kind, int frames, double fps, SequenceFiles* files,
                             DemoRandom& rng);

}  // namespace ikeer::demo
