#include "curation/eval/eval_motion.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "curation/run_layout.h"
#include "curation/sample_trajectory.h"
#include "io/error.h"
#include "io/json_file.h"
#include "io/npy.h"
#include "io/onsets.h"
#include "io/tar_writer.h"
#include "retarget/keypoint_map.h"
#include "retarget/robot_description.h"
#include "retarget/robot_kinematics.h"
#include "retarget/trajectory_fk.h"

namespace ikeer::curation {
using nlohmann::json;

// Positions (T, 3·J) of the SMPL-X joints `joints` over frames [begin, end), pelvis-relative.
Eigen::MatrixXd HumanRelative(const retarget::HumanKeypoints& human, const std::vector<int>& joints,
                              int begin, int end) {
  Eigen::MatrixXd p(end - begin, 3 * static_cast<Eigen::Index>(joints.size()));
  for (int t = begin; t < end; ++t) {
    for (size_t i = 0; i < joints.size(); ++i) {
      p.block<1, 3>(t - begin, 3 * static_cast<Eigen::Index>(i)) =
          (human.position(t, joints[i]) - human.position(t, 0)).transpose();
    }
  }
  return p;
}

// The audio onsets of a sample, in the mode's window (as AlignSequence takes them); nullopt when
// the sequence has no audio (its BC is then undefined, as in the retarget_metrics stage).
std::optional<std::vector<double>> SampleOnsets(const Sequence& seq, int begin, int end,
                                                retarget::BeatMode mode) {
  if (!seq.has_audio || seq.audio.sample_rate <= 0) return std::nullopt;
  const double fps = seq.fps();
  const double rate = seq.audio.sample_rate;
  // The sample's audio span, cut exactly as the encoder cuts its audio.wav; a whole sequence
  // uses the load stage's span as it is.
  const int64_t size = static_cast<int64_t>(seq.audio.samples.size());
  const int64_t a0 = begin == 0 ? 0 : std::min<int64_t>(size, std::llround(begin * rate / fps));
  const int64_t a1 =
      end == seq.frames() ? size : std::min<int64_t>(size, std::llround(end * rate / fps));
  const retarget::AudioWindow w = retarget::AlignAudioWindow(
      std::max<int64_t>(0, a1 - a0), seq.audio.sample_rate, end - begin, fps, mode);
  io::Audio slice;
  slice.sample_rate = seq.audio.sample_rate;
  slice.samples.assign(seq.audio.samples.begin() + a0 + w.begin,
                       seq.audio.samples.begin() + a0 + w.end);
  return io::DetectOnsetTimes(slice);
}

// BC of one sample; NaN when it has no onsets (or no audio) or too few frames to score.
double SampleBc(const Eigen::MatrixXd& positions, const Eigen::VectorXd& mean_speed, double fps,
                const std::optional<std::vector<double>>& onsets, retarget::BeatMode mode) {
  if (!onsets || positions.rows() <= 2 * retarget::AlignMaskFrames(fps)) return kEvalNaN;
  return retarget::BeatConsistency(*onsets,
                                   retarget::MotionBeatTimes(positions, mean_speed, fps, mode));
}

// Calls fn(span, positions, fps) for every sample in `by_shard` (shard file -> samples), with
// `positions` (T, 3·K) the pelvis-relative positions of the variant map's metrics.align points
// by the robot's FK of the sample's root_pos / root_quat / dof.
void ForEachRobotSample(
    const EvalVariantRun& run, const std::map<std::string, std::vector<SampleSpan>>& by_shard,
    const std::function<void(const SampleSpan&, const Eigen::MatrixXd&, double)>& fn) {
  const retarget::RobotModel& model = run.robot->model;
  if (!run.map) throw Error("eval: variant " + run.label + " has no keypoint map");
  const std::vector<retarget::AlignPoint> frames = run.map->metrics().align;
  const RunLayout layout{run.run_dir};
  for (const auto& [shard, spans] : by_shard) {
    const std::string path = (layout.shards_dir() / shard).string();
    std::unordered_map<std::string, std::string> members;
    for (auto& [name, bytes] : io::ReadTar(path)) members[name] = std::move(bytes);
    for (const SampleSpan& span : spans) {
      const std::string where = path + ": sample " + span.key;
      std::unordered_map<std::string, io::NpyArray> arrays;
      for (const char* member : {"root_pos.npy", "root_quat.npy", "dof.npy"}) {
        auto it = members.find(span.key + "." + member);
        if (it == members.end()) throw Error(where + ": no member " + member);
        arrays.emplace(member, io::ParseNpy(it->second, where + "." + member));
      }
      auto meta_it = members.find(span.key + ".json");
      if (meta_it == members.end()) throw Error(where + ": no member json");
      const json meta = io::ParseJson(meta_it->second, where + ".json");
      const double fps = meta.value("fps", 0.0);
      if (!(fps > 0.0)) throw Error(where + ".json: no positive fps");
      if (meta.value("joint_names", std::vector<std::string>{}) != run.robot->joint_names) {
        throw Error(where + ".json: joint_names differ from robot " + run.robot->name +
                    "'s joints (q order)");
      }
      const int64_t T = span.frames;
      const io::NpyArray& pos = arrays.at("root_pos.npy");
      const io::NpyArray& quat = arrays.at("root_quat.npy");
      const io::NpyArray& dof = arrays.at("dof.npy");
      const retarget::RobotTrajectory traj =
          SampleTrajectory(pos, quat, dof, T, model.num_q(), fps, where);
      const retarget::TrajectoryFk fk(model, traj);
      Eigen::MatrixXd rel(T, 3 * static_cast<Eigen::Index>(frames.size()));
      for (int64_t t = 0; t < T; ++t) {
        const retarget::RobotData<double>& data = fk.frame(static_cast<int>(t));
        const Eigen::Vector3d p_WR = traj.p_WR.row(t).transpose();
        for (size_t i = 0; i < frames.size(); ++i) {
          const Eigen::Vector3d p_WL =
              retarget::TransformPoint(data.X_WB[frames[i].body], frames[i].p_BP);
          rel.block<1, 3>(t, 3 * static_cast<Eigen::Index>(i)) = (p_WL - p_WR).transpose();
        }
      }
      fn(span, rel, fps);
    }
  }
}

}  // namespace ikeer::curation
