#pragma once
// Compatible skeletons from a node correspondence (paper §7, animation transfer): paths on two
// skeletons that correspond 1-1, built from the matched skeletal nodes. Pure: no I/O.
//
// Construction (docs/applications.md):
//  1. Matched nodes: the skeletal nodes of the matched feature pairs (m_i on A <-> n_i on B).
//  2. Adjacent pairs: matches i < j are adjacent on a skeleton when the shortest skeletal path
//     between their nodes (Dijkstra from the node of i, ties broken by node index) exists and
//     passes through no other matched node. A pair is kept when it is adjacent on BOTH
//     skeletons; its path on each side is that shortest path, oriented from i to j.
//  3. Splitting: on each side, every edge gets the signature {kept pairs whose path uses it}.
//     Break nodes are the matched nodes, the nodes where three or more kept-path edges meet
//     (branching nodes) and any node where the signature changes. Each kept path is cut at the
//     break nodes into segments; a segment used by several kept paths is emitted once, oriented
//     along the lowest-numbered kept path in its signature. Shared sub-paths thus become one
//     path each, and no two output paths share an edge.
//  4. Correspondence: a segment on A corresponds to the segment on B with the same signature;
//     when a signature has several segments they pair in order along that lowest kept path.
//     When the two sides do not have the same number of segments for some signature (the
//     skeletons branch differently between matched nodes), the kept pair with the longest
//     summed path length among the conflicting ones is dropped and step 3 is redone, until
//     every signature pairs 1-1 (dropped pairs are reported).
// The skeletons should be trees (§7 assumes so); on graphs with cycles the construction still
// runs on the shortest paths but paths of different pairs may cross.

#include <utility>
#include <vector>

#include "evbatch/core/skeleton_graph.h"

namespace evbatch {

struct CompatibleSkeletonsOptions {
  // Split shared sub-paths so paths correspond 1-1 (step 3-4). false returns the full shortest
  // path of every kept pair, which may overlap (an ablation / debugging view).
  bool split_overlaps = true;
};

struct CompatiblePath {
  std::vector<int> nodes_a;  // skeletal nodes on A, in path order
  std::vector<int> nodes_b;  // corresponding path on B, same orientation
  double length_a = 0.0;     // sum of Euclidean edge lengths, model units of A
  double length_b = 0.0;
  int match_start = -1;    // index into `matches` of the first node's match; -1: branching node
  int match_end = -1;      // likewise for the last node
  std::vector<int> pairs;  // indices into CompatibleSkeletonsResult::kept_pairs using this path
};

struct CompatibleSkeletonsResult {
  std::vector<CompatiblePath> paths;
  std::vector<std::pair<int, int>> kept_pairs;  // (i, j), i < j: adjacent on both sides
  int adjacent_only_a = 0;                      // match pairs adjacent on A but not on B (not kept)
  int adjacent_only_b = 0;
  int unreachable = 0;             // match pairs in different components on at least one side
  std::vector<int> dropped_pairs;  // kept_pairs indices dropped to make segments pair 1-1
  int branching_nodes_a = 0;       // unmatched break nodes on A (where paths were split)
  int branching_nodes_b = 0;
  double seconds = 0.0;
};

// matches: (skeletal node of A, skeletal node of B) per matched pair. Throws
// std::invalid_argument naming the problem on an index out of range or a node matched twice;
// invalid graphs throw from SkeletonGraph::validate().
[[nodiscard]] CompatibleSkeletonsResult build_compatible_skeletons(
    const SkeletonGraph& a, const SkeletonGraph& b, const std::vector<std::pair<int, int>>& matches,
    const CompatibleSkeletonsOptions& options = {});

}  // namespace evbatch
