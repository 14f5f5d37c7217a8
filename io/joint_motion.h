// A human motion as global joint frames over time, for any source skeleton: named joints with
// their parents, and per frame each joint's position p_WJ (m) and orientation R_WJ in the
// robot's world frame W (Z up, X forward, Y left), at `fps` frames per second.
//
// The BVH path fills it (io/bvh_fk.h); resampling to another rate works on it
// (io/motion_resampling.h). Layout: frame-major, element [t * num_joints() + j].
#pragma once

#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

namespace ikeer::io {

struct JointMotion {
  double fps = 0.0;
  std::vector<std::string> names;  // unique
  std::vector<int> parents;        // -1 for a root; a parent always precedes its children
  int num_frames = 0;
  std::vector<Eigen::Vector3d> p_WJ;
  std::vector<Eigen::Matrix3d> R_WJ;
  // The rest pose (every joint's R_WJ = I), one position per joint in W, metres, the root at
  // its rest offset: what the joint orientations are measured from. BVH: the offsets alone
  // (all channels zero). May be empty when the source has no rest pose.
  std::vector<Eigen::Vector3d> rest_p_WJ;

  int num_joints() const { return static_cast<int>(names.size()); }
  double duration_s() const { return num_frames / fps; }
  // Frames [begin, end) (0 <= begin <= end <= num_frames; the caller checks); the skeleton and
  // the rest pose copied.
  JointMotion Slice(int begin, int end) const {
    JointMotion out;
    out.fps = fps;
    out.names = names;
    out.parents = parents;
    out.rest_p_WJ = rest_p_WJ;
    out.num_frames = end - begin;
    const size_t J = names.size();
    out.p_WJ.assign(p_WJ.begin() + begin * J, p_WJ.begin() + end * J);
    out.R_WJ.assign(R_WJ.begin() + begin * J, R_WJ.begin() + end * J);
    return out;
  }
  const Eigen::Vector3d& position(int t, int j) const { return p_WJ[Index(t, j)]; }
  const Eigen::Matrix3d& orientation(int t, int j) const { return R_WJ[Index(t, j)]; }
  // Index of the joint called `name`, or -1.
  int JointIndex(std::string_view name) const {
    for (size_t j = 0; j < names.size(); ++j) {
      if (names[j] == name) return static_cast<int>(j);
    }
    return -1;
  }

 private:
  size_t Index(int t, int j) const {
    return static_cast<size_t>(t) * names.size() + static_cast<size_t>(j);
  }
};

}  // namespace ikeer::io
