#include "evbatch/core/collection_consistency.h"

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <stdexcept>
#include <string>

namespace evbatch {

CorrespondenceCollection::CorrespondenceCollection(std::vector<CollectionModel> models,
                                                   const CollectionConsistencyOptions& options)
    : models_(std::move(models)), options_(options) {
  options_.validate();
  for (const CollectionModel& m : models_) {
    if (m.feature_count < 0 || m.junction_count < 0 || m.junction_count > m.feature_count) {
      throw std::invalid_argument("CorrespondenceCollection: bad feature or junction count");
    }
  }
  const int n = model_count();
  thirds_.resize(n);
  std::iota(thirds_.begin(), thirds_.end(), 0);
  // Models without features (failed ones) have no answers to compose: they come last.
  std::sort(thirds_.begin(), thirds_.end(), [&](int x, int y) {
    const bool empty_x = models_[x].feature_count == 0, empty_y = models_[y].feature_count == 0;
    if (empty_x != empty_y) return empty_y;
    if (models_[x].order_key != models_[y].order_key) return models_[x].order_key < models_[y].order_key;
    return x < y;
  });
  const int k = options_.max_third_models;
  if (k > 0 && k + 2 < n) thirds_.resize(k + 2);
  slot_.assign(n, -1);
  for (int s = 0; s < static_cast<int>(thirds_.size()); ++s) slot_[thirds_[s]] = s;
  from_.assign(thirds_.size(), std::vector<std::vector<int>>(n));
  to_.assign(thirds_.size(), std::vector<std::vector<int>>(n));
}

bool CorrespondenceCollection::is_pair(int a, int b) const {
  return a >= 0 && b >= 0 && a < model_count() && b < model_count() && a != b;
}

bool CorrespondenceCollection::needs(int a, int b) const {
  return is_pair(a, b) && (slot_[a] >= 0 || slot_[b] >= 0);
}

bool CorrespondenceCollection::has(int a, int b) const { return needs(a, b) && !map(a, b).empty(); }

const std::vector<int>& CorrespondenceCollection::map(int a, int b) const {
  static const std::vector<int> none;
  if (slot_[a] >= 0) return from_[slot_[a]][b];
  if (slot_[b] >= 0) return to_[slot_[b]][a];
  return none;
}

namespace {

// The node maps of a 1-1 answer (p in a, q in b): forward by p, backward by q (-1: unmatched).
// Throws std::invalid_argument on a node out of range or used twice.
void node_maps(const std::vector<MatchedPair>& pairs, int features_a, int features_b,
               std::vector<int>& forward, std::vector<int>& backward) {
  forward.assign(features_a, -1);
  backward.assign(features_b, -1);
  for (const MatchedPair& m : pairs) {
    if (m.p < 0 || m.q < 0 || m.p >= features_a || m.q >= features_b) {
      throw std::invalid_argument("CorrespondenceCollection: feature index out of range");
    }
    if (forward[m.p] >= 0 || backward[m.q] >= 0) {
      throw std::invalid_argument("CorrespondenceCollection: a node is matched twice");
    }
    forward[m.p] = m.q;
    backward[m.q] = m.p;
  }
}

}  // namespace

void CorrespondenceCollection::add(int a, int b, const std::vector<MatchedPair>& pairs) {
  if (!is_pair(a, b)) {
    throw std::invalid_argument("CorrespondenceCollection::add: model index out of range");
  }
  if (has(a, b)) {
    throw std::invalid_argument("CorrespondenceCollection::add: models " + std::to_string(a) +
                                " and " + std::to_string(b) + " already have an answer");
  }
  std::vector<int> forward, backward;
  node_maps(pairs, models_[a].feature_count, models_[b].feature_count, forward, backward);
  // A model with no features, or an answer with no pairs, stays "no answer" (nothing to compose).
  if (pairs.empty() || !needs(a, b)) return;
  if (slot_[a] >= 0) {
    from_[slot_[a]][b] = forward;
    to_[slot_[a]][b] = backward;
  }
  if (slot_[b] >= 0) {
    from_[slot_[b]][a] = std::move(backward);
    to_[slot_[b]][a] = std::move(forward);
  }
}

void CollectionConsistencyOptions::validate() const {
  if (direct_weight < 0) throw std::invalid_argument("collection consistency: direct_weight must be >= 0");
  if (min_support < 1) throw std::invalid_argument("collection consistency: min_support must be >= 1");
  if (max_third_models < 0) {
    throw std::invalid_argument("collection consistency: max_third_models must be >= 0");
  }
}

ConsistentAnswer CorrespondenceCollection::consistent(int a, int b) const {
  if (!is_pair(a, b)) {
    throw std::invalid_argument("CorrespondenceCollection::consistent: model index out of range");
  }
  if (!needs(a, b)) {
    throw std::logic_error("CorrespondenceCollection::consistent: the answer of models " +
                           std::to_string(a) + " and " + std::to_string(b) + " is not kept");
  }
  std::vector<MatchedPair> direct;
  const std::vector<int>& stored = map(a, b);
  for (int p = 0; p < static_cast<int>(stored.size()); ++p) {
    if (stored[p] >= 0) direct.push_back({p, stored[p], 1});
  }
  return consistent(a, b, direct);
}

ConsistentAnswer CorrespondenceCollection::consistent(int a, int b,
                                                      const std::vector<MatchedPair>& direct_pairs) const {
  if (!is_pair(a, b)) {
    throw std::invalid_argument("CorrespondenceCollection::consistent: model index out of range");
  }
  const int np = models_[a].feature_count, nq = models_[b].feature_count;
  std::vector<int> direct, unused;
  node_maps(direct_pairs, np, nq, direct, unused);
  std::vector<std::int64_t> support(static_cast<std::size_t>(np) * nq, 0);
  ConsistentAnswer answer;
  for (int p = 0; p < np; ++p) {
    if (direct[p] >= 0) support[static_cast<std::size_t>(p) * nq + direct[p]] += options_.direct_weight;
  }
  // The third models in their fixed order, at most k of them with answers to both.
  const int k = options_.max_third_models;
  for (const int c : thirds_) {
    if (c == a || c == b) continue;
    if (k > 0 && answer.third_models == k) break;
    const std::vector<int>& to_c = map(a, c);
    const std::vector<int>& c_to_b = map(c, b);
    if (to_c.empty() || c_to_b.empty()) continue;
    ++answer.third_models;
    for (int p = 0; p < np; ++p) {
      const int x = to_c[p];
      if (x < 0 || c_to_b[x] < 0) continue;
      ++support[static_cast<std::size_t>(p) * nq + c_to_b[x]];
      ++answer.composed_paths;
    }
  }
  // §5's greedy pass on the support: descending, ties in the fixed pair order of select_by_votes
  // (junction pairs first, then by p, then q).
  const int jp = models_[a].junction_count, jq = models_[b].junction_count;
  std::vector<std::size_t> order;
  for (int p = 0; p < np; ++p) {
    for (int q = 0; q < nq; ++q) {
      const bool same_kind = (p < jp) == (q < jq);
      const std::size_t cell = static_cast<std::size_t>(p) * nq + q;
      if (same_kind && support[cell] >= options_.min_support) order.push_back(cell);
    }
  }
  const auto junction_pair = [&](std::size_t cell) {
    return static_cast<int>(cell / nq) < jp && static_cast<int>(cell % nq) < jq;
  };
  std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
    if (support[x] != support[y]) return support[x] > support[y];
    if (junction_pair(x) != junction_pair(y)) return junction_pair(x);
    return x < y;
  });
  std::vector<char> used_p(np, 0), used_q(nq, 0);
  for (const std::size_t cell : order) {
    const int p = static_cast<int>(cell / nq), q = static_cast<int>(cell % nq);
    if (used_p[p] || used_q[q]) continue;
    used_p[p] = used_q[q] = 1;
    answer.pairs.push_back({p, q, support[cell]});
    if (direct[p] == q) ++answer.kept;
  }
  return answer;
}

}  // namespace evbatch
