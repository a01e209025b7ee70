#include "evbatch/core/match_feature_graphs.h"

#include <chrono>
#include <cmath>
#include <stdexcept>

namespace evbatch {
namespace {

// One search (both directions when `symmetric`), votes summed.
ElectorsSearchResult search_pair(const FeatureGraph& P, const FeatureGraph& Q,
                                 const ElectorsSearchOptions& search_options, bool symmetric,
                                 const std::vector<std::uint8_t>* correct_pairs) {
  ElectorsSearchResult result = search_electors(P, Q, search_options, correct_pairs);
  if (symmetric) {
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
        result.votes[static_cast<std::size_t>(p) * Q.size() + q] +=
            reverse.votes[static_cast<std::size_t>(q) * P.size() + p];
    result.electors += reverse.electors;
    result.mirror_electors += reverse.mirror_electors;
    result.tree_nodes += reverse.tree_nodes;
    result.seconds += reverse.seconds;
    if (reverse.truncated) {
      result.truncated = true;
      result.truncation_reason += (result.truncation_reason.empty() ? "" : "; ") +
                                         std::string("reverse: ") + reverse.truncation_reason;
    }
    result.levels.resize(std::max(result.levels.size(), reverse.levels.size()));
    for (std::size_t k = 0; k < reverse.levels.size(); ++k) {
      LevelStatistics& s = result.levels[k];
      const LevelStatistics& r = reverse.levels[k];
      s.level = static_cast<int>(k + 1);
      s += r;
    }
  }
  return result;
}

}  // namespace

void AdaptiveSearchOptions::validate() const {
  if (min_electors < 1) throw std::invalid_argument("adaptive.min_electors must be >= 1");
  double previous = 1.0;
  for (double f : relax_factors) {
    if (!std::isfinite(f) || !(f > previous)) {
      throw std::invalid_argument(
          "adaptive.relax_factors must be finite, > 1 and increasing");
    }
    previous = f;
  }
  if (relaxed_max_tree_nodes < 0) {
    throw std::invalid_argument("adaptive.relaxed_max_tree_nodes must be >= 0");
  }
}

void MatchingOptions::validate() const {
  search.validate();
  adaptive.validate();
  voting.validate();
  refine_siblings.validate();
  mirror_flips.validate();
  assignment.validate();
}

MatchResult match_feature_graphs(const FeatureGraph& P, const FeatureGraph& Q,
                                 const MatchingOptions& options,
                                 const std::vector<std::uint8_t>* correct_pairs) {
  options.validate();
  MatchResult result;
  ElectorsSearchOptions search_options = options.search;
  search_options.find_best_elector = search_options.find_best_elector || options.run_best_elector;
  result.search = search_pair(P, Q, search_options, options.symmetric, correct_pairs);
  result.epsilon_c_used = search_options.epsilon_c;
  result.epsilon_rd_used = search_options.epsilon_rd;
  result.elector_min_level_used = search_options.elector_min_level;
  if (options.adaptive.enabled) {
    const std::vector<double>& factors = options.adaptive.relax_factors;
    const int steps = static_cast<int>(factors.size()) + (options.adaptive.level3_fallback ? 1 : 0);
    double seconds = result.search.seconds;
    for (int step = 1; step <= steps && result.search.electors < options.adaptive.min_electors;
         ++step) {
      const double factor = factors.empty() ? 1.0
                            : step <= static_cast<int>(factors.size()) ? factors[step - 1]
                                                                        : factors.back();
      ElectorsSearchOptions relaxed = search_options;
      relaxed.epsilon_c *= factor;
      relaxed.epsilon_rd *= factor;
      if (relaxed.epsilon_path_radius >= 0.0) relaxed.epsilon_path_radius *= factor;
      if (step > static_cast<int>(factors.size())) {
        relaxed.elector_min_level = std::min(relaxed.elector_min_level, 3);
      }
      if (options.adaptive.relaxed_max_tree_nodes > 0 &&
          (relaxed.max_tree_nodes == 0 ||
           relaxed.max_tree_nodes > options.adaptive.relaxed_max_tree_nodes)) {
        relaxed.max_tree_nodes = options.adaptive.relaxed_max_tree_nodes;
      }
      result.search = search_pair(P, Q, relaxed, options.symmetric, correct_pairs);
      seconds += result.search.seconds;
      result.search_step = step;
      result.epsilon_c_used = relaxed.epsilon_c;
      result.epsilon_rd_used = relaxed.epsilon_rd;
      result.elector_min_level_used = relaxed.elector_min_level;
    }
    result.search.seconds = seconds;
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
  if (options.mirror_flips.enabled) {
    result.mirror_flips = resolve_mirror_flips(P, Q, result.electors_voting.pairs, result.search.votes,
                                               options.mirror_flips);
    result.electors_voting.pairs = result.mirror_flips.pairs;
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
