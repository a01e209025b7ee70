#include "evbatch/core/resolve_mirror_flips.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <string>
#include <vector>

#include "evbatch/core/feature_graph.h"
#include "evbatch/core/match_feature_graphs.h"
#include "synthetic_skeleton.h"
#include "test_graphs.h"

namespace evbatch {
namespace {

using Named = testing::NamedFeatureGraph;

Named person(const testing::PersonShape& shape = {},
             const Eigen::Matrix3d& rotation = Eigen::Matrix3d::Identity()) {
  std::vector<std::string> node_names;
  const SkeletonGraph s = testing::make_person(shape, &node_names);
  return testing::named_feature_graph(
      testing::transformed(s, rotation, 1.3, Eigen::Vector3d(2, 0, 1)), node_names);
}

std::vector<MatchedPair> by_name(const Named& a, const Named& b,
                                 const std::vector<std::pair<std::string, std::string>>& names) {
  std::vector<MatchedPair> pairs;
  for (const auto& [p, q] : names) pairs.push_back({a.index(p), b.index(q), 10});
  return pairs;
}

// The answer with both feet swapped: what T4 returns when a mirror fits as well as the truth.
const std::vector<std::pair<std::string, std::string>> kFeetSwapped = {
    {"pelvis_junction", "pelvis_junction"}, {"neck_junction", "neck_junction"},
    {"left_foot", "right_foot"},            {"right_foot", "left_foot"},
    {"head_top", "head_top"},               {"left_hand", "left_hand"},
    {"right_hand", "right_hand"}};

std::vector<std::int64_t> votes_everywhere(const Named& a, const Named& b) {
  return std::vector<std::int64_t>(static_cast<std::size_t>(a.graph.size()) * b.graph.size(), 5);
}

void expect_feet_right(const Named& a, const Named& b, const std::vector<MatchedPair>& pairs) {
  for (const MatchedPair& m : pairs) {
    if (a.names[m.p].find("foot") != std::string::npos) EXPECT_EQ(a.names[m.p], b.names[m.q]);
  }
}

TEST(ResolveMirrorFlips, SwapsMirroredFeetBackOnAPosedTurnedCopy) {
  const Named a = person();
  testing::PersonShape pose;
  pose.leg_spread = 0.25;
  pose.foot_turn = 0.4;
  const Named b = person(pose, Eigen::AngleAxisd(3.0, Eigen::Vector3d::UnitZ()).toRotationMatrix());
  const std::vector<MatchedPair> pairs = by_name(a, b, kFeetSwapped);
  const MirrorFlipResult r = resolve_mirror_flips(a.graph, b.graph, pairs, votes_everywhere(a, b));
  EXPECT_EQ(r.flips, 1);
  EXPECT_EQ(r.candidates, 1);
  ASSERT_EQ(r.pairs.size(), pairs.size());
  expect_feet_right(a, b, r.pairs);
  // Everything else is as given, in the same order.
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    if (a.names[pairs[i].p].find("foot") == std::string::npos) {
      EXPECT_EQ(r.pairs[i].p, pairs[i].p);
      EXPECT_EQ(r.pairs[i].q, pairs[i].q);
    }
  }
}

TEST(ResolveMirrorFlips, LeavesAConsistentAnswerAlone) {
  const Named a = person(), b = person();
  std::vector<std::pair<std::string, std::string>> identity;
  for (const std::string& n : a.names) identity.emplace_back(n, n);
  const std::vector<MatchedPair> pairs = by_name(a, b, identity);
  const MirrorFlipResult r = resolve_mirror_flips(a.graph, b.graph, pairs, votes_everywhere(a, b));
  EXPECT_EQ(r.flips, 0);
  EXPECT_EQ(r.candidates, 1);
  for (std::size_t i = 0; i < pairs.size(); ++i) EXPECT_EQ(r.pairs[i].q, pairs[i].q);
}

TEST(ResolveMirrorFlips, NeverUsesACellWithoutVotesAndHonoursItsSwitches) {
  const Named a = person(), b = person();
  const std::vector<MatchedPair> pairs = by_name(a, b, kFeetSwapped);
  std::vector<std::int64_t> votes = votes_everywhere(a, b);
  votes[static_cast<std::size_t>(a.index("left_foot")) * b.graph.size() + b.index("left_foot")] = 0;
  EXPECT_EQ(resolve_mirror_flips(a.graph, b.graph, pairs, votes).flips, 0);

  const std::vector<std::int64_t> all = votes_everywhere(a, b);
  MirrorFlipOptions off;
  off.enabled = false;
  EXPECT_EQ(resolve_mirror_flips(a.graph, b.graph, pairs, all, off).flips, 0);
  MirrorFlipOptions strict;
  strict.min_chirality = 1.0;  // no foot reaches a determinant of 1
  EXPECT_EQ(resolve_mirror_flips(a.graph, b.graph, pairs, all, strict).flips, 0);
  MirrorFlipOptions ratio;
  ratio.min_vote_ratio = 1.5;  // the swapped cells hold as many votes as the current ones
  EXPECT_EQ(resolve_mirror_flips(a.graph, b.graph, pairs, all, ratio).flips, 0);
  FeatureGraph unknown = a.graph;
  unknown.chirality.clear();
  EXPECT_EQ(resolve_mirror_flips(unknown, b.graph, pairs, all).flips, 0);
  EXPECT_EQ(resolve_mirror_flips(a.graph, b.graph, pairs, all).flips, 1);
}

TEST(ResolveMirrorFlips, InvalidInputThrows) {
  const Named a = person(), b = person();
  const std::vector<MatchedPair> pairs = by_name(a, b, kFeetSwapped);
  EXPECT_THROW((void)resolve_mirror_flips(a.graph, b.graph, pairs, {1, 2, 3}), std::invalid_argument);
  const std::vector<std::int64_t> votes = votes_everywhere(a, b);
  std::vector<MatchedPair> out_of_range = pairs;
  out_of_range[0].q = b.graph.size();
  EXPECT_THROW((void)resolve_mirror_flips(a.graph, b.graph, out_of_range, votes), std::invalid_argument);
  FeatureGraph short_chirality = a.graph;
  short_chirality.chirality.pop_back();
  EXPECT_THROW((void)resolve_mirror_flips(short_chirality, b.graph, pairs, votes), std::invalid_argument);
  for (const double bad : {-0.1, 1.1}) {
    MirrorFlipOptions o;
    o.min_chirality = bad;
    EXPECT_THROW(o.validate(), std::invalid_argument);
    MirrorFlipOptions c;
    c.max_centricity_difference = bad;
    EXPECT_THROW(c.validate(), std::invalid_argument);
  }
  MirrorFlipOptions v;
  v.min_vote_ratio = -1.0;
  EXPECT_THROW((void)resolve_mirror_flips(a.graph, b.graph, pairs, votes_everywhere(a, b), v),
               std::invalid_argument);
}

// match_feature_graphs runs the step on the electors-voting answer after sibling refinement.
TEST(ResolveMirrorFlips, MatchFeatureGraphsAppliesItAfterVoting) {
  const Named a = person();
  const Named b = person({}, Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ()).toRotationMatrix());
  MatchingOptions options;
  options.mirror_flips.enabled = false;
  const MatchResult off = match_feature_graphs(a.graph, b.graph, options);
  options.mirror_flips.enabled = true;
  const MatchResult on = match_feature_graphs(a.graph, b.graph, options);
  const MirrorFlipResult expected =
      resolve_mirror_flips(a.graph, b.graph, off.electors_voting.pairs, off.search.votes);
  ASSERT_EQ(on.electors_voting.pairs.size(), expected.pairs.size());
  for (std::size_t i = 0; i < expected.pairs.size(); ++i) {
    EXPECT_EQ(on.electors_voting.pairs[i].p, expected.pairs[i].p);
    EXPECT_EQ(on.electors_voting.pairs[i].q, expected.pairs[i].q);
  }
  EXPECT_EQ(on.mirror_flips.flips, expected.flips);
  EXPECT_EQ(on.mirror_flips.candidates, expected.candidates);
  expect_feet_right(a, b, on.electors_voting.pairs);
}

}  // namespace
}  // namespace evbatch
