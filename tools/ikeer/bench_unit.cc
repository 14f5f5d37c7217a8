#include "tools/ikeer/bench_unit.h"

#include <time.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <vector>

#include "retarget/robot_kinematics.h"

namespace ikeer::bench {
namespace {

double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace

CostUnit MeasureCostUnit(const retarget::RobotDescription& robot, const retarget::KeypointMap& map,
                         int64_t evaluations, uint64_t seed) {
  const retarget::RobotModel& model = robot.model;
  const int n = model.num_q();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  // A few hundred distinct configurations, cycled, so drawing them is not what is timed.
  std::vector<Eigen::VectorXd> qs(256, Eigen::VectorXd(n));
  for (Eigen::VectorXd& q : qs) {
    for (int j = 0; j < n; ++j) {
      const double lo = model.joint(j).lower, hi = model.joint(j).upper;
      q(j) = std::isfinite(lo) && std::isfinite(hi) ? lo + (hi - lo) * u(rng) : 0.0;
    }
  }
  retarget::RobotData<double> data(model);
  Eigen::MatrixXd J(3, retarget::kRootColumns + n);
  const Eigen::Vector3d p_WR(0.0, 0.0, 0.8);
  const Eigen::Matrix3d R_WR = Eigen::Matrix3d::Identity();
  double sink = 0.0;  // keeps the work observable
  CostUnit unit;
  unit.keypoints = map.num_keypoints();
  const double t0 = ThreadCpuSeconds();
  for (int64_t e = 0; e < evaluations; ++e) {
    retarget::ForwardKinematics(model, p_WR, R_WR, qs[static_cast<size_t>(e) % qs.size()], &data);
    for (const retarget::Keypoint& k : map.keypoints()) {
      retarget::BodyPointJacobian(model, data, k.body, data.X_WB[k.body] * k.p_BP, J);
      sink += J(0, 0);
    }
  }
  unit.cpu_s = ThreadCpuSeconds() - t0;
  unit.evaluations = evaluations + (sink == 1e300 ? 1 : 0);
  return unit;
}

}  // namespace ikeer::bench
