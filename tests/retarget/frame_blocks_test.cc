// The refinement's frame layout (frame_blocks.h): the G1's spans as the URDF's tree gives them
// (hand-derived from the joint order in robot.yaml), which spans move which bodies, and the
// adapter that presents a whole-frame cost to Ceres as spans: the same residuals, and Jacobian
// blocks that are exactly the column slices of the whole-frame Jacobian.
#include "retarget/stages/frame_blocks.h"

#include <gtest/gtest.h>

#include <random>

#include "common/test_util.h"
#include "io/error.h"
#include "retarget/robot_description.h"

namespace ikeer::retarget {
namespace {

using testing::SourceDir;

RobotDescription G1() {
  return LoadRobotDescription(SourceDir() / "configs/robots/unitree_g1_29dof/robot.yaml");
}

TEST(FrameLayout, G1SpansAreRootLegsWaistAndArms) {
  const RobotDescription g1 = G1();
  const FrameLayout l = FrameLayout::FromModel(g1.model);
  // robot.yaml order: left leg 0-5, right leg 6-11, waist 12-14, left arm 15-21, right arm 22-28.
  const std::vector<std::pair<int, int>> expected = {{0, 3},  {3, 6},  {9, 6},
                                                     {15, 3}, {18, 7}, {25, 7}};
  ASSERT_EQ(l.num_spans(), static_cast<int>(expected.size()));
  for (int s = 0; s < l.num_spans(); ++s) {
    EXPECT_EQ(l.span(s).offset, expected[static_cast<size_t>(s)].first) << s;
    EXPECT_EQ(l.span(s).size, expected[static_cast<size_t>(s)].second) << s;
  }
  EXPECT_EQ(l.block_size(), 32);
  EXPECT_EQ(l.SpanOf(0), 0);
  EXPECT_EQ(l.SpanOf(3 + 12), 3);  // waist yaw
  EXPECT_EQ(l.SpanOf(3 + 28), 5);  // right wrist yaw
}

TEST(FrameLayout, SpansMovingABodyAreThoseOnItsPathToTheRoot) {
  const RobotDescription g1 = G1();
  const FrameLayout l = FrameLayout::FromModel(g1.model);
  const int foot = g1.model.frame(g1.model.FrameIndex("left_ankle_roll_link")).body;
  const int hand = g1.model.frame(g1.model.FrameIndex("right_wrist_yaw_link")).body;
  const int pelvis = g1.model.frame(g1.model.FrameIndex("pelvis")).body;
  EXPECT_EQ(l.SpansMovingBodies(g1.model, {foot}),
            (std::vector<bool>{true, true, false, false, false, false}));
  EXPECT_EQ(l.SpansMovingBodies(g1.model, {hand}),
            (std::vector<bool>{true, false, false, true, false, true}));
  EXPECT_EQ(l.SpansMovingBodies(g1.model, {pelvis}),
            (std::vector<bool>{true, false, false, false, false, false}));
  EXPECT_EQ(l.SpansMovingBodies(g1.model, {foot, hand}),
            (std::vector<bool>{true, true, false, true, false, true}));
}

// r = A0 x_0 + A1 x_1 (+ a quadratic term, so the Jacobian depends on x): an independent
// whole-frame cost over two frames.
class TwoFrameCost final : public ceres::CostFunction {
 public:
  TwoFrameCost(Eigen::MatrixXd A0, Eigen::MatrixXd A1) : A0_(std::move(A0)), A1_(std::move(A1)) {
    set_num_residuals(static_cast<int>(A0_.rows()));
    mutable_parameter_block_sizes()->push_back(static_cast<int>(A0_.cols()));
    mutable_parameter_block_sizes()->push_back(static_cast<int>(A1_.cols()));
  }
  bool Evaluate(double const* const* x, double* r, double** J) const override {
    const int n = static_cast<int>(A0_.cols());
    Eigen::Map<const Eigen::VectorXd> x0(x[0], n), x1(x[1], n);
    Eigen::Map<Eigen::VectorXd>(r, num_residuals()) = A0_ * x0 + A1_ * x1.cwiseAbs2();
    if (J != nullptr) {
      using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
      if (J[0] != nullptr) Eigen::Map<RowMajor>(J[0], num_residuals(), n) = A0_;
      if (J[1] != nullptr) {
        Eigen::Map<RowMajor>(J[1], num_residuals(), n) = A1_ * (2.0 * x1).asDiagonal();
      }
    }
    return true;
  }

