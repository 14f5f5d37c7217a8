// A corpus: a folder of motion files in one format, listed into SequenceRefs before anything is
// decoded, then loaded one sequence at a time by the `load` stage.
//
// Formats plug in through CorpusRegistry, keyed by the job's `corpus.format` (BEAT2 is the
// first; AMASS and BVH come the same way). Everything after the listing is format-free: the
// engine selects and shards SequenceRefs, `load` calls the corpus to decode one, and every
// later stage works on the Sequence record.
//
//   CorpusRegistry registry;  RegisterBuiltinCorpora(&registry);
//   std::unique_ptr<Corpus> c = registry.Open("beat2", "/data/beat_english_v2.0.0");
//   for (const SequenceRef& r : c->Select(selection)) { SourceMotion m = c->LoadSource(r, &sha); }
//
// Thread-safety: a Corpus is immutable once opened; LoadSource / LoadAudio are called from
// every worker thread at once and must not modify it.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "io/audio.h"
#include "io/error.h"
#include "io/sequence_ref.h"
#include "io/smplx_motion.h"
#include "io/source_motion.h"

namespace ikeer::io {

// Which sequences a job takes. Empty lists mean "all".
struct CorpusSelection {
  std::vector<std::string> splits;  // train / val / test / additional / unknown
  // Matched against the `speaker` and `speaker_id` tags (BEAT2: "2" or "scott").
  std::vector<std::string> speakers;
  std::vector<std::string> ids;          // fnmatch globs on ids, any may match
  std::vector<std::string> exclude_ids;  // fnmatch globs on ids, none may match
  int64_t limit = 0;                     // at most this many (after the rest), 0 = no limit
};

// How a job reads its corpus's files, beyond the folder: what the files themselves do not say.
// Formats ignore what does not concern them (the job config rejects such keys for the format).
struct CorpusOptions {
  // BVH (io/bvh_fk.h): metres per file unit, or 0 and the subject's height; the file's up and
  // forward axes ("+y", "-z", ...; empty = the BVH defaults).
  double unit_m = 0.0;
  double subject_height_m = 0.0;
  std::string up;
  std::string forward;
};

// The motion file exists and parses, but its arrays disagree with each other or with the
// format's layout (e.g. poses with 1906 frames, trans with 1900): the sequence is malformed,
// not the run.
class MotionShapeError : public Error {
 public:
  using Error::Error;
};

class Corpus {
 public:
  virtual ~Corpus() = default;

  // The registry key of the format ("beat2").
  virtual std::string format() const = 0;
  // The folder the corpus was opened from (absolute).
  virtual const std::string& root() const = 0;
  // Every sequence, sorted by id.
  virtual const std::vector<SequenceRef>& sequences() const = 0;
  // Problems of the listing that are not one sequence's (e.g. ids a split file lists but no
  // motion file has): reported, never silently ignored.
  virtual std::vector<std::string> ListingProblems() const { return {}; }

  // Decodes one sequence's motion in the layout the format delivers (source_motion.h: SMPL-X
  // parameters or joint frames), with the SHA-256 (hex) of the file's bytes into *sha256, from
  // one read of the file. The one way motion comes out of a corpus. Error (unreadable: the
  // file is named) or MotionShapeError.
  virtual SourceMotion LoadSource(const SequenceRef& ref, std::string* sha256) const = 0;
  // The sequence's audio at 16 kHz mono (resampled / downmixed if the file is not); Error if
  // it is missing or unreadable. The default reads ref.audio_path.
  virtual Audio LoadAudio(const SequenceRef& ref) const;

  // The sequences that `selection` takes, in id order.
  std::vector<SequenceRef> Select(const CorpusSelection& selection) const;

 protected:
  // SMPL-X parameters as a SourceMotion (skeleton named from the file: smplx / smplh).
  static SourceMotion FromSmplx(SmplxMotion motion);
};

using CorpusFactory =
    std::function<std::unique_ptr<Corpus>(const std::string& root, const CorpusOptions& options)>;

struct CorpusInfo {
  std::string format;  // the `corpus.format` value
  std::string doc;     // one line for listings
  CorpusFactory open;  // Error when the folder is not a corpus of this format
};

class CorpusRegistry {
 public:
  // Error when the format is registered already.
  void Register(CorpusInfo info);
  const CorpusInfo* Find(const std::string& format) const;
  std::vector<std::string> Formats() const;
  // Opens `root` as `format`; Error naming the known formats when it is not registered.
  std::unique_ptr<Corpus> Open(const std::string& format, const std::string& root,
                               const CorpusOptions& options = {}) const;

 private:
  std::map<std::string, CorpusInfo> formats_;
};

// The motion files of a folder tree with extension `ext` (".npz", ".bvh"; case-insensitive),
// as refs sorted by id, for formats without a listing file of their own (AMASS, BVH). The id is
// the path relative to `root` without the extension, '/' written "__" and '.' written "_" (ids
// name report files and shard keys, which may hold neither); split "unknown"; tags: `dataset`
// (the first folder under root, if any) and `speaker` (the file's own folder, if any: AMASS
// and CMU keep one subject per folder). The audio is the WAV beside it with the same stem
// (audio_path empty when there is none). Two files whose ids collide: the second is left
// out and named in *problems. Error if `root` is not a folder.
std::vector<SequenceRef> ListMotionFiles(const std::string& root, const std::string& ext,
                                         std::vector<std::string>* problems);

// The formats ikeer ships: beat2, amass, bvh.
void RegisterBuiltinCorpora(CorpusRegistry* registry);
// A registry holding the built-ins (the one the engine and the tools use).
const CorpusRegistry& BuiltinCorpora();

}  // namespace ikeer::io
