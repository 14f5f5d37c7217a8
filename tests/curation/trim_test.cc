// The job's `trim` policy end to end: a test-plug-in stage (`drop_frames`) drops sequences and
// names the frames at fault; under `policy: trim` the engine cuts them out and keeps the clean
// pieces long enough as samples `<id>_partNN`. The oracle for the pieces' contents is an
// untrimmed run of the same corpus: every stage after the cut works frame by frame (load's
// log-mel and audio, human_fk, synthetic_retarget), so a piece's arrays must be exactly the
// matching rows of the untrimmed sample, and its audio the matching span of samples.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "common/run_fixture.h"
#include "common/test_util.h"
#include "io/audio.h"
#include "io/error.h"
#include "io/npy.h"

namespace ikeer::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using ::testing::HasSubstr;

// Six 12 s sequences at 30 fps: 360 frames each (checked below). Motion-level defects of the
// demo corpus do not matter here (no plausibility filter), so every sequence loads.
constexpr int kSequences = 6;
constexpr double kSeconds = 12;
constexpr int kSeed = 23;
constexpr int kFrames = 360;
constexpr double kFps = 30;
constexpr int kRate = 16000;

fs::path Corpus() { return DemoCorpus(kSequences, kSeconds, kSeed); }

// Sequence ids by their speaker prefix ("5_" -> "5_stewart_0_34_34"), from the corpus truth.
std::string IdOf(const std::string& prefix) {
  const json defects = json::parse(ReadTextFile(Corpus() / "defects.json"));
  for (const json& s : defects["sequences"]) {
    const std::string id = s["id"];
    if (id.rfind(prefix, 0) == 0) return id;
  }
  ADD_FAILURE() << "no sequence " << prefix << "* in the demo corpus";
  return "";
}

// load -> cut_short -> cut_a -> cut_b -> human_fk -> synthetic_retarget, all drop_frames:
//   cut_short  only 6_*: frames [50, 320)
//   cut_a      every sequence: frames [100, 130) and [300, 310)
//   cut_b      only 5_*: frames [0, 200)
std::string CutStages() {
  return "  - stage: load\n"
         "  - stage: drop_frames\n"
         "    id: cut_short\n"
         "    params: {ranges: \"50:320\", pattern: \"6_*\"}\n"
         "  - stage: drop_frames\n"
         "    id: cut_a\n"
         "    params: {ranges: \"100:130,300:310\"}\n"
         "  - stage: drop_frames\n"
         "    id: cut_b\n"
         "    params: {ranges: \"0:200\", pattern: \"5_*\"}\n"
         "  - stage: human_fk\n"
         "  - stage: synthetic_retarget\n";
}

// margin 0.5 s = 15 frames, shortest piece 2 s = 60 frames.
const char* kTrim = "trim:\n  policy: trim\n  min_piece_s: 2.0\n  margin_s: 0.5\n";

// Expected pieces, derived by hand from the ranges above:
//   cut_a: [100,130) and [300,310) widened by 15 -> [85,145), [285,325); the clean parts
//     [0,85) (85 frames), [145,285) (140), [325,360) (35 < 60, cut) -> pieces [0,85), [145,285).
//   5_*, cut_b on those pieces: [0,85) is all inside [0,200) -> nothing left, piece dropped;
//     [145,285) meets it at [145,200) -> widened to [145,215) -> [215,285) (70 frames) kept.
//   6_*, cut_short on the whole: [50,320) widened -> [35,335); [0,35) and [335,360) are too
//     short -> dropped, as under the drop policy.
struct Piece {
  std::string suffix;
  int begin, end;
};
const std::vector<Piece> kPiecesA = {{"_part00", 0, 85}, {"_part01", 145, 285}};
const Piece kPieceB = {"_part01", 215, 285};

std::string RunArgs(const fs::path& job, const fs::path& out, const std::string& extra = "") {
  return "run " + job.string() + " --out " + out.string() + " " + extra;
}

void ExpectRunOk(const CommandResult& r) {
  EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 3) << r.output;
}