 private:
  Eigen::MatrixXd A0_, A1_;
};

TEST(FrameBlockCost, SameResidualsAndJacobianSlices) {
  const RobotDescription g1 = G1();
  const FrameLayout l = FrameLayout::FromModel(g1.model);
  const int n = l.block_size(), m = 5;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g;
  Eigen::MatrixXd A0(m, n), A1(m, n);
  for (int i = 0; i < m; ++i) {
    for (int c = 0; c < n; ++c) {
      A0(i, c) = g(rng);
      A1(i, c) = g(rng);
    }
  }
  // Mask out span 2 (right leg): zero its columns so the frame cost does not depend on it.
  for (int c = l.span(2).offset; c < l.span(2).offset + l.span(2).size; ++c) {
    A0.col(c).setZero();
    A1.col(c).setZero();
  }
  std::vector<bool> mask = l.AllSpans();
  mask[2] = false;
  TwoFrameCost direct(A0, A1);
  FrameBlockCost wrapped(new TwoFrameCost(A0, A1), l, mask);
  ASSERT_EQ(wrapped.used_spans(), (std::vector<int>{0, 1, 3, 4, 5}));
  ASSERT_EQ(wrapped.parameter_block_sizes().size(), 10u);

  std::vector<double> x0(static_cast<size_t>(n)), x1(static_cast<size_t>(n));
  for (int c = 0; c < n; ++c) {
    x0[static_cast<size_t>(c)] = g(rng);
    x1[static_cast<size_t>(c)] = g(rng);
  }
  const double* xd[2] = {x0.data(), x1.data()};
  std::vector<double> rd(m), Jd0(static_cast<size_t>(m * n)), Jd1(Jd0);
  double* Jd[2] = {Jd0.data(), Jd1.data()};
  ASSERT_TRUE(direct.Evaluate(xd, rd.data(), Jd));

  // The span blocks as Ceres would hand them: copies, not pointers into x0 / x1.
  std::vector<std::vector<double>> blocks;
  for (const std::vector<double>* x : {&x0, &x1}) {
    for (int s : wrapped.used_spans()) {
      blocks.emplace_back(x->begin() + l.span(s).offset,
                          x->begin() + l.span(s).offset + l.span(s).size);
    }
  }
  std::vector<const double*> xp;
  std::vector<std::vector<double>> J(blocks.size());
  std::vector<double*> Jp;
  for (size_t b = 0; b < blocks.size(); ++b) {
    xp.push_back(blocks[b].data());
    J[b].assign(static_cast<size_t>(m) * blocks[b].size(), -1.0);
    Jp.push_back(J[b].data());
  }
  std::vector<double> rw(m);
  ASSERT_TRUE(wrapped.Evaluate(xp.data(), rw.data(), Jp.data()));
  for (int i = 0; i < m; ++i)
    EXPECT_DOUBLE_EQ(rw[static_cast<size_t>(i)], rd[static_cast<size_t>(i)]);
  for (size_t b = 0; b < blocks.size(); ++b) {
    const int frame = static_cast<int>(b / wrapped.used_spans().size());
    const FrameSpan& sp = l.span(wrapped.used_spans()[b % wrapped.used_spans().size()]);
    const std::vector<double>& Jfull = frame == 0 ? Jd0 : Jd1;
    for (int i = 0; i < m; ++i) {
      for (int k = 0; k < sp.size; ++k) {
        EXPECT_EQ(J[b][static_cast<size_t>(i * sp.size + k)],
                  Jfull[static_cast<size_t>(i * n + sp.offset + k)])
            << "block " << b << " row " << i << " col " << k;
      }
    }
  }
  // Residuals only (no Jacobians requested) agree too.
  std::vector<double> rr(m);
  ASSERT_TRUE(wrapped.Evaluate(xp.data(), rr.data(), nullptr));
  EXPECT_EQ(rr, rw);
}

TEST(FrameBlockCost, RejectsAMaskOfTheWrongSizeOrAFrameOfTheWrongSize) {
  const RobotDescription g1 = G1();
  const FrameLayout l = FrameLayout::FromModel(g1.model);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2, l.block_size());
  EXPECT_THROW(FrameBlockCost(new TwoFrameCost(A, A), l, {true, false}), Error);
  Eigen::MatrixXd small = Eigen::MatrixXd::Zero(2, 5);
  EXPECT_THROW(FrameBlockCost(new TwoFrameCost(small, small), l, l.AllSpans()), Error);
}

}  // namespace
}  // namespace ikeer::retarget
