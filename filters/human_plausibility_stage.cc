// The stage `human_plausibility` (~590 lines): its twelve checks run in order over one shared
// set of keypoints and frame masks; splitting them into units is left for later.
#include "filters/human_plausibility_stage.h"

#include "curation/core/products.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "curation/core/frame_ranges.h"
#include "curation/core/sequence_keypoints.h"
#include "filters/ground_scene.h"
#include "io/error.h"
#include "io/format_fixed.h"
#include "retarget/frame_conversion.h"
#include "retarget/human_fk.h"
#include "retarget/rotation.h"
#include "retarget/smplx_body_model.h"
#include "retarget/smplx_skeleton.h"

namespace ikeer::filters {
using io::FormatFixed;

namespace {

namespace fs = std::filesystem;
using curation::FrameRange;
using curation::Metrics;
using curation::Params;
using curation::Sequence;
using curation::StageResult;
namespace sj = retarget::smplx_joint;

// First frame (row) with a NaN/inf in `m`, or -1; `column` receives the column.
int FirstNonFiniteRow(const Eigen::MatrixXd& m, int* column) {
  for (int t = 0; t < m.rows(); ++t) {
    for (int c = 0; c < m.cols(); ++c) {
      if (!std::isfinite(m(t, c))) {
        *column = c;
        return t;
      }
    }
  }
  return -1;
}

double Median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  return v[mid];
}

// Longest run of consecutive true entries.
int LongestRun(const std::vector<bool>& flags) {
  int best = 0, run = 0;
  for (bool f : flags) {
    run = f ? run + 1 : 0;
    best = std::max(best, run);
  }
  return best;
}

// Signed angle (rad, in (−π, π]) of the part of the local rotation `aa` (axis-angle) that turns
// about the unit `axis` (swing-twist decomposition R = R_swing · R_twist, in the child's frame).
double SignedTwistAngle(const Eigen::Vector3d& aa, const Eigen::Vector3d& axis) {
  const double angle = aa.norm();
  Eigen::Quaterniond q = angle < 1e-12 ? Eigen::Quaterniond::Identity()
                                       : Eigen::Quaterniond(Eigen::AngleAxisd(angle, aa / angle));
  if (q.w() < 0) q.coeffs() = -q.coeffs();  // q and −q are the same rotation
  return 2.0 * std::atan2(q.vec().dot(axis), q.w());
}

// `a` moved by a multiple of 2π into (−π, π].
double WrapPi(double a) { return a - 2.0 * M_PI * std::ceil((a - M_PI) / (2.0 * M_PI)); }

// `ranges` (sorted, disjoint) with the gaps shorter than `max_gap` frames between neighbours
// filled in (a jump away and back makes two fast steps; the frames between are at fault too).
std::vector<FrameRange> CloseGaps(std::vector<FrameRange> ranges, int max_gap) {
  std::vector<FrameRange> out;
  for (const FrameRange& r : ranges) {
    if (!out.empty() && r.begin - out.back().end < max_gap) {
      out.back().end = std::max(out.back().end, r.end);
    } else {
      out.push_back(r);
    }
  }
  return out;
}

// The runs of true in `mask` longer than `min_length` frames.
std::vector<FrameRange> RunsLongerThan(const std::vector<bool>& mask, int min_length) {
  std::vector<FrameRange> out;
  for (const FrameRange& r : curation::RangesOf(mask)) {
    if (r.size() > min_length) out.push_back(r);
  }
  return out;
}

// The scene file of the `scene` parameter: absolute as given, else relative to the job's folder
// (`config_dir`; the working directory when there is none, e.g. a stage made in a test).
fs::path ResolveScenePath(const std::string& given, const std::string& config_dir) {
  const fs::path p(given);
  if (p.is_absolute() || config_dir.empty()) return p;
  return fs::path(config_dir) / p;
}

// The scene of the `scene` / `scene_offset_z_m` parameters; nullopt for the default (a flat
// floor at each sequence's own floor height). Throws Error naming the file.
std::optional<GroundScene> LoadScene(const Params& p, const std::string& config_dir) {
  const std::string& given = p.GetString("scene");
  if (given.empty()) return std::nullopt;
  Check(fs::path(given).extension() == ".bt",
        "scene '" + given + "': expected an OctoMap binary tree (.bt) file");
  return GroundScene::Load(ResolveScenePath(given, config_dir))
      .Shifted(p.GetDouble("scene_offset_z_m"));
}

class HumanPlausibilityStage : public curation::Stage {
 public:
  HumanPlausibilityStage(const Params& p, const curation::JobResources& r)
      : resources_(r),
        require_audio_(p.GetBool("require_audio")),
        min_frames_(p.GetInt("min_frames")),
        expected_fps_(p.GetDouble("expected_fps")),
        fps_tolerance_(p.GetDouble("fps_tolerance")),
        min_audio_rms_(p.GetDouble("min_audio_rms")),
        min_audio_overlap_(p.GetDouble("min_audio_overlap")),
        max_root_speed_(p.GetDouble("max_root_speed_mps")),
        hyperextension_tol_(p.GetDouble("hyperextension_tolerance_rad")),
        max_limb_angle_(p.GetDouble("max_limb_angle_rad")),
        max_axial_twist_(p.GetDouble("max_axial_twist_rad")),
        float_height_(p.GetDouble("float_height_m")),
        max_float_s_(p.GetDouble("max_float_s")),
        penetration_(p.GetDouble("penetration_m")),
        max_root_jerk_(p.GetDouble("max_root_jerk_mps3")),
        min_pelvis_height_(p.GetDouble("min_pelvis_height_m")),
        max_pelvis_height_(p.GetDouble("max_pelvis_height_m")) {
    // Loaded once per stage instance, i.e. once per worker. A scene that cannot be loaded fails
    // every sequence with the file named (the job's validation normally reports it first).
    try {
      scene_ = LoadScene(p, r.config_dir);
    } catch (const Error& e) {
      scene_error_ = std::string("human_plausibility: ") + e.what();
    }
  }

