#include "filters/human_plausibility_stage.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "retarget/human_fk.h"
#include "retarget/smplx_body_model.h"
#include "retarget/smplx_skeleton.h"

namespace ikeer::filters {
namespace {

using curation::Metrics;
using curation::Params;
using curation::Sequence;
using curation::StageResult;
namespace sj = retarget::smplx_joint;

std::string Num(double v, int digits = 3) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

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

// |angle| (rad, in [0, π]) of the part of the local rotation `aa` (axis-angle) that turns about
// the unit `axis` (swing-twist decomposition R = R_swing · R_twist, as in the child's frame).
double TwistAngle(const Eigen::Vector3d& aa, const Eigen::Vector3d& axis) {
  const double angle = aa.norm();
  const Eigen::Quaterniond q = angle < 1e-12
                                   ? Eigen::Quaterniond::Identity()
                                   : Eigen::Quaterniond(Eigen::AngleAxisd(angle, aa / angle));
  const double proj = q.vec().dot(axis);
  double twist = 2.0 * std::atan2(std::abs(proj), std::abs(q.w()));
  return std::min(twist, 2.0 * M_PI - twist);
}

class HumanPlausibilityStage : public curation::Stage {
 public:
  HumanPlausibilityStage(const Params& p, const curation::JobResources& r)
      : body_model_(r.body_model.get()),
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
        max_pelvis_height_(p.GetDouble("max_pelvis_height_m")) {}

