#include "curation/sample_trajectory.h"

#include <vector>

#include "io/error.h"

namespace ikeer::curation {

void CheckSampleShape(const io::NpyArray& a, int64_t rows, int64_t cols, const std::string& where) {
  if (a.ndim() != 2 || a.shape[0] != rows || a.shape[1] != cols) {
    throw Error(where + ": shape " + a.ShapeString() + ", expected (" + std::to_string(rows) +
                ", " + std::to_string(cols) + ")");
  }
}

retarget::RobotTrajectory SampleTrajectory(const io::NpyArray& root_pos,
                                           const io::NpyArray& root_quat, const io::NpyArray& dof,
                                           int64_t T, int num_q, double fps,
                                           const std::string& where) {
  CheckSampleShape(root_pos, T, 3, where + ".root_pos.npy");
  CheckSampleShape(root_quat, T, 4, where + ".root_quat.npy");
  CheckSampleShape(dof, T, num_q, where + ".dof.npy");
  const std::vector<double> p = root_pos.ToDoubles("root_pos");
  const std::vector<double> r = root_quat.ToDoubles("root_quat");
  const std::vector<double> q = dof.ToDoubles("dof");
  retarget::RobotTrajectory traj;
  traj.fps = fps;
  traj.p_WR.resize(T, 3);
  traj.q.resize(T, num_q);
  traj.R_WR.reserve(static_cast<size_t>(T));
  for (int64_t t = 0; t < T; ++t) {
    traj.p_WR.row(t) << p[3 * t], p[3 * t + 1], p[3 * t + 2];
    // root_quat is (x, y, z, w); Eigen's constructor takes (w, x, y, z).
    traj.R_WR.emplace_back(r[4 * t + 3], r[4 * t], r[4 * t + 1], r[4 * t + 2]);
    for (int j = 0; j < num_q; ++j) traj.q(t, j) = q[static_cast<size_t>(t * num_q + j)];
  }
  return traj;
}

}  // namespace ikeer::curation