  StageResult Process(Sequence& seq) override {
    if (!seq.motion && !seq.joints) {
      return StageResult::Fail("no_motion", "human_plausibility needs the load stage first");
    }
    if (!scene_error_.empty()) return StageResult::Fail("scene_unreadable", scene_error_);
    Metrics m;
    const int T = seq.frames();
    m["frames"] = T;
    m["fps"] = seq.fps();

    // --- file level (non_finite is per frame, so it carries its frames) ---
    if (seq.motion) {
      const io::SmplxMotion& motion = *seq.motion;
      for (const auto& [name, mat] :
           {std::pair<const char*, const Eigen::MatrixXd*>{"poses", &motion.poses},
            {"trans", &motion.trans}}) {
        int column = -1;
        const int t = FirstNonFiniteRow(*mat, &column);
        if (t >= 0) {
          std::vector<bool> bad(T, false);
          for (int i = 0; i < T; ++i) {
            bad[i] = (i < motion.poses.rows() && !motion.poses.row(i).allFinite()) ||
                     (i < motion.trans.rows() && !motion.trans.row(i).allFinite());
          }
          m["first_bad_frame"] = t;
          return StageResult::Drop("non_finite",
                                   std::string(name) + " is not finite at frame " +
                                       std::to_string(t) + " (column " + std::to_string(column) +
                                       ")",
                                   m)
              .WithBadFrames(curation::RangesOf(bad));
        }
      }
    } else {
      const io::JointMotion& jm = *seq.joints;
      std::vector<bool> bad(T, false);
      int first = -1, joint = -1;
      for (int t = 0; t < T; ++t) {
        for (int j = 0; j < jm.num_joints(); ++j) {
          if (jm.position(t, j).allFinite() && jm.orientation(t, j).allFinite()) continue;
          bad[t] = true;
          if (first < 0) first = t, joint = j;
        }
      }
      if (first >= 0) {
        m["first_bad_frame"] = first;
        return StageResult::Drop("non_finite",
                                 "joint '" + jm.names[joint] + "' is not finite at frame " +
                                     std::to_string(first),
                                 m)
            .WithBadFrames(curation::RangesOf(bad));
      }
    }
    if (T < min_frames_) {
      return StageResult::Drop(
          "too_short",
          std::to_string(T) + " frames, fewer than min_frames = " + std::to_string(min_frames_), m);
    }
    if (std::abs(seq.fps() - expected_fps_) > fps_tolerance_) {
      return StageResult::Drop(
          "frame_rate_mismatch",
          "frame rate " + FormatFixed(seq.fps()) + " fps, expected " + FormatFixed(expected_fps_) +
              " ± " + FormatFixed(fps_tolerance_) + " (resample on load with corpus.fps)",
          m);
    }
    m["has_audio"] = seq.has_audio ? 1 : 0;
    std::string note;
    if (!seq.has_audio && !require_audio_) {
      // A corpus without speech (AMASS, BVH mocap): the audio checks do not apply.
      note = "no audio: the audio checks are not applicable (require_audio: false)";
    } else {
      if (!seq.has_audio) {
        return StageResult::Drop("audio_missing", "the sequence has no readable audio", m);
      }
      const double duration = T / seq.fps();
      const double overlap = duration > 0 ? seq.audio_overlap_s / duration : 0.0;
      m["audio_overlap_frac"] = overlap;
      if (overlap < min_audio_overlap_) {
        return StageResult::Drop(
            "audio_no_overlap",
            "audio covers " + FormatFixed(seq.audio_overlap_s, 2) + " s of the " +
                FormatFixed(duration, 2) + " s motion (" + FormatFixed(overlap) +
                " < min_audio_overlap = " + FormatFixed(min_audio_overlap_) + ")",
            m);
      }
      double sum_sq = 0;
      for (float s : seq.audio.samples) sum_sq += static_cast<double>(s) * s;
      const double rms =
          seq.audio.samples.empty() ? 0.0 : std::sqrt(sum_sq / seq.audio.samples.size());
      m["audio_rms"] = rms;
      if (rms < min_audio_rms_) {
        return StageResult::Drop("audio_silent",
                                 "audio RMS " + FormatFixed(rms, 6) +
                                     " below min_audio_rms = " + FormatFixed(min_audio_rms_, 6),
                                 m);
      }
    }

    // --- motion level: every Drop carries the frames at fault ---
    const retarget::HumanKeypoints kp =
        curation::SequenceKeypoints(seq, resources_, retarget::HumanFkOptions::BodyOnly());
    const retarget::SmplxSkeleton& skeleton = kp.skeleton();
    const double fps = seq.fps();
    const int one_second = std::max(1, static_cast<int>(std::lround(fps)));

    // Root speed (pelvis joint, 3-D, per frame step). A too-fast step t-1 -> t puts both frames
    // at fault (which side is displaced is not known); a jump away and back within a second
    // takes the frames between along.
    double max_speed = 0;
    int max_speed_frame = 0;
    std::vector<bool> fast(T, false);
    for (int t = 1; t < T; ++t) {
      const double v = (kp.position(t, sj::kPelvis) - kp.position(t - 1, sj::kPelvis)).norm() * fps;
      if (v > max_speed) {
        max_speed = v;
        max_speed_frame = t;
      }
      if (v > max_root_speed_) fast[t - 1] = fast[t] = true;
    }
    m["root_speed_max_mps"] = max_speed;
    if (max_speed > max_root_speed_) {
      return StageResult::Drop("root_teleport",
                               "root moves at " + FormatFixed(max_speed, 2) + " m/s at frame " +
                                   std::to_string(max_speed_frame) + " (> max_root_speed_mps = " +
                                   FormatFixed(max_root_speed_, 2) + ")",
                               m)
          .WithBadFrames(CloseGaps(curation::RangesOf(fast), one_second));
    }

    // Joint angles, from the local axis-angle poses (SMPL-X conventions: knee flexion is +x;
    // elbow flexion is −y on the left, +y on the right).
    double knee_hyper = 0, elbow_hyper = 0, limb_angle = 0, twist = 0;
    int knee_frame = 0, elbow_frame = 0, limb_frame = 0, limb_joint = 0, twist_frame = 0;
    int twist_joint = 0;
    static constexpr int kLimbJoints[] = {sj::kLeftHip,      sj::kRightHip,      sj::kLeftKnee,
                                          sj::kRightKnee,    sj::kLeftAnkle,     sj::kRightAnkle,
                                          sj::kLeftShoulder, sj::kRightShoulder, sj::kLeftElbow,
                                          sj::kRightElbow,   sj::kLeftWrist,     sj::kRightWrist};
    // Joints whose axial twist about the bone to their child is checked: (joint, child).
    static constexpr int kTwistJoints[][2] = {{sj::kLeftShoulder, sj::kLeftElbow},
                                              {sj::kRightShoulder, sj::kRightElbow},
                                              {sj::kLeftHip, sj::kLeftKnee},
                                              {sj::kRightHip, sj::kRightKnee}};
    Eigen::Vector3d bone_axis[4];
    for (int k = 0; k < 4; ++k)
      bone_axis[k] = skeleton.rest_offset(kTwistJoints[k][1]).normalized();
    // Local rotations in SMPL-X's frame: the file's own axis-angle for SMPL-X motion, else the
    // keypoints' parent-relative orientation (the same rotation, angle folded into [0, pi]).
    auto aa = [&](int t, int j) -> Eigen::Vector3d {
      if (seq.motion) return seq.motion->poses.block<1, 3>(t, 3 * j).transpose();
      const Eigen::Matrix3d R_PJ =
          kp.orientation(t, retarget::SmplxParent(j)).transpose() * kp.orientation(t, j);
      return retarget::RobotToSmplxPosition(retarget::RotationToAxisAngle(R_PJ));
    };
    // The twist is unwrapped over time: one frame cannot tell a twist of 4 rad from one of
    // 4 − 2π ≈ −2.3 rad, but a limb that turned continuously to 4 rad went through π on the way.
    double unwrapped[4] = {0, 0, 0, 0}, previous[4] = {0, 0, 0, 0};
    std::vector<bool> twisted(T, false);
    for (int t = 0; t < T; ++t) {
      bool bad = false;
      for (int j : {sj::kLeftKnee, sj::kRightKnee}) {
        const double h = -aa(t, j).x();
        if (h > knee_hyper) knee_hyper = h, knee_frame = t;
        bad |= h > hyperextension_tol_;
      }
      for (int j : {sj::kLeftElbow, sj::kRightElbow}) {
        const double sign = j == sj::kLeftElbow ? -1.0 : 1.0;  // flexion direction on y
        const double h = -sign * aa(t, j).y();
        if (h > elbow_hyper) elbow_hyper = h, elbow_frame = t;
        bad |= h > hyperextension_tol_;
      }
      for (int j : kLimbJoints) {
        const double a = aa(t, j).norm();
        if (a > limb_angle) limb_angle = a, limb_frame = t, limb_joint = j;
        bad |= a > max_limb_angle_;
      }
      for (int k = 0; k < 4; ++k) {
        const double now = SignedTwistAngle(aa(t, kTwistJoints[k][0]), bone_axis[k]);
        unwrapped[k] = t == 0 ? now : unwrapped[k] + WrapPi(now - previous[k]);
        previous[k] = now;
        const double a = std::abs(unwrapped[k]);
        if (a > twist) twist = a, twist_frame = t, twist_joint = kTwistJoints[k][0];
        bad |= a > max_axial_twist_;
      }
      twisted[t] = bad;
    }
    m["knee_hyperextension_rad"] = knee_hyper;
    m["elbow_hyperextension_rad"] = elbow_hyper;
    m["limb_angle_max_rad"] = limb_angle;
    m["axial_twist_max_rad"] = twist;
    std::string twisted_why;
    if (knee_hyper > hyperextension_tol_) {
      twisted_why = "knee bent backwards by " + FormatFixed(knee_hyper) + " rad at frame " +
                    std::to_string(knee_frame) + " (> " + FormatFixed(hyperextension_tol_) + ")";
    } else if (elbow_hyper > hyperextension_tol_) {
      twisted_why = "elbow bent backwards by " + FormatFixed(elbow_hyper) + " rad at frame " +
                    std::to_string(elbow_frame) + " (> " + FormatFixed(hyperextension_tol_) + ")";
    } else if (limb_angle > max_limb_angle_) {
      twisted_why = "joint " + std::to_string(limb_joint) + " rotated " + FormatFixed(limb_angle) +
                    " rad at frame " + std::to_string(limb_frame) +
                    " (> max_limb_angle_rad = " + FormatFixed(max_limb_angle_) + ")";
    } else if (twist > max_axial_twist_) {
      twisted_why = "joint " + std::to_string(twist_joint) + " twisted " + FormatFixed(twist) +
                    " rad about its bone at frame " + std::to_string(twist_frame) +
                    " (> max_axial_twist_rad = " + FormatFixed(max_axial_twist_) + ")";
    }
    if (!twisted_why.empty()) {
      return StageResult::Drop("twisted_limb", twisted_why, m)
          .WithBadFrames(curation::RangesOf(twisted));
    }

    // Ground: the scene's surface under each joint. The default scene is a flat floor at the
    // median over frames of the lowest foot joint height: a speaker stands on the floor for most
    // of a recording, and the median stays on it while fewer than half of the frames are
    // defective (a 5th percentile would follow a penetration covering 5 % of the frames).
    static constexpr int kFootJoints[] = {sj::kLeftAnkle, sj::kRightAnkle, sj::kLeftFoot,
                                          sj::kRightFoot};
    const GroundScene scene = scene_ ? *scene_ : DefaultFloor(kp, kFootJoints);
    // Per frame: clearance of the lowest foot joint above the ground under it, that ground (the
    // support, from which the pelvis height is measured), and how deep the deepest body joint is
    // inside the scene's solid. Nothing under a foot within the scene's range counts as that
    // range of clearance.
    std::vector<double> clearance(T), support(T), sink(T);
    for (int t = 0; t < T; ++t) {
      clearance[t] = std::numeric_limits<double>::infinity();
      for (int j : kFootJoints) {
        const Eigen::Vector3d& p_WJ = kp.position(t, j);
        const std::optional<double> g = scene.GroundHeightBelow(p_WJ);
        const double c = g ? p_WJ.z() - *g : scene.max_drop_m();
        if (c < clearance[t]) clearance[t] = c, support[t] = p_WJ.z() - c;
      }
      sink[t] = -std::numeric_limits<double>::infinity();
      for (int j = 0; j < retarget::kSmplxNumBodyJoints; ++j) {
        const Eigen::Vector3d& p_WJ = kp.position(t, j);
        if (const std::optional<double> g = scene.GroundHeightBelow(p_WJ)) {
          sink[t] = std::max(sink[t], *g - p_WJ.z());
        }
      }
    }
    m["ground_z_m"] = Median(support);
    m["scene_flat_floor"] = scene.is_flat_floor() ? 1 : 0;

    std::vector<bool> airborne(T);
    double float_max = 0;
    for (int t = 0; t < T; ++t) {
      airborne[t] = clearance[t] > float_height_;
      float_max = std::max(float_max, clearance[t]);
    }
    const double float_s = LongestRun(airborne) / fps;
    m["float_height_max_m"] = float_max;
    m["float_max_s"] = float_s;
    if (float_s > max_float_s_) {
      const int allowed = static_cast<int>(std::floor(max_float_s_ * fps + 1e-9));
      return StageResult::Drop("floating",
                               "lowest foot joint more than " + FormatFixed(float_height_, 2) +
                                   " m above the ground for " + FormatFixed(float_s, 2) + " s (> " +
                                   FormatFixed(max_float_s_, 2) + " s; highest " +
                                   FormatFixed(float_max) + " m; " + scene.Describe() + ")",
                               m)
          .WithBadFrames(RunsLongerThan(airborne, allowed));
    }

    double pen = 0;
    int pen_frame = 0;
    std::vector<bool> sunk(T);
    for (int t = 0; t < T; ++t) {
      if (sink[t] > pen) pen = sink[t], pen_frame = t;
      sunk[t] = sink[t] > penetration_;
    }
    m["penetration_max_m"] = pen;
    if (pen > penetration_) {
      return StageResult::Drop("ground_penetration",
                               "lowest body joint " + FormatFixed(pen) +
                                   " m below the ground at frame " + std::to_string(pen_frame) +
                                   " (> penetration_m = " + FormatFixed(penetration_) + "; " +
                                   scene.Describe() + ")",
                               m)
          .WithBadFrames(curation::RangesOf(sunk));
    }

    // Root jerk (PHUMA): mean over frames of ‖Δ³p_pelvis‖·fps³. The frames at fault are those of
    // every one-second window whose own mean reaches the limit (PHUMA judges 4 s chunks).
    std::vector<double> jerk_at(static_cast<size_t>(std::max(0, T - 3)));
    double jerk_sum = 0;
    for (int t = 0; t + 3 < T; ++t) {
      const Eigen::Vector3d d3 =
          kp.position(t + 3, sj::kPelvis) - 3.0 * kp.position(t + 2, sj::kPelvis) +
          3.0 * kp.position(t + 1, sj::kPelvis) - kp.position(t, sj::kPelvis);
      jerk_at[t] = d3.norm() * fps * fps * fps;
      jerk_sum += jerk_at[t];
    }
    const double jerk = T > 3 ? jerk_sum / (T - 3) : 0.0;
    m["root_jerk_mps3"] = jerk;
    if (jerk >= max_root_jerk_) {
      std::vector<bool> shaky(T, false);
      const int n = static_cast<int>(jerk_at.size()), w = std::min(one_second, n);
      double window = 0;
      for (int t = 0; t < n; ++t) {
        window += jerk_at[t] - (t >= w ? jerk_at[t - w] : 0.0);
        if (t + 1 >= w && window / w >= max_root_jerk_) {
          for (int i = t + 1 - w; i <= t + 3; ++i) shaky[i] = true;  // Δ³ at i spans i … i+3
        }
      }
      return StageResult::Drop(
                 "root_jerk",
                 "mean root jerk " + FormatFixed(jerk, 1) +
                     " m/s^3 (>= max_root_jerk_mps3 = " + FormatFixed(max_root_jerk_, 1) + ")",
                 m)
          .WithBadFrames(curation::RangesOf(shaky));
    }

    double pel_min = std::numeric_limits<double>::infinity(), pel_max = -pel_min;
    int pel_min_frame = 0, pel_max_frame = 0;
    std::vector<bool> pelvis_out(T);
    for (int t = 0; t < T; ++t) {
      const double h = kp.position(t, sj::kPelvis).z() - support[t];
      if (h < pel_min) pel_min = h, pel_min_frame = t;
      if (h > pel_max) pel_max = h, pel_max_frame = t;
      pelvis_out[t] = h < min_pelvis_height_ || h > max_pelvis_height_;
    }
    m["pelvis_height_min_m"] = pel_min;
    m["pelvis_height_max_m"] = pel_max;
    if (pel_min < min_pelvis_height_ || pel_max > max_pelvis_height_) {
      const bool low = pel_min < min_pelvis_height_;
      return StageResult::Drop("pelvis_height",
                               "pelvis " + FormatFixed(low ? pel_min : pel_max) +
                                   " m above the ground at frame " +
                                   std::to_string(low ? pel_min_frame : pel_max_frame) +
                                   ", outside [" + FormatFixed(min_pelvis_height_, 2) + ", " +
                                   FormatFixed(max_pelvis_height_, 2) + "] m",
                               m)
          .WithBadFrames(curation::RangesOf(pelvis_out));
    }
    StageResult kept = StageResult::Keep(std::move(m));
    kept.details = note;
    return kept;
  }

