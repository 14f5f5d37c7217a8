#include "tools/ikeer/demo_corpus.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <utility>

#include "io/error.h"
#include "io/npy.h"
#include "io/npz.h"
#include "tools/ikeer/demo_defects.h"
#include "tools/ikeer/demo_gestures.h"
#include "tools/ikeer/demo_speech.h"

namespace ikeer::demo {
namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// DemoRandom

namespace {
uint64_t SplitMix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}
}  // namespace

uint64_t DemoRandom::ChildSeed() { return SplitMix64(engine_()); }

double DemoRandom::Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

double DemoRandom::Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }

int DemoRandom::UniformInt(int lo, int hi) {
  if (hi <= lo) return lo;
  const int v = lo + static_cast<int>(std::floor(Uniform() * (static_cast<double>(hi) - lo + 1)));
  return std::min(v, hi);
}

// ---------------------------------------------------------------------------------------------
// The corpus

namespace {

struct Speaker {
  int id;
  const char* name;
  Voice voice;
};

// Real BEAT2 English speaker ids and names; the voices are invented.
const Speaker kSpeakers[] = {
    {1, "wayne", {112.0, 1.00, 3.8}},   {2, "scott", {120.0, 1.00, 4.2}},
    {3, "solomon", {104.0, 0.97, 3.5}}, {4, "lawrence", {128.0, 1.02, 4.4}},
    {5, "stewart", {115.0, 0.98, 3.9}}, {6, "carla", {205.0, 1.17, 4.3}},
    {7, "sophie", {215.0, 1.18, 4.6}},  {9, "miranda", {190.0, 1.15, 3.7}},
};
constexpr int kNumSpeakers = sizeof(kSpeakers) / sizeof(kSpeakers[0]);
static_assert(kNumSpeakers * 118 == kMaxDemoSequences);

// BEAT2 English speech index ranges per emotion (beat2.md).
struct IndexRange {
  int first, last;
};
constexpr IndexRange kEmotionRanges[] = {{1, 64},  {65, 72},  {73, 80},   {81, 86},
                                         {87, 94}, {95, 102}, {103, 110}, {111, 118}};

struct PlannedSequence {
  int speaker = 0;  // index into kSpeakers
  int index = 0;    // speech index (start == end)
  std::string id;
  std::string split = "train";
  bool defective = false;
  DefectKind defect = DefectKind::kFloating;
  int variant = 0;
  uint64_t seed = 0;
};

std::string Beat2Id(const Speaker& s, int index) {
  return std::to_string(s.id) + "_" + s.name + "_0_" + std::to_string(index) + "_" +
         std::to_string(index);
}

template <typename T>
void Shuffle(std::vector<T>* v, DemoRandom& rng) {
  for (int i = static_cast<int>(v->size()) - 1; i > 0; --i) {
    std::swap((*v)[i], (*v)[rng.UniformInt(0, i)]);
  }
}

std::vector<PlannedSequence> Plan(const DemoCorpusOptions& o, DemoRandom& rng) {
  std::vector<PlannedSequence> plan;
  std::set<std::pair<int, int>> used;
  const int speaker_offset = rng.UniformInt(0, kNumSpeakers - 1);
  for (int k = 0; k < o.sequences; ++k) {
    PlannedSequence p;
    p.speaker = (speaker_offset + k) % kNumSpeakers;
    // Half neutral (as in BEAT2, where 64 of 118 indices are), half one of the 7 emotions.
    const int bucket = rng.Bernoulli(0.5) ? 0 : rng.UniformInt(1, 7);
    const IndexRange& range = kEmotionRanges[bucket];
    p.index = rng.UniformInt(range.first, range.last);
    // Keep (speaker, index) unique: walk forward through all 118 indices if taken.
    for (int step = 0; used.count({p.speaker, p.index}) != 0 && step < 118; ++step) {
      p.index = p.index % 118 + 1;
    }
    Check(used.insert({p.speaker, p.index}).second, "make-demo-corpus: ran out of unique ids");
    p.id = Beat2Id(kSpeakers[p.speaker], p.index);
    plan.push_back(p);
  }
  std::sort(plan.begin(), plan.end(),
            [](const PlannedSequence& a, const PlannedSequence& b) { return a.id < b.id; });
  const int n = o.sequences;

  // Splits: about 70 % train, 15 % val, 15 % test (at least one of each from 4 sequences on).
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = i;
  Shuffle(&order, rng);
  const int n_held = n >= 4 ? std::max(1, static_cast<int>(std::lround(0.15 * n))) : 0;
  for (int i = 0; i < n_held && i < n; ++i) plan[order[i]].split = "val";
  for (int i = n_held; i < 2 * n_held && i < n; ++i) plan[order[i]].split = "test";

  // Defects: which sequences at random; kinds cycle in id order so they spread evenly.
  const int n_defective = std::clamp(static_cast<int>(std::lround(o.defect_fraction * n)), 0, n);
  Shuffle(&order, rng);
  std::vector<bool> defective(n, false);
  for (int i = 0; i < n_defective; ++i) defective[order[i]] = true;
  const std::vector<DefectKind> kinds = AllDefectKinds();
  int next_kind = 0, twisted = 0;
  for (int i = 0; i < n; ++i) {
    if (!defective[i]) continue;
    plan[i].defective = true;
    plan[i].defect = kinds[next_kind++ % kinds.size()];
    if (plan[i].defect == DefectKind::kTwistedLimb) plan[i].variant = twisted++;
  }
  for (PlannedSequence& p : plan) p.seed = rng.ChildSeed();
  return plan;
}

// The BEAT2 member list, in the order np.savez(betas=, poses=, expressions=, trans=, model=,
// gender=, mocap_frame_rate=) writes it.
std::string SerializeMotion(const io::SmplxMotion& m, const Eigen::MatrixXd& expressions) {
  const int T = m.frames();
  auto RowMajor = [](const Eigen::MatrixXd& a) {
    std::vector<double> v(static_cast<size_t>(a.size()));
    for (int r = 0; r < a.rows(); ++r) {
      for (int c = 0; c < a.cols(); ++c) v[static_cast<size_t>(r) * a.cols() + c] = a(r, c);
    }
    return v;
  };
  std::vector<double> poses_d = RowMajor(m.poses);
  std::vector<float> poses(poses_d.begin(), poses_d.end());
  std::vector<float> betas(m.betas.data(), m.betas.data() + m.betas.size());
  std::vector<std::pair<std::string, io::NpyArray>> members;
  members.emplace_back("betas", io::NpyArray::FromFloats({300}, betas));
  members.emplace_back("poses", io::NpyArray::FromFloats({T, 165}, poses));
  members.emplace_back("expressions", io::NpyArray::FromDoubles({T, 100}, RowMajor(expressions)));
  members.emplace_back("trans", io::NpyArray::FromDoubles({T, 3}, RowMajor(m.trans)));
  members.emplace_back("model", io::NpyArray::FromString("smplx2020"));
  members.emplace_back("gender", io::NpyArray::FromString("neutral"));
  members.emplace_back("mocap_frame_rate", io::NpyArray::ScalarInt32(30));
  return io::SerializeNpz(members, io::NpzCompression::kStored);
}

const char* const kOwnOutputs[] = {"smplxflame_30", "wave16k", "train_test_split.csv",
                                   "defects.json"};

void PrepareOutDir(const DemoCorpusOptions& o, const fs::path& root) {
  std::error_code ec;
  if (fs::exists(root, ec)) {
    Check(fs::is_directory(root, ec), root.string() + ": exists and is not a folder");
    const bool empty = fs::directory_iterator(root) == fs::directory_iterator();
    if (!empty) {
      Check(o.force, root.string() +
                         ": folder is not empty; pass --force to replace an earlier demo corpus");
      for (const char* name : kOwnOutputs) {
        fs::remove_all(root / name, ec);
        Check(!ec, (root / name).string() + ": cannot remove: " + ec.message());
      }
    }
  }
  for (const char* sub : {"smplxflame_30", "wave16k"}) {
    fs::create_directories(root / sub, ec);
    Check(!ec, (root / sub).string() + ": cannot create: " + ec.message());
  }
}

std::string Fixed(double v, int digits) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << v;
  return s.str();
}

}  // namespace

