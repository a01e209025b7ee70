#include "evbatch/core/assignment_baseline.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>

#include "evbatch/core/feature_graph.h"
#include "synthetic_skeleton.h"

namespace evbatch {
namespace {

double brute_force_minimum(const std::vector<std::vector<double>>& cost) {
  const int n = static_cast<int>(cost.size()), m = static_cast<int>(cost[0].size());
  std::vector<int> columns(m);
  std::iota(columns.begin(), columns.end(), 0);
  double best = std::numeric_limits<double>::infinity();
  do {
    double total = 0;
    for (int i = 0; i < n; ++i) total += cost[i][columns[i]];
    best = std::min(best, total);
  } while (std::next_permutation(columns.begin(), columns.end()));
  return best;
}

TEST(AssignmentBaseline, HungarianMatchesBruteForce) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 10.0);
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 2 + trial % 4, m = n + trial % 3;
    std::vector<std::vector<double>> cost(n, std::vector<double>(m));
    for (auto& row : cost)
      for (double& c : row) c = u(rng);
    const std::vector<int> a = hungarian_assignment(cost);
    double total = 0;
    std::vector<char> used(m, 0);
    for (int i = 0; i < n; ++i) {
      ASSERT_GE(a[i], 0);
      EXPECT_FALSE(used[a[i]]);
      used[a[i]] = 1;
      total += cost[i][a[i]];
    }
    EXPECT_NEAR(total, brute_force_minimum(cost), 1e-9);
  }
}

TEST(AssignmentBaseline, SelfMatchIsIdentityUpToSymmetricTwins) {
  std::vector<std::string> names;
  const SkeletonGraph s = testing::make_quadruped({}, &names);
  const FeatureGraph g = build_feature_graph(s).graph;
  const AssignmentBaselineResult r = assignment_baseline(g, g);
  ASSERT_EQ(static_cast<int>(r.pairs.size()), g.size());
  for (const MatchedPair& pair : r.pairs) {
    // Left/right twins have equal descriptors: the baseline cannot tell them apart, which is
    // exactly the weakness the paper names (§5). Same-kind, same-centricity is all it assures.
    EXPECT_EQ(g.is_junction(pair.p), g.is_junction(pair.q));
    EXPECT_NEAR(g.centricity[pair.p], g.centricity[pair.q], 1e-9);
  }
}

}  // namespace
}  // namespace evbatch
