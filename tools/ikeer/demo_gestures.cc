#include "tools/ikeer/demo_gestures.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "io/audio_features.h"
#include "io/error.h"
#include "retarget/human_fk.h"
#include "retarget/rotation.h"
#include "retarget/smplx_skeleton.h"

namespace ikeer::demo {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using retarget::SmplxSkeleton;
namespace sj = retarget::smplx_joint;

Matrix3d Rx(double a) { return Eigen::AngleAxisd(a, Vector3d::UnitX()).toRotationMatrix(); }
Matrix3d Ry(double a) { return Eigen::AngleAxisd(a, Vector3d::UnitY()).toRotationMatrix(); }
Matrix3d Rz(double a) { return Eigen::AngleAxisd(a, Vector3d::UnitZ()).toRotationMatrix(); }

// A smooth random signal of roughly unit amplitude: three sinusoids with random frequencies in
// [lo_hz, hi_hz] and random phases (cheap, band-limited, and exactly repeatable).
class SmoothNoise {
 public:
  SmoothNoise(DemoRandom& rng, double lo_hz, double hi_hz) {
    for (int k = 0; k < 3; ++k) {
      f_[k] = rng.Uniform(lo_hz, hi_hz);
      phase_[k] = rng.Uniform(0.0, 2.0 * M_PI);
    }
  }
  double operator()(double t) const {
    return (std::sin(2.0 * M_PI * f_[0] * t + phase_[0]) +
            0.6 * std::sin(2.0 * M_PI * f_[1] * t + phase_[1]) +
            0.4 * std::sin(2.0 * M_PI * f_[2] * t + phase_[2])) /
           2.0;
  }

 private:
  std::array<double, 3> f_{}, phase_{};
};

// Centred moving average over 2·half + 1 samples (fewer at the ends).
std::vector<double> MovingAverage(const std::vector<double>& x, int half) {
  const int n = static_cast<int>(x.size());
  std::vector<double> prefix(n + 1, 0.0), out(n);
  for (int i = 0; i < n; ++i) prefix[i + 1] = prefix[i] + x[i];
  for (int i = 0; i < n; ++i) {
    const int a = std::max(0, i - half), b = std::min(n, i + half + 1);
    out[i] = (prefix[b] - prefix[a]) / (b - a);
  }
  return out;
}

double Percentile(std::vector<double> x, double q) {
  std::sort(x.begin(), x.end());
  const double pos = q * (x.size() - 1);
  const size_t i = static_cast<size_t>(pos);
  const size_t j = std::min(i + 1, x.size() - 1);
  return x[i] + (pos - i) * (x[j] - x[i]);
}

// Exact IK of one SMPL-X leg (hip 3 DoF, knee 1 DoF about its x axis, ankle 3 DoF) for a given
// pelvis pose, ankle target and foot orientation, in the SMPL-X world frame S.
class LegSolver {
 public:
  LegSolver(const SmplxSkeleton& skeleton, int knee, int ankle)
      : o_HK_(skeleton.rest_offset(knee)), o_KA_(skeleton.rest_offset(ankle)) {
    // |o_HK + Rx(θ) o_KA| is largest when Rx(θ) turns o_KA's (y, z) part onto o_HK's.
    theta_straight_ = std::remainder(
        std::atan2(o_HK_.z(), o_HK_.y()) - std::atan2(o_KA_.z(), o_KA_.y()), 2.0 * M_PI);
  }

  double Reach(double theta) const { return (o_HK_ + Rx(theta) * o_KA_).norm(); }
  double max_reach() const { return Reach(theta_straight_); }

