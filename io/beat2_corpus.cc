#include "io/beat2_corpus.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "io/npz.h"

namespace ikeer::io {
namespace fs = std::filesystem;

namespace {

std::vector<std::string> SplitString(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur.push_back(c);
    }
  }
  out.push_back(cur);
  return out;
}

bool ParseNonNegativeInt(const std::string& s, int* out) {
  if (s.empty() || s.size() > 9) return false;
  int v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
    v = v * 10 + (c - '0');
  }
  *out = v;
  return true;
}

std::string Trim(std::string s) {
  while (!s.empty() && (s.back() == '\r' || s.back() == '\n' || s.back() == ' ')) s.pop_back();
  size_t i = 0;
  while (i < s.size() && s[i] == ' ') ++i;
  return s.substr(i);
}

}  // namespace

std::string Beat2Emotion(int kind, int start_index) {
  if (kind != 0) return "conversation";
  if (start_index >= 1 && start_index <= 64) return "neutral";
  if (start_index <= 72) return "happiness";
  if (start_index <= 80) return "anger";
  if (start_index <= 86) return "sadness";
  if (start_index <= 94) return "contempt";
  if (start_index <= 102) return "surprise";
  if (start_index <= 110) return "fear";
  if (start_index <= 118) return "disgust";
  return "unknown";
}

bool ParseBeat2Id(const std::string& id, SequenceRef* ref) {
  std::vector<std::string> parts = SplitString(id, '_');
  if (parts.size() < 5) return false;
  int speaker = 0, kind = 0, start = 0, end = 0;
  if (!ParseNonNegativeInt(parts[0], &speaker)) return false;
  const size_t n = parts.size();
  if (!ParseNonNegativeInt(parts[n - 3], &kind) || !ParseNonNegativeInt(parts[n - 2], &start) ||
      !ParseNonNegativeInt(parts[n - 1], &end)) {
    return false;
  }
  std::string name = parts[1];
  for (size_t i = 2; i + 3 < n; ++i) name += "_" + parts[i];
  ref->tags["speaker_id"] = std::to_string(speaker);
  ref->tags["speaker"] = name;
  ref->tags["kind"] = std::to_string(kind);
  ref->tags["index_start"] = std::to_string(start);
  ref->tags["index_end"] = std::to_string(end);
  ref->tags["emotion"] = Beat2Emotion(kind, start);
  return true;
}

Beat2Corpus Beat2Corpus::Open(const std::string& root_in) {
  Beat2Corpus corpus;
  fs::path root = fs::absolute(root_in).lexically_normal();
  corpus.root_ = root.string();
  Check(fs::is_directory(root), corpus.root_ + ": corpus folder not found");
  const fs::path motion_dir = root / "smplxflame_30";
  Check(fs::is_directory(motion_dir),
        corpus.root_ + ": not a BEAT2 folder (no smplxflame_30/ inside)");

  std::map<std::string, std::string> split_of;
  const fs::path split_file = root / "train_test_split.csv";
  if (fs::exists(split_file)) {
    std::ifstream in(split_file);
    Check(static_cast<bool>(in), split_file.string() + ": cannot read");
    std::string line;
    int line_no = 0;
    while (std::getline(in, line)) {
      ++line_no;
      line = Trim(line);
      if (line.empty()) continue;
      std::vector<std::string> cols = SplitString(line, ',');
      if (line_no == 1 && cols.size() >= 2 && Trim(cols[0]) == "id") continue;  // header
      Check(cols.size() >= 2, split_file.string() + ":" + std::to_string(line_no) +
                                  ": expected 'id,type', got '" + line + "'");
      split_of[Trim(cols[0])] = Trim(cols[1]);
    }
  }

  std::set<std::string> present;
  for (const auto& entry : fs::directory_iterator(motion_dir)) {
    if (!entry.is_regular_file() || entry.path().extension() != ".npz") continue;
    SequenceRef ref;
    ref.id = entry.path().stem().string();
    ParseBeat2Id(ref.id, &ref);  // ids outside the pattern have no tags
    auto it = split_of.find(ref.id);
    ref.split = it == split_of.end() ? "unknown" : it->second;
    ref.motion_path = entry.path().string();
    ref.audio_path = (root / "wave16k" / (ref.id + ".wav")).string();
    present.insert(ref.id);
    corpus.sequences_.push_back(std::move(ref));
  }
  std::sort(corpus.sequences_.begin(), corpus.sequences_.end(),
            [](const SequenceRef& a, const SequenceRef& b) { return a.id < b.id; });
  for (const auto& [id, split] : split_of) {
    if (!present.count(id)) corpus.missing_motion_.push_back(id);
  }
  return corpus;
}

