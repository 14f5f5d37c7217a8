// Regression test for the Eigen allocator mismatch between our objects and Debian's static
// libceres.a (cmake/Hardening.cmake, README "Reliability"): both must see the same Eigen
// configuration, and a sparse Cholesky solve through Ceres — which allocates through whichever
// copy of Eigen::internal::aligned_malloc the linker kept and frees through libceres's inlined
// aligned_free — must run clean. Under ASan with the mismatch this test aborted with "attempting
// free on address which was not malloc()-ed" inside EigenSparseCholesky::Factorize.
#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cstdint>
#include <cstdlib>
#include <vector>

namespace {

// Keeps an out-of-line copy of Eigen's allocator in this executable, as any translation unit
// that does not inline it does (the copy the linker may hand to libceres).
void* (*volatile keep_aligned_malloc)(std::size_t) = &Eigen::internal::aligned_malloc;
void (*volatile keep_aligned_free)(void*) = &Eigen::internal::aligned_free;

TEST(EigenCeresAbi, OurEigenConfigurationIsDebianCeresOne) {
  // What Debian's libceres.a (baseline x86-64, no sanitizer) was compiled with.
  EXPECT_EQ(EIGEN_MAX_ALIGN_BYTES, 16);
  EXPECT_EQ(EIGEN_MAX_STATIC_ALIGN_BYTES, 16);
  EXPECT_EQ(EIGEN_MALLOC_ALREADY_ALIGNED, 1);
}

TEST(EigenCeresAbi, MallocIsSixteenByteAlignedAsThatConfigurationAssumes) {
  // EIGEN_MALLOC_ALREADY_ALIGNED=1 is only right if malloc (glibc's, or a sanitizer's) returns
  // 16-byte-aligned blocks.
  std::vector<void*> blocks;
  for (std::size_t size = 1; size <= 4096; size += (size < 64 ? 1 : 61)) {
    void* p = std::malloc(size);
    ASSERT_NE(p, nullptr);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(p) % 16, 0u) << "malloc(" << size << ")";
    blocks.push_back(p);
  }
  for (std::size_t size : {std::size_t{1} << 16, std::size_t{1} << 20, std::size_t{3} << 22}) {
    void* p = std::malloc(size);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(p) % 16, 0u) << "malloc(" << size << ")";
    blocks.push_back(p);
  }
  for (void* p : blocks) std::free(p);
  void* q = keep_aligned_malloc(100);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(q) % 16, 0u);
  keep_aligned_free(q);
}

// A chain of coupled residuals: a banded normal matrix like ikeer_refine's windows.
struct Chain {
  template <typename T>
  bool operator()(const T* const a, const T* const b, T* r) const {
    r[0] = a[0] - 2.0 * b[0] + 1.0;
    r[1] = b[0] * b[0] - 3.0;
    return true;
  }
};

TEST(EigenCeresAbi, SparseNormalCholeskyWithEigenSparseRunsClean) {
  std::vector<double> x(300, 1.0);
  ceres::Problem problem;
  for (size_t i = 0; i + 1 < x.size(); ++i) {
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Chain, 2, 1, 1>(new Chain), nullptr,
                             &x[i], &x[i + 1]);
  }
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  options.sparse_linear_algebra_library_type = ceres::EIGEN_SPARSE;
  options.max_num_iterations = 5;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  EXPECT_TRUE(summary.IsSolutionUsable()) << summary.FullReport();
  EXPECT_LT(summary.final_cost, summary.initial_cost);
}

}  // namespace
