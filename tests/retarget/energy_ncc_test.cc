// Energy envelope, z-normalisation and NCC (retarget/metrics/energy_ncc.h). Oracles: numpy
// (np.gradient for E_m, np.std / np.corrcoef for z and NCC), hand-derived values (constant
// speed, sinusoids over whole periods whose correlation is cos φ), the identity
// Σ r² = 1 − NCC checked numerically, and finite differences for the ceres::Jet derivatives.
#include "retarget/metrics/energy_ncc.h"

#include <ceres/jet.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "common/test_util.h"
#include "io/error.h"

namespace ikeer::retarget {
namespace {

using ::ikeer::testing::RunPython;
using ::ikeer::testing::ScratchDir;
using ::testing::HasSubstr;

constexpr double kPi = 3.14159265358979323846;

Eigen::MatrixXd RandomMotion(int frames, int dims, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::MatrixXd m(frames, dims);
  // A random walk, so the velocities are varied but bounded.
  for (int d = 0; d < dims; ++d) m(0, d) = g(rng);
  for (int t = 1; t < frames; ++t) {
    for (int d = 0; d < dims; ++d) m(t, d) = m(t - 1, d) + 0.01 * g(rng);
  }
  return m;
}

void WriteMatrix(const std::string& path, const Eigen::MatrixXd& m) {
  std::ofstream out(path);
  out.precision(17);
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    for (Eigen::Index c = 0; c < m.cols(); ++c) out << (c ? " " : "") << m(r, c);
    out << "\n";
  }
}

std::vector<double> ParseNumbers(const std::string& text) {
  std::istringstream in(text);
  std::vector<double> v;
  double x;
  while (in >> x) v.push_back(x);
  return v;
}

TEST(MotionEnergyTest, ConstantVelocityGivesItsSpeedEverywhereIncludingTheEnds) {
  const double fps = 30.0;
  const Eigen::Vector3d v(0.3, -0.4, 1.2);  // ‖v‖ = 1.3 m/s
  Eigen::MatrixXd m(50, 3);
  for (int t = 0; t < 50; ++t) m.row(t) = (Eigen::Vector3d(1, 2, 3) + v * t / fps).transpose();
  const Eigen::VectorXd E = MotionEnergy(m, fps);
  ASSERT_EQ(E.size(), 50);
  for (int t = 0; t < 50; ++t) EXPECT_NEAR(E[t], 1.3, 1e-12) << "frame " << t;
}

TEST(MotionEnergyTest, EndsAreOneSidedAndInteriorIsCentral) {
  // m = t² (one column) at fps 1: interior (t+1)² − (t−1)² over 2 = 2t; ends 1 and 2T − 3.
  Eigen::MatrixXd m(6, 1);
  for (int t = 0; t < 6; ++t) m(t, 0) = t * t;
  const Eigen::VectorXd E = MotionEnergy(m, 1.0);
  EXPECT_DOUBLE_EQ(E[0], 1.0);
  for (int t = 1; t < 5; ++t) EXPECT_DOUBLE_EQ(E[t], 2.0 * t);
  EXPECT_DOUBLE_EQ(E[5], 25.0 - 16.0);
}

TEST(MotionEnergyTest, MatchesNumpyGradientNorm) {
  ScratchDir dir("energy_numpy");
  const double fps = 30.0;
  const Eigen::MatrixXd m = RandomMotion(200, 9, 7001);
  WriteMatrix((dir / "m.txt").string(), m);
  const auto r = RunPython(R"py(
import sys, numpy as np
m = np.loadtxt(sys.argv[1], ndmin=2)
v = np.gradient(m, 1.0 / float(sys.argv[2]), axis=0)   # central inside, one-sided at the ends
for e in np.linalg.norm(v, axis=1): print(repr(float(e)))
)py",
                           (dir / "m.txt").string() + " 30");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::vector<double> expected = ParseNumbers(r.output);
  const Eigen::VectorXd E = MotionEnergy(m, fps);
  ASSERT_EQ(expected.size(), static_cast<size_t>(E.size()));
  for (Eigen::Index t = 0; t < E.size(); ++t) {
    EXPECT_NEAR(E[t], expected[static_cast<size_t>(t)], 1e-9 * (1.0 + expected[t])) << t;
  }
}

TEST(MotionEnergyTest, EpsilonSmoothsOnlyNearZeroSpeed) {
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(5, 2);
  m(4, 0) = 1.0;  // still, then a step at the end
  const Eigen::VectorXd E0 = MotionEnergy(m, 1.0), E1 = MotionEnergy(m, 1.0, 1e-3);
  EXPECT_EQ(E0[0], 0.0);
  EXPECT_DOUBLE_EQ(E1[0], 1e-3);
  EXPECT_NEAR(E1[4], std::sqrt(1.0 + 1e-6), 1e-15);
}