 private:
  // A flat floor at the median over frames of the lowest foot joint height.
  static GroundScene DefaultFloor(const retarget::HumanKeypoints& kp, const int (&feet)[4]) {
    std::vector<double> foot_z(kp.num_frames());
    for (int t = 0; t < kp.num_frames(); ++t) {
      foot_z[t] = std::numeric_limits<double>::infinity();
      for (int j : feet) foot_z[t] = std::min(foot_z[t], kp.position(t, j).z());
    }
    return GroundScene::FlatFloor(Median(foot_z));
  }

  const curation::JobResources& resources_;
  const bool require_audio_;
  const int64_t min_frames_;
  const double expected_fps_, fps_tolerance_;
  const double min_audio_rms_, min_audio_overlap_;
  const double max_root_speed_;
  const double hyperextension_tol_, max_limb_angle_, max_axial_twist_;
  const double float_height_, max_float_s_, penetration_;
  const double max_root_jerk_;
  const double min_pelvis_height_, max_pelvis_height_;
  std::optional<GroundScene> scene_;  // nullopt: the per-sequence flat floor
  std::string scene_error_;           // why the configured scene could not be loaded
};

// Job validation: the scene file must load (relative paths resolve against the job file's
// folder, the file the diagnostics are collected for, like JobResources::config_dir).
void Validate(const Params& p, const std::string& where, const curation::Extensions*,
              curation::Diagnostics* d) {
  const std::string& given = p.GetString("scene");
  if (given.empty()) return;
  if (!fs::path(given).is_absolute() && d->file().empty()) {
    if (fs::path(given).extension() != ".bt") {
      d->Add(0, where + ".scene", "'" + given + "': expected an OctoMap binary tree (.bt) file");
    }
    return;  // no job folder to resolve it against: the stage reports it when it is made
  }
  const std::string config_dir =
      d->file().empty() ? std::string() : fs::path(d->file()).parent_path().string();
  try {
    LoadScene(p, config_dir);
  } catch (const Error& e) {
    d->Add(0, where + ".scene", e.what());
  }
}

}  // namespace

