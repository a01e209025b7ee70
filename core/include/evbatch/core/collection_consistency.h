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
  // model that agrees adds 1). Large values keep the direct answer; at 2, three third models that
  // agree on another partner overrule it. Chosen on SMAL_r half A, confirmed on half B, the zoo
  // and the humans (rows `default+collection_*` of docs/ablation_generality_*.md; README,
  // "The direct answer's weight in the collection stage").
  int direct_weight = 2;
  // Pairs with less support are never returned (>= 1). Equal to direct_weight: a pair the direct
  // answer did not return needs as many agreeing third models as the direct answer counts for
  // (with 1, composed pairs with little support fill in what the direct answer left out).
  int min_support = 2;
  // k: each pair's support comes from at most this many third models (0: every one). 50: more
  // than any set measured here has (quality grows with k up to all: docs/performance.md,
  // "Collection stage"), so their figures are those of the full stage. The third models are the
  // first k + 2 models of one fixed order of the collection (CollectionModel::order_key), less
  // the pair's own two and those without answers to both: the same for every pair, so the stage
  // needs the answers of those k + 2 models only besides each pair's own (O(models x k) answers
  // held, not O(models^2)) and costs O(models^2 x k x features) instead of O(models^3 x features).
  int max_third_models = 50;

  // Throws std::invalid_argument unless direct_weight >= 0, min_support >= 1 and
  // max_third_models >= 0.
  void validate() const;
};

// One model of the collection: its feature nodes, junctions first (FeatureGraph's order).
struct CollectionModel {
  int feature_count = 0;
  int junction_count = 0;
  // The model's place in the collection's order of third models (ascending key, ties by index):
  // a hash of its name, so that adding a model to a collection leaves the others' order.
  std::uint64_t order_key = 0;
};

struct ConsistentAnswer {
  std::vector<MatchedPair> pairs;  // in the order chosen; votes = support
  int composed_paths = 0;          // third-model paths that gave support
  int third_models = 0;            // third models with answers to both that were consulted
  int kept = 0;                    // pairs also in the direct answer
};

class CorrespondenceCollection {
 public:
  // Throws std::invalid_argument on a bad feature or junction count or bad options.
  explicit CorrespondenceCollection(std::vector<CollectionModel> models,
                                    const CollectionConsistencyOptions& options = {});

  [[nodiscard]] int model_count() const { return static_cast<int>(models_.size()); }
  [[nodiscard]] const CollectionConsistencyOptions& options() const { return options_; }
  // The models that may serve as third models, in order: the first k + 2 by order_key, models
  // without features last (every model when k = 0 or k + 2 >= model_count()).
  [[nodiscard]] const std::vector<int>& third_model_order() const { return thirds_; }
  // Whether the answer for models a and b is one a third model gives (a or b is one of
  // third_model_order()): the only answers add() keeps, besides none.
  [[nodiscard]] bool needs(int a, int b) const;

  // The answer for models a and b (a != b; either order): (p in a, q in b) pairs, 1-1. Kept when
  // needs(a, b); checked either way. Throws std::invalid_argument on an index out of range, a
  // repeated pair of kept answers, or a node used twice.
  void add(int a, int b, const std::vector<MatchedPair>& pairs);
  // Whether a non-empty answer for (a, b) is kept.
  [[nodiscard]] bool has(int a, int b) const;

  // The consistent answer for (a, b), a != b, whose own electors-voting answer is `direct`
  // ((p in a, q in b) pairs, 1-1; empty: none), composed through the third models' kept answers.
  // Throws std::invalid_argument on an index out of range or a bad direct answer.
  [[nodiscard]] ConsistentAnswer consistent(int a, int b, const std::vector<MatchedPair>& direct) const;
  // The same with the kept answer of (a, b) as `direct`; a pair add() does not keep (!needs(a,
  // b)) is a std::logic_error, since its answer is not here.
  [[nodiscard]] ConsistentAnswer consistent(int a, int b) const;

 private:
  // Whether a and b are two different models of the collection.
  [[nodiscard]] bool is_pair(int a, int b) const;
  // The node of b that a's node p is matched to, by p, or -1; empty when no answer is kept.
  const std::vector<int>& map(int a, int b) const;
  std::vector<CollectionModel> models_;
  CollectionConsistencyOptions options_;
  std::vector<int> thirds_;  // third_model_order()
  std::vector<int> slot_;    // by model: its position in thirds_, or -1
  // By slot s of third model t and model x: from_[s][x] maps t's nodes to x's, to_[s][x] x's to t's.
  std::vector<std::vector<std::vector<int>>> from_, to_;
};

}  // namespace evbatch
