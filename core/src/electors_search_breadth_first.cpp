// The paper's breadth-first expansion (§4.1), written plainly from the pruning tests'
// definitions. It exists as the reference the depth-first search is checked against.

#include <chrono>
#include <cmath>

#include "evbatch/core/electors_search.h"
#include "internal/pair_order.h"

namespace evbatch {

ElectorsSearchResult search_electors_breadth_first(const FeatureGraph& P, const FeatureGraph& Q,
                                                   const ElectorsSearchOptions& options,
                                                   const std::vector<std::uint8_t>* correct_pairs,
                                                   std::int64_t max_frontier_sets) {
  internal::validate_search_inputs(P, Q, options, correct_pairs);
  const auto start = std::chrono::steady_clock::now();
  const internal::PairOrder order = internal::make_pair_order(P, Q, options.allow_mixed_pairs);
  int max_depth = std::min(P.size(), Q.size());
  if (options.max_level > 0) max_depth = std::min(max_depth, options.max_level);

  ElectorsSearchResult result;
  result.p_count = P.size();
  result.q_count = Q.size();
  result.votes.assign(static_cast<std::size_t>(P.size()) * Q.size(), 0);
  result.levels.resize(max_depth);
  for (int k = 0; k < max_depth; ++k) result.levels[k].level = k + 1;

  const bool veto = options.mirror_veto >= 0.0 && !P.chirality.empty() && !Q.chirality.empty();
  struct Node {
    std::vector<FeaturePair> set;
    int next_rank = 0;  // candidates are ranks >= next_rank
  };
  auto is_correct = [&](FeaturePair pair) {
    return correct_pairs != nullptr &&
           (*correct_pairs)[static_cast<std::size_t>(pair.p) * Q.size() + pair.q] != 0;
  };
  auto accept = [&](const std::vector<FeaturePair>& set) {
    const int level = static_cast<int>(set.size());
    ++result.tree_nodes;
    LevelStatistics& stats = result.levels[level - 1];
    ++stats.tree_nodes;
    if (correct_pairs != nullptr) {
      stats.pairs_in_sets += level;
      for (const FeaturePair& pair : set) stats.correct_pairs += is_correct(pair) ? 1 : 0;
    }
    if (level >= options.elector_min_level) {
      if (veto) {
        double chirality = 0.0;
        for (const FeaturePair& pair : set) chirality = chirality + chirality_product(P, Q, pair);
        if (chirality < -options.mirror_veto) {
          ++result.mirror_electors;
          return;
        }
      }
      ++result.electors;
      std::int64_t weight = 1;
      for (int i = 0; i < options.vote_level_power; ++i) weight *= level;
      for (const FeaturePair& pair : set) {
        result.votes[static_cast<std::size_t>(pair.p) * Q.size() + pair.q] += weight;
      }
    }
  };

  std::vector<Node> frontier(1);
  for (const FeaturePair& required : options.required_pairs) {
    if (static_cast<int>(frontier[0].set.size()) >= max_depth) break;
    frontier[0].set.push_back(required);
    accept(frontier[0].set);
  }
  const bool constrained = !options.required_pairs.empty();
  std::vector<Node> next;
  while (!frontier.empty()) {
    next.clear();
    for (const Node& node : frontier) {
      const int level = static_cast<int>(node.set.size()) + 1;
      if (level > max_depth) continue;
      const int rank_end = (level == 1 && !constrained) ? order.junction_pairs : order.size();
      LevelStatistics& stats = result.levels[level - 1];
      for (int rank = node.next_rank; rank < rank_end; ++rank) {
        const FeaturePair candidate = order.pair[rank];
        bool shares_node = false;
        for (const FeaturePair& pair : node.set) {
          shares_node = shares_node || pair.p == candidate.p || pair.q == candidate.q;
        }
        if (shares_node) continue;
        ++stats.candidates;
        if (options.enable_t1 && !passes_centricity_test(P, Q, candidate, options.epsilon_c)) {
          ++stats.rejected_by(PruningTest::kT1);
          continue;
        }
        if (options.enable_t2 && level >= options.t2_from_level) {
          bool ok = true;
          for (const FeaturePair& pair : node.set) {
            ok = ok && passes_path_test(P, Q, candidate, pair, options.epsilon_c, options.epsilon_path_radius);
          }
          if (!ok) {
            ++stats.rejected_by(PruningTest::kT2);
            continue;
          }
        }
        if (options.enable_t3 && !passes_topology_test(P, Q, node.set, candidate)) {
          ++stats.rejected_by(PruningTest::kT3);
          continue;
        }
        if (options.enable_t4 && level >= options.t4_from_level) {
          const int d = options.t4_all_pairs ? static_cast<int>(node.set.size())
                                             : options.t4_pair_count;
          RotationMoments moments;
          for (std::size_t i = node.set.size() - d; i < node.set.size(); ++i) {
            moments.add(P.embedded.col(node.set[i].p), Q.embedded.col(node.set[i].q));
          }
          const RotationTest t4 = test_rotation_distortion(
              moments, P.embedded.col(candidate.p), Q.embedded.col(candidate.q),
              options.epsilon_rd, options.t4_degenerate_tolerance);
          if (t4.verdict != RotationVerdict::kPass) {
            ++stats.rejected_by(PruningTest::kT4);
            if (t4.verdict == RotationVerdict::kDegenerate) ++stats.t4_degenerate;
            continue;
          }
        }
        Node child{node.set, rank + 1};
        child.set.push_back(candidate);
        accept(child.set);
        next.push_back(std::move(child));
        if (max_frontier_sets > 0 && static_cast<std::int64_t>(next.size()) > max_frontier_sets) {
          result.truncated = true;
          result.truncation_reason =
              "max_frontier_sets (" + std::to_string(max_frontier_sets) + ")";
          next.clear();
          frontier.clear();
          break;
        }
      }
      if (result.truncated) break;
    }
    if (result.truncated) break;
    frontier.swap(next);
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace evbatch
