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
  result.search_seconds = result.search.seconds;
  result.electors_voting = select_by_votes(P, Q, result.search.votes, options.voting);
  result.voting_seconds = result.electors_voting.seconds;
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
