#include "evbatch/core/compatible_skeletons.h"

#include <gtest/gtest.h>

#include <map>
#include <set>
#include <string>

#include "evbatch/core/feature_graph.h"
#include "evbatch/core/match_feature_graphs.h"
#include "synthetic_skeleton.h"

namespace evbatch {
namespace {

struct Named {
  SkeletonGraph graph;
  std::vector<std::string> names;  // per skeletal node
};

Named quadruped(double fore_swing, double hind_swing, double tail_lift) {
  testing::QuadrupedShape shape;
  shape.fore_leg_swing = fore_swing;
  shape.hind_leg_swing = hind_swing;
  shape.tail_lift = tail_lift;
  Named out;
  out.graph = testing::make_quadruped(shape, &out.names);
  return out;
}

// (node of A, node of B) for every name present on both, in A's node order; `skip` left out.
std::vector<std::pair<int, int>> matches_by_name(const Named& a, const Named& b,
                                                 const std::string& skip = "") {
  std::map<std::string, int> in_b;
  for (int v = 0; v < b.graph.node_count(); ++v) {
    if (!b.names[v].empty()) in_b[b.names[v]] = v;
  }
  std::vector<std::pair<int, int>> matches;
  for (int v = 0; v < a.graph.node_count(); ++v) {
    if (a.names[v].empty() || a.names[v] == skip || !in_b.count(a.names[v])) continue;
    matches.emplace_back(v, in_b.at(a.names[v]));
  }
  return matches;
}

std::set<std::pair<int, int>> edges_of(const std::vector<int>& nodes) {
  std::set<std::pair<int, int>> edges;
  for (std::size_t k = 1; k < nodes.size(); ++k) {
    edges.emplace(std::min(nodes[k - 1], nodes[k]), std::max(nodes[k - 1], nodes[k]));
  }
  return edges;
}

double total_edge_length(const SkeletonGraph& g) {
  double total = 0.0;
  for (const auto& [u, v] : g.edges) total += (g.nodes[u].position - g.nodes[v].position).norm();
  return total;
}

// Every path is a walk along skeleton edges, no edge is in two paths, ends agree across sides.
void expect_well_formed(const CompatibleSkeletonsResult& r, const SkeletonGraph& a,
                        const SkeletonGraph& b, const std::vector<std::pair<int, int>>& matches) {
  std::set<std::pair<int, int>> graph_edges_a, graph_edges_b, used_a, used_b;
  for (const auto& [u, v] : a.edges) graph_edges_a.emplace(std::min(u, v), std::max(u, v));
  for (const auto& [u, v] : b.edges) graph_edges_b.emplace(std::min(u, v), std::max(u, v));
  for (const CompatiblePath& p : r.paths) {
    ASSERT_GE(p.nodes_a.size(), 2u);
    ASSERT_GE(p.nodes_b.size(), 2u);
    for (const auto& e : edges_of(p.nodes_a)) {
      EXPECT_TRUE(graph_edges_a.count(e)) << "not an edge of A";
      EXPECT_TRUE(used_a.insert(e).second) << "edge of A in two paths";
    }
    for (const auto& e : edges_of(p.nodes_b)) {
      EXPECT_TRUE(graph_edges_b.count(e)) << "not an edge of B";
      EXPECT_TRUE(used_b.insert(e).second) << "edge of B in two paths";
    }
    if (p.match_start >= 0) {
      EXPECT_EQ(p.nodes_a.front(), matches[p.match_start].first);
      EXPECT_EQ(p.nodes_b.front(), matches[p.match_start].second);
    }
    if (p.match_end >= 0) {
      EXPECT_EQ(p.nodes_a.back(), matches[p.match_end].first);
      EXPECT_EQ(p.nodes_b.back(), matches[p.match_end].second);
    }
    EXPECT_FALSE(p.pairs.empty());
  }
}

TEST(CompatibleSkeletons, BentCopyGivesOnePathPerFeatureTreeEdgeWithEqualLengths) {
  const Named a = quadruped(0.0, 0.0, 0.0);
  const Named b = quadruped(0.5, -0.4, 0.7);  // swung legs and lifted tail: same bone lengths
  const auto matches = matches_by_name(a, b);
  ASSERT_EQ(matches.size(), 11u);  // 3 junctions, 8 terminals
  const CompatibleSkeletonsResult r = build_compatible_skeletons(a.graph, b.graph, matches);
  // All features matched: the paths are the 10 edges of the feature tree, ends both matched.
  ASSERT_EQ(r.paths.size(), 10u);
  EXPECT_EQ(r.kept_pairs.size(), 10u);
  EXPECT_TRUE(r.dropped_pairs.empty());
  EXPECT_EQ(r.branching_nodes_a, 0);
  double sum_a = 0.0;
  for (const CompatiblePath& p : r.paths) {
    EXPECT_GE(p.match_start, 0);
    EXPECT_GE(p.match_end, 0);
    EXPECT_NEAR(p.length_a, p.length_b, 1e-9 * (1.0 + p.length_a));
    EXPECT_GT(p.length_a, 0.0);
    sum_a += p.length_a;
  }
  // A tree is covered exactly once.
  EXPECT_NEAR(sum_a, total_edge_length(a.graph), 1e-9);
  expect_well_formed(r, a.graph, b.graph, matches);
}

TEST(CompatibleSkeletons, BentCopyMatchedByElectorsVoting) {
  const Named a = quadruped(0.0, 0.0, 0.0);
  const Named b = quadruped(0.45, -0.35, 0.5);
  const FeatureGraph fa = build_feature_graph(a.graph).graph;
  const FeatureGraph fb = build_feature_graph(b.graph).graph;
  const MatchResult match = match_feature_graphs(fa, fb);
  std::vector<std::pair<int, int>> matches;
  int same_name = 0;
  for (const MatchedPair& m : match.electors_voting.pairs) {
    const int na = fa.skeletal_index[m.p], nb = fb.skeletal_index[m.q];
    matches.emplace_back(na, nb);
    same_name += a.names[na] == b.names[nb];
  }
  ASSERT_EQ(same_name, 11) << "the matcher should find the bent copy's correspondence";
  const CompatibleSkeletonsResult r = build_compatible_skeletons(a.graph, b.graph, matches);
  ASSERT_EQ(r.paths.size(), 10u);
  for (const CompatiblePath& p : r.paths) {
    EXPECT_NEAR(p.length_a, p.length_b, 1e-9 * (1.0 + p.length_a));
  }
  expect_well_formed(r, a.graph, b.graph, matches);
}

TEST(CompatibleSkeletons, UnmatchedJunctionSplitsSharedPathsThere) {
  const Named a = quadruped(0.0, 0.0, 0.0);
  const Named b = quadruped(0.3, 0.3, 0.3);
  const auto matches = matches_by_name(a, b, "head_junction");
  ASSERT_EQ(matches.size(), 10u);
  const CompatibleSkeletonsResult r = build_compatible_skeletons(a.graph, b.graph, matches);
  // Nose, both ears and the shoulders are pairwise adjacent through the unmatched head: 6 kept
  // pairs there whose paths overlap; splitting at the head gives 4 segments, so still 10 paths.
  EXPECT_EQ(r.kept_pairs.size(), 6u + 6u);
  ASSERT_EQ(r.paths.size(), 10u);
  EXPECT_EQ(r.branching_nodes_a, 1);
  EXPECT_EQ(r.branching_nodes_b, 1);
  EXPECT_TRUE(r.dropped_pairs.empty());
  int branching_ends = 0;
  for (const CompatiblePath& p : r.paths) {
    branching_ends += (p.match_start < 0) + (p.match_end < 0);
    EXPECT_NEAR(p.length_a, p.length_b, 1e-9 * (1.0 + p.length_a));
    if (p.match_start < 0 || p.match_end < 0) EXPECT_EQ(p.pairs.size(), 3u);  // 3 pairs per branch
  }
  EXPECT_EQ(branching_ends, 4);
  expect_well_formed(r, a.graph, b.graph, matches);

  // Without splitting, every kept pair keeps its whole (overlapping) path.
  CompatibleSkeletonsOptions whole;
  whole.split_overlaps = false;
  const CompatibleSkeletonsResult unsplit =
      build_compatible_skeletons(a.graph, b.graph, matches, whole);
  EXPECT_EQ(unsplit.paths.size(), r.kept_pairs.size());
}

// A star (one junction) against a skeleton where the same three leaves hang off two junctions.
TEST(CompatibleSkeletons, DifferentBranchingDropsAPairUntilPathsPairOneToOne) {
  SkeletonGraph star;
  star.nodes = {{{0, 0, 0}, 0.1}, {{1, 0, 0}, 0.1}, {{0, 1, 0}, 0.1}, {{-1, -1, 0}, 0.1}};
  star.edges = {{0, 1}, {0, 2}, {0, 3}};  // centre 0; leaves x=1, y=2, z=3
  // B: leaves x=1, y=2 on junction 0; z=3 via node 4, a junction with a side branch to 5.
  SkeletonGraph split;
  split.nodes = {{{0, 0, 0}, 0.1},   {{1, 0, 0}, 0.1},       {{0, 1, 0}, 0.1},
                 {{-1, -1, 0}, 0.1}, {{-0.5, -0.5, 0}, 0.1}, {{-0.5, -1.0, 0}, 0.1}};
  split.edges = {{0, 1}, {0, 2}, {0, 4}, {4, 3}, {4, 5}};
  const std::vector<std::pair<int, int>> matches = {{1, 1}, {2, 2}, {3, 3}};
  const CompatibleSkeletonsResult r = build_compatible_skeletons(star, split, matches);
  EXPECT_EQ(r.kept_pairs.size(), 3u);
  // Leaf 3 is reached via 0-4-3 on B: nodes 0 and 4 are both passed, but only 0 branches among
  // the kept paths (node 5 is off every path), so the segments still pair 1-1.
  EXPECT_TRUE(r.dropped_pairs.empty());
  EXPECT_EQ(r.paths.size(), 3u);
  expect_well_formed(r, star, split, matches);

  // Now make the third leaf's path branch off at 4 on B: leaf z2 at node 5 is also matched.
  SkeletonGraph star4 = star;
  star4.nodes.push_back({{-1, 0, 0}, 0.1});
  star4.edges.emplace_back(0, 4);  // A: four leaves on one centre
  const std::vector<std::pair<int, int>> four = {{1, 1}, {2, 2}, {3, 3}, {4, 5}};
  const CompatibleSkeletonsResult c = build_compatible_skeletons(star4, split, four);
  EXPECT_EQ(c.kept_pairs.size(), 6u);
  // A has 4 segments around one centre; B has 5 (two junctions, 0 and 4): signature of B's
  // segment 0-4 ({x,y} x {z,w}) does not exist on A, so pairs are dropped until it pairs 1-1.
  EXPECT_FALSE(c.dropped_pairs.empty());
  EXPECT_FALSE(c.paths.empty());
  expect_well_formed(c, star4, split, four);
}

TEST(CompatibleSkeletons, RejectsBadMatches) {
  const Named a = quadruped(0.0, 0.0, 0.0);
  EXPECT_THROW((void)build_compatible_skeletons(a.graph, a.graph, {{0, 0}, {0, 1}}),
               std::invalid_argument);
  EXPECT_THROW((void)build_compatible_skeletons(a.graph, a.graph, {{0, a.graph.node_count()}}),
               std::invalid_argument);
}

TEST(CompatibleSkeletons, Deterministic) {
  const Named a = quadruped(0.0, 0.0, 0.0);
  const Named b = quadruped(0.2, 0.1, 0.0);
  const auto matches = matches_by_name(a, b, "front_junction");
  const auto r1 = build_compatible_skeletons(a.graph, b.graph, matches);
  const auto r2 = build_compatible_skeletons(a.graph, b.graph, matches);
  ASSERT_EQ(r1.paths.size(), r2.paths.size());
  for (std::size_t k = 0; k < r1.paths.size(); ++k) {
    EXPECT_EQ(r1.paths[k].nodes_a, r2.paths[k].nodes_a);
    EXPECT_EQ(r1.paths[k].nodes_b, r2.paths[k].nodes_b);
  }
}

}  // namespace
}  // namespace evbatch
