#include "filters/robot_checks/reach_check.h"

#include <algorithm>
#include <limits>

#include "curation/core/frame_ranges.h"
#include "io/format_fixed.h"
#include "retarget/keypoint_map.h"
#include "retarget/retarget_setup.h"

namespace ikeer::filters {

using io::FormatFixed;

void ReachCheck::Declare(curation::ParamDecls* d) {
  const ReachabilityOptions reach;
  d->StringList("reach_keypoints", {"human_wrists"},
                "keypoints (of the keypoint map) whose scaled human targets must be in reach; "
                "human_wrists = those tracking the human wrists; [] = no reach check")
      .Double("max_unreachable_fraction", 0.1, 0.0, 1.0,
              "drop when more than this fraction of frames has a reach target outside the "
              "reachability map (IK-EER Fig. 2 idea; no peer threshold)")
      .Int("reach_samples", reach.samples, 1, 100000000,
           "joint-space samples per reachability map (filters/reachability_map.h)")
      .Double("reach_resolution_m", reach.resolution_m, 0.001, 1.0,
              "reachability octree leaf size (m)")
      .Double("reach_tolerance_m", reach.tolerance_m, 0.0, 1.0,
              "a target this close to a reachable leaf's centre is in reach (m)")
      .Int("reach_seed", static_cast<int64_t>(reach.seed), 0, std::numeric_limits<int64_t>::max(),
           "seed of the reachability sampling");
}

ReachCheck::ReachCheck(const curation::Params& p, const curation::JobResources& r)
    : max_unreachable_(p.GetDouble("max_unreachable_fraction")) {
  // One map per reach keypoint, built for the point that keypoint tracks (a named point or a
  // link origin, as the keypoint map names it).
  const retarget::KeypointMap& map = r.retarget->map;
  keypoints_ = map.ResolveKeypoints(p.GetStringList("reach_keypoints"));
  std::vector<std::string> effectors;
  for (const int k : keypoints_) {
    names_.push_back(map.keypoint(k).name);
    effectors.push_back(map.keypoint(k).robot);
  }
  if (!effectors.empty()) {
    ReachabilityOptions o;
    o.samples = p.GetInt("reach_samples");
    o.resolution_m = p.GetDouble("reach_resolution_m");
    o.tolerance_m = p.GetDouble("reach_tolerance_m");
    o.seed = static_cast<uint64_t>(p.GetInt("reach_seed"));
    maps_ = ReachabilityMaps::LoadOrBuild(*r.robot, r.robot_hash, effectors, o, r.cache_dir);
  }
}

std::optional<CheckDrop> ReachCheck::Run(const RobotCheckInput& in, curation::Metrics* m) const {
  const int T = in.frames();
  const int R = static_cast<int>(keypoints_.size());
  std::vector<bool> unreachable_any(static_cast<size_t>(T), false);
  std::vector<int> count(static_cast<size_t>(R), 0), first(static_cast<size_t>(R), -1);
  for (int t = 0; t < T && R > 0; ++t) {
    const Eigen::Matrix3d R_WR = in.traj.R_WR[t].normalized().toRotationMatrix();
    const Eigen::Vector3d p_WR = in.traj.p_WR.row(t).transpose();
    for (int e = 0; e < R; ++e) {
      const Eigen::Vector3d p_RE =
          R_WR.transpose() * (in.targets.position(t, keypoints_[e]) - p_WR);
      if (!maps_->Reachable(e, p_RE)) {
        unreachable_any[t] = true;
        if (count[e]++ == 0) first[e] = t;
      }
    }
  }
  const int frames =
      static_cast<int>(std::count(unreachable_any.begin(), unreachable_any.end(), true));
  const double frac = T > 0 ? static_cast<double>(frames) / T : 0.0;
  (*m)["unreachable_frac"] = frac;
  for (int e = 0; e < R; ++e) {
    (*m)["unreachable_frac_" + names_[e]] = T > 0 ? static_cast<double>(count[e]) / T : 0.0;
  }
  if (!(frac > max_unreachable_)) return std::nullopt;
  int worst = 0;
  for (int e = 1; e < R; ++e) {
    if (count[e] > count[worst]) worst = e;
  }
  return CheckDrop{"unreachable",
                   "the scaled human " + names_[worst] + " target is outside the robot's " +
                       "reach on " + std::to_string(count[worst]) + " frames (first " +
                       std::to_string(first[worst]) + "); frames with a target out " +
                       "of reach: " + FormatFixed(frac) +
                       " > max_unreachable_fraction = " + FormatFixed(max_unreachable_),
                   curation::RangesOf(unreachable_any)};
}

}  // namespace ikeer::filters
