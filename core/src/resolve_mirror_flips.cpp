#include "evbatch/core/resolve_mirror_flips.h"

#include <cmath>
#include <stdexcept>

namespace evbatch {

void MirrorFlipOptions::validate() const {
  if (!(min_chirality >= 0.0 && min_chirality <= 1.0)) {
    throw std::invalid_argument("mirror_flips: min_chirality must be in [0, 1]");
  }
  if (!(max_centricity_difference >= 0.0 && max_centricity_difference <= 1.0)) {
    throw std::invalid_argument("mirror_flips: max_centricity_difference must be in [0, 1]");
  }
  if (!(min_vote_ratio >= 0.0) || !std::isfinite(min_vote_ratio)) {
    throw std::invalid_argument("mirror_flips: min_vote_ratio must be finite and >= 0");
  }
}

MirrorFlipResult resolve_mirror_flips(const FeatureGraph& P, const FeatureGraph& Q,
                                      const std::vector<MatchedPair>& pairs,
                                      const std::vector<std::int64_t>& votes,
                                      const MirrorFlipOptions& options) {
  if (votes.size() != static_cast<std::size_t>(P.size()) * Q.size()) {
    throw std::invalid_argument("mirror_flips: the vote table must be |P| x |Q|");
  }
  options.validate();
  for (const FeatureGraph* g : {&P, &Q}) {
    if (!g->chirality.empty() && static_cast<int>(g->chirality.size()) != g->size()) {
      throw std::invalid_argument("mirror_flips: chirality size does not match the feature count");
    }
  }
  for (const MatchedPair& m : pairs) {
    if (m.p < 0 || m.p >= P.size() || m.q < 0 || m.q >= Q.size()) {
      throw std::invalid_argument("mirror_flips: a pair's feature index is out of range");
    }
  }
  MirrorFlipResult result;
  result.pairs = pairs;
  if (!options.enabled || P.chirality.empty() || Q.chirality.empty()) return result;
  const auto votes_of = [&](int p, int q) {
    return votes[static_cast<std::size_t>(p) * Q.size() + q];
  };
  const auto usable = [&](const MatchedPair& m) {
    return !P.is_junction(m.p) && !Q.is_junction(m.q) &&
           std::abs(P.chirality[m.p]) >= options.min_chirality &&
           std::abs(Q.chirality[m.q]) >= options.min_chirality;
  };
  std::vector<char> swapped(pairs.size(), 0);
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    if (swapped[i] || !usable(pairs[i])) continue;
    for (std::size_t k = i + 1; k < pairs.size(); ++k) {
      if (swapped[k] || !usable(pairs[k])) continue;
      const int a = pairs[i].p, a2 = pairs[i].q, b = pairs[k].p, b2 = pairs[k].q;
      // Twins on both models: close centricity, opposite chirality.
      if (std::abs(P.centricity[a] - P.centricity[b]) > options.max_centricity_difference ||
          std::abs(Q.centricity[a2] - Q.centricity[b2]) > options.max_centricity_difference ||
          P.chirality[a] * P.chirality[b] >= 0.0 || Q.chirality[a2] * Q.chirality[b2] >= 0.0) {
        continue;
      }
      ++result.candidates;
      // Opposite twins on both sides: the two pairs agree or disagree together.
      if (P.chirality[a] * Q.chirality[a2] > 0.0) continue;
      const std::int64_t current = votes_of(a, a2) + votes_of(b, b2);
      const std::int64_t swapped_votes = votes_of(a, b2) + votes_of(b, a2);
      if (votes_of(a, b2) <= 0 || votes_of(b, a2) <= 0 ||
          static_cast<double>(swapped_votes) < options.min_vote_ratio * static_cast<double>(current)) {
        continue;
      }
      result.pairs[i] = {a, b2, votes_of(a, b2)};
      result.pairs[k] = {b, a2, votes_of(b, a2)};
      swapped[i] = swapped[k] = 1;
      ++result.flips;
      break;
    }
  }
  return result;
}

}  // namespace evbatch