// A run of the untrimmed pipeline (no cutting stages): the oracle, made once per process.
const SampleSet& UntrimmedSamples() {
  static const SampleSet samples = [] {
    static ScratchDir dir("trim-ref");
    const fs::path job = WriteTestJob(dir.path(), Corpus(),
                                      "  - stage: load\n  - stage: human_fk\n"
                                      "  - stage: synthetic_retarget\n");
    ExpectRunOk(RunIkeer(RunArgs(job, dir / "out", "--threads 2")));
    return ReadAllSamples(dir / "out");
  }();
  return samples;
}

// The trim run of CutStages(), made once per process (several tests read it).
const fs::path& TrimmedRun() {
  static const fs::path out = [] {
    static ScratchDir dir("trim-run");
    const fs::path job = WriteTestJob(dir.path(), Corpus(), CutStages(), kTrim);
    ExpectRunOk(RunIkeer(RunArgs(job, dir / "out", "--threads 2")));
    return dir / "out";
  }();
  return out;
}

io::NpyArray Npy(const std::map<std::string, std::string>& members, const std::string& name) {
  auto it = members.find(name);
  if (it == members.end()) throw Error("no member " + name);
  return io::ParseNpy(it->second, name);
}

// Rows [begin, end) of a (T, ...) array's bytes.
std::vector<uint8_t> Rows(const io::NpyArray& a, int begin, int end) {
  const size_t row = a.bytes.size() / static_cast<size_t>(a.shape[0]);
  return {a.bytes.begin() + static_cast<std::ptrdiff_t>(row * begin),
          a.bytes.begin() + static_cast<std::ptrdiff_t>(row * end)};
}

// Checks one piece sample against the untrimmed sample of its sequence.
void ExpectSliceOf(const SampleSet& trimmed, const std::string& id, const Piece& p) {
  SCOPED_TRACE(id + p.suffix);
  const auto t = trimmed.find(id + p.suffix);
  ASSERT_NE(t, trimmed.end()) << "missing sample";
  const auto u = UntrimmedSamples().find(id);
  ASSERT_NE(u, UntrimmedSamples().end());
  for (const char* name :
       {"motion.npy", "dof.npy", "root_pos.npy", "root_quat.npy", "contacts.npy", "mel.npy"}) {
    const io::NpyArray piece = Npy(t->second, name);
    const io::NpyArray whole = Npy(u->second, name);
    ASSERT_EQ(whole.shape[0], kFrames) << name;
    ASSERT_EQ(piece.shape[0], p.end - p.begin) << name;
    EXPECT_EQ(piece.shape, (std::vector<int64_t>{p.end - p.begin, whole.shape[1]})) << name;
    EXPECT_TRUE(piece.bytes == Rows(whole, p.begin, p.end)) << name << " is not the slice";
  }
  // Audio: source frame f starts at sample round(f * 16000 / 30).
  const io::Audio piece = io::DecodeAudio(t->second.at("audio.wav"), "piece");
  const io::Audio whole = io::DecodeAudio(u->second.at("audio.wav"), "whole");
  const auto a0 = static_cast<size_t>(std::llround(p.begin * kRate / kFps));
  const auto a1 = static_cast<size_t>(std::llround(p.end * kRate / kFps));
  ASSERT_EQ(piece.samples.size(), a1 - a0);
  EXPECT_TRUE(std::equal(piece.samples.begin(), piece.samples.end(), whole.samples.begin() + a0));

  const json meta = json::parse(t->second.at("json"));
  EXPECT_EQ(meta["key"], id + p.suffix);
  EXPECT_EQ(meta["id"], id);
  EXPECT_EQ(meta["frames"], p.end - p.begin);
  EXPECT_EQ(meta["frame_offset"], p.begin);
  EXPECT_DOUBLE_EQ(meta["time_offset_s"].get<double>(), p.begin / kFps);
  EXPECT_DOUBLE_EQ(meta["duration_s"].get<double>(), (p.end - p.begin) / kFps);
  EXPECT_EQ(meta["trim"]["source_frames"], kFrames);
  EXPECT_EQ(meta["trim"]["piece"], std::stoi(p.suffix.substr(5)));
}

