#include "evbatch/core/skeleton_descriptors.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "evbatch/core/skeletal_geodesics.h"
#include "test_graphs.h"

namespace evbatch {
namespace {

TEST(SkeletonDescriptors, YGraphByHand) {
  const SkeletonGraph g = testing::make_y_graph();
  const SkeletonDescriptors d = compute_skeleton_descriptors(g);
  // Features: junction 0, terminals 1 (x arm), 2 (y arm), 3 (z arm).
  ASSERT_EQ(d.features.size(), 4);
  EXPECT_EQ(d.features.skeletal_index, (std::vector<int>{0, 1, 2, 3}));
  // Mean geodesic to all 4 nodes: centre (0+1+2+3)/4 = 1.5; tip1 (1+0+3+4)/4 = 2;
  // tip2 (2+3+0+5)/4 = 2.5; tip3 (3+4+5+0)/4 = 3. Normalised by the maximum 3.
  EXPECT_DOUBLE_EQ(d.max_mean_geodesic, 3.0);
  EXPECT_DOUBLE_EQ(d.centricity[0], 0.5);
  EXPECT_DOUBLE_EQ(d.centricity[1], 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(d.centricity[3], 1.0);
  // Path lengths normalised by the longest feature path (tip2-tip3 = 5).
  EXPECT_DOUBLE_EQ(d.max_feature_geodesic, 5.0);
  EXPECT_DOUBLE_EQ(d.path_length(1, 2), 3.0 / 5.0);
  EXPECT_DOUBLE_EQ(d.path_length(2, 1), 3.0 / 5.0);
  EXPECT_DOUBLE_EQ(d.path_length(0, 3), 3.0 / 5.0);
  // Length-weighted path radius of tip1-tip2: edge 1-0 length 1 mean radius 0.75, edge 0-2
  // length 2 mean radius 0.625: (0.75 + 1.25) / 3.
  const double r12 = (0.75 * 1 + 0.625 * 2) / 3.0;
  // The largest average path radius is on the shortest arm: centre-tip1, (1 + 0.5)/2 = 0.75.
  EXPECT_DOUBLE_EQ(d.max_path_radius, 0.75);
  EXPECT_NEAR(d.path_radius(1, 2), r12 / 0.75, 1e-15);
}

TEST(SkeletonDescriptors, UniformNodeAverageOption) {
  SkeletonDescriptorOptions options;
  options.length_weighted_path_radius = false;
  const SkeletonDescriptors d = compute_skeleton_descriptors(testing::make_y_graph(), options);
  // tip1-tip2 passes nodes 1, 0, 2: (0.5 + 1 + 0.25) / 3.
  const double r12 = 1.75 / 3.0;
  EXPECT_NEAR(d.path_radius(1, 2) * d.max_path_radius, r12, 1e-15);
}

TEST(SkeletonDescriptors, PathRadiusScalesDivideByTheMedianOrRank) {
  const SkeletonGraph g = testing::make_y_graph();
  const SkeletonDescriptors by_max = compute_skeleton_descriptors(g);
  const Eigen::MatrixXd raw = by_max.path_radius * by_max.max_path_radius;
  std::vector<double> pairs;  // the 6 pairs of distinct features
  for (int i = 0; i < 4; ++i) {
    for (int j = i + 1; j < 4; ++j) pairs.push_back(raw(i, j));
  }
  std::sort(pairs.begin(), pairs.end());
  const double median = 0.5 * (pairs[2] + pairs[3]);
  EXPECT_NEAR(by_max.median_path_radius, median, 1e-15);
  EXPECT_DOUBLE_EQ(pairs.back(), by_max.max_path_radius);  // the paper's scale

  SkeletonDescriptorOptions options;
  options.path_radius_scale = PathRadiusScale::kMedian;
  const SkeletonDescriptors by_median = compute_skeleton_descriptors(g, options);
  options.path_radius_scale = PathRadiusScale::kRank;
  const SkeletonDescriptors by_rank = compute_skeleton_descriptors(g, options);
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      if (i == j) {
        EXPECT_EQ(by_rank.path_radius(i, j), 0.0);
        continue;
      }
      EXPECT_NEAR(by_median.path_radius(i, j) * median, raw(i, j), 1e-15) << i << "," << j;
      // Mid-rank among the 6 pairs, + 0.5: those below, plus half of the equal ones (itself too).
      double below = 0.0;
      for (const double v : pairs) below += v < raw(i, j) ? 1.0 : v == raw(i, j) ? 0.5 : 0.0;
      EXPECT_NEAR(by_rank.path_radius(i, j), below / 6.0, 1e-15) << i << "," << j;
    }
  }
  // Other descriptors do not depend on the radius scale.
  EXPECT_EQ(by_rank.path_length, by_max.path_length);
  EXPECT_EQ(by_rank.centricity, by_max.centricity);

  // Doubling every radius changes no scaled value (the ranks are not even rounded differently).
  SkeletonGraph thicker = g;
  for (auto& node : thicker.nodes) node.radius *= 2.0;
  EXPECT_EQ(compute_skeleton_descriptors(thicker, options).path_radius, by_rank.path_radius);
  options.path_radius_scale = PathRadiusScale::kMedian;
  EXPECT_TRUE(compute_skeleton_descriptors(thicker, options)
                  .path_radius.isApprox(by_median.path_radius, 1e-15));
}

TEST(SkeletonDescriptors, GeodesicsFollowEdgesNotStraightLines) {
  // An L-shaped chain: the geodesic end to end is 2, the straight line sqrt(2).
  SkeletonGraph g;
  g.nodes = {{Eigen::Vector3d(1, 0, 0), 1}, {Eigen::Vector3d(0, 0, 0), 1}, {Eigen::Vector3d(0, 1, 0), 1}};
  g.edges = {{0, 1}, {1, 2}};
  const Eigen::MatrixXd geo = all_pairs_skeletal_geodesics(g);
  EXPECT_DOUBLE_EQ(geo(0, 2), 2.0);
  EXPECT_DOUBLE_EQ(geo(2, 0), 2.0);
}

TEST(SkeletonDescriptors, RejectsDisconnectedOrFeaturelessSkeletons) {
  SkeletonGraph g = testing::make_y_graph();
  g.nodes.push_back({Eigen::Vector3d(9, 9, 9), 1.0});
  EXPECT_THROW((void)compute_skeleton_descriptors(g), std::invalid_argument);
  SkeletonGraph ring;
  for (int i = 0; i < 4; ++i) ring.nodes.push_back({Eigen::Vector3d(i % 2, i / 2, 0), 1.0});
  ring.edges = {{0, 1}, {1, 3}, {3, 2}, {2, 0}};
  EXPECT_THROW((void)compute_skeleton_descriptors(ring), std::invalid_argument);
}

}  // namespace
}  // namespace evbatch