curation::StageInfo HumanPlausibilityStageInfo() {
  curation::ParamDecls d;
  d.Int("min_frames", 60, 1, 1000000, "shortest kept sequence (frames)")
      .Double("expected_fps", 30.0, 1.0, 1000.0,
              "frame rate the sequences must have after load (BEAT2: 30; see corpus.fps)")
      .Bool("require_audio", true,
            "drop a sequence without audio (co-speech corpora); false: the audio checks are not "
            "applicable to it (AMASS, BVH mocap)")
      .Double("fps_tolerance", 0.01, 0.0, 100.0, "allowed |fps - expected_fps|")
      .Double("min_audio_rms", 1e-4, 0.0, 1.0, "audio RMS below this is silent (1e-4 = -80 dBFS)")
      .Double("min_audio_overlap", 0.9, 0.0, 1.0,
              "smallest fraction of the motion's duration that must have audio under it")
      .Double("max_root_speed_mps", 5.0, 0.1, 100.0, "fastest plausible pelvis speed (m/s)")
      .Double("hyperextension_tolerance_rad", 0.35, 0.0, 3.2,
              "knee/elbow bent against its flexion direction by more than this is twisted")
      .Double("max_limb_angle_rad", 2.5, 0.0, 3.2,
              "largest local rotation angle |axis-angle| of a hip/knee/ankle/shoulder/elbow/wrist")
      .Double("max_axial_twist_rad", 2.0, 0.0, 6.3,
              "largest twist of an upper arm / thigh about its own bone, unwrapped over time "
              "(human range < ~1.7)")
      .Double("float_height_m", 0.2, 0.0, 10.0,
              "lowest foot joint this far above the ground counts as airborne (ProtoMotions 0.2)")
      .Double("max_float_s", 1.0, 0.0, 60.0, "longest time the body may be airborne (s)")
      .Double("penetration_m", 0.05, 0.0, 10.0,
              "a body joint this far inside the ground is penetration (ProtoMotions 0.05)")
      .Double("max_root_jerk_mps3", 50.0, 0.0, 1e6, "mean pelvis jerk limit (PHUMA 50 m/s^3)")
      .Double("min_pelvis_height_m", 0.6, 0.0, 10.0, "lowest pelvis height above ground (PHUMA)")
      .Double("max_pelvis_height_m", 1.5, 0.0, 10.0, "highest pelvis height above ground (PHUMA)")
      .String("scene", "",
              "OctoMap .bt file of the capture space (relative to the job file; Z up, metres, "
              "the human keypoints' frame); empty = a flat floor at each sequence's median "
              "lowest-foot height")
      .Double("scene_offset_z_m", 0.0, -100.0, 100.0, "the scene moved up by this much (m)");
  curation::StageInfo info{
      "human_plausibility",
      "drop sequences with broken, implausible human motion or missing/unusable audio",
      std::move(d),
      [](const Params& p, const curation::JobResources& r) {
        return std::make_unique<HumanPlausibilityStage>(p, r);
      },
      {"load"}};
  info.validate = Validate;
  info.needs_products = {curation::kProductMotion};
  return info;
}

}  // namespace ikeer::filters
