#include "evbatch/core/skeleton_graph.h"

#include <gtest/gtest.h>

#include "test_graphs.h"

namespace evbatch {
namespace {

TEST(SkeletonGraph, FeatureNodesAreJunctionsFirstThenTerminalsInNodeOrder) {
  // Two junctions (1 and 4) joined by a chain through 2 and 3 (degree 2: not features).
  SkeletonGraph g;
  for (int i = 0; i < 9; ++i) g.nodes.push_back({Eigen::Vector3d(i, 0, 0), 1.0});
  g.edges = {{0, 1}, {1, 2}, {2, 3}, {3, 4}, {4, 5}, {1, 6}, {4, 7}, {4, 8}};
  const FeatureNodes f = find_feature_nodes(g);
  EXPECT_EQ(f.junction_count, 2);
  EXPECT_EQ(f.skeletal_index, (std::vector<int>{1, 4, 0, 5, 6, 7, 8}));
  EXPECT_EQ(f.kind[1], FeatureKind::kJunction);
  EXPECT_EQ(f.kind[2], FeatureKind::kTerminal);
  EXPECT_TRUE(f.is_junction(1));
  EXPECT_FALSE(f.is_junction(2));
}

TEST(SkeletonGraph, CyclesAreAllowed) {
  // A loop (like an elephant's ear) hanging off a chain: 0-1-2-3-1 and 1-4.
  SkeletonGraph g;
  for (int i = 0; i < 5; ++i) g.nodes.push_back({Eigen::Vector3d(i, i * i, 0), 1.0});
  g.edges = {{0, 1}, {1, 2}, {2, 3}, {3, 1}, {1, 4}};
  EXPECT_NO_THROW(g.validate());
  const FeatureNodes f = find_feature_nodes(g);
  EXPECT_EQ(f.junction_count, 1);   // node 1 has degree 4
  EXPECT_EQ(f.size(), 3);           // terminals 0 and 4
}

TEST(SkeletonGraph, ValidateNamesTheProblem) {
  SkeletonGraph g = testing::make_y_graph();
  g.edges.emplace_back(0, 7);
  EXPECT_THROW(
      {
        try {
          g.validate();
        } catch (const std::invalid_argument& e) {
          EXPECT_NE(std::string(e.what()).find("out of range"), std::string::npos);
          throw;
        }
      },
      std::invalid_argument);
  g = testing::make_y_graph();
  g.edges.emplace_back(2, 2);
  EXPECT_THROW(g.validate(), std::invalid_argument);
  g = testing::make_y_graph();
  g.nodes[1].radius = -1.0;
  EXPECT_THROW(g.validate(), std::invalid_argument);
  g = testing::make_y_graph();
  g.nodes[1].position.x() = std::nan("");
  EXPECT_THROW(g.validate(), std::invalid_argument);
}

TEST(SkeletonGraph, ConnectedComponentsLabelInOrderOfLowestNode) {
  SkeletonGraph g;
  for (int i = 0; i < 5; ++i) g.nodes.push_back({Eigen::Vector3d(i, 0, 0), 1.0});
  g.edges = {{0, 3}, {1, 4}};
  int count = 0;
  const std::vector<int> label = connected_components(g, &count);
  EXPECT_EQ(count, 3);
  EXPECT_EQ(label, (std::vector<int>{0, 1, 2, 0, 1}));
}

}  // namespace
}  // namespace evbatch
