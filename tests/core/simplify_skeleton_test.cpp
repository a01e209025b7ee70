#include "evbatch/core/simplify_skeleton.h"

#include <gtest/gtest.h>

#include <tuple>
#include <vector>

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace evbatch {
namespace {

// Appends a node and returns its index; node_vertices gets {vertex} so merges can be tracked.
int add_node(SkeletonGraph* g, double x, double y, double radius, int vertex) {
  SkeletonNode node;
  node.position = Eigen::Vector3d(x, y, 0.0);
  node.radius = radius;
  g->nodes.push_back(node);
  g->node_vertices.push_back({vertex});
  return g->node_count() - 1;
}

// A straight chain of unit-spaced nodes from (x0, y0) in direction (dx, dy), attached to `from`.
int add_arm(SkeletonGraph* g, int from, double dx, double dy, int steps, double radius) {
  int previous = from;
  const Eigen::Vector3d start = g->nodes[from].position;
  for (int s = 1; s <= steps; ++s) {
    const int v = add_node(g, start.x() + dx * s, start.y() + dy * s, radius, g->node_count());
    g->edges.emplace_back(previous, v);
    previous = v;
  }
  return previous;
}

int total_vertices(const SkeletonGraph& g) {
  int total = 0;
  for (const auto& list : g.node_vertices) total += static_cast<int>(list.size());
  return total;
}

TEST(SimplifySkeleton, PrunesShortSpurAndKeepsLongArms) {
  // Star: junction radius 2 with three arms of length 10 and one spur of length 1.
  SkeletonGraph g;
  const int center = add_node(&g, 0, 0, 2.0, 0);
  add_arm(&g, center, 1, 0, 10, 0.5);
  add_arm(&g, center, -1, 0, 10, 0.5);
  add_arm(&g, center, 0, 1, 10, 0.5);
  add_arm(&g, center, 0, -1, 1, 0.5);  // spur: length 1 < 1.0 x radius 2
  SimplifySkeletonOptions options;
  options.prune_ratio = 1.0;
  const auto result = simplify_skeleton(g, options);
  EXPECT_EQ(result.terminals_before, 4);
  EXPECT_EQ(result.junctions_before, 1);
  EXPECT_EQ(result.branches_pruned, 1);
  EXPECT_EQ(result.nodes_pruned, 1);
  EXPECT_EQ(result.terminals_after, 3);
  EXPECT_EQ(result.junctions_after, 1);
  EXPECT_EQ(result.skeleton.node_count(), g.node_count() - 1);
  // The spur's vertex went to the junction.
  const auto& center_vertices = result.skeleton.node_vertices[0];
  EXPECT_EQ(center_vertices.size(), 2u);
  EXPECT_EQ(total_vertices(result.skeleton), total_vertices(g));
  EXPECT_NO_THROW(result.skeleton.validate());
}

TEST(SimplifySkeleton, PruneRatioThresholdIsStrict) {
  SkeletonGraph g;
  const int center = add_node(&g, 0, 0, 1.0, 0);
  add_arm(&g, center, 1, 0, 10, 0.5);
  add_arm(&g, center, -1, 0, 10, 0.5);
  add_arm(&g, center, 0, 1, 2, 0.5);  // length 2
  SimplifySkeletonOptions options;
  options.merge_ratio = 0.0;
  options.sibling_ratio = 0.0;
  options.prune_ratio = 2.0;  // 2 < 2 x 1 is false: kept
  EXPECT_EQ(simplify_skeleton(g, options).branches_pruned, 0);
  options.prune_ratio = 2.01;
  EXPECT_EQ(simplify_skeleton(g, options).branches_pruned, 1);
}

TEST(SimplifySkeleton, NeverPrunesAPathGraph) {
  SkeletonGraph g;
  const int start = add_node(&g, 0, 0, 5.0, 0);
  add_arm(&g, start, 1, 0, 2, 5.0);
  const auto result = simplify_skeleton(g);
  EXPECT_EQ(result.branches_pruned, 0);
  EXPECT_EQ(result.skeleton.node_count(), 3);
  EXPECT_EQ(result.terminals_after, 2);
}

TEST(SimplifySkeleton, MergesJunctionClusterIntoLargerRadiusNode) {
  // Two junctions 1 apart (radii 1 and 3), each with two long arms: an "H" that is really an X.
  SkeletonGraph g;
  const int a = add_node(&g, 0, 0, 1.0, 0);
  const int b = add_node(&g, 1, 0, 3.0, 1);
  g.edges.emplace_back(a, b);
  add_arm(&g, a, -1, 1, 10, 0.5);
  add_arm(&g, a, -1, -1, 10, 0.5);
  add_arm(&g, b, 1, 1, 10, 0.5);
  add_arm(&g, b, 1, -1, 10, 0.5);
  SimplifySkeletonOptions options;
  options.prune_ratio = 0.0;
  options.merge_ratio = 2.0;  // path 1 < 2 x max(1, 3)
  options.girdle_share = 0.0;  // two arms at each end and halves of equal length: two girdles
  const auto result = simplify_skeleton(g, options);
  EXPECT_EQ(result.junctions_before, 2);
  EXPECT_EQ(result.junctions_merged, 1);
  EXPECT_EQ(result.girdle_pairs_kept, 0);
  EXPECT_EQ(result.junctions_after, 1);
  EXPECT_EQ(result.terminals_after, 4);
  // The survivor is node b (larger radius): position and radius unchanged.
  const auto degrees = result.skeleton.degrees();
  const int merged =
      static_cast<int>(std::find(degrees.begin(), degrees.end(), 4) - degrees.begin());
  ASSERT_LT(merged, result.skeleton.node_count());
  EXPECT_EQ(result.source_node[merged], b);
  EXPECT_DOUBLE_EQ(result.skeleton.nodes[merged].radius, 3.0);
  EXPECT_EQ(result.skeleton.node_vertices[merged], (std::vector<int>{0, 1}));
  EXPECT_EQ(total_vertices(result.skeleton), total_vertices(g));
}

// Junctions a (radius 1) and b (radius 3) one apart, a carrying two arms of `a_arm_steps` and b two
// of 10 unit steps (sides of the path: 2 a_arm_steps and 20 of a total of 21 + 2 a_arm_steps).
SkeletonGraph short_path_between_arm_pairs(int a_arm_steps) {
  SkeletonGraph g;
  const int a = add_node(&g, 0, 0, 1.0, 0);
  const int b = add_node(&g, 1, 0, 3.0, 1);
  g.edges.emplace_back(a, b);
  add_arm(&g, a, -1, 0, a_arm_steps, 0.5);
  add_arm(&g, a, 0, 1, a_arm_steps, 0.5);
  add_arm(&g, b, 1, 0, 10, 0.5);
  add_arm(&g, b, 0, -1, 10, 0.5);
  return g;
}

// Only the tip-cluster operation, at `ratio` (cycles are still broken).
SimplifySkeletonOptions clusters_only(double ratio) {
  SimplifySkeletonOptions options;
  options.prune_ratio = 0.0;
  options.merge_ratio = 0.0;
  options.sibling_ratio = 0.0;
  options.cluster_ratio = ratio;
  return options;
}

// Only junction merging at the default merge_ratio, two girdles kept apart at `girdle_share`.
SimplifySkeletonOptions merges_only(double girdle_share) {
  SimplifySkeletonOptions options = clusters_only(0.0);
  options.merge_ratio = SimplifySkeletonOptions{}.merge_ratio;
  options.girdle_share = girdle_share;
  return options;
}

TEST(SimplifySkeleton, KeepsTwoGirdlesApart) {
  // Sides 20 and 20 of 41: both ends carry two terminal branches and both sides are heavy.
  const SkeletonGraph g = short_path_between_arm_pairs(10);
  const auto kept = simplify_skeleton(g, merges_only(0.2));
  EXPECT_EQ(kept.junctions_merged, 0);
  EXPECT_EQ(kept.girdle_pairs_kept, 1);
  EXPECT_EQ(kept.junctions_after, 2);
  EXPECT_EQ(kept.terminals_after, 4);
  EXPECT_EQ(kept.skeleton.node_count(), g.node_count());
  // The share bound is inclusive: 20 / 41 = 0.4878 keeps them at 0.4878, not just above.
  EXPECT_EQ(simplify_skeleton(g, merges_only(20.0 / 41.0)).girdle_pairs_kept, 1);
  const auto merged = simplify_skeleton(g, merges_only(0.49));
  EXPECT_EQ(merged.junctions_merged, 1);
  EXPECT_EQ(merged.girdle_pairs_kept, 0);
  EXPECT_EQ(merged.junctions_after, 1);
}

TEST(SimplifySkeleton, MergesAJunctionSplitWithALightSide) {
  // a's side holds its two arms of length 2 (4 of 25, 0.16): a head's ears, not a girdle.
  const SkeletonGraph g = short_path_between_arm_pairs(2);
  const auto result = simplify_skeleton(g, merges_only(0.2));
  EXPECT_EQ(result.junctions_merged, 1);
  EXPECT_EQ(result.girdle_pairs_kept, 0);
  EXPECT_EQ(result.junctions_after, 1);
  EXPECT_EQ(result.terminals_after, 4);
  EXPECT_EQ(simplify_skeleton(g, merges_only(0.15)).girdle_pairs_kept, 1);
}

TEST(SimplifySkeleton, MergesAJunctionSplitWithOneLimbAtAnEnd) {
  // A hip split in two: a carries one leg and the spine to the shoulders, b a leg and the tail.
  // Both sides are heavy, but a has one terminal branch: one junction, merged.
  SkeletonGraph g;
  const int a = add_node(&g, 0, 0, 1.0, 0);
  const int b = add_node(&g, -1, 0, 3.0, 1);
  g.edges.emplace_back(a, b);
  add_arm(&g, a, 0, -1, 10, 0.5);
  const int shoulders = add_arm(&g, a, 1, 0, 20, 1.0);
  add_arm(&g, shoulders, 0, -1, 10, 0.5);
  add_arm(&g, shoulders, 1, -1, 10, 0.5);
  add_arm(&g, b, -1, -1, 10, 0.5);
  add_arm(&g, b, -1, 0, 10, 0.5);
  const auto result = simplify_skeleton(g, merges_only(0.2));
  EXPECT_EQ(result.junctions_merged, 1);
  EXPECT_EQ(result.girdle_pairs_kept, 0);
  EXPECT_EQ(result.junctions_after, 2);
  EXPECT_EQ(result.terminals_after, 5);
}

// Node radii along a chain: `radius` everywhere but `thin` at its middle node.
int add_arm_with_waist(SkeletonGraph* g, int from, double dx, double dy, int steps, double radius,
                       double thin) {
  const int end = add_arm(g, from, dx, dy, steps, radius);
  g->nodes[end - steps / 2].radius = thin;
  return end;
}

TEST(SimplifySkeleton, BreaksACycleAtItsThinnestChain) {
  // Junctions a and b joined by two chains (a handle: a trunk resting on a tusk), the lower one
  // thinner at its middle; each junction carries two long arms.
  SkeletonGraph g;
  const int a = add_node(&g, 0, 0, 1.0, 0);
  const int upper_end = add_arm(&g, a, 1, 1, 5, 1.0);
  const int b = add_arm(&g, upper_end, 1, -1, 5, 1.0);  // a -> b over the top, 10 edges
  const int lower_end = add_arm_with_waist(&g, a, 1, -1, 5, 1.0, 0.1);
  const int lower_last = add_arm(&g, lower_end, 1, 1, 4, 1.0);  // back up towards b
  g.edges.emplace_back(lower_last, b);
  add_arm(&g, a, -1, 0, 10, 0.5);
  add_arm(&g, a, 0, 1, 10, 0.5);
  add_arm(&g, b, 1, 0, 10, 0.5);
  add_arm(&g, b, 0, 1, 10, 0.5);
  ASSERT_EQ(static_cast<int>(g.edges.size()), g.node_count());  // one cycle
  SimplifySkeletonOptions options = merges_only(0.2);
  options.merge_ratio = 0.0;
  const auto result = simplify_skeleton(g, options);
  EXPECT_EQ(result.cycles_broken, 1);
  EXPECT_EQ(static_cast<int>(result.skeleton.edges.size()), result.skeleton.node_count() - 1);
  EXPECT_EQ(result.skeleton.node_count(), g.node_count() - 9);  // the lower chain's 9 nodes
  EXPECT_EQ(result.junctions_after, 2);
  EXPECT_EQ(result.terminals_after, 4);
  EXPECT_EQ(total_vertices(result.skeleton), total_vertices(g));
  // The upper chain (no thin node) stayed: its top node is still there.
  EXPECT_NE(std::find(result.source_node.begin(), result.source_node.end(), upper_end),
            result.source_node.end());
  EXPECT_EQ(std::find(result.source_node.begin(), result.source_node.end(), lower_end),
            result.source_node.end());
  // Off: the cycle stays and a, b keep three branches plus the second chain.
  options.break_cycles = false;
  const auto kept = simplify_skeleton(g, options);
  EXPECT_EQ(kept.cycles_broken, 0);
  EXPECT_EQ(kept.skeleton.edges.size(), g.edges.size());
}

TEST(SimplifySkeleton, KeepsALoopBackToItsJunctionAndARing) {
  // A lasso: a junction with two arms and a loop of 8 nodes back to itself joins no two parts.
  SkeletonGraph lasso;
  const int j = add_node(&lasso, 0, 0, 1.0, 0);
  add_arm(&lasso, j, -1, 0, 10, 0.5);
  add_arm(&lasso, j, 0, -1, 10, 0.5);
  const int loop_mid = add_arm_with_waist(&lasso, j, 1, 1, 4, 0.5, 0.05);
  const int loop_end = add_arm(&lasso, loop_mid, 1, -1, 4, 0.5);
  lasso.edges.emplace_back(loop_end, j);
  const auto kept = simplify_skeleton(lasso, merges_only(0.2));
  EXPECT_EQ(kept.cycles_broken, 0);
  EXPECT_EQ(kept.skeleton.edges.size(), lasso.edges.size());
  // A ring alone is kept whole too.
  SkeletonGraph ring;
  const int first = add_node(&ring, 0, 0, 1.0, 0);
  const int last = add_arm_with_waist(&ring, first, 1, 0, 8, 1.0, 0.2);
  ring.edges.emplace_back(last, first);
  const auto ring_kept = simplify_skeleton(ring, merges_only(0.2));
  EXPECT_EQ(ring_kept.cycles_broken, 0);
  EXPECT_EQ(ring_kept.skeleton.edges.size(), 9u);
  // The lasso hung on one of two parallel chains: the chain with the thin waist goes, the
  // lasso stays.
  SkeletonGraph both = lasso;
  const int other = add_arm(&both, j, -1, -1, 3, 0.5);
  const int thin_end = add_arm_with_waist(&both, j, 1, -2, 3, 0.5, 0.01);
  add_arm(&both, other, -1, 0, 5, 0.5);
  add_arm(&both, other, 0, -1, 5, 0.5);
  both.edges.emplace_back(thin_end, other);  // a second path j ... other: a cycle through both
  const auto broken = simplify_skeleton(both, merges_only(0.2));
  EXPECT_EQ(broken.cycles_broken, 1);
  EXPECT_EQ(static_cast<int>(broken.skeleton.edges.size()), broken.skeleton.node_count());
  EXPECT_EQ(broken.skeleton.node_count(), both.node_count() - 3);
  EXPECT_EQ(total_vertices(broken.skeleton), total_vertices(both));
}

TEST(SimplifySkeleton, KeepsDistantJunctions) {
  SkeletonGraph g;
  const int a = add_node(&g, 0, 0, 1.0, 0);
  const int b = add_arm(&g, a, 1, 0, 10, 1.0);  // junction-to-junction path of length 10
  add_arm(&g, a, -1, 1, 10, 0.5);
  add_arm(&g, a, -1, -1, 10, 0.5);
  add_arm(&g, b, 1, 1, 10, 0.5);
  add_arm(&g, b, 1, -1, 10, 0.5);
  const auto result = simplify_skeleton(g);
  EXPECT_EQ(result.junctions_merged, 0);
  EXPECT_EQ(result.junctions_after, 2);
  EXPECT_EQ(result.terminals_after, 4);
}

TEST(SimplifySkeleton, SiblingTerminalsCollapseToOne) {
  // Junction radius 2; two arms of length 5 whose tips are 1 apart (a forked tip), one long arm.
  SkeletonGraph g;
  const int center = add_node(&g, 0, 0, 2.0, 0);
  add_arm(&g, center, -1, 0, 10, 0.5);
  const int upper = add_node(&g, 5, 0.5, 0.3, 1);
  const int lower = add_node(&g, 5.2, -0.5, 0.3, 2);
  g.edges.emplace_back(center, upper);
  g.edges.emplace_back(center, lower);
  SimplifySkeletonOptions options;
  options.prune_ratio = 0.0;
  options.sibling_ratio = 1.0;  // gap ~1.02 < 1.0 x 2
  const auto result = simplify_skeleton(g, options);
  EXPECT_EQ(result.sibling_branches_pruned, 1);
  EXPECT_EQ(result.terminals_after, 2);
  // The shorter (upper, length ~5.02 vs ~5.22) went.
  EXPECT_EQ(std::count(result.source_node.begin(), result.source_node.end(), upper), 0);
  EXPECT_EQ(std::count(result.source_node.begin(), result.source_node.end(), lower), 1);
  options.sibling_ratio = 0.4;  // gap > 0.8
  EXPECT_EQ(simplify_skeleton(g, options).sibling_branches_pruned, 0);
}

TEST(SimplifySkeleton, KeepsLargestComponentAndReassignsItsVertices) {
  SkeletonGraph g;
  const int center = add_node(&g, 0, 0, 0.1, 0);
  add_arm(&g, center, 1, 0, 5, 0.1);
  add_arm(&g, center, -1, 0, 5, 0.1);
  add_arm(&g, center, 0, 1, 5, 0.1);
  const int stray_a = add_node(&g, 0, -3, 0.1, 100);
  const int stray_b = add_node(&g, 0, -4, 0.1, 101);
  g.edges.emplace_back(stray_a, stray_b);
  const auto result = simplify_skeleton(g);
  EXPECT_EQ(result.components_before, 2);
  EXPECT_EQ(result.nodes_dropped_with_components, 2);
  EXPECT_EQ(result.skeleton.node_count(), 16);
  EXPECT_EQ(result.terminals_after, 3);
  // The strays' vertices went to the nearest kept node: the centre (distance 3).
  EXPECT_EQ(result.skeleton.node_vertices[0], (std::vector<int>{0, 100, 101}));
  int components = 0;
  (void)connected_components(result.skeleton, &components);
  EXPECT_EQ(components, 1);
}

TEST(SimplifySkeleton, QuadrupedWithSpursAndClusterReachesThreeJunctionsEightTerminals) {
  // Hand-built animal: spine from back (x=0) to front (x=10) to head (x=14), radii 2/2/1.
  SkeletonGraph g;
  const int back = add_node(&g, 0, 0, 2.0, 0);
  const int front = add_arm(&g, back, 1, 0, 10, 2.0);
  const int head = add_arm(&g, front, 1, 0, 4, 1.0);
  add_arm(&g, back, -0.4, -1, 8, 0.5);  // hind legs, feet 6.4 apart
  add_arm(&g, back, 0.4, -1, 8, 0.5);
  add_arm(&g, back, -1, 0.2, 8, 0.3);  // tail
  // Fore legs hang off two spine nodes 1 apart (front = node 10, node 9): a junction cluster.
  add_arm(&g, front, 0.4, -1, 8, 0.5);
  add_arm(&g, 9, -0.4, -1, 8, 0.5);
  add_arm(&g, head, 1, 0, 4, 0.3);    // nose
  add_arm(&g, head, 0.5, 1, 3, 0.2);  // ears, tips 3 apart (> head radius 1)
  add_arm(&g, head, -0.5, 1, 3, 0.2);
  // Spurious spur on the spine (length 0.5 < prune_ratio 0.5 x radius 2).
  add_arm(&g, 5, 0, 0.5, 1, 0.2);
  const auto result = simplify_skeleton(g);
  EXPECT_EQ(result.junctions_before, 5);
  EXPECT_EQ(result.branches_pruned, 1);
  EXPECT_EQ(result.junctions_merged, 1);
  EXPECT_EQ(result.terminals_before, 9);
  EXPECT_EQ(result.junctions_after, 3);
  EXPECT_EQ(result.terminals_after, 8);
  EXPECT_EQ(total_vertices(result.skeleton), total_vertices(g));
}

// A body (junction with four long limbs) and a fifth limb: an arm of length 20 ending in a hand
// junction with three fingers of lengths 2.8, 5 and 4.2 (the hand reaches 5 beyond its junction).
SkeletonGraph body_with_hand(int* hand, int* longest_finger_tip) {
  SkeletonGraph g;
  const int body = add_node(&g, 0, 0, 1.0, 0);
  add_arm(&g, body, -1, 0, 20, 0.3);
  add_arm(&g, body, 0, 1, 20, 0.3);
  add_arm(&g, body, 0, -1, 20, 0.3);
  add_arm(&g, body, -1, 1, 20, 0.3);
  *hand = add_arm(&g, body, 1, 0, 20, 0.3);
  add_arm(&g, *hand, 1, 1, 2, 0.1);
  *longest_finger_tip = add_arm(&g, *hand, 1, 0, 5, 0.1);
  add_arm(&g, *hand, 1, -1, 3, 0.1);
  return g;
}

TEST(SimplifySkeleton, TipClusterBecomesOneBranchToItsFarthestTip) {
  int hand = -1, tip = -1;
  const SkeletonGraph g = body_with_hand(&hand, &tip);
  // Reach beyond the hand 5 over a stem of 20: ratio 0.25.
  const auto result = simplify_skeleton(g, clusters_only(0.3));
  EXPECT_EQ(result.clusters_collapsed, 1);
  EXPECT_EQ(result.junctions_before, 2);
  EXPECT_EQ(result.terminals_before, 7);
  EXPECT_EQ(result.junctions_after, 1);
  EXPECT_EQ(result.terminals_after, 5);
  // The kept branch ends at the longest finger's tip; the other fingers' vertices went to the
  // hand node, so no vertex is lost.
  const auto kept_tip = std::find(result.source_node.begin(), result.source_node.end(), tip);
  EXPECT_NE(kept_tip, result.source_node.end());
  const auto hand_out = std::find(result.source_node.begin(), result.source_node.end(), hand);
  ASSERT_NE(hand_out, result.source_node.end());
  EXPECT_EQ(result.skeleton.node_vertices[hand_out - result.source_node.begin()].size(), 1u + 2 + 3);
  EXPECT_EQ(total_vertices(result.skeleton), total_vertices(g));
  EXPECT_NO_THROW(result.skeleton.validate());
}

TEST(SimplifySkeleton, ClusterReachingFarAgainstItsStemStays) {
  int hand = -1, tip = -1;
  const SkeletonGraph g = body_with_hand(&hand, &tip);
  // 0.25 is not below 0.2: a head on a neck of its own length is features, not one tip.
  const auto result = simplify_skeleton(g, clusters_only(0.2));
  EXPECT_EQ(result.clusters_collapsed, 0);
  EXPECT_EQ(result.terminals_after, 7);
}

// A person-like body: head and one plain arm on the body junction, two legs, and a hand with
// five fingers, so the hand holds more terminals (5) than the rest (4). It is still the shorter
// side by skeletal length, so it collapses to one finger; the body, seen from the hand junction,
// is the longer side and stays.
TEST(SimplifySkeleton, HandWithMoreTipsThanTheRestCollapsesByLength) {
  SkeletonGraph g;
  const int body = add_node(&g, 0, 0, 1.0, 0);
  add_arm(&g, body, 0, 1, 8, 0.5);     // head
  add_arm(&g, body, -1, 0, 20, 0.3);   // the other arm
  add_arm(&g, body, -1, -1, 25, 0.3);  // legs
  add_arm(&g, body, 1, -1, 25, 0.3);
  const int hand = add_arm(&g, body, 1, 0, 20, 0.3);
  for (const auto& [dx, dy, steps] : std::vector<std::tuple<double, double, int>>{
           {0.6, 0.8, 2}, {0.8, 0.6, 3}, {1, 0, 4}, {0.8, -0.6, 3}, {0.6, -0.8, 2}}) {
    add_arm(&g, hand, dx, dy, steps, 0.1);
  }
  const auto result = simplify_skeleton(g, clusters_only(0.3));
  EXPECT_EQ(result.terminals_before, 9);
  EXPECT_EQ(result.clusters_collapsed, 1);
  EXPECT_EQ(result.junctions_after, 1);
  EXPECT_EQ(result.terminals_after, 5);
  EXPECT_EQ(total_vertices(result.skeleton), total_vertices(g));
}

TEST(SimplifySkeleton, ClusterWithALoopThroughItsJunctionStays) {
  int hand = -1, tip = -1;
  SkeletonGraph g = body_with_hand(&hand, &tip);
  // Close a loop from the hand's finger back to the body through a new path.
  const int back = add_arm(&g, tip, 0, 1, 2, 0.1);
  g.edges.emplace_back(back, 21);  // node 21: on the arm at y = 20 (second limb's tip side)
  SimplifySkeletonOptions options = clusters_only(0.3);
  options.break_cycles = false;  // the cluster rule's own guard, on a graph that keeps its cycle
  const auto result = simplify_skeleton(g, options);
  EXPECT_EQ(result.clusters_collapsed, 0);
}

TEST(SimplifySkeleton, IsDeterministic) {
  SkeletonGraph g;
  const int a = add_node(&g, 0, 0, 1.0, 0);
  const int b = add_node(&g, 0.5, 0, 1.0, 1);
  g.edges.emplace_back(a, b);
  for (int k = 0; k < 3; ++k) add_arm(&g, a, -1, k - 1.0, 6, 0.3);
  for (int k = 0; k < 3; ++k) add_arm(&g, b, 1, k - 1.0, 6, 0.3);
  add_arm(&g, b, 0, 1, 1, 0.3);
  const auto first = simplify_skeleton(g);
  const auto second = simplify_skeleton(g);
  EXPECT_EQ(first.skeleton.edges, second.skeleton.edges);
  EXPECT_EQ(first.skeleton.node_vertices, second.skeleton.node_vertices);
  EXPECT_EQ(first.source_node, second.source_node);
}

TEST(SimplifySkeleton, RejectsNegativeClusterRatio) {
  int hand = -1, tip = -1;
  const SkeletonGraph g = body_with_hand(&hand, &tip);
  EXPECT_THROW((void)simplify_skeleton(g, clusters_only(-0.1)), std::invalid_argument);
}

TEST(SimplifySkeleton, RejectsBadInput) {
  SkeletonGraph g;
  add_node(&g, 0, 0, 1.0, 0);
  g.edges.emplace_back(0, 0);
  EXPECT_THROW((void)simplify_skeleton(g), std::invalid_argument);
  SkeletonGraph ok;
  add_node(&ok, 0, 0, 1.0, 0);
  SimplifySkeletonOptions options;
  options.prune_ratio = -1.0;
  EXPECT_THROW((void)simplify_skeleton(ok, options), std::invalid_argument);
  for (const double share : {-0.1, 0.51, std::numeric_limits<double>::quiet_NaN()}) {
    SimplifySkeletonOptions bad;
    bad.girdle_share = share;
    EXPECT_THROW((void)simplify_skeleton(ok, bad), std::invalid_argument) << share;
  }
}

}  // namespace
}  // namespace evbatch
