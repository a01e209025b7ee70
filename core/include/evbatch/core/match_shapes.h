#pragma once
// One call that matches two models' feature graphs with electors voting (§4, §5) and, on the
// same input, the two baselines the tables compare it with.

#include <cstdint>
#include <vector>

#include "evbatch/core/assignment_baseline.h"
#include "evbatch/core/electors_search.h"
#include "evbatch/core/refine_siblings.h"
#include "evbatch/core/voting.h"

namespace evbatch {

struct MatchingOptions {
  ElectorsSearchOptions search;
  VotingOptions voting;
  SiblingRefinementOptions refine_siblings;  // after voting, on the electors-voting answer
  AssignmentBaselineOptions assignment;
  bool run_best_elector = true;  // the elector with the largest summed score (§5)
  bool run_assignment = true;    // Hungarian on descriptor similarity
  // Also search with the models' roles swapped (Q to P) and add its votes, transposed: T3 and
  // T4 are not symmetric in the pair order, so each direction finds electors the other misses.
  bool symmetric = false;
};

struct MatchResult {
  ElectorsSearchResult search;        // votes, per-level statistics, caps
  VotingResult electors_voting;       // the method's answer (after refine_siblings when on)
  SiblingRefinementResult refinement;  // diagnostics of refine_siblings (pairs: the answer)
  std::vector<MatchedPair> best_elector;  // baseline, votes = s_pq from the same table
  AssignmentBaselineResult assignment;    // baseline
  double search_seconds = 0.0;
  double voting_seconds = 0.0;
  double assignment_seconds = 0.0;
};

[[nodiscard]] MatchResult match_feature_graphs(const FeatureGraph& P, const FeatureGraph& Q,
                                               const MatchingOptions& options = {},
                                               const std::vector<std::uint8_t>* correct_pairs =
                                                   nullptr);

}  // namespace evbatch
