#pragma once
// Cleans a raw curve skeleton before feature extraction: keeps the largest component, prunes
// spurious short terminal branches and merges clusters of nearby junctions. Pure graph code.

#include <vector>

#include "evbatch/core/skeleton_graph.h"

namespace evbatch {

struct SimplifySkeletonOptions {
  // A terminal branch (terminal ... degree-2 nodes ... junction) is pruned when its skeletal
  // length is below prune_ratio x the junction's radius (dimensionless; 0 disables pruning).
  // 0.5: with a medially centred MCF the skeletons have few spurs, and short real tips such as
  // ears survive (docs/skeletons.md).
  double prune_ratio = 0.5;
  // Two junctions joined by a path of degree-2 nodes shorter than merge_ratio x the larger of
  // their radii become one node (dimensionless; 0 disables merging).
  double merge_ratio = 2.0;
  // Two limb girdles are never merged: when each of the two junctions carries at least two
  // terminal branches besides the path between them, and removing that path leaves two sides
  // each holding at least girdle_share of the skeleton's total length, the path is a body
  // segment (a short, thick body's spine between shoulders and hips), not one junction the MCF
  // split in two (share of total skeletal length, in [0, 0.5]; 0 disables). A junction split at
  // a head or a hip leaves a light side (SMAL_r: at most 0.14) or one limb at an end; two real
  // girdles leave two heavy ones (the zoo's bear, elephant and armadillo: 0.2 to 0.38; choice:
  // docs/skeletons.md, "Girdles and cycles").
  double girdle_share = 0.2;
  // Two terminal branches hanging from the same junction whose terminal nodes lie closer than
  // sibling_ratio x the junction's radius are one feature split in two (an open mouth, a forked
  // tip): the shorter branch is pruned (dimensionless; 0 disables).
  double sibling_ratio = 1.0;
  // A cluster of tips at the end of a long branch (the fingers of a hand, the toes of a foot) is
  // one feature: when a pendant subtree hangs from a junction through a stem (the chain to the
  // subtree's first junction) and reaches no farther beyond its first junction than
  // cluster_ratio x the stem's length, the subtree becomes one terminal branch, the one to its
  // tip farthest from the junction (dimensionless; 0 disables). Pendant: the subtree with its
  // stem is shorter (total skeletal length) than the rest of the skeleton and has no cycle
  // through the junction. Applied after the other operations, smallest ratio first. From 0.4 on,
  // heads collapse (choice: docs/skeletons.md, "Defaults chosen with the adaptive remeshing").
  double cluster_ratio = 0.3;
  // Drop every component but the one with the most nodes (ties: lowest node index).
  bool keep_largest_component = true;
  // Before the other operations, break each cycle that runs through two or more junctions: it
  // comes from a handle of the surface where two parts touch (a trunk resting on a tusk), not
  // from a feature. The cycle loses its thinnest chain (between two of those junctions, the chain
  // whose thinnest node has the smallest radius), cut in the middle, each half folded into its
  // end. A loop that leaves one node and returns to it (a sliver handle an alpha wrap leaves at a
  // seam) joins no two parts and is kept: breaking it measured worse (docs/skeletons.md).
  bool break_cycles = true;
  // Upper bound on prune/merge rounds; each round removes one branch or merges one pair.
  int max_operations = 100000;

  // Throws std::invalid_argument naming the field unless every ratio is finite and >= 0,
  // girdle_share is in [0, 0.5] and max_operations >= 0.
  void validate() const;
};

struct SimplifySkeletonResult {
  // Nodes keep the relative order of the input; node_vertices are merged lists (ascending).
  SkeletonGraph skeleton;
  // For every output node, the input node it stands for (its position and radius are that node's).
  std::vector<int> source_node;
  int junctions_before = 0;
  int terminals_before = 0;
  int junctions_after = 0;
  int terminals_after = 0;
  int components_before = 0;
  int nodes_dropped_with_components = 0;
  int cycles_broken = 0;  // chains removed by break_cycles
  int branches_pruned = 0;  // short branches and sibling branches together
  int sibling_branches_pruned = 0;
  int nodes_pruned = 0;
  int junctions_merged = 0;  // merge operations (each joins two junctions and their path)
  // Junction pairs within the merge bound that were kept apart as two girdles (girdle_share),
  // counted on the final skeleton.
  int girdle_pairs_kept = 0;
  int clusters_collapsed = 0;  // tip clusters made one terminal branch (cluster_ratio)
};

// Preconditions (std::invalid_argument): graph.validate() passes; ratios finite and >= 0.
[[nodiscard]] SimplifySkeletonResult simplify_skeleton(const SkeletonGraph& graph,
                                                       const SimplifySkeletonOptions& options = {});

}  // namespace evbatch