void ValidateDemoCorpusOptions(const DemoCorpusOptions& o) {
  Check(!o.out_dir.empty(), "make-demo-corpus: --out is required");
  Check(o.sequences >= 1 && o.sequences <= kMaxDemoSequences,
        "make-demo-corpus: --sequences must be in [1, " + std::to_string(kMaxDemoSequences) +
            "], got " + std::to_string(o.sequences));
  Check(std::isfinite(o.seconds) && o.seconds >= 6.0 && o.seconds <= 600.0,
        "make-demo-corpus: --seconds must be in [6, 600], got " + Fixed(o.seconds, 3));
  Check(
      std::isfinite(o.defect_fraction) && o.defect_fraction >= 0.0 && o.defect_fraction <= 1.0,
      "make-demo-corpus: --defect-fraction must be in [0, 1], got " + Fixed(o.defect_fraction, 3));
}

DemoCorpusSummary MakeDemoCorpus(const DemoCorpusOptions& o) {
  ValidateDemoCorpusOptions(o);
  const fs::path root = fs::absolute(o.out_dir).lexically_normal();
  PrepareOutDir(o, root);

  DemoRandom master(o.seed);
  const std::vector<PlannedSequence> plan = Plan(o, master);
  const int frames = static_cast<int>(std::lround(o.seconds * kDemoFps));

  DemoCorpusSummary summary;
  summary.out_dir = root.string();
  summary.sequences = o.sequences;
  std::map<std::string, int> counts{{"clean", 0}};
  for (DefectKind k : AllDefectKinds()) counts[DefectName(k)] = 0;
  nlohmann::ordered_json entries = nlohmann::ordered_json::array();
  std::ostringstream split_csv;
  split_csv << "id,type\n";
  double ncc_sum = 0.0;
  double ncc_min = 1.0;

  for (const PlannedSequence& p : plan) {
    const Speaker& speaker = kSpeakers[p.speaker];
    DemoRandom rng(p.seed);
    const uint64_t speech_seed = rng.ChildSeed();
    const uint64_t motion_seed = rng.ChildSeed();
    DemoRandom defect_rng(rng.ChildSeed());
    const GestureStyle style = RandomGestureStyle(rng);
    const double audio_extra_s = rng.Uniform(0.2, 0.6);

    const SpeechTrack speech =
        SynthesizeSpeech(speaker.voice, frames / kDemoFps + audio_extra_s, speech_seed);
    DemoMotion demo = GenerateTalkingMotion(speech, frames, style, motion_seed);

    DefectRecord defect;
    if (p.defective && !IsFileLevelDefect(p.defect)) {
      defect = ApplyMotionDefect(p.defect, p.variant, &demo.motion, defect_rng);
    }
    SequenceFiles files;
    files.npz_bytes = SerializeMotion(demo.motion, demo.expressions);
    files.audio = speech.audio;
    if (p.defective && IsFileLevelDefect(p.defect)) {
      defect = ApplyFileDefect(p.defect, frames, kDemoFps, &files, defect_rng);
    }

    const fs::path npz_path = root / "smplxflame_30" / (p.id + ".npz");
    io::WriteFileAtomically(npz_path.string(), files.npz_bytes);
    ++summary.npz_files;
    if (files.write_audio) {
      io::WriteWavFloat((root / "wave16k" / (p.id + ".wav")).string(), files.audio);
      ++summary.wav_files;
    }
    split_csv << p.id << "," << p.split << "\n";
    ++summary.sequences_by_split[p.split];
    summary.motion_seconds += frames / kDemoFps;

    nlohmann::ordered_json e;
    e["id"] = p.id;
    e["split"] = p.split;
    e["speaker"] = std::to_string(speaker.id) + "_" + speaker.name;
    e["frames"] = frames;
    e["motion_seconds"] = frames / kDemoFps;
    e["audio_seconds"] = files.write_audio ? files.audio.duration_s() : 0.0;
    e["ncc_wrist_speed_vs_audio_energy"] = demo.ncc_wrist_speed_vs_audio;
    if (!p.defective) {
      e["defect"] = "clean";
      ++summary.clean;
      ++counts["clean"];
      ncc_sum += demo.ncc_wrist_speed_vs_audio;
      ncc_min = std::min(ncc_min, demo.ncc_wrist_speed_vs_audio);
    } else {
      const std::string kind = DefectName(defect.kind);
      e["defect"] = kind;
      if (!defect.limb.empty()) e["limb"] = defect.limb;
      e["frame_start"] = defect.frame_start;
      e["frame_end"] = defect.frame_end;
      e["time_start_s"] = defect.frame_start / kDemoFps;
      e["time_end_s"] = defect.frame_end / kDemoFps;
      e["ramp_s"] = defect.ramp_s;
      e["magnitude"] = defect.magnitude;
      e["magnitude_unit"] = defect.magnitude_unit;
      e["detail"] = defect.detail;
      ++summary.defective;
      ++summary.defects_by_kind[kind];
      ++counts[kind];
    }
    entries.push_back(std::move(e));
  }
  summary.mean_clean_ncc = summary.clean > 0 ? ncc_sum / summary.clean : 0.0;
  summary.min_clean_ncc = summary.clean > 0 ? ncc_min : 0.0;

  nlohmann::ordered_json truth;
  truth["generator"] = "ikeer make-demo-corpus";
  truth["seed"] = o.seed;
  truth["sequences_requested"] = o.sequences;
  truth["seconds"] = o.seconds;
  truth["defect_fraction"] = o.defect_fraction;
  truth["fps"] = static_cast<int>(kDemoFps);
  truth["sample_rate"] = kDemoSampleRate;
  truth["floor_height_m"] = kDemoFloorHeight;
  truth["floor_axis"] =
      "SMPL-X Y (up) = robot Z; the lowest foot joint (ankles 7/8, feet 10/11, neutral "
      "skeleton) is at floor_height_m on clean frames";
  nlohmann::ordered_json vocabulary = nlohmann::ordered_json::array();
  for (DefectKind k : AllDefectKinds()) vocabulary.push_back(DefectName(k));
  truth["defect_kinds"] = vocabulary;
  nlohmann::ordered_json count_json;
  count_json["clean"] = counts["clean"];
  for (DefectKind k : AllDefectKinds()) count_json[DefectName(k)] = counts[DefectName(k)];
  truth["counts"] = count_json;
  truth["sequences"] = std::move(entries);

  io::WriteFileAtomically((root / "train_test_split.csv").string(), split_csv.str());
  io::WriteFileAtomically((root / "defects.json").string(), truth.dump(2) + "\n");
  return summary;
}

