#pragma once
// Collection consistency: re-chooses each pair's correspondence from the whole collection's
// answers. Electors voting (paper §4-§5) matches two shapes on their own; on a collection every
// pair (A, B) also has, through each third model C, the composed answer A -> C -> B. Features
// whose own descriptors cannot tell them apart (the paper's §6 names ears and nose) are often
// told apart in some of the other pairs, so the composed answers vote for the right partner
// where the direct one went wrong (the cycle-consistency idea of map synchronisation, e.g.
// Nguyen et al. 2011, "An optimization approach to improving collections of shape maps").
//
// Support of (p, q) for the pair (A, B): direct_weight if the direct answer has (p, q), plus one
// for every third model C whose answers map p -> c (A to C) and c -> q (C to B). The answer is
// then chosen like §5's greedy pass: by descending support, 1-1, same kind of node (junction to
// junction, terminal to terminal). Pure: integers only, the same result in any call order.

#include <cstdint>
#include <vector>

#include "evbatch/core/voting.h"

namespace evbatch {

struct CollectionConsistencyOptions {
  // alpha: the support the direct answer gives its own pairs, in composed paths (each third
  // model that agrees adds 1). Large values keep the direct answer; the zoo (5 third models per
  // quadruped pair) needs >= 4 not to lose precision (rows `default+collection_direct_weight_*`
  // of docs/ablation_smal_r.md and docs/ablation_zoo.md).
  int direct_weight = 4;
  // Pairs with less support are never returned (>= 1). Equal to direct_weight: a pair the direct
  // answer did not return needs as many agreeing third models as the direct answer counts for
  // (with 1, composed pairs with little support fill in what the direct answer left out, mostly
  // wrongly: row `default+collection_min_support_1`).
  int min_support = 4;
  // k: each pair's support comes from at most this many third models (0: every one). 50: more
  // than any set measured here has (quality grows with k up to all: docs/performance.md,
  // "Collection stage"), so their figures are those of the full stage. They are
  // taken in a fixed pseudo-random order per pair (a stride through the models from a start
  // both drawn from a hash of the two models), skipping those without answers to both, so the
  // choice is deterministic, the same for (a, b) and (b, a), and costs O(k) per pair: the stage
  // is O(models^2 x k x features) instead of O(models^3 x features).
  int max_third_models = 50;

  // Throws std::invalid_argument unless direct_weight >= 0, min_support >= 1 and
  // max_third_models >= 0.
  void validate() const;
};

// One model of the collection: its feature nodes, junctions first (FeatureGraph's order).
struct CollectionModel {
  int feature_count = 0;
  int junction_count = 0;
};

struct ConsistentAnswer {
  std::vector<MatchedPair> pairs;  // in the order chosen; votes = support
  int composed_paths = 0;          // third-model paths that gave support
  int third_models = 0;            // third models with answers to both that were consulted
  int kept = 0;                    // pairs also in the direct answer
};

class CorrespondenceCollection {
 public:
  explicit CorrespondenceCollection(std::vector<CollectionModel> models);

  // The answer for models a and b (a != b; either order): (p in a, q in b) pairs, 1-1.
  // Throws std::invalid_argument on an index out of range, a repeated pair of models, or a
  // node used twice.
  void add(int a, int b, const std::vector<MatchedPair>& pairs);

  [[nodiscard]] int model_count() const { return static_cast<int>(models_.size()); }
  [[nodiscard]] bool has(int a, int b) const;

  // The consistent answer for (a, b), a != b, from every stored answer (a pair without a stored
  // answer of its own still gets one from the composed paths).
  [[nodiscard]] ConsistentAnswer consistent(int a, int b,
                                            const CollectionConsistencyOptions& options = {}) const;

 private:
  // map_[a][b][p] = the node of b that a's node p is matched to, or -1 (empty when no answer).
  const std::vector<int>& map(int a, int b) const;
  std::vector<CollectionModel> models_;
  std::vector<std::vector<std::vector<int>>> map_;
};

}  // namespace evbatch