TEST(MotionEnergyTest, RejectsBadInput) {
  EXPECT_THAT([] { MotionEnergy(Eigen::MatrixXd::Zero(1, 3), 30.0); },
              ::testing::ThrowsMessage<Error>(HasSubstr("at least 2 frames")));
  EXPECT_THAT([] { MotionEnergy(Eigen::MatrixXd::Zero(5, 3), 0.0); },
              ::testing::ThrowsMessage<Error>(HasSubstr("fps")));
  EXPECT_THAT([] { MotionEnergy(Eigen::MatrixXd::Zero(5, 3), 30.0, -1.0); },
              ::testing::ThrowsMessage<Error>(HasSubstr("epsilon")));
}

TEST(ZNormalizeTest, ZeroMeanUnitPopulationVarianceAndMatchesNumpy) {
  std::mt19937_64 rng(42);
  std::gamma_distribution<double> g(2.0, 1.5);
  Eigen::VectorXd x(101);
  for (Eigen::Index i = 0; i < x.size(); ++i) x[i] = g(rng);
  const Eigen::VectorXd z = ZNormalize(x);
  EXPECT_NEAR(z.sum(), 0.0, 1e-10);
  EXPECT_NEAR(z.squaredNorm(), 101.0, 1e-9);  // Σ z² = T (population std)

  ScratchDir dir("znorm_numpy");
  WriteMatrix((dir / "x.txt").string(), x);
  const auto r = RunPython(R"py(
import sys, numpy as np
x = np.loadtxt(sys.argv[1])
for v in (x - x.mean()) / x.std(): print(repr(float(v)))   # np.std: ddof = 0
)py",
                           (dir / "x.txt").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::vector<double> expected = ParseNumbers(r.output);
  ASSERT_EQ(expected.size(), 101u);
  for (int i = 0; i < 101; ++i) EXPECT_NEAR(z[i], expected[static_cast<size_t>(i)], 1e-12);
}

TEST(ZNormalizeTest, ConstantSignalGivesZerosAndNccZero) {
  const Eigen::VectorXd c = Eigen::VectorXd::Constant(20, 3.5);
  EXPECT_EQ(ZNormalize(c), Eigen::VectorXd::Zero(20));
  Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(20, 0.0, 1.0);
  EXPECT_EQ(Ncc(c, x), 0.0);
  EXPECT_THAT([] { ZNormalize(Eigen::VectorXd()); },
              ::testing::ThrowsMessage<Error>(HasSubstr("empty")));
}

TEST(NccTest, SelfIsOneNegationIsMinusOneAndScaleOffsetInvariant) {
  Eigen::VectorXd x(90);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  for (Eigen::Index i = 0; i < x.size(); ++i) x[i] = g(rng);
  EXPECT_NEAR(Ncc(x, x), 1.0, 1e-12);
  EXPECT_NEAR(Ncc(x, (-x).eval()), -1.0, 1e-12);
  const Eigen::VectorXd y = (3.0 * x.array() + 7.0).matrix();
  EXPECT_NEAR(Ncc(x, y), 1.0, 1e-12);
}

TEST(NccTest, ShiftedSinusoidOverWholePeriodsGivesCosineOfTheShift) {
  // a = sin(ωt), b = sin(ωt + φ) over 4 whole periods of 30 frames: means are 0, both have
  // population variance ½, and (1/T) Σ sin(ωt) sin(ωt + φ) = ½ cos φ, so NCC = cos φ.
  const int T = 120, period = 30;
  for (const int shift : {0, 3, 5, 10, 15, 22}) {
    const double phi = 2.0 * kPi * shift / period;
    Eigen::VectorXd a(T), b(T);
    for (int t = 0; t < T; ++t) {
      a[t] = std::sin(2.0 * kPi * t / period);
      b[t] = std::sin(2.0 * kPi * t / period + phi);
    }
    EXPECT_NEAR(Ncc(a, b), std::cos(phi), 1e-12) << "shift " << shift;
  }
}