  StageResult Process(Sequence& seq) override {
    if (!seq.motion) {
      return StageResult::Fail("no_motion", "human_plausibility needs the load stage first");
    }
    const io::SmplxMotion& motion = *seq.motion;
    Metrics m;
    const int T = motion.frames();
    m["frames"] = T;
    m["fps"] = motion.fps;

    // --- file level ---
    for (const auto& [name, mat] :
         {std::pair<const char*, const Eigen::MatrixXd*>{"poses", &motion.poses},
          {"trans", &motion.trans}}) {
      int column = -1;
      const int t = FirstNonFiniteRow(*mat, &column);
      if (t >= 0) {
        m["first_bad_frame"] = t;
        return StageResult::Drop("non_finite",
                                 std::string(name) + " is not finite at frame " +
                                     std::to_string(t) + " (column " + std::to_string(column) + ")",
                                 m);
      }
    }
    if (T < min_frames_) {
      return StageResult::Drop(
          "too_short",
          std::to_string(T) + " frames, fewer than min_frames = " + std::to_string(min_frames_), m);
    }
    if (std::abs(motion.fps - expected_fps_) > fps_tolerance_) {
      return StageResult::Drop("frame_rate_mismatch",
                               "frame rate " + Num(motion.fps) + " fps, expected " +
                                   Num(expected_fps_) + " ± " + Num(fps_tolerance_),
                               m);
    }
    m["has_audio"] = seq.has_audio ? 1 : 0;
    if (!seq.has_audio) {
      return StageResult::Drop("audio_missing", "the sequence has no readable audio", m);
    }
    const double duration = motion.duration_s();
    const double overlap = duration > 0 ? seq.audio_overlap_s / duration : 0.0;
    m["audio_overlap_frac"] = overlap;
    if (overlap < min_audio_overlap_) {
      return StageResult::Drop("audio_no_overlap",
                               "audio covers " + Num(seq.audio_overlap_s, 2) + " s of the " +
                                   Num(duration, 2) + " s motion (" + Num(overlap) +
                                   " < min_audio_overlap = " + Num(min_audio_overlap_) + ")",
                               m);
    }
    double sum_sq = 0;
    for (float s : seq.audio.samples) sum_sq += static_cast<double>(s) * s;
    const double rms =
        seq.audio.samples.empty() ? 0.0 : std::sqrt(sum_sq / seq.audio.samples.size());
    m["audio_rms"] = rms;
    if (rms < min_audio_rms_) {
      return StageResult::Drop(
          "audio_silent",
          "audio RMS " + Num(rms, 6) + " below min_audio_rms = " + Num(min_audio_rms_, 6), m);
    }

    // --- motion level ---
    const retarget::SmplxSkeleton skeleton = retarget::SkeletonForMotion(motion, body_model_);
    const retarget::HumanKeypoints kp =
        retarget::ComputeHumanKeypoints(motion, skeleton, retarget::HumanFkOptions::BodyOnly());
    const double fps = motion.fps;

    // Root speed (pelvis joint, 3-D, per frame step).
    double max_speed = 0;
    int max_speed_frame = 0;
    for (int t = 1; t < T; ++t) {
      const double v = (kp.position(t, sj::kPelvis) - kp.position(t - 1, sj::kPelvis)).norm() * fps;
      if (v > max_speed) {
        max_speed = v;
        max_speed_frame = t;
      }
    }
    m["root_speed_max_mps"] = max_speed;
    if (max_speed > max_root_speed_) {
      return StageResult::Drop("root_teleport",
                               "root moves at " + Num(max_speed, 2) + " m/s at frame " +
                                   std::to_string(max_speed_frame) +
                                   " (> max_root_speed_mps = " + Num(max_root_speed_, 2) + ")",
                               m);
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
    auto aa = [&](int t, int j) -> Eigen::Vector3d {
      return motion.poses.block<1, 3>(t, 3 * j).transpose();
    };
    for (int t = 0; t < T; ++t) {
      for (int j : {sj::kLeftKnee, sj::kRightKnee}) {
        const double h = -aa(t, j).x();
        if (h > knee_hyper) knee_hyper = h, knee_frame = t;
      }
      for (int j : {sj::kLeftElbow, sj::kRightElbow}) {
        const double sign = j == sj::kLeftElbow ? -1.0 : 1.0;  // flexion direction on y
        const double h = -sign * aa(t, j).y();
        if (h > elbow_hyper) elbow_hyper = h, elbow_frame = t;
      }
      for (int j : kLimbJoints) {
        const double a = aa(t, j).norm();
        if (a > limb_angle) limb_angle = a, limb_frame = t, limb_joint = j;
      }
      for (int k = 0; k < 4; ++k) {
        const double a = TwistAngle(aa(t, kTwistJoints[k][0]), bone_axis[k]);
        if (a > twist) twist = a, twist_frame = t, twist_joint = kTwistJoints[k][0];
      }
    }
    m["knee_hyperextension_rad"] = knee_hyper;
    m["elbow_hyperextension_rad"] = elbow_hyper;
    m["limb_angle_max_rad"] = limb_angle;
    m["axial_twist_max_rad"] = twist;
    if (knee_hyper > hyperextension_tol_) {
      return StageResult::Drop("twisted_limb",
                               "knee bent backwards by " + Num(knee_hyper) + " rad at frame " +
                                   std::to_string(knee_frame) + " (> " + Num(hyperextension_tol_) +
                                   ")",
                               m);
    }
    if (elbow_hyper > hyperextension_tol_) {
      return StageResult::Drop("twisted_limb",
                               "elbow bent backwards by " + Num(elbow_hyper) + " rad at frame " +
                                   std::to_string(elbow_frame) + " (> " + Num(hyperextension_tol_) +
                                   ")",
                               m);
    }
    if (limb_angle > max_limb_angle_) {
      return StageResult::Drop("twisted_limb",
                               "joint " + std::to_string(limb_joint) + " rotated " +
                                   Num(limb_angle) + " rad at frame " + std::to_string(limb_frame) +
                                   " (> max_limb_angle_rad = " + Num(max_limb_angle_) + ")",
                               m);
    }
    if (twist > max_axial_twist_) {
      return StageResult::Drop("twisted_limb",
                               "joint " + std::to_string(twist_joint) + " twisted " + Num(twist) +
                                   " rad about its bone at frame " + std::to_string(twist_frame) +
                                   " (> max_axial_twist_rad = " + Num(max_axial_twist_) + ")",
                               m);
    }

    // Ground: median over frames of the lowest foot joint height.
    std::vector<double> foot_z(T), body_z(T);
    for (int t = 0; t < T; ++t) {
      double f = std::numeric_limits<double>::infinity();
      for (int j : {sj::kLeftAnkle, sj::kRightAnkle, sj::kLeftFoot, sj::kRightFoot}) {
        f = std::min(f, kp.position(t, j).z());
      }
      double b = std::numeric_limits<double>::infinity();
      for (int j = 0; j < retarget::kSmplxNumBodyJoints; ++j)
        b = std::min(b, kp.position(t, j).z());
      foot_z[t] = f;
      body_z[t] = b;
    }
    const double ground = Median(foot_z);
    m["ground_z_m"] = ground;

    std::vector<bool> airborne(T);
    double float_max = 0;
    for (int t = 0; t < T; ++t) {
      const double h = foot_z[t] - ground;
      airborne[t] = h > float_height_;
      float_max = std::max(float_max, h);
    }
    const double float_s = LongestRun(airborne) / fps;
    m["float_height_max_m"] = float_max;
    m["float_max_s"] = float_s;
    if (float_s > max_float_s_) {
      return StageResult::Drop("floating",
                               "lowest foot joint more than " + Num(float_height_, 2) +
                                   " m above the ground for " + Num(float_s, 2) + " s (> " +
                                   Num(max_float_s_, 2) + " s; highest " + Num(float_max) + " m)",
                               m);
    }

    double pen = 0;
    int pen_frame = 0;
    for (int t = 0; t < T; ++t) {
      if (ground - body_z[t] > pen) pen = ground - body_z[t], pen_frame = t;
    }
    m["penetration_max_m"] = pen;
    if (pen > penetration_) {
      return StageResult::Drop("ground_penetration",
                               "lowest body joint " + Num(pen) + " m below the ground at frame " +
                                   std::to_string(pen_frame) +
                                   " (> penetration_m = " + Num(penetration_) + ")",
                               m);
    }

    // Root jerk (PHUMA): mean over frames of ‖Δ³p_pelvis‖·fps³.
    double jerk_sum = 0;
    for (int t = 0; t + 3 < T; ++t) {
      const Eigen::Vector3d d3 =
          kp.position(t + 3, sj::kPelvis) - 3.0 * kp.position(t + 2, sj::kPelvis) +
          3.0 * kp.position(t + 1, sj::kPelvis) - kp.position(t, sj::kPelvis);
      jerk_sum += d3.norm() * fps * fps * fps;
    }
    const double jerk = T > 3 ? jerk_sum / (T - 3) : 0.0;
    m["root_jerk_mps3"] = jerk;
    if (jerk >= max_root_jerk_) {
      return StageResult::Drop("root_jerk",
                               "mean root jerk " + Num(jerk, 1) +
                                   " m/s^3 (>= max_root_jerk_mps3 = " + Num(max_root_jerk_, 1) +
                                   ")",
                               m);
    }

    double pel_min = std::numeric_limits<double>::infinity(), pel_max = -pel_min;
    int pel_min_frame = 0, pel_max_frame = 0;
    for (int t = 0; t < T; ++t) {
      const double h = kp.position(t, sj::kPelvis).z() - ground;
      if (h < pel_min) pel_min = h, pel_min_frame = t;
      if (h > pel_max) pel_max = h, pel_max_frame = t;
    }
    m["pelvis_height_min_m"] = pel_min;
    m["pelvis_height_max_m"] = pel_max;
    if (pel_min < min_pelvis_height_ || pel_max > max_pelvis_height_) {
      const bool low = pel_min < min_pelvis_height_;
      return StageResult::Drop(
          "pelvis_height",
          "pelvis " + Num(low ? pel_min : pel_max) + " m above the ground at frame " +
              std::to_string(low ? pel_min_frame : pel_max_frame) + ", outside [" +
              Num(min_pelvis_height_, 2) + ", " + Num(max_pelvis_height_, 2) + "] m",
          m);
    }
    return StageResult::Keep(std::move(m));
  }

 private:
  const retarget::SmplxBodyModel* body_model_;
  const int64_t min_frames_;
  const double expected_fps_, fps_tolerance_;
  const double min_audio_rms_, min_audio_overlap_;
  const double max_root_speed_;
  const double hyperextension_tol_, max_limb_angle_, max_axial_twist_;
  const double float_height_, max_float_s_, penetration_;
  const double max_root_jerk_;
  const double min_pelvis_height_, max_pelvis_height_;
};

}  // namespace

curation::StageInfo HumanPlausibilityStageInfo() {
  curation::ParamDecls d;
  d.Int("min_frames", 60, 1, 1000000, "shortest kept sequence (frames)")
      .Double("expected_fps", 30.0, 1.0, 1000.0, "frame rate the corpus must have (BEAT2: 30)")
      .Double("fps_tolerance", 0.01, 0.0, 100.0, "allowed |fps - expected_fps|")
      .Double("min_audio_rms", 1e-4, 0.0, 1.0, "audio RMS below this is silent (1e-4 = -80 dBFS)")
      .Double("min_audio_overlap", 0.9, 0.0, 1.0,
              "smallest fraction of the motion's duration that must have audio under it")
      .Double("max_root_speed_mps", 5.0, 0.1, 100.0, "fastest plausible pelvis speed (m/s)")
      .Double("hyperextension_tolerance_rad", 0.35, 0.0, 3.2,
              "knee/elbow bent against its flexion direction by more than this is twisted")
      .Double("max_limb_angle_rad", 2.5, 0.0, 3.2,
              "largest local rotation angle |axis-angle| of a hip/knee/ankle/shoulder/elbow/wrist")
      .Double("max_axial_twist_rad", 2.0, 0.0, 3.2,
              "largest twist of an upper arm / thigh about its own bone (human range < ~1.7)")
      .Double("float_height_m", 0.2, 0.0, 10.0,
              "lowest foot joint this far above the ground counts as airborne (ProtoMotions 0.2)")
      .Double("max_float_s", 1.0, 0.0, 60.0, "longest time the body may be airborne (s)")
      .Double("penetration_m", 0.05, 0.0, 10.0,
              "lowest body joint this far below the ground is penetration (ProtoMotions 0.05)")
      .Double("max_root_jerk_mps3", 50.0, 0.0, 1e6, "mean pelvis jerk limit (PHUMA 50 m/s^3)")
      .Double("min_pelvis_height_m", 0.6, 0.0, 10.0, "lowest pelvis height above ground (PHUMA)")
      .Double("max_pelvis_height_m", 1.5, 0.0, 10.0, "highest pelvis height above ground (PHUMA)");
  return {"human_plausibility",
          "drop sequences with broken, implausible human motion or missing/unusable audio",
          std::move(d),
          [](const Params& p, const curation::JobResources& r) {
            return std::make_unique<HumanPlausibilityStage>(p, r);
          },
          {"load"}};
}

}  // namespace ikeer::filters
