#include "io/corpus.h"

#include <fnmatch.h>

#include <algorithm>
#include <filesystem>

#include "io/beat2_corpus.h"
#include "io/hash.h"

namespace ikeer::io {
namespace {

bool MatchesAny(const std::vector<std::string>& globs, const std::string& id) {
  for (const std::string& g : globs) {
    if (::fnmatch(g.c_str(), id.c_str(), 0) == 0) return true;
  }
  return false;
}

}  // namespace

int SequenceRef::TagInt(const std::string& name, int fallback) const {
  auto it = tags.find(name);
  if (it == tags.end() || it->second.empty() || it->second.size() > 9) return fallback;
  int v = 0;
  for (char c : it->second) {
    if (c < '0' || c > '9') return fallback;
    v = v * 10 + (c - '0');
  }
  return v;
}

SmplxMotion Corpus::LoadMotionAndHash(const SequenceRef& ref, std::string* sha256) const {
  *sha256 = Sha256FileHex(ref.motion_path);
  return LoadMotion(ref);
}

Audio Corpus::LoadAudio(const SequenceRef& ref) const {
  Check(!ref.audio_path.empty(), ref.id + ": the sequence has no audio file");
  Check(std::filesystem::exists(ref.audio_path), ref.audio_path + ": audio file not found");
  return ReadAudio(ref.audio_path, 16000);
}

std::vector<SequenceRef> Corpus::Select(const CorpusSelection& s) const {
  std::vector<SequenceRef> out;
  for (const SequenceRef& ref : sequences()) {
    if (!s.splits.empty() &&
        std::find(s.splits.begin(), s.splits.end(), ref.split) == s.splits.end()) {
      continue;
    }
    if (!s.speakers.empty()) {
      const std::string& name = ref.Tag("speaker");
      const std::string& id = ref.Tag("speaker_id");
      bool hit = false;
      for (const std::string& sp : s.speakers) {
        hit = hit || (!name.empty() && sp == name) || (!id.empty() && sp == id);
      }
      if (!hit) continue;
    }
    if (!s.ids.empty() && !MatchesAny(s.ids, ref.id)) continue;
    if (MatchesAny(s.exclude_ids, ref.id)) continue;
    out.push_back(ref);
    if (s.limit > 0 && static_cast<int64_t>(out.size()) >= s.limit) break;
  }
  return out;
}

void CorpusRegistry::Register(CorpusInfo info) {
  Check(!info.format.empty() && info.open != nullptr,
        "corpus registry: a format needs a name and an open function");
  Check(formats_.count(info.format) == 0,
        "corpus registry: format '" + info.format + "' is registered twice");
  const std::string key = info.format;
  formats_.emplace(key, std::move(info));
}

const CorpusInfo* CorpusRegistry::Find(const std::string& format) const {
  auto it = formats_.find(format);
  return it == formats_.end() ? nullptr : &it->second;
}

std::vector<std::string> CorpusRegistry::Formats() const {
  std::vector<std::string> out;
  for (const auto& [name, info] : formats_) out.push_back(name);
  return out;
}

std::unique_ptr<Corpus> CorpusRegistry::Open(const std::string& format,
                                             const std::string& root) const {
  const CorpusInfo* info = Find(format);
  if (info == nullptr) {
    std::string known;
    for (const std::string& f : Formats()) known += (known.empty() ? "" : ", ") + f;
    throw Error("unknown corpus format '" + format + "' (known: " + known + ")");
  }
  return info->open(root);
}

void RegisterBuiltinCorpora(CorpusRegistry* registry) {
  registry->Register({"beat2", "a BEAT2 language folder (smplxflame_30/, wave16k/, split csv)",
                      [](const std::string& root) -> std::unique_ptr<Corpus> {
                        return std::make_unique<Beat2Corpus>(Beat2Corpus::Open(root));
                      }});
}

const CorpusRegistry& BuiltinCorpora() {
  static const CorpusRegistry registry = [] {
    CorpusRegistry r;
    RegisterBuiltinCorpora(&r);
    return r;
  }();
  return registry;
}

}  // namespace ikeer::io
