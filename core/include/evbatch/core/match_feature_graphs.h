#pragma once
// One call that matches two models' feature graphs with electors voting (§4, §5) and, on the
// same input, the two baselines the tables compare it with.

#include <cstdint>
#include <vector>

#include "evbatch/core/assignment_baseline.h"
#include "evbatch/core/electors_search.h"
#include "evbatch/core/refine_siblings.h"
#include "evbatch/core/resolve_mirror_flips.h"
#include "evbatch/core/voting.h"

namespace evbatch {

// When the paper's search finds too few electors (a pair of shapes whose proportions differ more
// than eps_C allows dies at level 4), search again with looser bounds, step by step; the first
// step that yields enough electors answers. Step 0 is always the paper's search, so pairs that
// have electors there keep their answer.
struct AdaptiveSearchOptions {
  bool enabled = true;
  // A step answers when it finds at least this many electors.
  std::int64_t min_electors = 1;
  // Steps 1..n: eps_C, eps_RD (and eps_path_radius when set) multiplied by these factors
  // (dimensionless, increasing, each > 1).
  std::vector<double> relax_factors = {1.5, 2.0, 3.0};
  // Step n + 1: the loosest bounds again, with level-3 sets (three pairs, T1-T3 only) as
  // electors.
  bool level3_fallback = true;
  // Tree-node cap of each relaxed step (0: none); the paper's step keeps the search's own caps.
  std::int64_t relaxed_max_tree_nodes = 2'000'000;

  // Throws std::invalid_argument naming the field for a value out of range.
  void validate() const;
};

struct MatchingOptions {
  ElectorsSearchOptions search;
  AdaptiveSearchOptions adaptive;
  VotingOptions voting;
  SiblingRefinementOptions refine_siblings;  // after voting, on the electors-voting answer
  MirrorFlipOptions mirror_flips;            // after refine_siblings, on the same answer
  AssignmentBaselineOptions assignment;
  bool run_best_elector = true;  // the elector with the largest summed score (§5)
  bool run_assignment = true;    // Hungarian on descriptor similarity
  // Also search with the models' roles swapped (Q to P) and add its votes, transposed: T3 and
  // T4 are not symmetric in the pair order, so each direction finds electors the other misses.
  bool symmetric = false;

  // Every sub-struct's validate(); match_feature_graphs calls it.
  void validate() const;
};

struct MatchResult {
  ElectorsSearchResult search;        // the answering step's votes, per-level statistics, caps
  // Which search step answered: 0 = the paper's bounds, k = relax_factors[k - 1], and
  // relax_factors.size() + 1 = the level-3 fallback. The last step tried when none had enough.
  int search_step = 0;
  double epsilon_c_used = 0.0;    // the answering step's eps_C
  double epsilon_rd_used = 0.0;   // the answering step's eps_RD
  int elector_min_level_used = 0;  // the answering step's elector level
  VotingResult electors_voting;       // the method's answer (after refine_siblings when on)
  SiblingRefinementResult refinement;  // diagnostics of refine_siblings (pairs: the answer)
  MirrorFlipResult mirror_flips;       // diagnostics of resolve_mirror_flips (pairs: the answer)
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
