// `corpus.format: bvh`: a folder tree of `.bvh` motion capture (ids from relative paths:
// io/corpus.h ListMotionFiles), parsed by io/bvh.h and turned into global joint frames in the
// robot's world by io/bvh_fk.h with the job's units and axes (CorpusOptions). Which source joint
// stands for which SMPL-X joint is the job's skeleton map (`retarget.skeleton_map`), applied by
// the FK stage. Audio: the WAV beside the file with the same stem, else none.
//
// A `Frames:` header that disagrees with the data rows is a warning (the rows are used), kept in
// the sequence's report.
#pragma once

#include <string>
#include <vector>

#include "io/bvh_fk.h"
#include "io/corpus.h"

namespace ikeer::io {

class BvhCorpus : public Corpus {
 public:
  // Error if `root` is not a folder, or an option is not valid (naming it).
  static BvhCorpus Open(const std::string& root, const CorpusOptions& options);

  std::string format() const override { return "bvh"; }
  const std::string& root() const override { return root_; }
  const std::vector<SequenceRef>& sequences() const override { return sequences_; }
  std::vector<std::string> ListingProblems() const override { return problems_; }
  // Parse + FK; Error naming the file (and line) when it is not valid BVH.
  SourceMotion LoadSource(const SequenceRef& ref, std::string* sha256) const override;

  const BvhFkOptions& fk_options() const { return fk_; }

 private:
  std::string root_;
  std::vector<SequenceRef> sequences_;
  std::vector<std::string> problems_;
  BvhFkOptions fk_;
};

}  // namespace ikeer::io
