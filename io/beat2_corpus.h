// A BEAT2 language folder (e.g. beat_english_v2.0.0/) as a list of sequences, loaded lazily.
//
// Listing reads only file names and `train_test_split.csv`; motion and audio are decoded when a
// stage asks (one sequence at a time, so memory does not grow with the corpus). Layout and
// formats: ../shared/reference/beat2.md and the README. Every error names the file.
#pragma once

#include <string>
#include <vector>

#include "io/audio.h"
#include "io/error.h"
#include "io/sequence_ref.h"
#include "io/smplx_motion.h"

namespace ikeer::io {

// Which sequences a job takes. Empty lists mean "all".
struct CorpusSelection {
  std::vector<std::string> splits;       // train / val / test / additional / unknown
  std::vector<std::string> speakers;     // speaker ids ("2") or names ("scott")
  std::vector<std::string> ids;          // fnmatch globs on ids, any may match
  std::vector<std::string> exclude_ids;  // fnmatch globs on ids, none may match
  int64_t limit = 0;                     // at most this many (after the rest), 0 = no limit
};

// The motion file exists and parses, but its arrays disagree with each other or with BEAT2's
// layout (e.g. poses with 1906 frames, trans with 1900): the sequence is malformed, not the run.
class MotionShapeError : public Error {
 public:
  using Error::Error;
};

// Fills id-derived fields of a ref (speaker, kind, start/end, emotion) from a BEAT2 id
// `{speakerId}_{name}_{type}_{start}_{end}`; false if the id does not follow that pattern.
bool ParseBeat2Id(const std::string& id, SequenceRef* ref);
// Emotion of an English speech index (1–64 neutral, 65–72 happiness, ... beat2.md).
std::string Beat2Emotion(int kind, int start_index);

class Beat2Corpus {
 public:
  // Lists `root/smplxflame_30/*.npz` (sorted by id) and reads `root/train_test_split.csv`
  // (ids missing from it get split "unknown"). Error if `root` or `smplxflame_30/` is missing.
  static Beat2Corpus Open(const std::string& root);

  const std::string& root() const { return root_; }
  const std::vector<SequenceRef>& sequences() const { return sequences_; }
  std::vector<SequenceRef> Select(const CorpusSelection& selection) const;
  // Ids listed in the split file that have no motion file (reported, never silently ignored).
  const std::vector<std::string>& missing_motion_ids() const { return missing_motion_; }

  // Decodes `poses`, `trans`, `betas`, `mocap_frame_rate`, `model`, `gender` with BEAT2's
  // dtypes and shapes checked. Error (unreadable) or MotionShapeError (inconsistent).
  static SmplxMotion LoadMotion(const std::string& npz_path);
  // 16 kHz mono (resampled/downmixed if the file is not). Error if missing or unreadable.
  static Audio LoadAudio(const std::string& wav_path);

 private:
  std::string root_;
  std::vector<SequenceRef> sequences_;
  std::vector<std::string> missing_motion_;
};

}  // namespace ikeer::io
