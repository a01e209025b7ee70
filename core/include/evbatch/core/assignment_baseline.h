#pragma once
// The "traditional bipartite matching" baseline (§5): an optimal assignment (Hungarian
// algorithm) between feature nodes on descriptor similarity alone, with no electors.

#include <vector>

#include "evbatch/core/feature_graph.h"
#include "evbatch/core/voting.h"

namespace evbatch {

struct AssignmentBaselineOptions {
  // Cost of (p, q): relative centricity difference + radius_weight x relative difference of the
  // node radii normalised by each model's largest feature radius + profile_weight x mean
  // absolute difference of the sorted normalised path lengths to the other features.
  double radius_weight = 1.0;
  double profile_weight = 1.0;
  // Pairs failing T1 (eps_C) are not returned. A run config that sets matching.search.epsilon_c
  // and not this sets this to the same value, so the baseline keeps the method's T1.
  double epsilon_c = 0.5;
  bool allow_mixed_pairs = false;  // junction-terminal pairs may be assigned

  // Throws std::invalid_argument ("assignment: <field> ...") unless the weights and eps_C are
  // finite and >= 0.
  void validate() const;
};

struct AssignmentBaselineResult {
  std::vector<MatchedPair> pairs;  // ordered by p; votes = 0
  double total_cost = 0.0;
};

[[nodiscard]] AssignmentBaselineResult assignment_baseline(
    const FeatureGraph& P, const FeatureGraph& Q, const AssignmentBaselineOptions& options = {});

// Minimum-cost assignment of rows to columns (rows <= columns) by the Hungarian algorithm
// (shortest augmenting paths, O(n^2 m)). Returns the column of each row.
[[nodiscard]] std::vector<int> hungarian_assignment(const std::vector<std::vector<double>>& cost);

}  // namespace evbatch
