// `corpus.format: amass`: a folder tree of AMASS `.npz` files (SMPL-X or SMPL+H fits), listed
// recursively (ids from relative paths: io/corpus.h ListMotionFiles), decoded by
// io/amass_motion.h. Files that are not motion (AMASS ships `shape.npz` beside the takes: betas
// and gender only) are left out of the listing and named in ListingProblems. Audio: the WAV
// beside the npz with the same stem, else none.
//
// The motion stays Z-up (up_axis = kZ): the FK converts it with the rest skeleton it uses
// (retarget/human_fk.h), since the root's conversion depends on the rest pelvis.
#pragma once

#include <string>
#include <vector>

#include "io/corpus.h"

namespace ikeer::io {

class AmassCorpus : public Corpus {
 public:
  // Error if `root` is not a folder.
  static AmassCorpus Open(const std::string& root);

  std::string format() const override { return "amass"; }
  const std::string& root() const override { return root_; }
  const std::vector<SequenceRef>& sequences() const override { return sequences_; }
  std::vector<std::string> ListingProblems() const override { return problems_; }
  // One read of the file: hashed and decoded from the same bytes (amass_motion.h).
  SourceMotion LoadSource(const SequenceRef& ref, std::string* sha256) const override;

 private:
  std::string root_;
  std::vector<SequenceRef> sequences_;
  std::vector<std::string> problems_;
};

}  // namespace ikeer::io