// "%.1f", as the report prints seconds.
std::string FormatSeconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.1f", s);
  return buf;
}

TEST(Trim, DemoCorpusIsWhatTheExpectationsAssume) {
  const json defects = json::parse(ReadTextFile(Corpus() / "defects.json"));
  ASSERT_EQ(defects["sequences"].size(), static_cast<size_t>(kSequences));
  EXPECT_EQ(defects["fps"], 30);
  EXPECT_EQ(defects["sample_rate"], kRate);
  for (const json& s : defects["sequences"]) EXPECT_EQ(s["frames"], kFrames) << s.dump();
  EXPECT_EQ(UntrimmedSamples().size(), static_cast<size_t>(kSequences));
}

TEST(Trim, DropPolicyIsTheDefaultAndChangesNothing) {
  ScratchDir dir("trim-drop");
  const fs::path job_default = WriteTestJob(dir.path(), Corpus(), CutStages());
  ExpectRunOk(RunIkeer(RunArgs(job_default, dir / "default")));
  ScratchDir dir2("trim-drop2");
  const fs::path job_drop = WriteTestJob(dir2.path(), Corpus(), CutStages(),
                                         "trim: {policy: drop, min_piece_s: 1, margin_s: 0}\n");
  ExpectRunOk(RunIkeer(RunArgs(job_drop, dir / "drop")));
  // Same config hash (trim is not part of it under the drop policy), same bytes.
  const json run1 = json::parse(ReadTextFile(dir / "default" / "run.json"));
  const json run2 = json::parse(ReadTextFile(dir / "drop" / "run.json"));
  EXPECT_EQ(run1["config_hash"], run2["config_hash"]);
  EXPECT_FALSE(run1["config"].contains("trim"));
  for (const char* f : {"manifest.jsonl", "rejected.jsonl"}) {
    EXPECT_EQ(ReadTextFile(dir / "default" / f), ReadTextFile(dir / "drop" / f)) << f;
  }
  // Every sequence meets cut_a (or cut_short): all dropped, whole, with the stage's reason.
  EXPECT_THAT(ReadAllSamples(dir / "drop"), ::testing::IsEmpty());
  const auto rejected = ReadLines(dir / "drop" / "rejected.jsonl");
  ASSERT_EQ(rejected.size(), static_cast<size_t>(kSequences));
  for (const std::string& line : rejected) {
    const json row = json::parse(line);
    EXPECT_EQ(row["reason"], "marked_frames");
    EXPECT_EQ(row["stage"], row["id"] == IdOf("6_") ? "cut_short" : "cut_a");
    EXPECT_FALSE(row.contains("trim"));
  }
  const json stats = json::parse(ReadTextFile(dir / "drop" / "stats.json"));
  EXPECT_FALSE(stats.contains("trim"));
  for (const json& s : stats["stages"]) EXPECT_FALSE(s.contains("trimmed")) << s.dump();
}

TEST(Trim, KeepsTheCleanPiecesAsSlicesOfTheSource) {
  const fs::path out = TrimmedRun();
  const SampleSet samples = ReadAllSamples(out);
  std::set<std::string> keys;
  for (const auto& [key, members] : samples) keys.insert(key);
  std::set<std::string> expected;
  for (const char* prefix : {"1_", "2_", "3_", "4_"}) {
    for (const Piece& p : kPiecesA) expected.insert(IdOf(prefix) + p.suffix);
  }
  expected.insert(IdOf("5_") + kPieceB.suffix);
  EXPECT_EQ(keys, expected);
  for (const char* prefix : {"1_", "2_", "3_", "4_"}) {
    for (const Piece& p : kPiecesA) ExpectSliceOf(samples, IdOf(prefix), p);
  }
  ExpectSliceOf(samples, IdOf("5_"), kPieceB);  // cut again by a later stage (depth 1)
}