std::string FormatDemoCorpusSummary(const DemoCorpusSummary& s) {
  std::ostringstream out;
  out << "demo corpus: " << s.sequences << " sequences, " << Fixed(s.motion_seconds, 1)
      << " s of motion, in " << s.out_dir << "\n";
  out << "  smplxflame_30/        " << s.npz_files << " .npz (SMPL-X poses, 30 fps)\n";
  out << "  wave16k/              " << s.wav_files << " .wav (16 kHz mono float)\n";
  out << "  train_test_split.csv ";
  for (const auto& [split, n] : s.sequences_by_split) out << " " << split << " " << n;
  out << "\n";
  out << "  defects.json          " << s.clean << " clean, " << s.defective << " defective";
  if (!s.defects_by_kind.empty()) {
    out << " (";
    bool first = true;
    for (const auto& [kind, n] : s.defects_by_kind) {
      out << (first ? "" : ", ") << kind << " " << n;
      first = false;
    }
    out << ")";
  }
  out << "\n";
  if (s.clean > 0) {
    out << "  clean motion follows the speech: NCC(wrist speed, audio energy) mean "
        << Fixed(s.mean_clean_ncc, 2) << ", min " << Fixed(s.min_clean_ncc, 2) << "\n";
  }
  return out.str();
}

}  // namespace ikeer::demo
