#include "tools/ikeer/demo_defects.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "io/error.h"
#include "retarget/rotation.h"
#include "retarget/smplx_skeleton.h"

namespace ikeer::demo {
namespace {

namespace sj = retarget::smplx_joint;

// Raised-cosine fade: 0 at x <= 0, 1 at x >= 1.
double Fade(double x) {
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 1.0;
  return 0.5 - 0.5 * std::cos(M_PI * x);
}

// How much of the defect is in effect at frame i: 1 on the plateau [start, end), cosine ramps
// of `ramp` frames on either side, 0 elsewhere.
double Weight(int i, int start, int end, int ramp) {
  if (i >= start && i < end) return 1.0;
  if (ramp <= 0) return 0.0;
  if (i < start) return Fade(static_cast<double>(i - (start - ramp)) / ramp);
  return Fade(static_cast<double>(end + ramp - 1 - i) / ramp);
}

// A plateau of about `seconds` (at most 60 % of the motion minus the ramps) placed at random
// with its ramps inside the middle 80 % of the motion.
void PlacePlateau(int frames, double fps, double seconds, int ramp, DemoRandom& rng,
                  DefectRecord* r) {
  const int margin = frames / 10;
  const int longest = std::max(1, static_cast<int>(0.6 * frames) - 2 * ramp);
  const int length = std::clamp(static_cast<int>(std::lround(seconds * fps)), 1, longest);
  const int first = margin + ramp;
  const int last = std::max(first, frames - margin - ramp - length);
  r->frame_start = rng.UniformInt(first, last);
  r->frame_end = r->frame_start + length;
  r->ramp_s = ramp / fps;
}

std::string Fixed(double v, int digits) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << v;
  return s.str();
}

std::string FrameSpan(const DefectRecord& r, double fps) {
  return "frames [" + std::to_string(r.frame_start) + ", " + std::to_string(r.frame_end) + ") (" +
         Fixed(r.frame_start / fps, 2) + "–" + Fixed(r.frame_end / fps, 2) + " s)";
}

}  // namespace

const char* DefectName(DefectKind kind) {
  switch (kind) {
    case DefectKind::kFloating:
      return "floating";
    case DefectKind::kGroundPenetration:
      return "ground_penetration";
    case DefectKind::kTwistedLimb:
      return "twisted_limb";
    case DefectKind::kNanFrames:
      return "nan_frames";
    case DefectKind::kRootTeleport:
      return "root_teleport";
    case DefectKind::kTruncatedNpz:
      return "truncated_npz";
    case DefectKind::kMissingAudio:
      return "missing_audio";
    case DefectKind::kLengthMismatch:
      return "length_mismatch";
  }
  return "unknown";
}

std::vector<DefectKind> AllDefectKinds() {
  return {DefectKind::kFloating,     DefectKind::kGroundPenetration, DefectKind::kTwistedLimb,
          DefectKind::kNanFrames,    DefectKind::kRootTeleport,      DefectKind::kTruncatedNpz,
          DefectKind::kMissingAudio, DefectKind::kLengthMismatch};
}

bool IsFileLevelDefect(DefectKind kind) {
  return kind == DefectKind::kTruncatedNpz || kind == DefectKind::kMissingAudio ||
         kind == DefectKind::kLengthMismatch;
}

