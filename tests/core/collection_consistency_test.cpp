#include "evbatch/core/collection_consistency.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace evbatch {
namespace {

using Pairs = std::vector<std::pair<int, int>>;

std::vector<MatchedPair> matched(const Pairs& pairs) {
  std::vector<MatchedPair> out;
  for (const auto& [p, q] : pairs) out.push_back({p, q, 1});
  return out;
}

Pairs pairs_of(const ConsistentAnswer& answer) {
  Pairs out;
  for (const MatchedPair& m : answer.pairs) out.emplace_back(m.p, m.q);
  std::sort(out.begin(), out.end());
  return out;
}

// n models of one junction (node 0) and three terminals (1, 2, 3); every pair's answer is the
// identity except (0, 1), which swaps terminals 2 and 3 (an ear/nose-like confusion).
CorrespondenceCollection star_collection(int n) {
  CorrespondenceCollection c(std::vector<CollectionModel>(n, CollectionModel{4, 1}));
  const Pairs identity = {{0, 0}, {1, 1}, {2, 2}, {3, 3}};
  for (int a = 0; a < n; ++a) {
    for (int b = a + 1; b < n; ++b) {
      c.add(a, b, matched(a == 0 && b == 1 ? Pairs{{0, 0}, {1, 1}, {2, 3}, {3, 2}} : identity));
    }
  }
  return c;
}

TEST(CollectionConsistency, TwoModelsKeepTheirDirectAnswer) {
  CorrespondenceCollection c({{4, 1}, {5, 2}});
  c.add(0, 1, matched({{0, 1}, {2, 4}, {3, 2}}));
  const ConsistentAnswer answer = c.consistent(0, 1);
  EXPECT_EQ(pairs_of(answer), (Pairs{{0, 1}, {2, 4}, {3, 2}}));
  EXPECT_EQ(answer.kept, 3);
  EXPECT_EQ(answer.composed_paths, 0);
  for (const MatchedPair& m : answer.pairs) EXPECT_EQ(m.votes, CollectionConsistencyOptions{}.direct_weight);
}

TEST(CollectionConsistency, ThirdModelsOutvoteAWrongDirectAnswer) {
  const CorrespondenceCollection c = star_collection(7);  // 5 third models agree on the identity
  CollectionConsistencyOptions options;
  options.direct_weight = 4;
  const ConsistentAnswer answer = c.consistent(0, 1, options);
  EXPECT_EQ(pairs_of(answer), (Pairs{{0, 0}, {1, 1}, {2, 2}, {3, 3}}));
  EXPECT_EQ(answer.kept, 2);
  EXPECT_EQ(answer.composed_paths, 5 * 4);
  // The support of a repaired pair is its composed paths alone; of a kept pair, both.
  for (const MatchedPair& m : answer.pairs) EXPECT_EQ(m.votes, m.p < 2 ? 4 + 5 : 5);
}

TEST(CollectionConsistency, AHeavyDirectWeightKeepsTheDirectAnswer) {
  const CorrespondenceCollection c = star_collection(7);
  CollectionConsistencyOptions options;
  options.direct_weight = 6;  // more than the 5 composed paths
  EXPECT_EQ(pairs_of(c.consistent(0, 1, options)), (Pairs{{0, 0}, {1, 1}, {2, 3}, {3, 2}}));
  // The other pairs were consistent already and stay as they were.
  EXPECT_EQ(pairs_of(c.consistent(2, 5, options)), (Pairs{{0, 0}, {1, 1}, {2, 2}, {3, 3}}));
}

TEST(CollectionConsistency, BothDirectionsGiveMirroredAnswers) {
  const CorrespondenceCollection c = star_collection(7);
  Pairs forward = pairs_of(c.consistent(0, 1)), backward;
  for (const auto& [q, p] : pairs_of(c.consistent(1, 0))) backward.emplace_back(p, q);
  std::sort(backward.begin(), backward.end());
  EXPECT_EQ(forward, backward);
}

TEST(CollectionConsistency, ComposedPathsNeverPairAJunctionWithATerminal) {
  // Model 1 has its junction where models 0 and 2 have a terminal; a junction-to-terminal
  // answer through it must not come back as a pair of different kinds.
  CorrespondenceCollection c({{3, 1}, {3, 1}, {3, 1}});
  c.add(0, 1, matched({{0, 0}, {1, 1}, {2, 2}}));
  c.add(1, 2, matched({{0, 1}, {1, 0}, {2, 2}}));  // junction 0 of model 1 -> terminal 1 of 2
  CollectionConsistencyOptions options;
  options.min_support = 1;
  const ConsistentAnswer answer = c.consistent(0, 2, options);
  for (const MatchedPair& m : answer.pairs) EXPECT_EQ(m.p == 0, m.q == 0) << m.p << "-" << m.q;
  EXPECT_EQ(pairs_of(answer), (Pairs{{2, 2}}));
}

TEST(CollectionConsistency, APairWithoutItsOwnAnswerIsComposed) {
  CorrespondenceCollection c({{2, 1}, {2, 1}, {2, 1}});
  c.add(0, 1, matched({{0, 0}, {1, 1}}));
  c.add(1, 2, matched({{0, 0}, {1, 1}}));
  EXPECT_FALSE(c.has(0, 2));
  CollectionConsistencyOptions options;
  options.min_support = 1;
  const ConsistentAnswer answer = c.consistent(0, 2, options);
  EXPECT_EQ(pairs_of(answer), (Pairs{{0, 0}, {1, 1}}));
  EXPECT_EQ(answer.kept, 0);
  // One third model is less support than the default minimum (the direct weight).
  EXPECT_TRUE(c.consistent(0, 2).pairs.empty());
}

TEST(CollectionConsistency, PairsBelowTheMinimumSupportAreDropped) {
  // Model 0's terminal 2 is unmatched in the direct answer (0, 1); three third models map it to
  // terminal 2 of model 1, which takes min_support 3 to come back, not 4.
  CorrespondenceCollection c(std::vector<CollectionModel>(5, CollectionModel{3, 1}));
  const Pairs identity = {{0, 0}, {1, 1}, {2, 2}};
  c.add(0, 1, matched({{0, 0}, {1, 1}}));
  for (int a = 0; a < 5; ++a)
    for (int b = std::max(a + 1, 2); b < 5; ++b) c.add(a, b, matched(identity));
  CollectionConsistencyOptions options;
  options.min_support = 3;
  EXPECT_EQ(pairs_of(c.consistent(0, 1, options)), identity);
  options.min_support = 4;
  EXPECT_EQ(pairs_of(c.consistent(0, 1, options)), (Pairs{{0, 0}, {1, 1}}));
}

TEST(CollectionConsistency, TheOrderOfAddingDoesNotMatter) {
  const Pairs identity = {{0, 0}, {1, 1}, {2, 2}, {3, 3}};
  CorrespondenceCollection reversed(std::vector<CollectionModel>(7, CollectionModel{4, 1}));
  for (int a = 6; a >= 0; --a) {
    for (int b = 6; b > a; --b) {
      // Added as (b, a): the reverse map of the same answers as star_collection's.
      Pairs answer = a == 0 && b == 1 ? Pairs{{0, 0}, {1, 1}, {3, 2}, {2, 3}} : identity;
      reversed.add(b, a, matched(answer));
    }
  }
  const CorrespondenceCollection forward = star_collection(7);
  for (int a = 0; a < 7; ++a) {
    for (int b = 0; b < 7; ++b) {
      if (a == b) continue;
      const ConsistentAnswer x = forward.consistent(a, b), y = reversed.consistent(a, b);
      ASSERT_EQ(x.pairs.size(), y.pairs.size());
      for (std::size_t i = 0; i < x.pairs.size(); ++i) {
        EXPECT_EQ(x.pairs[i].p, y.pairs[i].p);
        EXPECT_EQ(x.pairs[i].q, y.pairs[i].q);
        EXPECT_EQ(x.pairs[i].votes, y.pairs[i].votes);
      }
    }
  }
}

// n models of 6 features (2 junctions); every pair but every fifth has an answer: a random 1-1
// map of junctions to junctions and terminals to terminals (fixed seed), some nodes unmatched.
CorrespondenceCollection random_collection(int n) {
  CorrespondenceCollection c(std::vector<CollectionModel>(n, CollectionModel{6, 2}));
  std::uint32_t state = 12345;
  const auto next = [&state](int bound) {
    state = state * 1664525u + 1013904223u;
    return static_cast<int>((state >> 8) % static_cast<std::uint32_t>(bound));
  };
  int k = 0;
  for (int a = 0; a < n; ++a) {
    for (int b = a + 1; b < n; ++b) {
      if (++k % 5 == 0) continue;
      std::vector<int> junctions = {0, 1}, terminals = {2, 3, 4, 5};
      for (int i = 1; i > 0; --i) std::swap(junctions[i], junctions[next(i + 1)]);
      for (int i = 3; i > 0; --i) std::swap(terminals[i], terminals[next(i + 1)]);
      Pairs answer = {{0, junctions[0]}, {1, junctions[1]}};
      for (int t = 0; t < 4; ++t) {
        if (next(4) != 0) answer.emplace_back(2 + t, terminals[t]);
      }
      c.add(a, b, matched(answer));
    }
  }
  return c;
}

void expect_same_answer(const ConsistentAnswer& x, const ConsistentAnswer& y) {
  ASSERT_EQ(x.pairs.size(), y.pairs.size());
  for (std::size_t i = 0; i < x.pairs.size(); ++i) {
    EXPECT_EQ(x.pairs[i].p, y.pairs[i].p);
    EXPECT_EQ(x.pairs[i].q, y.pairs[i].q);
    EXPECT_EQ(x.pairs[i].votes, y.pairs[i].votes);
  }
  EXPECT_EQ(x.composed_paths, y.composed_paths);
  EXPECT_EQ(x.kept, y.kept);
  EXPECT_EQ(x.third_models, y.third_models);
}

TEST(CollectionConsistency, KThirdModelsAtNMinusTwoEqualTheFullStage) {
  const int n = 12;
  const CorrespondenceCollection c = random_collection(n);
  CollectionConsistencyOptions full, limited;
  full.max_third_models = 0;
  limited.max_third_models = n - 2;
  int composed = 0;
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b) {
      if (a == b) continue;
      SCOPED_TRACE(std::to_string(a) + "-" + std::to_string(b));
      const ConsistentAnswer all = c.consistent(a, b, full);
      expect_same_answer(all, c.consistent(a, b, limited));
      composed += all.composed_paths;
    }
  }
  EXPECT_GT(composed, 0);
}

