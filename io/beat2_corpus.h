// A BEAT2 language folder (e.g. beat_english_v2.0.0/) as a list of sequences, loaded lazily.
//
// Listing reads only file names and `train_test_split.csv`; motion and audio are decoded when a
// stage asks (one sequence at a time, so memory does not grow with the corpus). Layout and
// formats: ../shared/reference/beat2.md and the README. Every error names the file.
#pragma once

#include <string>
#include <vector>

#include "io/audio.h"
#include "io/corpus.h"
#include "io/error.h"
#include "io/npz.h"
#include "io/sequence_ref.h"
#include "io/smplx_motion.h"

namespace ikeer::io {

// Fills the id-derived tags of a ref (speaker, speaker_id, kind, index_start, index_end,
// emotion) from a BEAT2 id `{speakerId}_{name}_{type}_{start}_{end}`; false if the id does not
// follow that pattern.
bool ParseBeat2Id(const std::string& id, SequenceRef* ref);
// Emotion of an English speech index (1–64 neutral, 65–72 happiness, ... beat2.md).
std::string Beat2Emotion(int kind, int start_index);

class Beat2Corpus : public Corpus {
 public:
  Beat2Corpus() = default;
  // Lists `root/smplxflame_30/*.npz` (sorted by id) and reads `root/train_test_split.csv`
  // (ids missing from it get split "unknown"). Error if `root` or `smplxflame_30/` is missing.
  static Beat2Corpus Open(const std::string& root);

  std::string format() const override { return "beat2"; }
  const std::string& root() const override { return root_; }
  const std::vector<SequenceRef>& sequences() const override { return sequences_; }
  std::vector<std::string> ListingProblems() const override;
  // One read of the file: hashed and decoded from the same bytes.
  SourceMotion LoadSource(const SequenceRef& ref, std::string* sha256) const override {
    const NpzArchive npz = NpzArchive::Open(ref.motion_path);
    *sha256 = npz.Sha256();
    return FromSmplx(LoadMotion(npz));
  }
  Audio LoadAudio(const SequenceRef& ref) const override { return LoadAudio(ref.audio_path); }
  // Ids listed in the split file that have no motion file (reported, never silently ignored).
  const std::vector<std::string>& missing_motion_ids() const { return missing_motion_; }

  // Decodes `poses`, `trans`, `betas`, `mocap_frame_rate`, `model`, `gender` with BEAT2's
  // dtypes and shapes checked. Error (unreadable) or MotionShapeError (inconsistent).
  // Only these members are decoded: any other (e.g. a generator's Fortran-order `expressions`
  // or an object array) is never read.
  static SmplxMotion LoadMotion(const std::string& npz_path);
  // The same from an archive already read (e.g. to hash and parse from one read).
  static SmplxMotion LoadMotion(const NpzArchive& npz);
  // 16 kHz mono (resampled/downmixed if the file is not). Error if missing or unreadable.
  static Audio LoadAudio(const std::string& wav_path);

 private:
  std::string root_;
  std::vector<SequenceRef> sequences_;
  std::vector<std::string> missing_motion_;
};

}  // namespace ikeer::io
