// The motion side of `ikeer eval`'s Align and diversity columns (eval_table.h): pelvis-relative
// point positions of a sample — the human's joints from the decoded source, the robot's links
// by FK of the shard's trajectory — its audio onsets, and its beat consistency. Internal to the
// evaluation table.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "curation/core/sequence.h"
#include "curation/eval/eval_listing.h"
#include "retarget/metrics/align_bc.h"

namespace ikeer::curation {

// Positions (T, 3·J) of the SMPL-X joints `joints` over frames [begin, end), pelvis-relative.
Eigen::MatrixXd HumanRelative(const retarget::HumanKeypoints& human, const std::vector<int>& joints,
                              int begin, int end);

// The audio onsets of a sample, in the mode's window (as AlignSequence takes them); nullopt when
// the sequence has no audio (its BC is then undefined, as in the retarget_metrics stage).
std::optional<std::vector<double>> SampleOnsets(const Sequence& seq, int begin, int end,
                                                retarget::BeatMode mode);

// BC of one sample; NaN when it has no onsets (or no audio) or too few frames to score.
double SampleBc(const Eigen::MatrixXd& positions, const Eigen::VectorXd& mean_speed, double fps,
                const std::optional<std::vector<double>>& onsets, retarget::BeatMode mode);

// Calls fn(span, positions, fps) for every sample in `by_shard` (shard file -> samples), with
// `positions` (T, 3·K) the pelvis-relative positions of the variant map's metrics.align points
// by the robot's FK of the sample's root_pos / root_quat / dof.
void ForEachRobotSample(
    const EvalVariantRun& run, const std::map<std::string, std::vector<SampleSpan>>& by_shard,
    const std::function<void(const SampleSpan&, const Eigen::MatrixXd&, double)>& fn);

}  // namespace ikeer::curation
