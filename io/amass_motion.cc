#include "io/amass_motion.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>
#include <vector>

#include "io/beat2_corpus.h"
#include "io/error.h"

namespace ikeer::io {
namespace {

constexpr int kSmplxWidth = 165;
constexpr int kSmplhWidth = 156;
// SMPL+H's 52 joints are SMPL-X's 0-21 and 25-54: jaw (22) and eyes (23, 24) are missing.
constexpr int kSmplhBodyValues = 22 * 3;
constexpr int kSmplxHandStart = 25 * 3;

using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

std::string Shape(const NpyArray& a) { return a.ShapeString(); }

[[noreturn]] void ShapeFail(const std::string& path, const std::string& key, const NpyArray& a,
                            const std::string& expected) {
  throw Error(path + ": member '" + key + "' has shape " + Shape(a) + "; expected " + expected);
}

double ReadRate(const NpzArchive& npz) {
  const std::string& path = npz.path();
  double rate = NAN;
  std::string from;
  for (const char* key : {"mocap_frame_rate", "mocap_framerate"}) {
    if (!npz.Has(key)) continue;
    const NpyArray a = RequireMember(npz, key, NpyKind::kNumber, "a scalar frame rate");
    if (a.size() != 1) ShapeFail(path, key, a, "a scalar frame rate");
    const double v = a.ScalarDouble(path + ":" + key);
    if (!(v > 0 && v < 10000)) {
      std::ostringstream msg;
      msg.precision(10);
      msg << path << ": " << key << " = " << v << " is not a frame rate";
      throw MotionShapeError(msg.str());
    }
    if (!from.empty() && std::abs(v - rate) > 1e-6 * rate) {
      std::ostringstream msg;
      msg.precision(10);
      msg << path << ": " << from << " = " << rate << " and " << key << " = " << v << " disagree";
      throw MotionShapeError(msg.str());
    }
    if (from.empty()) {
      rate = v;
      from = key;
    }
  }
  if (from.empty()) {
    std::string has;
    for (const std::string& k : npz.Keys()) has += (has.empty() ? "" : ", ") + k;
    throw Error(path + ": no frame rate: neither 'mocap_frame_rate' nor 'mocap_framerate' (has: " +
                has + ")");
  }
  return rate;
}

std::string ReadGender(const NpzArchive& npz) {
  const std::string& path = npz.path();
  if (!npz.Has("gender")) return "neutral";
  const std::string expected = "a scalar 'male', 'female' or 'neutral'";
  const NpyArray a = RequireMember(npz, "gender", NpyKind::kString, expected);
  if (a.size() != 1) ShapeFail(path, "gender", a, expected);
  std::string g = a.ScalarString(path + ":gender");
  // Some exports pad or capitalise ("Female ").
  while (!g.empty() && std::isspace(static_cast<unsigned char>(g.back()))) g.pop_back();
  g.erase(0, std::min(g.size(), g.find_first_not_of(" \t")));
  std::transform(g.begin(), g.end(), g.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (g != "male" && g != "female" && g != "neutral") {
    throw Error(path + ": member 'gender' is '" + g + "'; expected " + expected);
  }
  return g;
}

}  // namespace

SmplxMotion LoadAmassMotion(const std::string& npz_path) {
  return LoadAmassMotion(NpzArchive::Open(npz_path));
}

SmplxMotion LoadAmassMotion(const NpzArchive& npz) {
  const std::string& path = npz.path();
  const std::string poses_shape = "shape (T, 165) (SMPL-X) or (T, 156) (SMPL+H)";
  const NpyArray poses = RequireMember(npz, "poses", NpyKind::kNumber, poses_shape);
  if (poses.ndim() != 2 || (poses.shape[1] != kSmplxWidth && poses.shape[1] != kSmplhWidth)) {
    ShapeFail(path, "poses", poses, poses_shape);
  }
  const NpyArray trans = RequireMember(npz, "trans", NpyKind::kNumber, "shape (T, 3)");
  if (trans.ndim() != 2 || trans.shape[1] != 3) ShapeFail(path, "trans", trans, "shape (T, 3)");
  if (poses.shape[0] != trans.shape[0]) {
    throw MotionShapeError(path + ": 'poses' has " + std::to_string(poses.shape[0]) +
                           " frames but 'trans' has " + std::to_string(trans.shape[0]));
  }
  SmplxMotion m;
  m.fps = ReadRate(npz);
  m.gender = ReadGender(npz);
  m.up_axis = UpAxis::kZ;
  const int64_t T = poses.shape[0];
  const std::vector<double> pv = poses.ToDoubles(path + ":poses");
  const RowMajor p = Eigen::Map<const RowMajor>(pv.data(), T, poses.shape[1]);
  if (poses.shape[1] == kSmplxWidth) {
    m.poses = p;
    m.source_skeleton = SmplSkeleton::kSmplx;
    m.model = "smplx";
  } else {
    m.poses = Eigen::MatrixXd::Zero(T, kSmplxWidth);
    m.poses.leftCols(kSmplhBodyValues) = p.leftCols(kSmplhBodyValues);
    m.poses.rightCols(kSmplxWidth - kSmplxHandStart) = p.rightCols(kSmplhWidth - kSmplhBodyValues);
    m.source_skeleton = SmplSkeleton::kSmplh;
    m.model = "smplh";
  }
  const std::vector<double> tv = trans.ToDoubles(path + ":trans");
  m.trans = Eigen::Map<const RowMajor>(tv.data(), T, 3);
  if (npz.Has("betas")) {
    const std::string want = "shape (N,) with N in 1..400, or (T, N)";
    const NpyArray b = RequireMember(npz, "betas", NpyKind::kNumber, want);
    const int64_t n = b.ndim() >= 1 ? b.shape.back() : 0;
    if (!((b.ndim() == 1 || (b.ndim() == 2 && b.shape[0] > 0)) && n >= 1 && n <= 400)) {
      ShapeFail(path, "betas", b, want);
    }
    std::vector<double> bv = b.ToDoubles(path + ":betas");
    bv.resize(static_cast<size_t>(n));  // per-frame betas: the first row
    m.betas = Eigen::Map<const Eigen::VectorXd>(bv.data(), n);
  }
  return m;
}

Eigen::Matrix3d ZUpToYUpRotation() {
  Eigen::Matrix3d R_YZ;
  R_YZ << 1, 0, 0,  //
      0, 0, 1,      //
      0, -1, 0;
  return R_YZ;
}

SmplxMotion AmassZUpToYUp(const SmplxMotion& motion, const Eigen::Vector3d& J_pelvis) {
  SmplxMotion out = motion;
  if (motion.up_axis == UpAxis::kY) return out;
  const Eigen::Matrix3d R_YZ = ZUpToYUpRotation();
  for (int t = 0; t < motion.frames(); ++t) {
    const Eigen::Vector3d w = motion.poses.row(t).head<3>().transpose();
    const double angle = w.norm();
    const Eigen::Matrix3d R_0 = angle > 0 ? Eigen::AngleAxisd(angle, w / angle).toRotationMatrix()
                                          : Eigen::Matrix3d::Identity();
    const Eigen::AngleAxisd aa(R_YZ * R_0);
    out.poses.row(t).head<3>() = (aa.angle() * aa.axis()).transpose();
    const Eigen::Vector3d trans = motion.trans.row(t).transpose();
    out.trans.row(t) = (R_YZ * (J_pelvis + trans) - J_pelvis).transpose();
  }
  out.up_axis = UpAxis::kY;
  return out;
}

}  // namespace ikeer::io