TEST(Trim, ListingsHaveOneManifestRowPerPieceAndStatsCountTheCuts) {
  const fs::path out = TrimmedRun();
  // Manifest: one row per kept piece, in id then time order, each naming its shard.
  std::vector<std::string> keys;
  for (const std::string& line : ReadLines(out / "manifest.jsonl")) {
    const json row = json::parse(line);
    keys.push_back(row["key"]);
    ASSERT_EQ(row["samples"].size(), 1u) << line;
    EXPECT_EQ(row["samples"][0]["key"], row["key"]);
    EXPECT_TRUE(fs::exists(out / "shards" / row["samples"][0]["shard"].get<std::string>()));
    EXPECT_EQ(row["frame_offset"], row["samples"][0]["frame_offset"]);
  }
  std::vector<std::string> expected;
  for (const char* prefix : {"1_", "2_", "3_", "4_"}) {
    for (const Piece& p : kPiecesA) expected.push_back(IdOf(prefix) + p.suffix);
  }
  expected.push_back(IdOf("5_") + kPieceB.suffix);
  EXPECT_EQ(keys, expected);

  // Rejected: only the sequence with no piece left, with the reason of the drop policy.
  const auto rejected = ReadLines(out / "rejected.jsonl");
  ASSERT_EQ(rejected.size(), 1u);
  const json row = json::parse(rejected[0]);
  EXPECT_EQ(row["id"], IdOf("6_"));
  EXPECT_EQ(row["stage"], "cut_short");
  EXPECT_EQ(row["reason"], "marked_frames");
  EXPECT_EQ(row["decision"], "drop");

  // Frames cut: 360 - 85 - 140 = 135 by cut_a on each of five sequences, and 140 - 70 = 70 by
  // cut_b on 5_'s second piece. Kept: 4 * (85 + 140) + 70 = 970.
  const json stats = json::parse(ReadTextFile(out / "stats.json"));
  const json& trim = stats["trim"];
  EXPECT_EQ(trim["sequences"], 5);
  EXPECT_EQ(trim["sequences_kept"], 5);
  EXPECT_EQ(trim["sequences_rejected"], 0);
  EXPECT_EQ(trim["pieces"]["kept"], 9);
  EXPECT_EQ(trim["pieces"]["dropped"], 1);
  EXPECT_EQ(trim["frames_cut"], 5 * 135 + 70);
  EXPECT_NEAR(trim["seconds_cut"].get<double>(), (5 * 135 + 70) / kFps, 1e-9);
  EXPECT_EQ(trim["cut_reasons"]["cut_a/marked_frames"]["cuts"], 5);
  EXPECT_EQ(trim["cut_reasons"]["cut_a/marked_frames"]["frames_cut"], 5 * 135);
  EXPECT_EQ(trim["cut_reasons"]["cut_b/marked_frames"]["frames_cut"], 70);
  EXPECT_EQ(trim["piece_rejections"]["cut_b/marked_frames"], 1);
  EXPECT_EQ(stats["sequences"]["kept"], 5);
  EXPECT_EQ(stats["sequences"]["dropped"], 1);
  EXPECT_EQ(stats["samples"], 9);
  EXPECT_EQ(stats["frames"]["in"], kSequences * kFrames);
  EXPECT_EQ(stats["frames"]["kept"], 970);
  EXPECT_EQ(stats["drop_reasons"], json({{"cut_short/marked_frames", 1}}));
  // Per stage, every piece is a unit of its own: cut_a sees 5 sequences (6_ stopped earlier)
  // and then their 10 pieces again; cut_b sees those 10 pieces and 5_'s re-cut piece.
  std::map<std::string, json> by_stage;
  for (const json& s : stats["stages"]) by_stage[s["stage"]] = s;
  EXPECT_EQ(by_stage["cut_a"]["in"], 15);
  EXPECT_EQ(by_stage["cut_a"]["kept"], 10);
  EXPECT_EQ(by_stage["cut_a"]["trimmed"], json({{"marked_frames", 5}}));
  EXPECT_EQ(by_stage["cut_b"]["in"], 11);
  EXPECT_EQ(by_stage["cut_b"]["kept"], 9);
  EXPECT_EQ(by_stage["cut_b"]["dropped"], json({{"marked_frames", 1}}));
  EXPECT_EQ(by_stage["cut_b"]["trimmed"], json({{"marked_frames", 1}}));
  EXPECT_EQ(by_stage["synthetic_retarget"]["in"], 9);

  // The run report shows the cuts in the funnel: a column, cut_a's count and the summary.
  const std::string html = ReadTextFile(out / "report.html");
  EXPECT_NE(html.find("<th>cut into pieces</th>"), std::string::npos);
  EXPECT_NE(html.find("cut_a: cut into pieces (marked_frames) 5"), std::string::npos);
  EXPECT_NE(html.find("5 sequence(s) cut, " + FormatSeconds((5 * 135 + 70) / kFps) +
                      " s removed; pieces kept 9, dropped 1, failed 0."),
            std::string::npos);
}