  // The knee flexion (≥ the straight-leg angle) at which hip and ankle are `d` apart; Reach is
  // strictly decreasing there, so bisection is exact to double precision.
  double KneeForDistance(double d) const {
    double lo = theta_straight_, hi = 2.5;
    if (d >= Reach(lo)) return lo;
    for (int it = 0; it < 100; ++it) {
      const double mid = 0.5 * (lo + hi);
      (Reach(mid) > d ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  }

  struct Solution {
    Vector3d hip_aa, knee_aa, ankle_aa;  // local axis-angles (SMPL-X pose entries)
    double miss_m = 0.0;                 // |ankle − target| (0 unless out of reach)
  };

  // R_SP: pelvis orientation; p_SH: hip joint position; p_SA: ankle target; R_SA: wanted ankle
  // (foot) orientation — all in S.
  Solution Solve(const Matrix3d& R_SP, const Vector3d& p_SH, const Vector3d& p_SA,
                 const Matrix3d& R_SA) const {
    const Vector3d p_HA_S = p_SA - p_SH;
    const double theta = KneeForDistance(p_HA_S.norm());
    const Vector3d v_H = o_HK_ + Rx(theta) * o_KA_;  // hip → ankle in the hip's frame
    // The minimal rotation carrying the (pelvis-rotated) leg onto the target keeps the knee
    // pointing where the pelvis faces.
    const Matrix3d Q = Eigen::Quaterniond::FromTwoVectors(R_SP * v_H, p_HA_S).toRotationMatrix();
    const Matrix3d R_SHip = Q * R_SP;
    const Matrix3d R_SKnee = R_SHip * Rx(theta);
    Solution s;
    s.hip_aa = retarget::RotationToAxisAngle(R_SP.transpose() * R_SHip);
    s.knee_aa = Vector3d(theta, 0.0, 0.0);
    s.ankle_aa = retarget::RotationToAxisAngle(R_SKnee.transpose() * R_SA);
    s.miss_m = (p_SH + R_SHip * v_H - p_SA).norm();
    return s;
  }

 private:
  Vector3d o_HK_, o_KA_;  // rest offsets hip → knee, knee → ankle (S, at zero pose)
  double theta_straight_ = 0.0;
};

void SetJoint(Eigen::MatrixXd* poses, int t, int j, const Vector3d& aa) {
  poses->block<1, 3>(t, 3 * j) = aa.transpose();
}

Vector3d Aa(const Matrix3d& R) { return retarget::RotationToAxisAngle(R); }

// One value per frame: the centred-difference speed of the stacked wrist positions.
Eigen::VectorXd WristEnergy(const retarget::HumanKeypoints& kp) {
  const int T = kp.num_frames();
  Eigen::VectorXd e(T);
  for (int t = 0; t < T; ++t) {
    const int a = std::max(0, t - 1), b = std::min(T - 1, t + 1);
    const double dt = (b - a) / kp.fps();
    double sq = 0.0;
    for (int j : {sj::kLeftWrist, sj::kRightWrist}) {
      sq += ((kp.position(b, j) - kp.position(a, j)) / dt).squaredNorm();
    }
    e[t] = std::sqrt(sq);
  }
  return e;
}

double Ncc(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  const Eigen::ArrayXd za = a.array() - a.mean(), zb = b.array() - b.mean();
  const double sa = std::sqrt(za.square().mean()), sb = std::sqrt(zb.square().mean());
  if (sa < 1e-12 || sb < 1e-12) return 0.0;
  return (za * zb).mean() / (sa * sb);
}

}  // namespace

GestureStyle RandomGestureStyle(DemoRandom& rng) {
  GestureStyle s;
  s.lag_s = rng.Uniform(0.10, 0.20);
  s.right_handed = rng.Bernoulli(0.8);
  s.beat_hz = rng.Uniform(1.8, 2.6);
  s.amplitude = rng.Uniform(0.8, 1.2);
  s.sway_m = rng.Uniform(0.025, 0.045);
  s.sway_period_s = rng.Uniform(3.5, 7.0);
  s.toe_out_rad = rng.Uniform(0.05, 0.18);
  s.x_m = rng.Uniform(-0.25, 0.25);
  s.z_m = rng.Uniform(-0.25, 0.25);
  return s;
}

DemoMotion GenerateTalkingMotion(const SpeechTrack& speech, int frames, const GestureStyle& style,
                                 uint64_t seed) {
  Check(frames >= 3, "GenerateTalkingMotion: need at least 3 frames");
  const int T = frames;
  const double fps = kDemoFps;
  const SmplxSkeleton& skeleton = SmplxSkeleton::Neutral();
  auto J = [&](int j) -> const Vector3d& { return skeleton.rest_position(j); };
  DemoRandom rng(seed);

  // --- The drive: the audio energy envelope, normalised, delayed, smoothed. ---
  const Eigen::VectorXd E_a = io::EnergyEnvelope(io::MelPowerAtFrames(speech.audio, T, fps));
  std::vector<double> e(E_a.data(), E_a.data() + T);
  const double lo = Percentile(e, 0.10), hi = Percentile(e, 0.95);
  const double span = std::max(hi - lo, 1e-6);
  std::vector<double> now(T), lagged(T, 0.0);
  for (int i = 0; i < T; ++i) now[i] = std::clamp((e[i] - lo) / span, 0.0, 1.0);
  const int lag = static_cast<int>(std::lround(style.lag_s * fps));
  for (int i = lag; i < T; ++i) lagged[i] = now[i - lag];
  const std::vector<double> fast = MovingAverage(lagged, 1);
  const std::vector<double> slow = MovingAverage(lagged, 15);
  const std::vector<double> mouth = MovingAverage(now, 1);

  // Nods: a short pitch pulse after every syllable onset, large on stressed ones.
  double max_amp = 1e-9;
  for (const Syllable& s : speech.syllables) max_amp = std::max(max_amp, s.amplitude);
  std::vector<double> nod(T, 0.0);
  for (const Syllable& s : speech.syllables) {
    const double a = (s.stressed ? 0.14 : 0.03) * std::min(1.0, s.amplitude / max_amp);
    const double tc = s.start_s + 0.06 + style.lag_s;
    const int i0 = std::max(0, static_cast<int>((tc - 0.4) * fps));
    const int i1 = std::min(T, static_cast<int>((tc + 0.4) * fps) + 1);
    for (int i = i0; i < i1; ++i) {
      const double x = (i / fps - tc) / 0.09;
      nod[i] += a * std::exp(-0.5 * x * x);
    }
  }

  // --- Slow idle and noise sources (drawn in a fixed order). ---
  const SmoothNoise n_sway2(rng, 0.05, 0.12), n_fwd(rng, 0.04, 0.10), n_bob(rng, 0.1, 0.3);
  const SmoothNoise n_jitter_x(rng, 0.3, 1.0), n_jitter_z(rng, 0.3, 1.0);
  const SmoothNoise n_yaw(rng, 0.03, 0.10), n_pitch(rng, 0.05, 0.2);
  const SmoothNoise n_spine_roll(rng, 0.05, 0.2), n_spine_yaw(rng, 0.05, 0.25);
  const SmoothNoise n_spine_pitch(rng, 0.05, 0.2);
  const SmoothNoise n_head_yaw(rng, 0.1, 0.5), n_head_roll(rng, 0.05, 0.2);
  const SmoothNoise n_head_pitch(rng, 0.05, 0.25);
  const SmoothNoise n_gain_r(rng, 0.3, 1.5), n_gain_l(rng, 0.3, 1.5);
  const SmoothNoise n_elbow_r(rng, 0.1, 0.5), n_elbow_l(rng, 0.1, 0.5);
  const SmoothNoise n_wrist_r(rng, 0.2, 0.8), n_wrist_l(rng, 0.2, 0.8);
  const SmoothNoise n_shoulder_r(rng, 0.1, 0.4), n_shoulder_l(rng, 0.1, 0.4);
  std::array<SmoothNoise, 9> n_face{
      SmoothNoise(rng, 0.1, 0.6), SmoothNoise(rng, 0.1, 0.6), SmoothNoise(rng, 0.1, 0.6),
      SmoothNoise(rng, 0.1, 0.6), SmoothNoise(rng, 0.1, 0.6), SmoothNoise(rng, 0.1, 0.6),
      SmoothNoise(rng, 0.1, 0.6), SmoothNoise(rng, 0.1, 0.6), SmoothNoise(rng, 0.1, 0.6)};
  const double sway_phase = rng.Uniform(0.0, 2.0 * M_PI);
  double phase_r = rng.Uniform(0.0, 2.0 * M_PI), phase_l = rng.Uniform(0.0, 2.0 * M_PI);
  const double tempo_l = rng.Uniform(0.85, 1.15);
  const double dom = 1.0, sub = rng.Uniform(0.45, 0.7);  // dominant / other hand gain
  const double gain_r = style.amplitude * (style.right_handed ? dom : sub);
  const double gain_l = style.amplitude * (style.right_handed ? sub : dom);
  const double finger_curl = rng.Uniform(0.12, 0.3);
  // Beat-stroke size, chosen so that the mean speeds match BEAT2's order of magnitude
  // (metrics.md, mean_vel): wrists ≈ 0.3 m/s (BEAT2 0.25–0.27), elbows ≈ 0.11 (0.16). The trunk
  // is calmer than BEAT2's (pelvis ≈ 0.02 m/s vs 0.08): these speakers never step.
  constexpr double kStroke = 0.4;

  // --- The stance: ankle targets and the base pelvis height for a slight knee bend. ---
  const LegSolver left_leg(skeleton, sj::kLeftKnee, sj::kLeftAnkle);
  const LegSolver right_leg(skeleton, sj::kRightKnee, sj::kRightAnkle);
  const Matrix3d R_S_left_foot = Ry(style.toe_out_rad);  // toes turned out (+X for left)
  const Matrix3d R_S_right_foot = Ry(-style.toe_out_rad);
  const double kKneeBend = 0.30;  // rad at the base stance
  auto AnkleTarget = [&](int ankle, int foot, const Matrix3d& R_S_foot, double widen) {
    Vector3d p = J(ankle) - J(sj::kPelvis);
    p.x() += widen + style.x_m;
    p.z() += style.z_m;
    // Height: the foot joint (the lower one of the foot) exactly on the floor.
    p.y() = kDemoFloorHeight - (R_S_foot * (J(foot) - J(ankle))).y();
    return p;
  };
  const Vector3d p_S_left_ankle = AnkleTarget(sj::kLeftAnkle, sj::kLeftFoot, R_S_left_foot, 0.015);
  const Vector3d p_S_right_ankle =
      AnkleTarget(sj::kRightAnkle, sj::kRightFoot, R_S_right_foot, -0.015);
  auto BasePelvisHeight = [&](const LegSolver& leg, int hip, const Vector3d& p_SA) {
    const Vector3d o_PH = J(hip) - J(sj::kPelvis);
    const double d = leg.Reach(kKneeBend);
    const Eigen::Vector2d horizontal(style.x_m + o_PH.x() - p_SA.x(),
                                     style.z_m + o_PH.z() - p_SA.z());
    return p_SA.y() + std::sqrt(d * d - horizontal.squaredNorm()) - o_PH.y();
  };
  const double pelvis_y = 0.5 * (BasePelvisHeight(left_leg, sj::kLeftHip, p_S_left_ankle) +
                                 BasePelvisHeight(right_leg, sj::kRightHip, p_S_right_ankle));

  DemoMotion out;
  io::SmplxMotion& m = out.motion;
  m.fps = fps;
  m.poses = Eigen::MatrixXd::Zero(T, retarget::kSmplxPoseSize);
  m.trans = Eigen::MatrixXd::Zero(T, 3);
  m.betas = Eigen::VectorXd::Zero(300);
  out.expressions = Eigen::MatrixXd::Zero(T, 100);
  double worst_miss = 0.0;

  for (int i = 0; i < T; ++i) {
    const double t = i / fps;
    const double f = fast[i], s = slow[i];

    // Pelvis: weight shift sideways with a matching roll, a little forward drift and bob
    // (only ever downwards, so the legs stay within reach).
    const double sway =
        style.sway_m *
            (0.8 * std::sin(2.0 * M_PI * t / style.sway_period_s + sway_phase) + 0.2 * n_sway2(t)) +
        0.004 * n_jitter_x(t);
    const double fwd = 0.012 * n_fwd(t) + 0.004 * n_jitter_z(t);
    const double bob =
        -0.002 * (1.0 + n_bob(t)) - 0.004 * (sway / style.sway_m) * (sway / style.sway_m);
    const Vector3d p_S_pelvis(style.x_m + sway, pelvis_y + bob, style.z_m + fwd);
    const double pelvis_roll = 0.5 * sway;
    const Matrix3d R_SP = Ry(0.04 * n_yaw(t)) * Rz(pelvis_roll) * Rx(0.01 * n_pitch(t));
    m.trans.row(i) = (p_S_pelvis - J(sj::kPelvis)).transpose();
    SetJoint(&m.poses, i, sj::kPelvis, Aa(R_SP));

    // Legs: exact IK onto the fixed ankle targets.
    for (int side = 0; side < 2; ++side) {
      const bool left = side == 0;
      const int hip = left ? sj::kLeftHip : sj::kRightHip;
      const LegSolver& leg = left ? left_leg : right_leg;
      const Vector3d p_SH = p_S_pelvis + R_SP * (J(hip) - J(sj::kPelvis));
      const LegSolver::Solution sol = leg.Solve(R_SP, p_SH, left ? p_S_left_ankle : p_S_right_ankle,
                                                left ? R_S_left_foot : R_S_right_foot);
      worst_miss = std::max(worst_miss, sol.miss_m);
      SetJoint(&m.poses, i, hip, sol.hip_aa);
      SetJoint(&m.poses, i, left ? sj::kLeftKnee : sj::kRightKnee, sol.knee_aa);
      SetJoint(&m.poses, i, left ? sj::kLeftAnkle : sj::kRightAnkle, sol.ankle_aa);
    }

    // Spine: upright over the rolled pelvis, leaning in a little while talking, twisting with
    // the dominant hand's strokes.
    phase_r += 2.0 * M_PI * style.beat_hz * (0.7 + 0.6 * s) / fps;
    phase_l += 2.0 * M_PI * style.beat_hz * tempo_l * (0.7 + 0.6 * s) / fps;
    // Each stroke has an in-phase part (elbow and forward raise: the beat itself) and a
    // quadrature part (the arm swinging a little sideways), so the hand traces a narrow loop
    // and its speed follows the energy instead of rippling to zero twice per beat.
    const double drive_r = gain_r * f * (1.0 + 0.25 * n_gain_r(t));
    const double drive_l = gain_l * f * (1.0 + 0.25 * n_gain_l(t));
    const double stroke_r = drive_r * 0.5 * (1.0 - std::cos(phase_r));
    const double stroke_l = drive_l * 0.5 * (1.0 - std::cos(phase_l));
    const double swing_r = drive_r * 0.5 * std::sin(phase_r);
    const double swing_l = drive_l * 0.5 * std::sin(phase_l);
    const double spine_pitch =
        0.02 + 0.03 * s + 0.02 * (stroke_r + stroke_l) + 0.01 * n_spine_pitch(t);
    const double spine_roll = -pelvis_roll / 3.0 + 0.012 * n_spine_roll(t);
    const double spine_yaw = 0.02 * n_spine_yaw(t) + 0.03 * (stroke_r - stroke_l);
    for (int j : {sj::kSpine1, sj::kSpine2, sj::kSpine3}) {
      SetJoint(&m.poses, i, j, Aa(Rx(spine_pitch / 3.0) * Rz(spine_roll) * Ry(spine_yaw / 3.0)));
    }

    // Head and neck: nods at stressed syllables, looking around slowly.
    const double head_pitch = 0.05 + nod[i] + 0.03 * n_head_pitch(t);
    const double head_yaw = 0.15 * n_head_yaw(t);
    const double head_roll = 0.04 * n_head_roll(t);
    SetJoint(&m.poses, i, sj::kNeck,
             Aa(Rx(0.4 * head_pitch) * Ry(0.4 * head_yaw) * Rz(0.4 * head_roll)));
    SetJoint(&m.poses, i, sj::kHead,
             Aa(Rx(0.6 * head_pitch) * Ry(0.6 * head_yaw) * Rz(0.6 * head_roll)));
    SetJoint(&m.poses, i, sj::kJaw, Vector3d(0.02 + 0.18 * mouth[i], 0.0, 0.0));

    // Arms. Left arm rests along +X, right along −X: rotating about +Z by ∓down brings them to
    // the sides; Rx(−α) then raises them forward; the elbow flexes about its own y axis
    // (forearm towards +Z), with opposite signs left and right.
    for (int side = 0; side < 2; ++side) {
      const bool left = side == 0;
      const double sign = left ? -1.0 : 1.0;  // mirror: left uses negative z / y rotations
      const double stroke = left ? stroke_l : stroke_r;
      const double swing = left ? swing_l : swing_r;
      const SmoothNoise& ne = left ? n_elbow_l : n_elbow_r;
      const SmoothNoise& nw = left ? n_wrist_l : n_wrist_r;
      const SmoothNoise& ns = left ? n_shoulder_l : n_shoulder_r;
      const double g = left ? gain_l : gain_r;
      const double down = 1.30 - 0.10 * s * g - kStroke * 0.36 * swing + 0.02 * ns(t);
      const double forward = 0.12 + 0.28 * s * g + kStroke * 0.20 * stroke + 0.03 * ns(t + 17.0);
      const double elbow = 0.30 + 0.55 * s * g + kStroke * 0.55 * stroke + 0.04 * ne(t);
      const double wrist_flex = kStroke * 0.12 * stroke + 0.05 * nw(t);
      const double collar = 0.03 + kStroke * 0.05 * stroke;
      SetJoint(&m.poses, i, left ? sj::kLeftCollar : sj::kRightCollar, Aa(Rz(-sign * collar)));
      SetJoint(&m.poses, i, left ? sj::kLeftShoulder : sj::kRightShoulder,
               Aa(Rx(-forward) * Rz(sign * down)));
      SetJoint(&m.poses, i, left ? sj::kLeftElbow : sj::kRightElbow,
               Vector3d(0.0, sign * elbow, 0.0));
      SetJoint(&m.poses, i, left ? sj::kLeftWrist : sj::kRightWrist,
               Aa(Rz(sign * wrist_flex) * Ry(0.04 * nw(t + 5.0))));
    }

    // Relaxed fingers: every finger joint but the thumbs curls towards the palm (−Y at rest),
    // i.e. about −Z on the left hand and +Z on the right.
    for (int k = 0; k < 12; ++k) {
      const double curl = finger_curl * (1.0 + 0.3 * (k % 3));
      SetJoint(&m.poses, i, sj::kLeftHandFirst + k, Vector3d(0.0, 0.0, -curl));
      SetJoint(&m.poses, i, sj::kRightHandFirst + k, Vector3d(0.0, 0.0, curl));
    }

    // Face: the first expression coefficient opens the mouth with the energy.
    out.expressions(i, 0) = 1.5 * (mouth[i] - 0.3);
    for (int k = 1; k < 10; ++k) out.expressions(i, k) = 0.4 / std::sqrt(k) * n_face[k - 1](t);
  }
  Check(worst_miss < 1e-6,
        "GenerateTalkingMotion: internal error: a leg target was out of reach (" +
            std::to_string(worst_miss) + " m)");

  PlaceOnFloor(&m, kDemoFloorHeight);
  out.ncc_wrist_speed_vs_audio = WristSpeedAudioNcc(m, speech.audio);
  return out;
}

void PlaceOnFloor(io::SmplxMotion* motion, double floor_height) {
  const retarget::HumanKeypoints kp = retarget::ComputeHumanKeypoints(
      *motion, SmplxSkeleton::Neutral(), retarget::HumanFkOptions::BodyOnly());
  for (int t = 0; t < kp.num_frames(); ++t) {
    double lowest = kp.position(t, sj::kLeftAnkle).z();  // robot Z = SMPL-X Y
    for (int j : {sj::kRightAnkle, sj::kLeftFoot, sj::kRightFoot}) {
      lowest = std::min(lowest, kp.position(t, j).z());
    }
    motion->trans(t, 1) += floor_height - lowest;
  }
}

double WristSpeedAudioNcc(const io::SmplxMotion& motion, const io::Audio& audio) {
  const retarget::HumanKeypoints kp = retarget::ComputeHumanKeypoints(
      motion, SmplxSkeleton::Neutral(), retarget::HumanFkOptions::BodyOnly());
  const Eigen::VectorXd E_m = WristEnergy(kp);
  const Eigen::VectorXd E_a =
      io::EnergyEnvelope(io::MelPowerAtFrames(audio, motion.frames(), motion.fps));
  return Ncc(E_m, E_a);
}

}  // namespace ikeer::demo
