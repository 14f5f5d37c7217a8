// A plug-in used by the engine tests: it registers two stages through the public plug-in
// interface (curation/core/plugin.h), exactly as a user's plug-in would.
//
//   synthetic_retarget  fills the robot trajectory from the human pelvis and a deterministic
//                       function of the SMPL-X poses, so engine tests get real shards without
//                       depending on the IK stages; `delay_ms` slows it down for kill tests.
//   drop_by_id          drops the sequences whose id matches a glob (to exercise drop paths).
#include <fnmatch.h>

#include <chrono>
#include <cmath>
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

}  // namespace

extern "C" int ikeer_plugin_register(PluginContext* ctx) {
  if (ctx->abi_version != IKEER_PLUGIN_ABI_VERSION) return 1;
  ctx->stages->Register(
      {"synthetic_retarget",
       "test plug-in: a deterministic fake robot trajectory",
       ParamDecls()
           .Int("joints", 29, 1, 64, "number of joint angles to make")
           .Int("delay_ms", 0, 0, 10000, "sleep per sequence (kill tests)"),
       [](const Params& p, const JobResources&) { return std::make_unique<SyntheticRetarget>(p); },
       {"human_fk"}});
  ctx->stages->Register(
      {"drop_by_id", "test plug-in: drop sequences whose id matches a glob",
       ParamDecls().String("pattern", "", "fnmatch glob on the sequence id"),
       [](const Params& p, const JobResources&) { return std::make_unique<DropById>(p); }});
  return 0;
}