DefectRecord ApplyMotionDefect(DefectKind kind, int variant, io::SmplxMotion* motion,
                               DemoRandom& rng) {
  Check(!IsFileLevelDefect(kind),
        std::string("ApplyMotionDefect: '") + DefectName(kind) + "' is a file-level defect");
  const int T = motion->frames();
  const double fps = motion->fps;
  Check(T >= static_cast<int>(6.0 * fps), "ApplyMotionDefect: the motion must be at least 6 s");
  DefectRecord r;
  r.kind = kind;
  Eigen::MatrixXd& poses = motion->poses;
  Eigen::MatrixXd& trans = motion->trans;

  switch (kind) {
    case DefectKind::kFloating: {
      const int ramp = static_cast<int>(std::lround(0.5 * fps));
      PlacePlateau(T, fps, rng.Uniform(1.8, 3.0), ramp, rng, &r);
      r.magnitude = rng.Uniform(0.30, 0.50);
      r.magnitude_unit = "m";
      for (int i = 0; i < T; ++i)
        trans(i, 1) += r.magnitude * Weight(i, r.frame_start, r.frame_end, ramp);
      r.detail = "whole body raised " + Fixed(r.magnitude, 3) + " m above the floor on " +
                 FrameSpan(r, fps) + ", " + Fixed(r.ramp_s, 2) + " s ramps";
      break;
    }
    case DefectKind::kGroundPenetration: {
      const int ramp = static_cast<int>(std::lround(0.4 * fps));
      PlacePlateau(T, fps, rng.Uniform(1.0, 2.5), ramp, rng, &r);
      r.magnitude = rng.Uniform(0.15, 0.25);
      r.magnitude_unit = "m";
      for (int i = 0; i < T; ++i)
        trans(i, 1) -= r.magnitude * Weight(i, r.frame_start, r.frame_end, ramp);
      r.detail = "whole body lowered " + Fixed(r.magnitude, 3) + " m, feet below the floor on " +
                 FrameSpan(r, fps) + ", " + Fixed(r.ramp_s, 2) + " s ramps";
      break;
    }
    case DefectKind::kTwistedLimb: {
      const int ramp = static_cast<int>(std::lround(0.2 * fps));
      PlacePlateau(T, fps, rng.Uniform(1.0, 2.5), ramp, rng, &r);
      const bool left = rng.Bernoulli(0.5);
      const std::string side = left ? "left" : "right";
      r.magnitude_unit = "rad";
      switch (((variant % 3) + 3) % 3) {
        case 0: {  // elbow hyperextended: flexion about y has sign −1 (left) / +1 (right)
          r.limb = "elbow_backwards";
          r.magnitude = rng.Uniform(0.7, 1.2);
          const int j = left ? sj::kLeftElbow : sj::kRightElbow;
          const double flex_sign = left ? -1.0 : 1.0;
          for (int i = 0; i < T; ++i) {
            const double w = Weight(i, r.frame_start, r.frame_end, ramp);
            poses(i, 3 * j + 1) = (1.0 - w) * poses(i, 3 * j + 1) - w * flex_sign * r.magnitude;
          }
          r.detail = side + " elbow bent backwards by " + Fixed(r.magnitude, 3) + " rad on " +
                     FrameSpan(r, fps);
          break;
        }
        case 1: {  // knee hyperextended: flexion is +x
          r.limb = "knee_backwards";
          r.magnitude = rng.Uniform(0.5, 0.9);
          const int j = left ? sj::kLeftKnee : sj::kRightKnee;
          for (int i = 0; i < T; ++i) {
            const double w = Weight(i, r.frame_start, r.frame_end, ramp);
            poses(i, 3 * j) = (1.0 - w) * poses(i, 3 * j) - w * r.magnitude;
          }
          r.detail = side + " knee bent backwards by " + Fixed(r.magnitude, 3) + " rad on " +
                     FrameSpan(r, fps) + " (that foot leaves its place)";
          break;
        }
        default: {  // the upper arm twisted about its own bone axis by more than half a turn
          r.limb = "arm_axial_twist";
          r.magnitude = rng.Uniform(3.5, 4.4);
          const int shoulder = left ? sj::kLeftShoulder : sj::kRightShoulder;
          const int elbow = left ? sj::kLeftElbow : sj::kRightElbow;
          const Eigen::Vector3d axis =
              retarget::SmplxSkeleton::Neutral().rest_offset(elbow).normalized();
          for (int i = 0; i < T; ++i) {
            const double w = Weight(i, r.frame_start, r.frame_end, ramp);
            if (w == 0.0) continue;
            const Eigen::Vector3d aa = poses.block<1, 3>(i, 3 * shoulder).transpose();
            const Eigen::Matrix3d R = retarget::AxisAngleToRotation(aa) *
                                      Eigen::AngleAxisd(w * r.magnitude, axis).toRotationMatrix();
            poses.block<1, 3>(i, 3 * shoulder) = retarget::RotationToAxisAngle(R).transpose();
          }
          r.detail = side + " upper arm rotated " + Fixed(r.magnitude, 3) + " rad (" +
                     Fixed(r.magnitude * 180.0 / M_PI, 0) + "°) about its own axis on " +
                     FrameSpan(r, fps);
          break;
        }
      }
      break;
    }
    case DefectKind::kNanFrames: {
      const int count = rng.UniformInt(5, 20);
      r.frame_start = rng.UniformInt(T / 10, T - T / 10 - count);
      r.frame_end = r.frame_start + count;
      r.magnitude = count;
      r.magnitude_unit = "frames";
      const double nan = std::numeric_limits<double>::quiet_NaN();
      for (int i = r.frame_start; i < r.frame_end; ++i) {
        poses.row(i).setConstant(nan);
        trans.row(i).setConstant(nan);
      }
      r.detail = "poses and trans are NaN on " + FrameSpan(r, fps);
      break;
    }
    case DefectKind::kRootTeleport: {
      const int count = rng.UniformInt(1, 8);
      r.frame_start = rng.UniformInt(T / 10, T - T / 10 - count);
      r.frame_end = r.frame_start + count;
      r.magnitude = rng.Uniform(1.2, 2.0);
      r.magnitude_unit = "m";
      const double heading = rng.Uniform(0.0, 2.0 * M_PI);
      for (int i = r.frame_start; i < r.frame_end; ++i) {
        trans(i, 0) += r.magnitude * std::cos(heading);
        trans(i, 2) += r.magnitude * std::sin(heading);
      }
      r.detail = "root translation jumps " + Fixed(r.magnitude, 3) +
                 " m horizontally and back on " + FrameSpan(r, fps);
      break;
    }
    default:
      break;
  }
  return r;
}

