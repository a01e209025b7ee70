#pragma once
// The fixed order of feature pairs (§4.1): junction-junction pairs first, then (when allowed)
// mixed pairs, then terminal-terminal pairs; within a class by p, then q. A set of pairs is
// enumerated once, as the increasing sequence of its ranks, so each set appears once.

#include <stdexcept>
#include <string>
#include <vector>

#include "evbatch/core/electors_search.h"

namespace evbatch::internal {

struct PairOrder {
  int p_count = 0;
  int q_count = 0;
  std::vector<FeaturePair> pair;  // rank -> pair
  std::vector<int> rank;          // p * q_count + q -> rank, or -1 when the kinds may not pair
  int junction_pairs = 0;         // ranks [0, junction_pairs) are junction-junction

  [[nodiscard]] int size() const { return static_cast<int>(pair.size()); }
};

inline PairOrder make_pair_order(const FeatureGraph& P, const FeatureGraph& Q, bool allow_mixed) {
  PairOrder order;
  order.p_count = P.size();
  order.q_count = Q.size();
  order.rank.assign(static_cast<std::size_t>(order.p_count) * order.q_count, -1);
  auto add_class = [&](bool p_junction, bool q_junction) {
    for (int p = 0; p < order.p_count; ++p) {
      if (P.is_junction(p) != p_junction) continue;
      for (int q = 0; q < order.q_count; ++q) {
        if (Q.is_junction(q) != q_junction) continue;
        order.rank[static_cast<std::size_t>(p) * order.q_count + q] = order.size();
        order.pair.push_back({p, q});
      }
    }
  };
  add_class(true, true);
  order.junction_pairs = order.size();
  if (allow_mixed) {
    add_class(true, false);
    add_class(false, true);
  }
  add_class(false, false);
  return order;
}

inline void validate_search_inputs(const FeatureGraph& P, const FeatureGraph& Q,
                                   const ElectorsSearchOptions& options,
                                   const std::vector<std::uint8_t>* correct_pairs) {
  P.validate();
  Q.validate();
  options.validate();
  if (correct_pairs != nullptr &&
      correct_pairs->size() != static_cast<std::size_t>(P.size()) * Q.size()) {
    throw std::invalid_argument("correct-pair mask must have |P| x |Q| entries");
  }
  std::vector<char> used_p(P.size(), 0), used_q(Q.size(), 0);
  for (const FeaturePair& r : options.required_pairs) {
    if (r.p < 0 || r.p >= P.size() || r.q < 0 || r.q >= Q.size()) {
      throw std::invalid_argument("required pair (" + std::to_string(r.p) + ", " +
                                  std::to_string(r.q) + ") is out of range");
    }
    if (used_p[r.p] || used_q[r.q]) {
      throw std::invalid_argument("required pairs must be 1-1: feature used twice");
    }
    used_p[r.p] = used_q[r.q] = 1;
  }
}

}  // namespace evbatch::internal