TEST(Trim, ReportSaysWhatWasCutAndWhatBecameOfEachPiece) {
  const fs::path out = TrimmedRun();
  const json r = json::parse(ReadTextFile(out / "reports" / (IdOf("5_") + ".json")));
  EXPECT_EQ(r["decision"], "keep");
  EXPECT_EQ(r["frames"], kFrames);
  ASSERT_EQ(r["stages"].size(), 3u);  // load, cut_short, then cut_a's cut
  EXPECT_EQ(r["stages"][2]["stage"], "cut_a");
  EXPECT_EQ(r["stages"][2]["decision"], "trim");
  EXPECT_EQ(r["stages"][2]["reason"], "marked_frames");

  const json& cuts = r["trim"]["cuts"];
  ASSERT_EQ(cuts.size(), 3u);  // cut_a on the whole, cut_b on each of its two pieces
  EXPECT_EQ(cuts[0]["stage"], "cut_a");
  EXPECT_EQ(cuts[0]["depth"], 0);
  EXPECT_EQ(cuts[0]["span_frames"], json({0, kFrames}));
  EXPECT_EQ(cuts[0]["bad_frames"], json({{100, 130}, {300, 310}}));
  EXPECT_DOUBLE_EQ(cuts[0]["bad_s"][1][0].get<double>(), 10.0);
  EXPECT_EQ(cuts[0]["pieces_frames"], json({{0, 85}, {145, 285}}));
  EXPECT_EQ(cuts[0]["removed_frames"], json({{85, 145}, {285, 360}}));
  EXPECT_EQ(cuts[1]["stage"], "cut_b");
  EXPECT_EQ(cuts[1]["depth"], 1);
  EXPECT_EQ(cuts[1]["span_frames"], json({0, 85}));
  EXPECT_EQ(cuts[1]["pieces_frames"], json::array());
  EXPECT_EQ(cuts[1]["removed_frames"], json::array());  // the piece was dropped, not cut
  EXPECT_EQ(cuts[1]["frames_cut"], 0);
  EXPECT_THAT(cuts[1]["note"].get<std::string>(), HasSubstr("no clean piece of at least 60"));
  EXPECT_EQ(cuts[2]["span_frames"], json({145, 285}));
  EXPECT_EQ(cuts[2]["bad_frames"], json({{145, 200}}));
  EXPECT_EQ(cuts[2]["pieces_frames"], json({{215, 285}}));

  const json& pieces = r["pieces"];
  ASSERT_EQ(pieces.size(), 2u);
  EXPECT_EQ(pieces[0]["key"], IdOf("5_") + "_part00");
  EXPECT_EQ(pieces[0]["frame_offset"], 0);
  EXPECT_EQ(pieces[0]["frames"], 85);
  EXPECT_EQ(pieces[0]["decision"], "drop");
  EXPECT_EQ(pieces[0]["stage"], "cut_b");
  EXPECT_EQ(pieces[1]["key"], IdOf("5_") + "_part01");
  EXPECT_EQ(pieces[1]["frame_offset"], 215);
  EXPECT_EQ(pieces[1]["decision"], "keep");
  EXPECT_EQ(pieces[1]["samples"][0]["key"], IdOf("5_") + "_part01");
  EXPECT_EQ(r["trim"]["frames_cut"], 135 + 70);
  EXPECT_EQ(r["trim"]["frames_kept"], 70);
  // Every source frame is either cut or in a piece.
  int in_pieces = 0;
  for (const json& p : pieces) in_pieces += p["frames"].get<int>();
  EXPECT_EQ(r["trim"]["frames_cut"].get<int>() + in_pieces, kFrames);

  // The sequence nothing was left of: dropped, and the report says the cut kept nothing.
  const json c = json::parse(ReadTextFile(out / "reports" / (IdOf("6_") + ".json")));
  EXPECT_EQ(c["decision"], "drop");
  EXPECT_EQ(c["reason"], "marked_frames");
  ASSERT_EQ(c["trim"]["cuts"].size(), 1u);
  EXPECT_EQ(c["trim"]["cuts"][0]["bad_frames"], json({{50, 320}}));
  EXPECT_THAT(c["trim"]["cuts"][0]["note"].get<std::string>(), HasSubstr("no clean piece"));
  EXPECT_THAT(ReadTextFile(out / "logs" / "task-000.log"),
              HasSubstr("trim " + IdOf("5_") + " stage=cut_a reason=marked_frames kept 1/2"));
}

