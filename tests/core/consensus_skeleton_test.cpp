#include "evbatch/core/consensus_skeleton.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

namespace evbatch {
namespace {

// A star: one junction at the origin and a two-node arm to each given tip (z = 0).
SkeletonGraph star(const std::vector<Eigen::Vector2d>& tips, Eigen::Vector2d centre = {0.0, 0.0}) {
  SkeletonGraph g;
  SkeletonNode root;
  root.position = Eigen::Vector3d(centre.x(), centre.y(), 0.0);
  root.radius = 0.1;
  g.nodes.push_back(root);
  for (const Eigen::Vector2d& tip : tips) {
    SkeletonNode middle, end;
    middle.position = Eigen::Vector3d(0.5 * (centre.x() + tip.x()), 0.5 * (centre.y() + tip.y()), 0.0);
    end.position = Eigen::Vector3d(tip.x(), tip.y(), 0.0);
    middle.radius = end.radius = 0.05;
    g.nodes.push_back(middle);
    g.nodes.push_back(end);
    const int m = g.node_count() - 2;
    g.edges.emplace_back(0, m);
    g.edges.emplace_back(m, m + 1);
  }
  return g;
}

const std::vector<Eigen::Vector2d> kFourTips = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};

TEST(ConsensusSkeleton, CountsFeatureNodesWithoutAPartnerOnBothSides) {
  const SkeletonGraph four = star(kFourTips);
  const SkeletonGraph three = star({{1, 0}, {0, 1}, {-1, 0}});
  EXPECT_EQ(feature_disagreement(four, four, 0.2), 0);
  // One terminal of `four` has no partner.
  EXPECT_EQ(feature_disagreement(four, three, 0.2), 1);
  EXPECT_EQ(feature_disagreement(three, four, 0.2), 1);
  // Moved beyond the radius: the moved tip and its old place are both unmatched.
  const SkeletonGraph moved = star({{1, 0}, {0, 1}, {-1, 0}, {0.5, -1}});
  EXPECT_EQ(feature_disagreement(four, moved, 0.2), 2);
  EXPECT_EQ(feature_disagreement(four, moved, 0.6), 0);
  // The junction moved by 0.5: it and its old place are unmatched; the tips stayed.
  const SkeletonGraph shifted = star(kFourTips, {0.5, 0.0});
  EXPECT_EQ(feature_disagreement(four, shifted, 0.2), 2);
}

TEST(ConsensusSkeleton, KeepsTheMajorityStructureAndTheLowestIndexOnATie) {
  const SkeletonGraph four = star(kFourTips);
  const SkeletonGraph three = star({{1, 0}, {0, 1}, {-1, 0}});
  ConsensusSkeletonOptions options;
  options.match_radius = 0.2;
  // The three-tip run is the odd one out whichever position it has.
  for (int odd = 0; odd < 3; ++odd) {
    std::vector<SkeletonGraph> runs(3, four);
    runs[odd] = three;
    const ConsensusSkeletonResult result = consensus_skeleton(runs, options);
    EXPECT_EQ(result.chosen, odd == 0 ? 1 : 0) << "odd run " << odd;
    EXPECT_EQ(result.total[odd], 2);
    EXPECT_EQ(result.disagreement[odd][odd], 0);
  }
  // Two runs that disagree: a tie, so the first (the single-run skeleton) stays.
  const ConsensusSkeletonResult tie = consensus_skeleton({three, four}, options);
  EXPECT_EQ(tie.chosen, 0);
  EXPECT_EQ(tie.disagreement[0][1], tie.disagreement[1][0]);
  // One run is its own consensus.
  EXPECT_EQ(consensus_skeleton({four}, options).chosen, 0);
}

TEST(ConsensusSkeleton, RefusesNoRunsAndABadRadius) {
  ConsensusSkeletonOptions options;
  EXPECT_THROW((void)consensus_skeleton({star(kFourTips)}, options), std::invalid_argument);
  options.match_radius = 0.1;
  EXPECT_THROW((void)consensus_skeleton({}, options), std::invalid_argument);
}

}  // namespace
}  // namespace evbatch
