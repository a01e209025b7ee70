#pragma once
// Synthetic feature-graph pairs of exact sizes for the matching benchmarks (docs/performance.md
// says which family each case uses).

#include <cstdint>
#include <string>

#include "evbatch/core/feature_graph.h"
#include "evbatch/core/skeleton_graph.h"

namespace evbatch::bench {

struct FeatureGraphPair {
  std::string name;  // e.g. "tree/12x12", "quadruped/11x23", "real/zoo/armadillo__man"
  FeatureGraph p;
  FeatureGraph q;
};

// "tree" family, |P| = |Q| = features: P = make_random_tree with (features - 2) / 2 degree-3
// junctions (one degree-4 junction more when `features` is odd); Q = P rotated, scaled by 1.3,
// translated and with every node jittered by N(0, 0.004) (branch lengths are 0.3 - 1): the same
// shape, so nearly every elector survives T1-T4. The hard case for the search.
[[nodiscard]] FeatureGraphPair make_tree_pair(int features, std::uint32_t seed = 7);

// "tree" family with different sizes: two unrelated random trees (seeds differ).
[[nodiscard]] FeatureGraphPair make_unrelated_tree_pair(int p_features, int q_features,
                                                        std::uint32_t seed = 7);

// "quadruped" family: make_quadruped (3 junctions, 8 terminals = 11 features) in two poses, with
// short random twigs (spurious skeleton branches, like those of real MCF skeletons) added until
// each side has the requested count: a twig at a degree-2 node adds a junction and a terminal,
// a twig at a junction adds a terminal. p_features, q_features >= 11.
[[nodiscard]] FeatureGraphPair make_quadruped_pair(int p_features, int q_features,
                                                   std::uint32_t seed = 11);

// The quadruped skeleton with twigs, before the feature graph is built (also for descriptors).
[[nodiscard]] SkeletonGraph make_twiggy_quadruped(int features, bool second_pose,
                                                  std::uint32_t seed);

}  // namespace evbatch::bench
