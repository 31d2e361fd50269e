// The marginal covariances of core/map/marginal_covariance against Ceres' own covariance
// (dense SVD of the whole Jacobian) on a random problem with the structure of a map
// build: eliminated blocks (camera poses) each coupling a few kept blocks (landmarks),
// residuals on kept blocks only (priors) and on an eliminated block only (floor), a
// constant block (the reference), a manifold (a held height) and a robust loss that is
// active (residuals in Huber's linear region).
#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <array>
#include <random>

#include "../../core/map/marginal_covariance.hpp"

namespace zenith::map {
namespace {

// Two residuals, nonlinear in both blocks, with random coefficients.
struct Coupled {
  template <typename T>
  bool operator()(const T* e, const T* k, T* r) const {
    T a = T(offset[0]), b = T(offset[1]);
    for (int i = 0; i < 6; ++i) a += c[i] * e[i], b += c[6 + i] * sin(e[i]);
    for (int i = 0; i < 4; ++i) a += c[12 + i] * k[i] * k[i], b += c[16 + i] * k[i];
    r[0] = a + T(0.3) * e[0] * k[1];
    r[1] = b + T(0.2) * cos(k[0] + e[2]);
    return true;
  }
  std::array<double, 20> c;
  std::array<double, 2> offset;
};
struct OnOne {  // 3 residuals on one block of size N
  template <typename T>
  bool operator()(const T* x, T* r) const {
    for (int j = 0; j < 3; ++j) {
      r[j] = T(offset[j]);
      for (int i = 0; i < 6; ++i) r[j] += c[6 * j + i] * x[i % size];
    }
    return true;
  }
  std::array<double, 18> c;
  std::array<double, 3> offset;
  int size;
};
struct KeptPair {  // a prior between two kept blocks
  template <typename T>
  bool operator()(const T* a, const T* b, T* r) const {
    for (int i = 0; i < 4; ++i) r[i] = T(w[i]) * (a[i] - b[i]) + T(0.1) * a[i] * b[(i + 1) % 4];
    return true;
  }
  std::array<double, 4> w;
};

struct CameraPair {  // a residual between two eliminated blocks
  template <typename T>
  bool operator()(const T* a, const T* b, T* r) const {
    for (int i = 0; i < 6; ++i) r[i] = a[i] - b[i];
    return true;
  }
};

class MarginalCovarianceTest : public ::testing::Test {
 protected:
  void Build(bool robust) {
    std::mt19937_64 rng(7);
    std::normal_distribution<double> n(0.0, 1.0);
    for (auto& e : cameras_)
      for (double& v : e) v = 0.3 * n(rng);
    for (auto& k : landmarks_)
      for (double& v : k) v = 0.5 * n(rng);
    for (std::size_t e = 0; e < cameras_.size(); ++e) {
      for (int seen = 0; seen < 3; ++seen) {  // each camera sees 3 neighbouring landmarks
        const std::size_t k = (e + seen) % landmarks_.size();
        for (int rep = 0; rep < 2; ++rep) {
          auto* f = new Coupled;
          for (double& v : f->c) v = n(rng);
          for (double& v : f->offset) v = robust ? 3.0 * n(rng) : 0.1 * n(rng);
          problem_.AddResidualBlock(new ceres::AutoDiffCostFunction<Coupled, 2, 6, 4>(f),
                                    robust ? new ceres::HuberLoss(1.0) : nullptr,
                                    cameras_[e].data(), landmarks_[k].data());
        }
      }
      auto* floor = new OnOne;
      for (double& v : floor->c) v = n(rng);
      for (double& v : floor->offset) v = 0.1 * n(rng);
      floor->size = 6;
      problem_.AddResidualBlock(new ceres::AutoDiffCostFunction<OnOne, 3, 6>(floor), nullptr,
                                cameras_[e].data());
    }
    auto* prior = new KeptPair{{2.0, 1.0, 0.5, 1.5}};
    problem_.AddResidualBlock(new ceres::AutoDiffCostFunction<KeptPair, 4, 4, 4>(prior), nullptr,
                              landmarks_[1].data(), landmarks_[4].data());
    problem_.SetParameterBlockConstant(landmarks_[0].data());  // the gauge
    problem_.SetManifold(landmarks_[3].data(), new ceres::SubsetManifold(4, {2}));
  }