TEST(Trim, PiecesCutAgainStopAtMaxDepth) {
  // `relative` blames frame 0 of whatever record the stage sees, so every piece is cut again:
  // [0,360) -> [1,360) (depth 1) -> [2,360) (depth 2) -> max_depth 2 reached: dropped.
  ScratchDir dir("trim-depth");
  const fs::path job = WriteTestJob(dir.path(), Corpus(),
                                    "  - stage: load\n  - stage: drop_frames\n"
                                    "    params: {ranges: \"0:1\", relative: true}\n",
                                    "trim: {policy: trim, margin_s: 0, max_depth: 2}\n");
  ExpectRunOk(RunIkeer(RunArgs(job, dir / "out", "--set corpus.ids=[" + IdOf("1_") + "]")));
  const auto rejected = ReadLines(dir / "out" / "rejected.jsonl");
  ASSERT_EQ(rejected.size(), 1u);
  const json row = json::parse(rejected[0]);
  EXPECT_EQ(row["stage"], "drop_frames");
  EXPECT_EQ(row["reason"], "marked_frames");
  EXPECT_EQ(row["trim"]["frames_cut"], 2);
  EXPECT_EQ(row["trim"]["pieces"]["dropped"], 1);
  const json r = json::parse(ReadTextFile(dir / "out" / "reports" / (IdOf("1_") + ".json")));
  const json& cuts = r["trim"]["cuts"];
  ASSERT_EQ(cuts.size(), 3u);
  EXPECT_EQ(cuts[1]["span_frames"], json({1, kFrames}));
  EXPECT_EQ(cuts[2]["span_frames"], json({2, kFrames}));
  EXPECT_THAT(cuts[2]["note"].get<std::string>(), HasSubstr("max_depth 2"));
  EXPECT_EQ(r["pieces"][0]["frame_offset"], 2);
  const json stats = json::parse(ReadTextFile(dir / "out" / "stats.json"));
  EXPECT_EQ(stats["trim"]["sequences_rejected"], 1);
  EXPECT_EQ(stats["drop_reasons"], json({{"drop_frames/marked_frames", 1}}));
}

