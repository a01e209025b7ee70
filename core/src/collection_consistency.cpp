#include "evbatch/core/collection_consistency.h"

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <stdexcept>
#include <string>

namespace evbatch {

CorrespondenceCollection::CorrespondenceCollection(std::vector<CollectionModel> models)
    : models_(std::move(models)) {
  for (const CollectionModel& m : models_) {
    if (m.feature_count < 0 || m.junction_count < 0 || m.junction_count > m.feature_count) {
      throw std::invalid_argument("CorrespondenceCollection: bad feature or junction count");
    }
  }
  map_.assign(models_.size(), std::vector<std::vector<int>>(models_.size()));
}

bool CorrespondenceCollection::has(int a, int b) const {
  return a >= 0 && b >= 0 && a < model_count() && b < model_count() && !map_[a][b].empty();
}

const std::vector<int>& CorrespondenceCollection::map(int a, int b) const { return map_[a][b]; }

void CorrespondenceCollection::add(int a, int b, const std::vector<MatchedPair>& pairs) {
  if (a < 0 || b < 0 || a >= model_count() || b >= model_count() || a == b) {
    throw std::invalid_argument("CorrespondenceCollection::add: model index out of range");
  }
  if (!map_[a][b].empty()) {
    throw std::invalid_argument("CorrespondenceCollection::add: models " + std::to_string(a) +
                                " and " + std::to_string(b) + " already have an answer");
  }
  std::vector<int> forward(models_[a].feature_count, -1), backward(models_[b].feature_count, -1);
  for (const MatchedPair& m : pairs) {
    if (m.p < 0 || m.q < 0 || m.p >= models_[a].feature_count || m.q >= models_[b].feature_count) {
      throw std::invalid_argument("CorrespondenceCollection::add: feature index out of range");
    }
    if (forward[m.p] >= 0 || backward[m.q] >= 0) {
      throw std::invalid_argument("CorrespondenceCollection::add: a node is matched twice");
    }
    forward[m.p] = m.q;
    backward[m.q] = m.p;
  }
  // A model with no features, or an answer with no pairs, stays "no answer" (nothing to compose).
  if (pairs.empty()) return;
  map_[a][b] = std::move(forward);
  map_[b][a] = std::move(backward);
}

void CollectionConsistencyOptions::validate() const {
  if (direct_weight < 0) throw std::invalid_argument("collection consistency: direct_weight must be >= 0");
  if (min_support < 1) throw std::invalid_argument("collection consistency: min_support must be >= 1");
  if (max_third_models < 0) {
    throw std::invalid_argument("collection consistency: max_third_models must be >= 0");
  }
}

namespace {

// SplitMix64's finaliser: a fixed, well-mixed 64-bit hash (the same on every platform).
std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// The order in which the k-limited stage consults the models for the pair (a, b): the i-th is
// (start + i x stride) mod n, with stride coprime to n, so n steps visit every model once.
struct ThirdModelOrder {
  std::uint64_t start = 0;
  std::uint64_t stride = 1;
  std::uint64_t count = 1;
  ThirdModelOrder(int a, int b, int n) : count(static_cast<std::uint64_t>(std::max(n, 1))) {
    const std::uint64_t key = mix((static_cast<std::uint64_t>(std::min(a, b)) << 32) |
                                  static_cast<std::uint32_t>(std::max(a, b)));
    start = key % count;
    if (count > 1) {
      stride = 1 + mix(key) % (count - 1);
      while (std::gcd(stride, count) != 1) stride = stride % (count - 1) + 1;
    }
  }
  [[nodiscard]] int operator[](std::uint64_t i) const {
    return static_cast<int>((start + (i % count) * stride) % count);
  }
};

}  // namespace

ConsistentAnswer CorrespondenceCollection::consistent(int a, int b,
                                                      const CollectionConsistencyOptions& options) const {
  if (a < 0 || b < 0 || a >= model_count() || b >= model_count() || a == b) {
    throw std::invalid_argument("CorrespondenceCollection::consistent: model index out of range");
  }
  options.validate();
  const int np = models_[a].feature_count, nq = models_[b].feature_count;
  std::vector<std::int64_t> support(static_cast<std::size_t>(np) * nq, 0);
  ConsistentAnswer answer;
  const std::vector<int>& direct = map(a, b);
  for (int p = 0; p < static_cast<int>(direct.size()); ++p) {
    if (direct[p] >= 0) support[static_cast<std::size_t>(p) * nq + direct[p]] += options.direct_weight;
  }
  // Every third model in index order, or the first k with answers in the pair's own order.
  const bool limited = options.max_third_models > 0;
  const ThirdModelOrder order_of_thirds(a, b, model_count());
  for (int i = 0; i < model_count(); ++i) {
    const int c = limited ? order_of_thirds[static_cast<std::uint64_t>(i)] : i;
    if (c == a || c == b) continue;
    if (limited && answer.third_models == options.max_third_models) break;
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
      if (same_kind && support[cell] >= options.min_support) order.push_back(cell);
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
    if (p < static_cast<int>(direct.size()) && direct[p] == q) ++answer.kept;
  }
  return answer;
}

}  // namespace evbatch
