#include "evbatch/core/mds_embedding.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "evbatch/core/feature_graph.h"
#include "synthetic_skeleton.h"

namespace evbatch {
namespace {

Eigen::MatrixXd euclidean_distances(const Eigen::Matrix3Xd& x) {
  Eigen::MatrixXd d(x.cols(), x.cols());
  for (int i = 0; i < x.cols(); ++i)
    for (int j = 0; j < x.cols(); ++j) d(i, j) = (x.col(i) - x.col(j)).norm();
  return d;
}

TEST(MdsEmbedding, EuclideanTargetsFromTheTruePositionsHaveZeroStress) {
  Eigen::Matrix3Xd x(3, 5);
  x << 0, 1, 0, 0, 1, 0, 0, 1, 0, 1, 0, 0, 0, 1, 1;
  MdsOptions options;
  options.normalise_size = false;
  const MdsResult r = mds_embedding(euclidean_distances(x), x, options);
  EXPECT_LT(r.final_stress, 1e-9);
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR((euclidean_distances(r.positions) - euclidean_distances(x)).norm(), 0.0, 1e-7);
}

TEST(MdsEmbedding, StressDecreasesAndHandednessIsKept) {
  // A bent chain: targets are geodesics (the chain straightened), start is the bent pose.
  const int n = 12;
  Eigen::Matrix3Xd bent(3, n);
  for (int i = 0; i < n; ++i) {
    const double a = 0.25 * i;
    bent.col(i) = Eigen::Vector3d(std::cos(a), std::sin(a), 0.05 * i);
  }
  Eigen::MatrixXd geodesic(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      double d = 0;
      for (int k = std::min(i, j); k < std::max(i, j); ++k) d += (bent.col(k + 1) - bent.col(k)).norm();
      geodesic(i, j) = d;
    }
  }
  const MdsResult r = mds_embedding(geodesic, bent);
  EXPECT_LT(r.final_stress, r.initial_stress);
  EXPECT_GT(r.iterations, 0);
  // The embedding is scaled by the largest target distance.
  EXPECT_DOUBLE_EQ(r.scale, geodesic.maxCoeff());
  // Handedness: a mirrored start gives the mirrored embedding, not the same one.
  Eigen::Matrix3Xd mirror = bent;
  mirror.row(2) *= -1.0;
  const MdsResult m = mds_embedding(geodesic, mirror);
  Eigen::Matrix3Xd expected = r.positions;
  expected.row(2) *= -1.0;
  EXPECT_NEAR((m.positions - expected).norm(), 0.0, 1e-9);
}

TEST(MdsEmbedding, RejectsBadInput) {
  Eigen::Matrix3Xd x = Eigen::Matrix3Xd::Zero(3, 3);
  EXPECT_THROW((void)mds_embedding(Eigen::MatrixXd::Zero(2, 2), x), std::invalid_argument);
  Eigen::MatrixXd d = Eigen::MatrixXd::Ones(3, 3);
  d(0, 1) = std::numeric_limits<double>::infinity();
  EXPECT_THROW((void)mds_embedding(d, x), std::invalid_argument);
}

TEST(MdsEmbedding, BentPosesEmbedCloseTogether) {
  // Two poses of one quadruped: their pose-normalised feature positions agree much better than
  // the raw positions do, which is what T4 needs (§4.2, Figure 3).
  testing::QuadrupedShape standing;
  testing::QuadrupedShape running = standing;
  running.fore_leg_swing = 0.8;
  running.hind_leg_swing = -0.8;
  running.tail_lift = 0.9;
  FeatureGraphOptions paper;  // the paper's embedding: every skeletal node, pure geodesics
  paper.embed_all_skeletal_nodes = true;
  paper.geodesic_weight = 1.0;
  const FeatureGraph a = build_feature_graph(testing::make_quadruped(standing), paper).graph;
  const FeatureGraph b = build_feature_graph(testing::make_quadruped(running), paper).graph;
  ASSERT_EQ(a.size(), b.size());
  auto centred = [](const Eigen::Matrix3Xd& m) -> Eigen::Matrix3Xd {
    return m.colwise() - m.rowwise().mean();
  };
  const double raw = (centred(a.position) - centred(b.position)).norm();
  const double scale = (centred(a.position)).norm();
  const double embedded = (a.embedded - b.embedded).norm() / a.embedded.norm();
  EXPECT_LT(embedded, 0.5 * raw / scale);
}

}  // namespace
}  // namespace evbatch
