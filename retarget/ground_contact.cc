#include "retarget/ground_contact.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "io/error.h"

namespace ikeer::retarget {
namespace {

// Linear-interpolated percentile (numpy's default) of a non-empty sample; sorts `v`.
double Percentile(std::vector<double>* v, double pct) {
  std::sort(v->begin(), v->end());
  const double pos = pct / 100.0 * static_cast<double>(v->size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, v->size() - 1);
  const double f = pos - static_cast<double>(lo);
  return (*v)[lo] + f * ((*v)[hi] - (*v)[lo]);
}

double Median(std::vector<double>* v) { return Percentile(v, 50.0); }

// The level of one joint kind from the heights of its still frames (see the header).
double StillLevel(std::vector<double> sorted, double band) {
  const double p10 = Percentile(&sorted, 10.0);
  std::vector<double> near;
  for (double z : sorted) {
    if (std::abs(z - p10) <= band) near.push_back(z);
  }
  if (near.empty()) {  // a gap wider than 2·band around the percentile: take the nearest height
    double best = sorted.front();
    for (double z : sorted) {
      if (std::abs(z - p10) < std::abs(best - p10)) best = z;
    }
    return best;
  }
  return Median(&near);
}

}  // namespace

FootContacts DetectFootContacts(const HumanKeypoints& human, const FootContactOptions& options) {
  const int T = human.num_frames();
  if (T <= 0) throw Error("DetectFootContacts: the human motion has no frames");
  for (int j : kContactJoints) {
    if (!human.has_joint(j)) {
      throw Error("DetectFootContacts: the human keypoints lack SMPL-X joint " + std::to_string(j) +
                  " (" + std::string(SmplxJointName(j)) + ")");
    }
  }
  const double max_step = options.max_step_m * 30.0 / human.fps();
  const double band = options.height_band_m;

  FootContacts out;
  out.joint_contacts = Eigen::MatrixXd::Zero(T, 4);
  out.contacts = Eigen::MatrixXd::Zero(T, 2);
  std::vector<std::vector<char>> still(4, std::vector<char>(static_cast<size_t>(T), 0));
  for (int c = 0; c < 4; ++c) {
    const int j = kContactJoints[c];
    for (int t = 0; t < T; ++t) {
      double step = 0.0;
      if (t + 1 < T) {
        step = (human.position(t + 1, j) - human.position(t, j)).norm();
      } else if (T >= 2) {
        step = (human.position(t, j) - human.position(t - 1, j)).norm();
      }
      still[c][static_cast<size_t>(t)] = step < max_step ? 1 : 0;
    }
  }

  // Levels per kind: columns {0, 1} ankles, {2, 3} feet.
  double level[2] = {0.0, 0.0};
  for (int kind = 0; kind < 2; ++kind) {
    std::vector<double> still_z;
    std::vector<double> all_z;
    for (int side = 0; side < 2; ++side) {
      const int c = 2 * kind + side;
      for (int t = 0; t < T; ++t) {
        const double z = human.position(t, kContactJoints[c]).z();
        all_z.push_back(z);
        if (still[c][static_cast<size_t>(t)]) still_z.push_back(z);
      }
    }
    if (!still_z.empty()) {
      level[kind] = StillLevel(std::move(still_z), band);
    } else {
      level[kind] = Percentile(&all_z, 5.0);
      out.levels_from_contacts = false;
    }
  }
  out.ankle_level_z = level[0];
  out.foot_level_z = level[1];
  out.ground_z = level[1];

  for (int c = 0; c < 4; ++c) {
    const int j = kContactJoints[c];
    const double lv = level[c / 2];
    for (int t = 0; t < T; ++t) {
      const bool in_band = std::abs(human.position(t, j).z() - lv) <= band;
      out.joint_contacts(t, c) = (still[c][static_cast<size_t>(t)] && in_band) ? 1.0 : 0.0;
    }
  }
  for (int t = 0; t < T; ++t) {
    for (int side = 0; side < 2; ++side) {
      const bool planted =
          out.joint_contacts(t, side) > 0.5 || out.joint_contacts(t, 2 + side) > 0.5;
      out.contacts(t, side) = planted ? 1.0 : 0.0;
    }
  }
  return out;
}

}  // namespace ikeer::retarget
