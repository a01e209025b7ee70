#include "evbatch/core/match_shapes.h"

#include <chrono>

namespace evbatch {

MatchResult match_feature_graphs(const FeatureGraph& P, const FeatureGraph& Q,
                                 const MatchingOptions& options,
                                 const std::vector<std::uint8_t>* correct_pairs) {
  MatchResult result;
  ElectorsSearchOptions search_options = options.search;
  search_options.find_best_elector = search_options.find_best_elector || options.run_best_elector;
  result.search = search_electors(P, Q, search_options, correct_pairs);
  if (options.symmetric) {
    ElectorsSearchOptions reverse_options = search_options;
    reverse_options.find_best_elector = false;
    for (FeaturePair& r : reverse_options.required_pairs) std::swap(r.p, r.q);
    std::vector<std::uint8_t> reverse_mask;
    if (correct_pairs != nullptr) {
      reverse_mask.resize(correct_pairs->size());
      for (int p = 0; p < P.size(); ++p)
        for (int q = 0; q < Q.size(); ++q)
          reverse_mask[static_cast<std::size_t>(q) * P.size() + p] =
              (*correct_pairs)[static_cast<std::size_t>(p) * Q.size() + q];
    }
    const ElectorsSearchResult reverse =
        search_electors(Q, P, reverse_options, correct_pairs != nullptr ? &reverse_mask : nullptr);
    for (int p = 0; p < P.size(); ++p)
      for (int q = 0; q < Q.size(); ++q)
        result.search.votes[static_cast<std::size_t>(p) * Q.size() + q] +=
            reverse.votes[static_cast<std::size_t>(q) * P.size() + p];
    result.search.electors += reverse.electors;
    result.search.tree_nodes += reverse.tree_nodes;
    result.search.seconds += reverse.seconds;
    if (reverse.truncated) {
      result.search.truncated = true;
      result.search.truncation_reason += (result.search.truncation_reason.empty() ? "" : "; ") +
                                         std::string("reverse: ") + reverse.truncation_reason;
    }
    result.search.levels.resize(std::max(result.search.levels.size(), reverse.levels.size()));
    for (std::size_t k = 0; k < reverse.levels.size(); ++k) {
      LevelStatistics& s = result.search.levels[k];
      const LevelStatistics& r = reverse.levels[k];
      s.level = static_cast<int>(k + 1);
      s.candidates += r.candidates;
      s.rejected_t1 += r.rejected_t1;
      s.rejected_t2 += r.rejected_t2;
      s.rejected_t3 += r.rejected_t3;
      s.rejected_t4 += r.rejected_t4;
      s.t4_degenerate += r.t4_degenerate;
      s.tree_nodes += r.tree_nodes;
      s.pairs_in_sets += r.pairs_in_sets;
      s.correct_pairs += r.correct_pairs;
    }
  }
  result.search_seconds = result.search.seconds;
  result.electors_voting = select_by_votes(P, Q, result.search.votes, options.voting);
  result.voting_seconds = result.electors_voting.seconds;
  if (options.refine_siblings.enabled) {
    const auto start = std::chrono::steady_clock::now();
    result.refinement = refine_siblings(P, Q, result.electors_voting.pairs, result.search.votes,
                                        options.refine_siblings);
    result.electors_voting.pairs = result.refinement.pairs;
    result.voting_seconds +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  if (options.run_best_elector) {
    for (const FeaturePair& pair : result.search.best_elector) {
      result.best_elector.push_back(
          {pair.p, pair.q, result.search.votes[static_cast<std::size_t>(pair.p) * Q.size() + pair.q]});
    }
  }
  if (options.run_assignment) {
    const auto start = std::chrono::steady_clock::now();
    result.assignment = assignment_baseline(P, Q, options.assignment);
    result.assignment_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return result;
}

}  // namespace evbatch
