#include "retarget/foot_pinning.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "io/error.h"
#include "retarget/retarget_targets.h"

namespace ikeer::retarget {
namespace {

// Heading of the foot target: the yaw of R · R_calibᵀ's x axis (as LevelFoot in
// retarget_targets.cc measures it).
double Heading(const Eigen::Matrix3d& R_WF, const Eigen::Matrix3d& R_WF_calib) {
  const Eigen::Vector3d x = (R_WF * R_WF_calib.transpose()).col(0);
  return std::atan2(x.y(), x.x());
}

double WrapPi(double a) { return std::atan2(std::sin(a), std::cos(a)); }

struct Pin {
  Eigen::Vector2d p_xy = Eigen::Vector2d::Zero();
  double psi = 0.0;
};

// A plant with its frames (the gaps of merged runs included) and one pin per anchor.
struct Plant {
  int begin = 0, end = 0;
  std::vector<int> frames;  // contact frames only: what the pins average
  std::vector<Pin> pins;    // per anchor of the side
};

std::vector<Pin> Pins(const RetargetTargets& targets, const std::vector<const Keypoint*>& anchors,
                      const std::vector<int>& anchor_index, const std::vector<int>& frames) {
  std::vector<Pin> pins(anchors.size());
  for (size_t a = 0; a < anchors.size(); ++a) {
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    double s = 0.0, c = 0.0;
    for (int t : frames) {
      sum += targets.position(t, anchor_index[a]).head<2>();
      const double psi = Heading(targets.rotation(t, anchor_index[a]), anchors[a]->R_WF_calib);
      s += std::sin(psi);
      c += std::cos(psi);
    }
    pins[a].p_xy = sum / static_cast<double>(frames.size());
    pins[a].psi = std::atan2(s, c);
  }
  return pins;
}

std::vector<Plant> SidePlants(const RetargetTargets& targets, const Eigen::MatrixXd& contacts,
                              int side, const std::vector<const Keypoint*>& anchors,
                              const std::vector<int>& anchor_index, int r) {
  const int T = targets.frames();
  std::vector<Plant> plants;
  for (int t = 0; t < T;) {
    if (contacts(t, side) <= 0.5) {
      ++t;
      continue;
    }
    Plant p;
    p.begin = t;
    while (t < T && contacts(t, side) > 0.5) p.frames.push_back(t++);
    p.end = t;
    p.pins = Pins(targets, anchors, anchor_index, p.frames);
    if (!plants.empty()) {
      Plant& prev = plants.back();
      bool same = p.begin - prev.end <= 2 * r;
      for (size_t a = 0; same && a < anchors.size(); ++a) {
        same = (p.pins[a].p_xy - prev.pins[a].p_xy).norm() < kSamePlantM;
      }
      if (same) {
        prev.frames.insert(prev.frames.end(), p.frames.begin(), p.frames.end());
        prev.end = p.end;
        prev.pins = Pins(targets, anchors, anchor_index, prev.frames);
        continue;
      }
    }
    plants.push_back(std::move(p));
  }
  return plants;
}

void CheckShapes(const Eigen::MatrixXd& contacts, const RetargetTargets& targets) {
  if (contacts.rows() != targets.frames() || contacts.cols() != 2) {
    throw Error("foot pinning: contacts are (" + std::to_string(contacts.rows()) + ", " +
                std::to_string(contacts.cols()) + "), the targets have " +
                std::to_string(targets.frames()) + " frames (need (T, 2))");
  }
}

// The anchors of one side: keypoints on that foot, with their indices.
void SideAnchors(const KeypointMap& map, int side, std::vector<const Keypoint*>* anchors,
                 std::vector<int>* index) {
  const auto& kps = map.keypoints();
  for (size_t k = 0; k < kps.size(); ++k) {
    if (kps[k].contact_side == side) {
      anchors->push_back(&kps[k]);
      index->push_back(static_cast<int>(k));
    }
  }
}

}  // namespace

std::vector<FootPlant> FindFootPlants(const KeypointMap& map, const RetargetTargets& targets,
                                      const Eigen::MatrixXd& contacts, int half_width) {
  CheckShapes(contacts, targets);
  std::vector<FootPlant> out;
  for (int side = 0; side < 2; ++side) {
    std::vector<const Keypoint*> anchors;
    std::vector<int> index;
    SideAnchors(map, side, &anchors, &index);
    if (anchors.empty()) continue;
    for (const Plant& p : SidePlants(targets, contacts, side, anchors, index, half_width)) {
      out.push_back({side, p.begin, p.end});
    }
  }
  return out;
}

void PinPlantedFeet(const KeypointMap& map, const Eigen::MatrixXd& contacts, int half_width,
                    RetargetTargets* targets) {
  CheckShapes(contacts, *targets);
  const int T = targets->frames();
  const int r = half_width;
  for (int side = 0; side < 2; ++side) {
    std::vector<const Keypoint*> anchors;
    std::vector<int> index;
    SideAnchors(map, side, &anchors, &index);
    if (anchors.empty()) continue;
    // Pins come from the unpinned targets; all of them first, then the frames are moved.
    const std::vector<Plant> plants = SidePlants(*targets, contacts, side, anchors, index, r);
    if (plants.empty()) continue;
    size_t next = 0;  // the first plant that ends after t
    for (int t = 0; t < T; ++t) {
      while (next < plants.size() && plants[next].end <= t) ++next;
      // Distance to the plant before (ends at or before t) and the one after (next).
      int best = -1;
      int best_d = std::numeric_limits<int>::max();
      if (next > 0) {
        best = static_cast<int>(next) - 1;
        best_d = t - (plants[next - 1].end - 1);
      }
      if (next < plants.size()) {
        const int d = std::max(0, plants[next].begin - t);
        if (d < best_d) {
          best = static_cast<int>(next);
          best_d = d;
        }
      }
      if (best < 0 || best_d > r) continue;
      const double v = 1.0 - static_cast<double>(best_d) / static_cast<double>(r + 1);
      const Plant& plant = plants[static_cast<size_t>(best)];
      for (size_t a = 0; a < anchors.size(); ++a) {
        Eigen::Vector3d& p = targets->mutable_position(t, index[a]);
        p.head<2>() = (1.0 - v) * p.head<2>() + v * plant.pins[a].p_xy;
        Eigen::Matrix3d& R = targets->mutable_rotation(t, index[a]);
        const double dpsi = WrapPi(plant.pins[a].psi - Heading(R, anchors[a]->R_WF_calib));
        R = Eigen::AngleAxisd(v * dpsi, Eigen::Vector3d::UnitZ()).toRotationMatrix() * R;
      }
    }
  }
}

}  // namespace ikeer::retarget
