// The central-difference Jacobian of a residual function of one robot frame's coordinates
// (root position p_WR, then the joints q): the oracle the IK tests hold the solver's analytic
// Jacobian to.
#pragma once

#include <Eigen/Core>

namespace ikeer::testing {

// Column c of the result is (r(x + h e_c) − r(x − h e_c)) / 2h over x = (p_WR, q), the root's
// three coordinates first. `residuals(p_WR, q, &r)` evaluates the function.
template <typename Residuals>
Eigen::MatrixXd CentralDifferenceJacobian(const Residuals& residuals, const Eigen::Vector3d& p_WR,
                                          const Eigen::VectorXd& q, double h) {
  Eigen::MatrixXd J;
  const int n = 3 + static_cast<int>(q.size());
  for (int c = 0; c < n; ++c) {
    Eigen::Vector3d p_plus = p_WR, p_minus = p_WR;
    Eigen::VectorXd q_plus = q, q_minus = q;
    if (c < 3) {
      p_plus(c) += h;
      p_minus(c) -= h;
    } else {
      q_plus(c - 3) += h;
      q_minus(c - 3) -= h;
    }
    Eigen::VectorXd r_plus, r_minus;
    residuals(p_plus, q_plus, &r_plus);
    residuals(p_minus, q_minus, &r_minus);
    if (c == 0) J.resize(r_plus.size(), n);
    J.col(c) = (r_plus - r_minus) / (2 * h);
  }
  return J;
}

}  // namespace ikeer::testing
