#pragma once
// Mirror flips of a finished correspondence: two matched terminals that are a left/right twin on
// both models (close centricity, opposite terminal chirality) but whose chirality disagrees
// across the match are swapped. This mends the answers T4 cannot tell from their mirror image
// (feature nodes close to one plane, as on a standing person; terminal_chirality.h). The swap
// keeps the number of pairs, never uses a pair without votes and touches nothing else.

#include <cstdint>
#include <vector>

#include "evbatch/core/feature_graph.h"
#include "evbatch/core/voting.h"

namespace evbatch {

struct MirrorFlipOptions {
  bool enabled = true;  // off: the paper (no chirality)
  // |chirality| every one of the four terminals must reach for a swap (terminal_chirality's
  // det of unit vectors, in [0, 1]); weaker signs are not trusted. Choice: docs/ablation_*.md.
  double min_chirality = 0.2;
  // Largest centricity difference (T1's normalised centricity, in [0, 1]) of two terminals on
  // one model for them to count as twins.
  double max_centricity_difference = 0.1;
  // A swap also needs the two swapped cells' votes to be at least this share of the two current
  // cells' votes (dimensionless, >= 0; 0: any votes on both cells).
  double min_vote_ratio = 0.0;
  // Throws std::invalid_argument naming the field for a value out of range.
  void validate() const;
};

struct MirrorFlipResult {
  std::vector<MatchedPair> pairs;  // the input's pairs, swapped ones rewritten in place
  int candidates = 0;              // twin-to-twin pair couples whose chirality was compared
  int flips = 0;                   // couples swapped
};

// Couples are taken in the pairs' order (first pair, then second) and each pair is swapped at
// most once, so the result is deterministic. Both graphs need chirality (empty: nothing is
// swapped). votes: |P| x |Q| at [p * |Q| + q].
[[nodiscard]] MirrorFlipResult resolve_mirror_flips(const FeatureGraph& P, const FeatureGraph& Q,
                                                    const std::vector<MatchedPair>& pairs,
                                                    const std::vector<std::int64_t>& votes,
                                                    const MirrorFlipOptions& options = {});

}  // namespace evbatch
