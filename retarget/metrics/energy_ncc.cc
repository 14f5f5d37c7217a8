#include "retarget/metrics/energy_ncc.h"

namespace ikeer::retarget {

double EnergyNcc(const Eigen::MatrixXd& m, double fps, const Eigen::VectorXd& energy_a) {
  const Eigen::VectorXd energy_m = MotionEnergy(m, fps);
  return Ncc(energy_m, energy_a);
}

double EnergyLoss(const Eigen::MatrixXd& m, double fps, const Eigen::VectorXd& energy_a) {
  return 1.0 - EnergyNcc(m, fps, energy_a);
}

}  // namespace ikeer::retarget
