// A plug-in used by the engine tests: it registers two stages through the public plug-in
// interface (curation/core/plugin.h), exactly as a user's plug-in would.
//
//   synthetic_retarget  fills the robot trajectory from the human pelvis and a deterministic
//                       function of the SMPL-X poses, so engine tests get real shards without
//                       depending on the IK stages; `delay_ms` slows it down for kill tests.
//   drop_by_id          drops the sequences whose id matches a glob (to exercise drop paths).
//   drop_frames         drops a sequence whose frames meet given ranges and names those frames
//                       (StageResult::bad_frames), to exercise the engine's trim policy.
#include <fnmatch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <sstream>
#include <thread>

#include "curation/core/plugin.h"

namespace {

using namespace ikeer::curation;

class SyntheticRetarget : public Stage {
 public:
  explicit SyntheticRetarget(const Params& p)
      : joints_(static_cast<int>(p.GetInt("joints"))), delay_ms_(p.GetInt("delay_ms")) {}

  StageResult Process(Sequence& seq) override {
    if (delay_ms_ > 0) std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms_));
    if (!seq.human) return StageResult::Fail("no_human", "needs human_fk");
    const int T = seq.frames();
    auto& r = seq.robot;
    r.fps = seq.fps();
    r.p_WR.resize(T, 3);
    r.q.resize(T, joints_);
    r.contacts.resize(T, 2);
    r.R_WR.clear();
    for (int t = 0; t < T; ++t) {
      r.p_WR.row(t) = seq.human->position(t, 0).transpose();
      r.R_WR.emplace_back(seq.human->orientation(t, 0));
      for (int j = 0; j < joints_; ++j) r.q(t, j) = std::tanh(seq.motion->poses(t, 3 + j));
      r.contacts(t, 0) = seq.human->position(t, 10).z() < 0.1 ? 1 : 0;
      r.contacts(t, 1) = seq.human->position(t, 11).z() < 0.1 ? 1 : 0;
    }
    Metrics m;
    m["mean_pelvis_z"] = r.p_WR.col(2).mean();
    return StageResult::Keep(m);
  }

 private:
  const int joints_;
  const int64_t delay_ms_;
};

class DropById : public Stage {
 public:
  explicit DropById(const Params& p) : pattern_(p.GetString("pattern")) {}
  StageResult Process(Sequence& seq) override {
    if (!pattern_.empty() && ::fnmatch(pattern_.c_str(), seq.ref.id.c_str(), 0) == 0) {
      return StageResult::Drop("matched_pattern", "id matches " + pattern_, {{"matched", 1}});
    }
    return StageResult::Keep({{"matched", 0}});
  }

 private:
  const std::string pattern_;
};

// "b:e,b:e" -> ranges [b, e) (nullopt when malformed or a range is empty or negative).
std::optional<std::vector<FrameRange>> ParseRanges(const std::string& text) {
  std::vector<FrameRange> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (item.empty()) continue;
    const size_t colon = item.find(':');
    if (colon == std::string::npos) return std::nullopt;
    try {
      size_t used_b = 0, used_e = 0;
      const std::string b = item.substr(0, colon), e = item.substr(colon + 1);
      FrameRange r{std::stoi(b, &used_b), std::stoi(e, &used_e)};
      if (used_b != b.size() || used_e != e.size() || r.begin < 0 || r.end <= r.begin) {
        return std::nullopt;
      }
      out.push_back(r);
    } catch (const std::exception&) {
      return std::nullopt;
    }
  }
  return out;
}

// Drops a sequence (of those whose id matches `pattern`) whose frames meet `ranges` and names
// the frames met, in the frames it sees. `ranges` are source frames, so a piece the engine cut
// away from them is kept; with `relative` they are frames of whatever record the stage sees,
// so every piece is blamed again (to exercise recursion and max_depth).
class DropFrames : public Stage {
 public:
  explicit DropFrames(const Params& p)
      : ranges_(*ParseRanges(p.GetString("ranges"))),
        pattern_(p.GetString("pattern")),
        relative_(p.GetBool("relative")) {}

  StageResult Process(Sequence& seq) override {
    if (::fnmatch(pattern_.c_str(), seq.ref.id.c_str(), 0) != 0) return StageResult::Keep();
    const int T = seq.frames();
    const int offset = relative_ ? 0 : seq.frame_offset;
    std::vector<FrameRange> bad;
    int frames = 0;
    for (const FrameRange& r : ranges_) {
      const FrameRange local{std::max(r.begin, offset) - offset,
                             std::min(r.end, offset + T) - offset};
      if (local.end <= local.begin) continue;
      bad.push_back(local);
      frames += local.size();
    }
    if (bad.empty()) return StageResult::Keep({{"bad_frames", 0}});
    return StageResult::Drop("marked_frames",
                             std::to_string(frames) + " marked frames from frame " +
                                 std::to_string(bad.front().begin),
                             {{"bad_frames", frames}})
        .WithBadFrames(bad);
  }

 private:
  const std::vector<FrameRange> ranges_;
  const std::string pattern_;
  const bool relative_;
};

}  // namespace

extern "C" int ikeer_plugin_register(PluginContext* ctx) {
  if (ctx->abi_version != IKEER_PLUGIN_ABI_VERSION) return 1;
  StageInfo synthetic{
      "synthetic_retarget",
      "test plug-in: a deterministic fake robot trajectory",
      ParamDecls()
          .Int("joints", 29, 1, 64, "number of joint angles to make")
          .Int("delay_ms", 0, 0, 10000, "sleep per sequence (kill tests)"),
      [](const Params& p, const JobResources&) { return std::make_unique<SyntheticRetarget>(p); },
      {"human_fk"}};
  synthetic.makes_products = {"trajectory"};  // curation/core/products.h
  ctx->stages->Register(std::move(synthetic));
  ctx->stages->Register(
      {"drop_by_id", "test plug-in: drop sequences whose id matches a glob",
       ParamDecls().String("pattern", "", "fnmatch glob on the sequence id"),
       [](const Params& p, const JobResources&) { return std::make_unique<DropById>(p); }});
  StageInfo drop_frames{
      "drop_frames", "test plug-in: drop sequences that meet frame ranges, naming the frames",
      ParamDecls()
          .String("ranges", "", "frame ranges \"b:e,b:e\" (source frames, end exclusive)")
          .String("pattern", "*", "fnmatch glob on the ids it applies to")
          .Bool("relative", false, "ranges are frames of the record seen, not source frames"),
      [](const Params& p, const JobResources&) { return std::make_unique<DropFrames>(p); }};
  drop_frames.validate = [](const Params& p, const std::string& where,
                            const ikeer::curation::Extensions*, Diagnostics* d) {
    if (!ParseRanges(p.GetString("ranges"))) {
      d->Add(0, where + ".ranges", "expected \"b:e,b:e\" with 0 <= b < e");
    }
  };
  ctx->stages->Register(std::move(drop_frames));
  return 0;
}