  // Ceres' covariance of each landmark but the constant one, in tangent space.
  std::vector<Eigen::MatrixXd> Reference() {
    ceres::Covariance::Options options;
    options.algorithm_type = ceres::DENSE_SVD;
    ceres::Covariance covariance(options);
    std::vector<std::pair<const double*, const double*>> blocks;
    for (std::size_t k = 1; k < landmarks_.size(); ++k)
      blocks.emplace_back(landmarks_[k].data(), landmarks_[k].data());
    EXPECT_TRUE(covariance.Compute(blocks, &problem_));
    std::vector<Eigen::MatrixXd> out;
    for (std::size_t k = 1; k < landmarks_.size(); ++k) {
      const int size = problem_.ParameterBlockTangentSize(landmarks_[k].data());
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> c(size, size);
      covariance.GetCovarianceBlockInTangentSpace(landmarks_[k].data(), landmarks_[k].data(),
                                                  c.data());
      out.emplace_back(c);
    }
    return out;
  }

  std::vector<const double*> Cameras() const {
    std::vector<const double*> out;
    for (const auto& e : cameras_) out.push_back(e.data());
    return out;
  }
  std::vector<const double*> Landmarks() const {
    std::vector<const double*> out;
    for (std::size_t k = 1; k < landmarks_.size(); ++k) out.push_back(landmarks_[k].data());
    return out;
  }

  void ExpectSameAsCeres() {
    std::vector<Eigen::MatrixXd> covariances;
    std::string why;
    ASSERT_TRUE(MarginalCovariances(problem_, Cameras(), Landmarks(), &covariances, &why)) << why;
    const std::vector<Eigen::MatrixXd> reference = Reference();
    ASSERT_EQ(covariances.size(), reference.size());
    for (std::size_t i = 0; i < reference.size(); ++i) {
      ASSERT_EQ(covariances[i].rows(), reference[i].rows()) << "landmark " << i + 1;
      // The relative agreement of two double-precision inversions of the same matrix.
      EXPECT_LT((covariances[i] - reference[i]).norm(), 1e-8 * reference[i].norm())
          << "landmark " << i + 1 << "\n"
          << covariances[i] << "\nCeres:\n"
          << reference[i];
    }
  }

  ceres::Problem problem_;
  std::array<std::array<double, 6>, 10> cameras_;
  std::array<std::array<double, 4>, 8> landmarks_;
};

TEST_F(MarginalCovarianceTest, EqualsCeresDenseCovariance) {
  Build(false);
  ExpectSameAsCeres();
}

TEST_F(MarginalCovarianceTest, EqualsCeresWithActiveRobustLoss) {
  Build(true);
  ExpectSameAsCeres();
}

// A map of its reference landmark alone (the mapper's first rebuilds): nothing to compute.
TEST_F(MarginalCovarianceTest, NoWantedBlocksGiveNoCovariances) {
  Build(false);
  std::vector<Eigen::MatrixXd> covariances(3);
  std::string why;
  EXPECT_TRUE(MarginalCovariances(problem_, Cameras(), {}, &covariances, &why)) << why;
  EXPECT_TRUE(covariances.empty());
  ceres::Problem reference_only;
  std::array<double, 4> reference{0, 0, 2.8, 0};
  auto* f = new OnOne;
  f->c.fill(1.0);
  f->offset.fill(0.0);
  f->size = 4;
  reference_only.AddResidualBlock(new ceres::AutoDiffCostFunction<OnOne, 3, 4>(f), nullptr,
                                  reference.data());
  reference_only.SetParameterBlockConstant(reference.data());
  EXPECT_TRUE(MarginalCovariances(reference_only, {}, {}, &covariances, &why)) << why;
}

TEST_F(MarginalCovarianceTest, ARankDeficientProblemIsRefusedWithTheReason) {
  Build(false);
  std::array<double, 4> unconstrained{1, 2, 3, 4};
  // Only a residual that ignores its last coordinates: the block is not constrained.
  auto* f = new OnOne;
  f->c.fill(0.0);
  f->c[0] = 1.0;
  f->offset.fill(0.0);
  f->size = 1;
  problem_.AddResidualBlock(new ceres::AutoDiffCostFunction<OnOne, 3, 4>(f), nullptr,
                            unconstrained.data());
  std::vector<Eigen::MatrixXd> covariances;
  std::string why;
  EXPECT_FALSE(MarginalCovariances(problem_, Cameras(), Landmarks(), &covariances, &why));
  EXPECT_NE(why.find("singular"), std::string::npos) << why;
}

TEST_F(MarginalCovarianceTest, AResidualOnTwoEliminatedBlocksIsRefused) {
  Build(false);
  problem_.AddResidualBlock(new ceres::AutoDiffCostFunction<CameraPair, 6, 6, 6>(new CameraPair),
                            nullptr, cameras_[0].data(), cameras_[1].data());
  std::vector<Eigen::MatrixXd> covariances;
  std::string why;
  EXPECT_FALSE(MarginalCovariances(problem_, Cameras(), Landmarks(), &covariances, &why));
  EXPECT_NE(why.find("two eliminated"), std::string::npos) << why;
}

}  // namespace
}  // namespace zenith::map