TEST(NccTest, EqualsNumpyCorrcoefOnRandomSignals) {
  ScratchDir dir("ncc_numpy");
  std::mt19937_64 rng(99);
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::MatrixXd ab(150, 2);
  for (int t = 0; t < 150; ++t) {
    ab(t, 0) = g(rng);
    ab(t, 1) = 0.6 * ab(t, 0) + 0.8 * g(rng) + 4.0;
  }
  WriteMatrix((dir / "ab.txt").string(), ab);
  const auto r = RunPython(R"py(
import sys, numpy as np
ab = np.loadtxt(sys.argv[1])
print(repr(float(np.corrcoef(ab[:, 0], ab[:, 1])[0, 1])))
)py",
                           (dir / "ab.txt").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::vector<double> expected = ParseNumbers(r.output);
  ASSERT_EQ(expected.size(), 1u);
  EXPECT_NEAR(Ncc(ab.col(0), ab.col(1)), expected[0], 1e-12);
}

TEST(NccTest, RejectsDifferentLengths) {
  EXPECT_THAT([] { Ncc(Eigen::VectorXd::Zero(4), Eigen::VectorXd::Zero(5)); },
              ::testing::ThrowsMessage<Error>(HasSubstr("different lengths")));
}

TEST(EnergyResidualsTest, SumOfSquaresIsOneMinusNcc) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const int T = 10 + 37 * trial;
    Eigen::VectorXd em(T), ea(T);
    for (int t = 0; t < T; ++t) {
      ea[t] = g(rng);
      em[t] = std::exp(0.5 * g(rng)) + (trial % 3) * ea[t];  // uncorrelated to strongly
    }
    const Eigen::VectorXd r = EnergyResiduals(em, ea);
    ASSERT_EQ(r.size(), T);
    EXPECT_NEAR(r.squaredNorm(), 1.0 - Ncc(em, ea), 1e-12) << "trial " << trial;
  }
}

TEST(EnergyNccTest, MotionWhoseSpeedFollowsTheEnvelopeScoresHigherThanAShiftedOne) {
  // A 1-D motion whose speed is 1 + 0.5 sin(ωt): its energy envelope correlates with E_a =
  // sin(ωt) near 1 and with the half-period shifted envelope near −1.
  const double fps = 30.0;
  const int T = 300;
  Eigen::MatrixXd m(T, 1);
  Eigen::VectorXd ea(T), ea_shift(T);
  const double w = 2.0 * kPi / 60.0;  // a 2 s period, 5 whole periods
  double x = 0.0;
  for (int t = 0; t < T; ++t) {
    m(t, 0) = x;
    x += (1.0 + 0.5 * std::sin(w * (t + 0.5))) / fps;
    ea[t] = std::sin(w * t);
    ea_shift[t] = std::sin(w * t + kPi);
  }
  EXPECT_GT(EnergyNcc(m, fps, ea), 0.99);
  EXPECT_LT(EnergyNcc(m, fps, ea_shift), -0.99);
  EXPECT_NEAR(EnergyLoss(m, fps, ea), 1.0 - EnergyNcc(m, fps, ea), 1e-15);
}

// The templates run on ceres::Jet: d(1 − NCC)/dm and d(Σ r²)/dm agree with central finite
// differences of the double version.
TEST(EnergyNccJetTest, DerivativesMatchFiniteDifferences) {
  using Jet = ceres::Jet<double, 1>;
  const double fps = 30.0;
  const int T = 60, D = 3;
  const Eigen::MatrixXd m = RandomMotion(T, D, 31337);
  Eigen::VectorXd ea(T);
  for (int t = 0; t < T; ++t) ea[t] = std::sin(0.2 * t) + 0.1 * t / T;

  const auto loss = [&](const Eigen::MatrixXd& mm) { return 1.0 - Ncc(MotionEnergy(mm, fps), ea); };
  for (const auto& [row, col] : std::vector<std::pair<int, int>>{{0, 0}, {17, 1}, {59, 2}}) {
    Eigen::Matrix<Jet, Eigen::Dynamic, Eigen::Dynamic> mj = m.cast<Jet>();
    mj(row, col).v[0] = 1.0;
    const VectorX<Jet> em = MotionEnergy(mj, fps);
    const Jet l = Jet(1.0) - Ncc(em, ea);
    const Jet rr = EnergyResiduals(em, ea).squaredNorm();

    const double h = 1e-6;
    Eigen::MatrixXd plus = m, minus = m;
    plus(row, col) += h;
    minus(row, col) -= h;
    const double fd = (loss(plus) - loss(minus)) / (2.0 * h);
    EXPECT_NEAR(l.a, loss(m), 1e-14);
    EXPECT_NEAR(l.v[0], fd, 1e-6 * (1.0 + std::abs(fd))) << row << "," << col;
    EXPECT_NEAR(rr.a, l.a, 1e-12);
    EXPECT_NEAR(rr.v[0], l.v[0], 1e-9 * (1.0 + std::abs(fd)));
  }
}

}  // namespace
}  // namespace ikeer::retarget