std::vector<std::string> Beat2Corpus::ListingProblems() const {
  std::vector<std::string> out;
  for (const std::string& id : missing_motion_) {
    out.push_back(root_ + "/train_test_split.csv lists '" + id + "' but smplxflame_30/" + id +
                  ".npz does not exist");
  }
  return out;
}

SmplxMotion Beat2Corpus::LoadMotion(const std::string& path) {
  return LoadMotion(NpzArchive::Open(path));
}

SmplxMotion Beat2Corpus::LoadMotion(const NpzArchive& npz) {
  const std::string& path = npz.path();
  auto shape_error = [&](const std::string& key, const NpyArray& a, const std::string& want) {
    throw MotionShapeError(path + ": '" + key + "' has shape " + a.ShapeString() + ", expected " +
                           want);
  };
  const NpyArray poses = RequireMember(npz, "poses", NpyKind::kNumber, "shape (T, 165)");
  const NpyArray trans = RequireMember(npz, "trans", NpyKind::kNumber, "shape (T, 3)");
  if (poses.ndim() != 2 || poses.shape[1] != 165) shape_error("poses", poses, "(T, 165)");
  if (trans.ndim() != 2 || trans.shape[1] != 3) shape_error("trans", trans, "(T, 3)");
  if (poses.shape[0] != trans.shape[0]) {
    throw MotionShapeError(path + ": 'poses' has " + std::to_string(poses.shape[0]) +
                           " frames but 'trans' has " + std::to_string(trans.shape[0]));
  }
  SmplxMotion m;
  const int64_t T = poses.shape[0];
  std::vector<double> pv = poses.ToDoubles(path + ":poses");
  std::vector<double> tv = trans.ToDoubles(path + ":trans");
  // Both arrays are C-order (row-major); Eigen's default is column-major.
  m.poses =
      Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
          pv.data(), T, 165);
  m.trans =
      Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
          tv.data(), T, 3);
  if (npz.Has("betas")) {
    const NpyArray b = RequireMember(npz, "betas", NpyKind::kNumber, "shape (N,)");
    std::vector<double> bv = b.ToDoubles(path + ":betas");
    // Some exports store betas per frame (T, N): BEAT2's are (300,), constant per sequence.
    if (b.ndim() == 2 && b.shape[0] > 0)
      bv.resize(b.shape[1]);
    else if (b.ndim() != 1)
      shape_error("betas", b, "(N,)");
    m.betas = Eigen::Map<const Eigen::VectorXd>(bv.data(), bv.size());
  }
  if (npz.Has("mocap_frame_rate")) {
    m.fps = RequireMember(npz, "mocap_frame_rate", NpyKind::kNumber, "a scalar")
                .ScalarDouble(path + ":mocap_frame_rate");
    if (!(m.fps > 0 && m.fps < 10000)) {
      throw MotionShapeError(path + ": mocap_frame_rate " + std::to_string(m.fps) +
                             " is not a frame rate");
    }
  }
  if (npz.Has("model")) {
    m.model =
        RequireMember(npz, "model", NpyKind::kString, "a scalar").ScalarString(path + ":model");
  }
  if (npz.Has("gender")) {
    m.gender =
        RequireMember(npz, "gender", NpyKind::kString, "a scalar").ScalarString(path + ":gender");
  }
  return m;
}

Audio Beat2Corpus::LoadAudio(const std::string& wav_path) {
  Check(fs::exists(wav_path), wav_path + ": audio file not found");
  return ReadAudio(wav_path, kBeat2SampleRate);
}

}  // namespace ikeer::io