TEST(Trim, SameBytesWithOneOrTwoThreadsAndAfterAKill) {
  ScratchDir dir("trim-threads");
  const fs::path job = WriteTestJob(dir.path(), Corpus(), CutStages(), kTrim);
  ExpectRunOk(RunIkeer(RunArgs(job, dir / "one", "--threads 1")));
  EXPECT_TRUE(SameSamples(ReadAllSamples(dir / "one"), ReadAllSamples(TrimmedRun())));
  for (const char* f : {"manifest.jsonl", "rejected.jsonl"}) {
    EXPECT_EQ(ReadTextFile(dir / "one" / f), ReadTextFile(TrimmedRun() / f)) << f;
  }
  // Killed right after the second sequence's pieces went into a shard, then resumed.
  const CommandResult killed =
      RunIkeer(RunArgs(job, dir / "killed", "--threads 2"), "IKEER_FAULT=sample_added:2");
  ASSERT_EQ(killed.exit_code, 128 + 9) << killed.output;
  ExpectRunOk(RunIkeer(RunArgs(job, dir / "killed", "--threads 2")));
  EXPECT_TRUE(SameSamples(ReadAllSamples(dir / "killed"), ReadAllSamples(TrimmedRun())));
  EXPECT_EQ(ReadTextFile(dir / "killed" / "manifest.jsonl"),
            ReadTextFile(TrimmedRun() / "manifest.jsonl"));
  EXPECT_THAT(NonShardFiles(dir / "killed"), ::testing::IsEmpty());
}

TEST(Trim, ShardedTasksMergeToTheSingleRunListings) {
  ScratchDir dir("trim-shard");
  const fs::path job = WriteTestJob(dir.path(), Corpus(), CutStages(), kTrim);
  const fs::path out = dir / "out";
  ExpectRunOk(RunIkeer(RunArgs(job, out, "--shard 0/2")));
  ExpectRunOk(RunIkeer(RunArgs(job, out, "--shard 1/2")));
  const CommandResult merged = RunIkeer("merge " + out.string());
  EXPECT_EQ(merged.exit_code, 0) << merged.output;
  EXPECT_TRUE(SameSamples(ReadAllSamples(out), ReadAllSamples(TrimmedRun())));
  EXPECT_EQ(ReadTextFile(out / "rejected.jsonl"), ReadTextFile(TrimmedRun() / "rejected.jsonl"));
  // The same manifest rows in the same order, but for the shard names (they carry the task).
  auto without_shards = [](const fs::path& manifest) {
    std::vector<json> rows;
    for (const std::string& line : ReadLines(manifest)) {
      json row = json::parse(line);
      for (json& s : row["samples"]) s.erase("shard");
      rows.push_back(row);
    }
    return rows;
  };
  EXPECT_EQ(without_shards(out / "manifest.jsonl"),
            without_shards(TrimmedRun() / "manifest.jsonl"));
  const json a = json::parse(ReadTextFile(out / "stats.json"));
  const json b = json::parse(ReadTextFile(TrimmedRun() / "stats.json"));
  EXPECT_EQ(a["trim"], b["trim"]);
}

TEST(Trim, BadTrimKeysAreConfigErrorsWithTheirLine) {
  ScratchDir dir("trim-cfg");
  const fs::path job =
      WriteTestJob(dir.path(), Corpus(), CutStages(), "trim:\n  policy: cut\n  min_piece: 3\n");
  // The line of each key in the file WriteTestJob wrote.
  const std::vector<std::string> lines = Split(ReadTextFile(job), '\n');
  int policy_line = 0, min_piece_line = 0;
  for (size_t i = 0; i < lines.size(); ++i) {
    if (lines[i] == "  policy: cut") policy_line = static_cast<int>(i) + 1;
    if (lines[i] == "  min_piece: 3") min_piece_line = static_cast<int>(i) + 1;
  }
  ASSERT_GT(policy_line, 0);
  const CommandResult r = RunIkeer(RunArgs(job, dir / "out"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("job.yaml:" + std::to_string(policy_line) +
                                  ": trim.policy: 'cut' is not one of"));
  EXPECT_THAT(r.output, HasSubstr("job.yaml:" + std::to_string(min_piece_line) +
                                  ": trim.min_piece: unknown parameter"));
  EXPECT_FALSE(fs::exists(dir / "out"));
  const CommandResult range =
      RunIkeer(RunArgs(job, dir / "out", "--set trim.policy=trim --set trim.min_piece_s=-1"));
  EXPECT_EQ(range.exit_code, 2) << range.output;
  EXPECT_THAT(range.output, HasSubstr("trim.min_piece_s"));
}

}  // namespace
}  // namespace ikeer::testing
