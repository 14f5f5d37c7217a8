#include "io/bvh_fk.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <sstream>

#include "io/error.h"

namespace ikeer::io {
namespace {

std::string Lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

Eigen::Matrix3d ElementaryRotation(int axis, double degrees) {
  return Eigen::AngleAxisd(degrees * M_PI / 180.0, Eigen::Vector3d::Unit(axis)).toRotationMatrix();
}

// The local transform of joint `j` at one frame (`row` = that frame's values, or nullptr for
// the rest pose), translation in file units.
void LocalTransform(const BvhJoint& j, const double* row, PositionChannels mode,
                    Eigen::Matrix3d* R_PJ, Eigen::Vector3d* t_PJ) {
  R_PJ->setIdentity();
  *t_PJ = j.offset;
  if (row == nullptr) return;
  for (size_t k = 0; k < j.channels.size(); ++k) {
    const BvhChannel c = j.channels[k];
    const double v = row[j.first_column + static_cast<int>(k)];
    if (IsRotation(c)) {
      *R_PJ = *R_PJ * ElementaryRotation(ChannelAxis(c), v);
    } else if (mode == PositionChannels::kReplaceOffset) {
      (*t_PJ)[ChannelAxis(c)] = v;
    } else {
      (*t_PJ)[ChannelAxis(c)] += v;
    }
  }
}

}  // namespace

Axis ParseAxis(std::string_view text, const std::string& what) {
  const std::string t = Lower(text);
  static const std::pair<const char*, Axis> kNames[] = {
      {"x", Axis::kPosX}, {"+x", Axis::kPosX}, {"-x", Axis::kNegX},
      {"y", Axis::kPosY}, {"+y", Axis::kPosY}, {"-y", Axis::kNegY},
      {"z", Axis::kPosZ}, {"+z", Axis::kPosZ}, {"-z", Axis::kNegZ},
  };
  for (const auto& [name, axis] : kNames) {
    if (t == name) return axis;
  }
  throw Error(what + ": '" + std::string(text) + "' is not an axis (x, y, z, -x, -y, -z)");
}

Eigen::Vector3d AxisVector(Axis a) {
  const int i = static_cast<int>(a) / 2;
  const double sign = static_cast<int>(a) % 2 == 0 ? 1.0 : -1.0;
  return sign * Eigen::Vector3d::Unit(i);
}

Axis DefaultForward(Axis up) {
  switch (up) {
    case Axis::kPosY:
      return Axis::kPosZ;  // left = Y x Z = +X
    case Axis::kNegY:
      return Axis::kNegZ;  // left = (-Y) x (-Z) = +X
    case Axis::kPosZ:
      return Axis::kNegY;  // left = Z x (-Y) = +X
    case Axis::kNegZ:
      return Axis::kPosY;  // left = (-Z) x Y = +X
    case Axis::kPosX:
      return Axis::kNegZ;  // left = X x (-Z) = +Y
    case Axis::kNegX:
      return Axis::kPosZ;  // left = (-X) x Z = +Y
  }
  return Axis::kPosZ;
}

double UnitMetres(std::string_view unit, const std::string& what) {
  const std::string u = Lower(unit);
  if (u == "m" || u == "metre" || u == "meter" || u == "metres" || u == "meters") return 1.0;
  if (u == "cm" || u == "centimetre" || u == "centimeter" || u == "centimetres" ||
      u == "centimeters") {
    return 0.01;
  }
  if (u == "mm" || u == "millimetre" || u == "millimeter") return 0.001;
  if (u == "in" || u == "inch" || u == "inches") return 0.0254;
  if (u == "ft" || u == "foot" || u == "feet") return 0.3048;
  throw Error(what + ": unknown unit '" + std::string(unit) + "' (m, cm, mm, in, ft)");
}

Eigen::Matrix3d BvhToRobotRotation(Axis up, Axis forward) {
  const Eigen::Vector3d u = AxisVector(up);
  const Eigen::Vector3d f = AxisVector(forward);
  if (std::abs(u.dot(f)) > 0.5) {
    throw Error("BVH axes: the forward axis must be perpendicular to the up axis");
  }
  const Eigen::Vector3d l = u.cross(f);
  Eigen::Matrix3d R_WB;
  R_WB.row(0) = f.transpose();
  R_WB.row(1) = l.transpose();
  R_WB.row(2) = u.transpose();
  return R_WB;
}

double BvhRestHeight(const BvhFile& bvh, Axis up) {
  const Eigen::Vector3d u = AxisVector(up);
  std::vector<Eigen::Vector3d> p(bvh.joints.size());
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (size_t j = 0; j < bvh.joints.size(); ++j) {
    const BvhJoint& joint = bvh.joints[j];
    p[j] = joint.parent < 0 ? joint.offset : p[joint.parent] + joint.offset;
    lo = std::min(lo, u.dot(p[j]));
    hi = std::max(hi, u.dot(p[j]));
  }
  return bvh.joints.empty() ? 0.0 : hi - lo;
}

double BvhUnitScale(const BvhFile& bvh, const BvhFkOptions& o) {
  if (o.unit_m != 0.0) {
    Check(std::isfinite(o.unit_m) && o.unit_m > 0,
          bvh.source + ": unit_m must be a positive number of metres per file unit");
    return o.unit_m;
  }
  Check(std::isfinite(o.subject_height_m) && o.subject_height_m > 0,
        bvh.source +
            ": the BVH's unit is unknown: give unit_m (metres per file unit) or "
            "subject_height_m");
  const double h = BvhRestHeight(bvh, o.up);
  Check(h > 0, bvh.source +
                   ": the rest pose has no extent along the up axis, so "
                   "subject_height_m cannot give a scale; give unit_m");
  return o.subject_height_m / h;
}

JointMotion BvhForwardKinematics(const BvhFile& bvh, const BvhFkOptions& options) {
  const double s = BvhUnitScale(bvh, options);
  const Eigen::Matrix3d R_WB = BvhToRobotRotation(options.up, options.forward);
  const int J = static_cast<int>(bvh.joints.size());
  JointMotion m;
  m.fps = bvh.fps();
  m.num_frames = bvh.num_frames;
  m.names.reserve(J);
  m.parents.reserve(J);
  for (const BvhJoint& j : bvh.joints) {
    m.names.push_back(j.name);
    m.parents.push_back(j.parent);
  }
  m.rest_p_WJ.resize(J);
  for (int j = 0; j < J; ++j) {
    const BvhJoint& joint = bvh.joints[j];
    const Eigen::Vector3d p_W = R_WB * (s * joint.offset);
    m.rest_p_WJ[j] = joint.parent < 0 ? p_W : m.rest_p_WJ[joint.parent] + p_W;
  }
  m.p_WJ.resize(static_cast<size_t>(J) * bvh.num_frames);
  m.R_WJ.resize(m.p_WJ.size());
  std::vector<Eigen::Matrix3d> R_BJ(J);
  std::vector<Eigen::Vector3d> p_BJ(J);
  for (int t = 0; t < bvh.num_frames; ++t) {
    const double* row = bvh.values.data() + static_cast<size_t>(t) * bvh.num_channels;
    for (int j = 0; j < J; ++j) {
      const BvhJoint& joint = bvh.joints[j];
      Eigen::Matrix3d R_PJ;
      Eigen::Vector3d t_PJ;
      LocalTransform(joint, row, options.position_channels, &R_PJ, &t_PJ);
      if (joint.parent < 0) {
        R_BJ[j] = R_PJ;
        p_BJ[j] = s * t_PJ;
      } else {
        R_BJ[j] = R_BJ[joint.parent] * R_PJ;
        p_BJ[j] = p_BJ[joint.parent] + R_BJ[joint.parent] * (s * t_PJ);
      }
      const size_t k = static_cast<size_t>(t) * J + j;
      m.p_WJ[k] = R_WB * p_BJ[j];
      m.R_WJ[k] = R_WB * R_BJ[j] * R_WB.transpose();
    }
  }
  return m;
}

}  // namespace ikeer::io
