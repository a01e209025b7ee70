#include "evbatch/core/pruning_tests.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <iostream>
#include <span>
#include <limits>
#include <random>

#include <Eigen/SVD>

namespace evbatch {
namespace {

// A hand-made feature graph: `junctions` junctions, then terminals; explicit descriptors.
FeatureGraph hand_graph(int junctions, const std::vector<double>& centricity,
                        const Eigen::MatrixXd& path_length, const Eigen::Matrix3Xd& embedded) {
  FeatureGraph g;
  const int n = static_cast<int>(centricity.size());
  for (int i = 0; i < n; ++i) g.kind.push_back(i < junctions ? FeatureKind::kJunction : FeatureKind::kTerminal);
  g.junction_count = junctions;
  g.skeletal_index.resize(n);
  for (int i = 0; i < n; ++i) g.skeletal_index[i] = i;
  g.centricity = centricity;
  g.path_length = path_length;
  g.path_radius = Eigen::MatrixXd::Constant(n, n, 0.5);
  g.radius.assign(n, 1.0);
  g.position = embedded;
  g.embedded = embedded;
  return g;
}

TEST(PruningTests, RelativeDifference) {
  EXPECT_DOUBLE_EQ(relative_difference(1.0, 3.0), 1.0);  // |1-3| / 2
  EXPECT_DOUBLE_EQ(relative_difference(0.0, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(relative_difference(0.6, 0.4), 0.4);
}

TEST(PruningTests, T1RejectsDifferentCentricityKeepsSimilar) {
  const Eigen::MatrixXd L = Eigen::MatrixXd::Zero(2, 2);
  const Eigen::Matrix3Xd X = Eigen::Matrix3Xd::Zero(3, 2);
  const FeatureGraph P = hand_graph(1, {0.4, 1.0}, L, X);
  const FeatureGraph Q = hand_graph(1, {0.5, 0.2}, L, X);
  EXPECT_TRUE(passes_centricity_test(P, Q, {0, 0}, 0.5));   // 0.1 / 0.45 = 0.22
  EXPECT_FALSE(passes_centricity_test(P, Q, {1, 1}, 0.5));  // 0.8 / 0.6 = 1.33
  EXPECT_TRUE(passes_centricity_test(P, Q, {1, 1}, 1.5));   // a looser eps_C keeps it
}

TEST(PruningTests, T2RejectsDifferentPathLengthOrRadius) {
  Eigen::MatrixXd LP(3, 3), LQ(3, 3);
  LP << 0, 0.5, 1.0, 0.5, 0, 0.7, 1.0, 0.7, 0;
  LQ << 0, 0.55, 0.3, 0.55, 0, 0.9, 0.3, 0.9, 0;
  const Eigen::Matrix3Xd X = Eigen::Matrix3Xd::Zero(3, 3);
  FeatureGraph P = hand_graph(1, {0.5, 0.8, 1.0}, LP, X);
  FeatureGraph Q = hand_graph(1, {0.5, 0.8, 1.0}, LQ, X);
  EXPECT_TRUE(passes_path_test(P, Q, {1, 1}, {0, 0}, 0.5));   // 0.5 vs 0.55
  EXPECT_FALSE(passes_path_test(P, Q, {2, 2}, {0, 0}, 0.5));  // 1.0 vs 0.3: 1.08
  Q.path_radius(1, 0) = Q.path_radius(0, 1) = 0.1;           // radius 0.5 vs 0.1: 1.33
  EXPECT_FALSE(passes_path_test(P, Q, {1, 1}, {0, 0}, 0.5));
}

TEST(PruningTests, T3RejectsWhenNearestMatchedJunctionsDisagree) {
  // Each model: junctions 0 and 1, terminal 2 close to junction 1 and far from junction 0.
  Eigen::MatrixXd L(3, 3);
  L << 0, 1.0, 1.2, 1.0, 0, 0.2, 1.2, 0.2, 0;
  const Eigen::Matrix3Xd X = Eigen::Matrix3Xd::Zero(3, 3);
  const FeatureGraph P = hand_graph(2, {0.5, 0.5, 1.0}, L, X);
  const FeatureGraph Q = hand_graph(2, {0.5, 0.5, 1.0}, L, X);
  // Junctions matched straight: terminal 2's nearest junctions (1 and 1) form a pair.
  EXPECT_TRUE(passes_topology_test(P, Q, {{0, 0}, {1, 1}}, {2, 2}));
  // Junctions matched crossed: nearest junctions 1 (in P) and 1 (in Q) are not a pair.
  EXPECT_FALSE(passes_topology_test(P, Q, {{0, 1}, {1, 0}}, {2, 2}));
  // Only one side has a junction in the set: nothing to check.
  EXPECT_TRUE(passes_topology_test(P, Q, {}, {2, 2}));
}

Eigen::Matrix3Xd tetrahedron_plus() {
  Eigen::Matrix3Xd x(3, 5);
  x.col(0) = Eigen::Vector3d(0, 0, 0);
  x.col(1) = Eigen::Vector3d(1, 0, 0);
  x.col(2) = Eigen::Vector3d(0, 1.2, 0);
  x.col(3) = Eigen::Vector3d(0.1, 0.2, 0.9);
  x.col(4) = Eigen::Vector3d(0.8, 0.9, 0.4);
  return x;
}

TEST(PruningTests, T4KeepsARotationRejectsAFlip) {
  const Eigen::Matrix3Xd x = tetrahedron_plus();
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.9, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Matrix3Xd rotated = R * x;
  const Eigen::MatrixXd L = Eigen::MatrixXd::Zero(5, 5);
  const std::vector<double> c(5, 0.5);
  const FeatureGraph P = hand_graph(1, c, L, x);
  const FeatureGraph Q = hand_graph(1, c, L, rotated);
  const std::vector<FeaturePair> set = {{0, 0}, {1, 1}, {2, 2}, {3, 3}};
  // RD = sqrt(||A||^2 - 2 sum sigma + 3) loses half the digits near 0 (cancellation): ~1e-8.
  EXPECT_NEAR(rotation_distortion(P, Q, set, {4, 4}, 3), 0.0, 1e-6);
  // Swap two nodes (a "switched legs" set): far from a rotation.
  const std::vector<FeaturePair> swapped = {{0, 0}, {1, 2}, {2, 1}, {3, 3}};
  EXPECT_GT(rotation_distortion(P, Q, swapped, {4, 4}, 3), 1.0);
  // A mirror image: a reflection. R is negated (§4.2), so RD >= 2 sqrt(3) - small terms.
  Eigen::Matrix3Xd mirror = x;
  mirror.row(1) *= -1.0;
  const FeatureGraph M = hand_graph(1, c, L, mirror);
  EXPECT_GT(rotation_distortion(P, M, set, {4, 4}, 3), 3.4);
  // A uniform scale of 1.3 costs |1.3 - 1| sqrt(3) one way and |1/1.3 - 1| sqrt(3) the other.
  const FeatureGraph S = hand_graph(1, c, L, 1.3 * x);
  EXPECT_NEAR(rotation_distortion(P, S, set, {4, 4}, 3), 0.3 * std::sqrt(3.0), 1e-9);
}

TEST(PruningTests, T4DistortionEqualsThePolarDecompositionDefinition) {
  // RD computed from moments and singular-value invariants equals ||A - R||_F with R from an
  // explicit SVD (negated when det R = -1), on random configurations.
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::Matrix3Xd from(3, 3 + trial % 4), to(3, 3 + trial % 4);
    for (int i = 0; i < from.size(); ++i) from.data()[i] = n(rng);
    const Eigen::Matrix3d mix = Eigen::Matrix3d::Identity() + 0.4 * Eigen::Matrix3d::Random();
    to = mix * from;
    for (int i = 0; i < to.size(); ++i) to.data()[i] += 0.1 * n(rng);
    const Eigen::Matrix3d a = (to * from.transpose()) * (from * from.transpose()).inverse();
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(a, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d r = svd.matrixU() * svd.matrixV().transpose();
    if (r.determinant() < 0) r = -r;
    EXPECT_NEAR(one_sided_rotation_distortion(from, to), (a - r).norm(), 1e-9) << "trial " << trial;
  }
}

TEST(PruningTests, T4DecisionAgreesWithTheExactDistortion) {
  // test_rotation_distortion decides RD <= eps from a threshold comparison on e1 (no RD); it
  // must agree with the exact value (eps = +inf) wherever RD is not within rounding of eps,
  // including reflections (eps >= sqrt 3) and thresholds both sides of typical values.
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  int decided = 0, passed = 0, reflected = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    RotationMoments moments;
    const Eigen::Matrix3d mix = Eigen::Matrix3d::Identity() + (0.2 + 0.3 * (trial % 5)) *
                                                                  Eigen::Matrix3d::Random();
    Eigen::Matrix3d flip = Eigen::Matrix3d::Identity();
    if (trial % 7 == 0) flip(0, 0) = -1.0;
    const int count = 3 + trial % 5;
    for (int i = 0; i < count; ++i) {
      const Eigen::Vector3d p(n(rng), n(rng), n(rng));
      const Eigen::Vector3d q = flip * mix * p + 0.05 * Eigen::Vector3d(n(rng), n(rng), n(rng));
      moments.add(p, q);
    }
    const Eigen::Vector3d cp(n(rng), n(rng), n(rng));
    const Eigen::Vector3d cq = flip * mix * cp;
    const RotationTest exact = test_rotation_distortion(
        moments, cp, cq, std::numeric_limits<double>::infinity());
    if (exact.verdict == RotationVerdict::kDegenerate) continue;
    for (const double eps : {0.25, 0.5, 1.0, 1.5, 2.0, 3.0, 5.0}) {
      if (std::abs(exact.distortion - eps) < 1e-9) continue;
      const RotationTest quick = test_rotation_distortion(moments, cp, cq, eps);
      const bool expected = exact.distortion <= eps;
      ASSERT_EQ(quick.verdict == RotationVerdict::kPass, expected)
          << "trial " << trial << " eps " << eps << " RD " << exact.distortion;
      EXPECT_LE(quick.distortion, exact.distortion + 1e-9);  // a lower bound
      ++decided;
      passed += expected ? 1 : 0;
      reflected += (flip(0, 0) < 0 && expected) ? 1 : 0;
    }
  }
  // The sample exercises both verdicts and passing reflections.
  EXPECT_GT(decided, 15000);
  EXPECT_GT(passed, 3000);
  EXPECT_LT(passed, decided - 3000);
  EXPECT_GT(reflected, 50);
}

TEST(PruningTests, T4DegenerateConfigurationIsInfinite) {
  Eigen::Matrix3Xd flat = tetrahedron_plus();
  flat.row(2).setZero();  // all five points in one plane
  const Eigen::MatrixXd L = Eigen::MatrixXd::Zero(5, 5);
  const std::vector<double> c(5, 0.5);
  const FeatureGraph P = hand_graph(1, c, L, flat);
  const std::vector<FeaturePair> set = {{0, 0}, {1, 1}, {2, 2}, {3, 3}};
  EXPECT_TRUE(std::isinf(rotation_distortion(P, P, set, {4, 4}, 3)));
}

TEST(PruningTests, T4BatchGivesTheSameVerdictsAtEveryWidth) {
  // test_rotation_batch runs 8, 4 or 2 candidates per vector (branch-free) and the rest in
  // pairs or one at a time; every lane must reach exactly test_rotation_distortion's verdict.
  // Requests mix several sets' moments (lanes of one vector from different sets), near-flat
  // sets (degenerate), reflections and distortions on both sides of eps.
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<RotationMoments> sets(40);
  std::vector<Eigen::Matrix3d> maps(sets.size());
  for (std::size_t s = 0; s < sets.size(); ++s) {
    maps[s] = Eigen::Matrix3d::Identity() + (0.1 + 0.2 * (s % 6)) * Eigen::Matrix3d::Random();
    if (s % 5 == 0) maps[s].row(0) *= -1.0;  // a reflection
    const int count = 3 + static_cast<int>(s % 6);
    for (int i = 0; i < count; ++i) {
      Eigen::Vector3d p(n(rng), n(rng), n(rng));
      if (s % 9 == 0) p.z() *= 1e-5;  // nearly coplanar
      sets[s].add(p, maps[s] * p + 0.05 * Eigen::Vector3d(n(rng), n(rng), n(rng)));
    }
  }
  std::vector<Eigen::Vector3d> cp, cq;
  std::vector<RotationRequest> requests;
  const int total = 1003;  // not a multiple of any width: every tail path runs
  cp.reserve(total);
  cq.reserve(total);
  for (int i = 0; i < total; ++i) {
    // Runs of requests on the same set (as one tree node's candidates), then a switch.
    const std::size_t s = (i / (1 + i % 7)) % sets.size();
    cp.emplace_back(n(rng), n(rng), s % 9 == 0 ? 1e-5 * n(rng) : n(rng));
    cq.push_back(maps[s] * cp.back() + (0.1 * (i % 4)) * Eigen::Vector3d(n(rng), n(rng), n(rng)));
    requests.push_back({&sets[s], cp.back().data(), cq.back().data()});
  }
  for (const double eps : {0.6, 1.0, 2.0}) {
    std::vector<RotationVerdict> expected(total);
    std::array<int, 3> tally{};
    for (int i = 0; i < total; ++i) {
      expected[i] = test_rotation_distortion(*requests[i].moments, cp[i], cq[i], eps).verdict;
      ++tally[static_cast<int>(expected[i])];
    }
    // The sample has passes, distortions and degenerate sets at every eps.
    std::cout << "[ info ] eps " << eps << ": " << tally[0] << " pass, " << tally[1]
              << " distorted, " << tally[2] << " degenerate\n";
    EXPECT_GT(tally[static_cast<int>(RotationVerdict::kPass)], 50) << eps;
    EXPECT_GT(tally[static_cast<int>(RotationVerdict::kDistorted)], 50) << eps;
    EXPECT_GT(tally[static_cast<int>(RotationVerdict::kDegenerate)], 10) << eps;
    for (const int lanes : {0, 1, 2, 4, 8}) {
      std::vector<RotationVerdict> got(total, RotationVerdict::kPass);
      test_rotation_batch(requests, eps, 1e-6, got, lanes);
      for (int i = 0; i < total; ++i) {
        ASSERT_EQ(got[i], expected[i]) << "request " << i << " lanes " << lanes << " eps " << eps;
      }
      // Short batches take the pair and single paths only.
      const std::span<const RotationRequest> head(requests.data(), 3);
      test_rotation_batch(head, eps, 1e-6, got, lanes);
      for (int i = 0; i < 3; ++i) ASSERT_EQ(got[i], expected[i]) << lanes;
    }
  }
  // eps = +inf asks for RD itself: one at a time at every width, same verdicts.
  const double inf = std::numeric_limits<double>::infinity();
  for (const int lanes : {0, 4, 8}) {
    std::vector<RotationVerdict> got(total);
    test_rotation_batch(requests, inf, 1e-6, got, lanes);
    for (int i = 0; i < total; ++i) {
      ASSERT_EQ(got[i], test_rotation_distortion(*requests[i].moments, cp[i], cq[i], inf).verdict)
          << i;
    }
  }
  // Say which widths this CPU ran natively (8 and 4 fall back to narrower kernels elsewhere),
  // so narrowed coverage shows in the log.
  std::cout << "[ info ] widest T4 vector on this CPU: " << widest_rotation_lanes() << " lanes"
            << (widest_rotation_lanes() < 8 ? " (the 8-lane kernel was not exercised)" : "")
            << "\n";
  std::vector<RotationVerdict> too_few(2), enough(total);
  EXPECT_THROW(test_rotation_batch(requests, 1.0, 1e-6, too_few), std::invalid_argument);
  EXPECT_THROW(test_rotation_batch(requests, 1.0, 1e-6, enough, 3), std::invalid_argument);
  std::vector<RotationRequest> broken = {requests[0], {nullptr, cp[0].data(), cq[0].data()}};
  EXPECT_THROW(test_rotation_batch(broken, 1.0, 1e-6, enough), std::invalid_argument);
}

}  // namespace
}  // namespace evbatch
