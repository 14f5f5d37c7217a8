#include "io/corpus.h"

#include <fnmatch.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <map>

#include "io/amass_corpus.h"
#include "io/beat2_corpus.h"
#include "io/bvh_corpus.h"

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

SourceMotion Corpus::FromSmplx(SmplxMotion motion) {
  SourceMotion out;
  out.skeleton = SkeletonName(motion);
  out.smplx = std::move(motion);
  return out;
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

std::vector<SequenceRef> ListMotionFiles(const std::string& root_in, const std::string& ext,
                                         std::vector<std::string>* problems) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path root = fs::absolute(root_in, ec).lexically_normal();
  Check(!ec && fs::is_directory(root, ec), root_in + ": not a folder");
  auto lower = [](std::string s) {
    for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
  };
  const std::string want = lower(ext);
  std::map<std::string, SequenceRef> by_id;
  for (fs::recursive_directory_iterator
           it(root, fs::directory_options::follow_directory_symlink, ec),
       end;
       !ec && it != end; it.increment(ec)) {
    std::error_code file_ec;
    if (!it->is_regular_file(file_ec) || lower(it->path().extension().string()) != want) continue;
    const fs::path rel = it->path().lexically_relative(root);
    std::string id = rel.parent_path().empty() ? rel.stem().string()
                                               : (rel.parent_path() / rel.stem()).generic_string();
    std::string safe;
    for (char c : id) {
      if (c == '/') {
        safe += "__";
      } else {
        safe += c == '.' ? '_' : c;
      }
    }
    SequenceRef ref;
    ref.id = safe;
    ref.split = "unknown";
    ref.motion_path = it->path().string();
    const fs::path wav = fs::path(it->path()).replace_extension(".wav");
    std::error_code wav_ec;
    if (fs::is_regular_file(wav, wav_ec)) ref.audio_path = wav.string();
    auto first = rel.begin();
    if (rel.has_parent_path()) {
      ref.tags["dataset"] = first->string();
      ref.tags["speaker"] = rel.parent_path().filename().string();
    }
    auto [pos, inserted] = by_id.emplace(safe, ref);
    if (!inserted && problems != nullptr) {
      // Keep the first in path order so the choice does not depend on the listing order.
      if (ref.motion_path < pos->second.motion_path) std::swap(ref, pos->second);
      problems->push_back(ref.motion_path + ": its id '" + safe + "' is also " +
                          pos->second.motion_path + "'s; left out");
    }
  }
  Check(!ec, root.string() + ": cannot list the folder: " + ec.message());
  std::vector<SequenceRef> out;
  out.reserve(by_id.size());
  for (auto& [id, ref] : by_id) out.push_back(std::move(ref));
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

std::unique_ptr<Corpus> CorpusRegistry::Open(const std::string& format, const std::string& root,
                                             const CorpusOptions& options) const {
  const CorpusInfo* info = Find(format);
  if (info == nullptr) {
    std::string known;
    for (const std::string& f : Formats()) known += (known.empty() ? "" : ", ") + f;
    throw Error("unknown corpus format '" + format + "' (known: " + known + ")");
  }
  return info->open(root, options);
}

void RegisterBuiltinCorpora(CorpusRegistry* registry) {
  registry->Register({"beat2", "a BEAT2 language folder (smplxflame_30/, wave16k/, split csv)",
                      [](const std::string& root, const CorpusOptions&) -> std::unique_ptr<Corpus> {
                        return std::make_unique<Beat2Corpus>(Beat2Corpus::Open(root));
                      }});
  registry->Register({"amass", "a folder tree of AMASS .npz (SMPL-X or SMPL+H), WAV beside",
                      [](const std::string& root, const CorpusOptions&) -> std::unique_ptr<Corpus> {
                        return std::make_unique<AmassCorpus>(AmassCorpus::Open(root));
                      }});
  registry->Register(
      {"bvh", "a folder tree of .bvh motion capture, WAV beside",
       [](const std::string& root, const CorpusOptions& o) -> std::unique_ptr<Corpus> {
         return std::make_unique<BvhCorpus>(BvhCorpus::Open(root, o));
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
