// The IK-EER energy-envelope alignment (method.md, metrics.md): the motion energy E_m, the
// z-normalisation both envelopes get, their normalised cross-correlation (NCC; the loss is
// L_EE = 1 − NCC) and the per-frame residuals a least-squares refinement minimises instead.
//
//   const Eigen::VectorXd E_m = MotionEnergy(upper_body_positions, fps);   // (T)
//   const Eigen::VectorXd E_a = io::EnergyEnvelope(io::MelPowerAtFrames(audio, T, fps));
//   const double ncc = Ncc(E_m, E_a);                                      // in [−1, 1]
//
// Definitions (T frames, Δt = 1/fps):
//   E_m(t) = ‖(m_{t+1} − m_{t−1}) / (2Δt)‖₂ for 0 < t < T−1, and the one-sided differences
//            E_m(0) = ‖(m_1 − m_0)/Δt‖, E_m(T−1) = ‖(m_{T−1} − m_{T−2})/Δt‖ at the ends (as
//            numpy.gradient and the BEAT2 beat code). m is any motion signal with D columns
//            (e.g. keypoint positions in m, then E_m is in m/s; which signal is the caller's
//            choice and must be reported). Optional smoothing ε: E_m = sqrt(‖v‖² + ε²), for
//            solvers that differentiate E_m (the derivative of ‖v‖ is undefined at v = 0);
//            ε = 0 (the default) is the metric.
//   z(x)   = (x − mean(x)) / std(x), std the *population* standard deviation (divide by T), so
//            Σ z = 0 and Σ z² = T. A constant signal (std = 0) gives z = 0.
//   NCC    = (1/T) Σ_t z_m(t) z_a(t)  (= Pearson's correlation coefficient of E_m and E_a;
//            0 when either is constant). E_a is taken on the motion's frame times
//            (io/audio_features.h) and must have the same length.
//   Residuals for least squares: r_t = (z_m(t) − z_a(t)) / sqrt(2T). Derivation: for
//   z-normalised signals Σ z_m² = Σ z_a² = T, so
//        Σ_t (z_m − z_a)² = Σ z_m² + Σ z_a² − 2 Σ z_m z_a = 2T − 2T·NCC = 2T (1 − NCC),
//   hence Σ_t r_t² = 1 − NCC = L_EE: a solver minimising ½ Σ r² minimises the loss exactly
//   (not a surrogate). It holds only when neither signal is constant.
//
// The functions are templates over the scalar so the refinement can run them on ceres::Jet (no
// branches on values except the std = 0 guard and ε); plain-double overloads are the metric.
// All are pure and thread-safe.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <string>

#include "io/error.h"

namespace ikeer::retarget {

template <typename T>
using VectorX = Eigen::Matrix<T, Eigen::Dynamic, 1>;

// E_m of `m` (T, D) at `fps`: T values (see above). Throws Error for T < 2, D < 1, fps <= 0 or
// epsilon < 0.
template <typename Derived>
VectorX<typename Derived::Scalar> MotionEnergy(const Eigen::MatrixBase<Derived>& m, double fps,
                                               double epsilon = 0.0) {
  using T = typename Derived::Scalar;
  using std::sqrt;
  const Eigen::Index frames = m.rows();
  // Explicit ifs, not Check(): the messages are only built on failure (a refinement calls this
  // on every cost evaluation).
  if (frames < 2) {
    throw Error("motion energy: needs at least 2 frames, got " + std::to_string(frames));
  }
  if (m.cols() < 1) throw Error("motion energy: the motion signal has no columns");
  if (!(fps > 0.0 && std::isfinite(fps))) {
    throw Error("motion energy: fps must be positive, got " + std::to_string(fps));
  }
  if (!(epsilon >= 0.0)) {
    throw Error("motion energy: epsilon must be >= 0, got " + std::to_string(epsilon));
  }
  VectorX<T> energy(frames);
  for (Eigen::Index t = 0; t < frames; ++t) {
    const Eigen::Index a = t == 0 ? 0 : t - 1;
    const Eigen::Index b = t == frames - 1 ? frames - 1 : t + 1;
    const double scale = fps / static_cast<double>(b - a);  // 1/Δt one-sided, 1/(2Δt) central
    const T squared = ((m.row(b) - m.row(a)) * T(scale)).squaredNorm();
    energy[t] = epsilon > 0.0 ? sqrt(squared + T(epsilon * epsilon)) : sqrt(squared);
  }
  return energy;
}

// z(x) (see above); zeros for a constant signal. Throws Error for an empty signal.
template <typename Derived>
VectorX<typename Derived::Scalar> ZNormalize(const Eigen::MatrixBase<Derived>& x) {
  using T = typename Derived::Scalar;
  using std::sqrt;
  if (x.size() < 1) throw Error("z-normalise: empty signal");
  const Eigen::Index n = x.size();
  const T mean = x.sum() / T(static_cast<double>(n));
  const VectorX<T> centred = (x.array() - mean).matrix();
  const T variance = centred.squaredNorm() / T(static_cast<double>(n));
  // Exactly constant only: a tiny but real variation is still a signal (and its derivative
  // through sqrt is finite). NaN input stays NaN.
  if (variance == T(0.0)) return VectorX<T>::Zero(n);
  return centred / sqrt(variance);
}

// (1/T) Σ z_a z_b. Throws Error for different lengths or empty signals.
template <typename DerivedA, typename DerivedB>
typename DerivedA::Scalar Ncc(const Eigen::MatrixBase<DerivedA>& a,
                              const Eigen::MatrixBase<DerivedB>& b) {
  using T = typename DerivedA::Scalar;
  if (a.size() != b.size()) {
    throw Error("NCC: signals of different lengths " + std::to_string(a.size()) + " and " +
                std::to_string(b.size()));
  }
  const VectorX<T> za = ZNormalize(a);
  const VectorX<typename DerivedB::Scalar> zb = ZNormalize(b);
  return za.dot(zb.template cast<T>()) / T(static_cast<double>(a.size()));
}

// r_t = (z_m(t) − z_a(t)) / sqrt(2T), so that Σ r_t² = 1 − NCC(E_m, E_a). Throws Error for
// different lengths or empty signals.
template <typename DerivedM, typename DerivedA>
VectorX<typename DerivedM::Scalar> EnergyResiduals(const Eigen::MatrixBase<DerivedM>& energy_m,
                                                   const Eigen::MatrixBase<DerivedA>& energy_a) {
  using T = typename DerivedM::Scalar;
  if (energy_m.size() != energy_a.size()) {
    throw Error("energy residuals: E_m has " + std::to_string(energy_m.size()) + " frames, E_a " +
                std::to_string(energy_a.size()));
  }
  const VectorX<T> zm = ZNormalize(energy_m);
  const VectorX<typename DerivedA::Scalar> za = ZNormalize(energy_a);
  const double scale = 1.0 / std::sqrt(2.0 * static_cast<double>(energy_m.size()));
  return (zm - za.template cast<T>()) * T(scale);
}

// NCC(E_m(m, fps), E_a) in doubles: the energy-alignment metric of a motion signal against the
// audio envelope on the same frames. Errors as MotionEnergy and Ncc.
double EnergyNcc(const Eigen::MatrixXd& m, double fps, const Eigen::VectorXd& energy_a);

// L_EE = 1 − EnergyNcc(m, fps, energy_a).
double EnergyLoss(const Eigen::MatrixXd& m, double fps, const Eigen::VectorXd& energy_a);

}  // namespace ikeer::retarget
