#include "io/amass_corpus.h"

#include <filesystem>

#include "io/amass_motion.h"
#include "io/npz.h"

namespace ikeer::io {

AmassCorpus AmassCorpus::Open(const std::string& root) {
  AmassCorpus c;
  c.root_ = std::filesystem::absolute(root).lexically_normal().string();
  for (SequenceRef& ref : ListMotionFiles(root, ".npz", &c.problems_)) {
    // AMASS's per-subject shape files hold betas and gender but no motion.
    if (std::filesystem::path(ref.motion_path).filename() == "shape.npz") continue;
    c.sequences_.push_back(std::move(ref));
  }
  return c;
}

SourceMotion AmassCorpus::LoadSource(const SequenceRef& ref, std::string* sha256) const {
  const NpzArchive npz = NpzArchive::Open(ref.motion_path);
  *sha256 = npz.Sha256();
  return FromSmplx(LoadAmassMotion(npz));
}

}  // namespace ikeer::io