DefectRecord ApplyFileDefect(DefectKind kind, int frames, double fps, SequenceFiles* files,
                             DemoRandom& rng) {
  Check(IsFileLevelDefect(kind),
        std::string("ApplyFileDefect: '") + DefectName(kind) + "' is a motion-level defect");
  DefectRecord r;
  r.kind = kind;
  r.frame_start = 0;
  r.frame_end = frames;
  switch (kind) {
    case DefectKind::kTruncatedNpz: {
      r.magnitude = rng.Uniform(0.35, 0.70);
      r.magnitude_unit = "fraction of the file's bytes kept";
      const size_t full = files->npz_bytes.size();
      const size_t kept = static_cast<size_t>(r.magnitude * static_cast<double>(full));
      files->npz_bytes.resize(kept);
      r.detail = "the .npz is cut after " + std::to_string(kept) + " of " + std::to_string(full) +
                 " bytes";
      break;
    }
    case DefectKind::kMissingAudio:
      files->write_audio = false;
      r.magnitude = 1.0;
      r.magnitude_unit = "fraction of the motion without audio";
      r.detail = "no wave16k/<id>.wav";
      break;
    case DefectKind::kLengthMismatch: {
      r.magnitude = rng.Uniform(0.30, 0.45);
      r.magnitude_unit = "audio duration / motion duration";
      const int rate = files->audio.sample_rate;
      const int64_t keep = static_cast<int64_t>(std::llround(r.magnitude * frames / fps * rate));
      files->audio.samples.resize(
          std::min<size_t>(files->audio.samples.size(), static_cast<size_t>(keep)));
      // The frames whose time lies beyond the end of the audio.
      const double audio_s = static_cast<double>(files->audio.samples.size()) / rate;
      r.magnitude = audio_s / (frames / fps);
      r.frame_start = std::min(frames, static_cast<int>(std::ceil(audio_s * fps)));
      r.frame_end = frames;
      r.detail = "audio cut to " + Fixed(audio_s, 3) + " s for " + Fixed(frames / fps, 3) +
                 " s of motion; no audio on " + FrameSpan(r, fps);
      break;
    }
    default:
      break;
  }
  return r;
}

}  // namespace ikeer::demo
