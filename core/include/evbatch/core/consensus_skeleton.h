#pragma once
// The most typical of several skeletons of one shape (a medoid). Mean curvature flow is chaotic
// in small things: two triangulations of the same surface can give skeletons that differ in
// whether an ear branch survives or a short neck keeps its junction. Extracting a few times from
// differently sampled surfaces and keeping the skeleton whose feature nodes agree best with the
// others turns each such coin toss into a majority vote.

#include <vector>

#include "evbatch/core/skeleton_graph.h"

namespace evbatch {

struct ConsensusSkeletonOptions {
  // Two feature nodes of the same kind (junction, terminal) correspond when they are closer than
  // this (model units; the pipeline passes a share of the bounding-box diagonal). > 0.
  double match_radius = 0.0;

  // Throws std::invalid_argument unless match_radius is finite and > 0.
  void validate() const;
};

struct ConsensusSkeletonResult {
  int chosen = -1;  // index of the medoid skeleton (ties: the lowest index)
  // disagreement[i][j]: feature nodes of i and j left without a partner of the same kind within
  // the radius (greedy one-to-one, closest first), counted on both sides; symmetric, 0 on i == i.
  std::vector<std::vector<int>> disagreement;
  std::vector<int> total;  // total[i] = sum over j of disagreement[i][j]; chosen minimises it
};

// Feature nodes unmatched between two skeletons, counted on both sides.
[[nodiscard]] int feature_disagreement(const SkeletonGraph& a, const SkeletonGraph& b,
                                       double match_radius);

// Throws std::invalid_argument for an empty list or bad options.
[[nodiscard]] ConsensusSkeletonResult consensus_skeleton(const std::vector<SkeletonGraph>& skeletons,
                                                         const ConsensusSkeletonOptions& options);

}  // namespace evbatch
