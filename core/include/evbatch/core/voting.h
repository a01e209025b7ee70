#pragma once
// Electors voting's final step (paper §5): pick feature pairs greedily by descending vote with
// the 1-1 and topology-consistency conditions.

#include <cstdint>
#include <vector>

#include "evbatch/core/feature_graph.h"
#include "evbatch/core/pruning_tests.h"

namespace evbatch {

struct MatchedPair {
  int p = -1;
  int q = -1;
  std::int64_t votes = 0;  // s_pq
};

enum class SelectionRule {
  kGreedy,      // §5: repeatedly the highest-voted pair that passes 1-1 and topology
  kAssignment,  // the 1-1 assignment of largest total votes (Hungarian), then the same
                // topology filter in vote order, then a greedy fill of what is left
};

struct VotingOptions {
  SelectionRule selection = SelectionRule::kGreedy;
  // Topology consistency (§5): the closest already-chosen junctions of p and q must be a chosen
  // pair (the T3 rule). Off leaves only the 1-1 condition.
  bool topology_check = true;
  std::int64_t min_votes = 1;  // pairs with fewer votes are never returned (0 votes: never)

  // Throws std::invalid_argument ("voting: <field> ...") for a negative min_votes.
  void validate() const;
};

struct VotingResult {
  std::vector<MatchedPair> pairs;     // in the order they were chosen
  int rejected_by_topology = 0;       // candidate checks that failed the topology condition
  double seconds = 0.0;
};

// votes: |P| x |Q| at [p * |Q| + q]. Ties in votes are broken by the fixed pair order
// (junction pairs first, then by p, then q), so the result is deterministic.
[[nodiscard]] VotingResult select_by_votes(const FeatureGraph& P, const FeatureGraph& Q,
                                           const std::vector<std::int64_t>& votes,
                                           const VotingOptions& options = {});

}  // namespace evbatch