TEST(CollectionConsistency, KThirdModelsAreAtMostKTheSameBothWaysAndDeterministic) {
  const int n = 12;
  const CorrespondenceCollection c = random_collection(n);
  CollectionConsistencyOptions options, full;
  options.max_third_models = 3;
  full.max_third_models = 0;
  int limited_pairs = 0;
  for (int a = 0; a < n; ++a) {
    for (int b = a + 1; b < n; ++b) {
      const ConsistentAnswer ab = c.consistent(a, b, options), ba = c.consistent(b, a, options);
      EXPECT_LE(ab.third_models, 3);
      EXPECT_EQ(ab.third_models, ba.third_models);
      EXPECT_EQ(ab.composed_paths, ba.composed_paths);  // the same third models, both ways
      EXPECT_LE(ab.composed_paths, c.consistent(a, b, full).composed_paths);
      expect_same_answer(ab, c.consistent(a, b, options));
      limited_pairs += c.consistent(a, b, full).third_models > 3 ? 1 : 0;
      if (c.consistent(a, b, full).third_models >= 3) EXPECT_EQ(ab.third_models, 3);
    }
  }
  EXPECT_GT(limited_pairs, 0);
}

TEST(CollectionConsistency, RejectsBadInput) {
  EXPECT_THROW(CorrespondenceCollection({{2, 3}}), std::invalid_argument);  // junctions > features
  CorrespondenceCollection c({{3, 1}, {3, 1}});
  EXPECT_THROW(c.add(0, 0, matched({{0, 0}})), std::invalid_argument);
  EXPECT_THROW(c.add(0, 2, matched({{0, 0}})), std::invalid_argument);
  EXPECT_THROW(c.add(0, 1, matched({{0, 3}})), std::invalid_argument);
  EXPECT_THROW(c.add(0, 1, matched({{0, 0}, {1, 0}})), std::invalid_argument);
  c.add(0, 1, matched({{0, 0}}));
  EXPECT_THROW(c.add(1, 0, matched({{0, 0}})), std::invalid_argument);  // already answered
  EXPECT_THROW((void)c.consistent(0, 0), std::invalid_argument);
  CollectionConsistencyOptions bad;
  bad.min_support = 0;
  EXPECT_THROW((void)c.consistent(0, 1, bad), std::invalid_argument);
  CollectionConsistencyOptions negative_k;
  negative_k.max_third_models = -1;
  EXPECT_THROW((void)c.consistent(0, 1, negative_k), std::invalid_argument);
}

}  // namespace
}  // namespace evbatch
