#include "evbatch/core/collection_consistency.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <map>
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
CorrespondenceCollection star_collection(int n, const CollectionConsistencyOptions& options = {}) {
  CorrespondenceCollection c(std::vector<CollectionModel>(n, CollectionModel{4, 1}), options);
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
  CollectionConsistencyOptions options;
  options.direct_weight = 4;
  const CorrespondenceCollection c = star_collection(7, options);  // 5 third models agree
  const ConsistentAnswer answer = c.consistent(0, 1);
  EXPECT_EQ(pairs_of(answer), (Pairs{{0, 0}, {1, 1}, {2, 2}, {3, 3}}));
  EXPECT_EQ(answer.kept, 2);
  EXPECT_EQ(answer.composed_paths, 5 * 4);
  // The support of a repaired pair is its composed paths alone; of a kept pair, both.
  for (const MatchedPair& m : answer.pairs) EXPECT_EQ(m.votes, m.p < 2 ? 4 + 5 : 5);
}

TEST(CollectionConsistency, AHeavyDirectWeightKeepsTheDirectAnswer) {
  CollectionConsistencyOptions options;
  options.direct_weight = 6;  // more than the 5 composed paths
  const CorrespondenceCollection c = star_collection(7, options);
  EXPECT_EQ(pairs_of(c.consistent(0, 1)), (Pairs{{0, 0}, {1, 1}, {2, 3}, {3, 2}}));
  // The other pairs were consistent already and stay as they were.
  EXPECT_EQ(pairs_of(c.consistent(2, 5)), (Pairs{{0, 0}, {1, 1}, {2, 2}, {3, 3}}));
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
  CollectionConsistencyOptions options;
  options.min_support = 1;
  CorrespondenceCollection c({{3, 1}, {3, 1}, {3, 1}}, options);
  c.add(0, 1, matched({{0, 0}, {1, 1}, {2, 2}}));
  c.add(1, 2, matched({{0, 1}, {1, 0}, {2, 2}}));  // junction 0 of model 1 -> terminal 1 of 2
  const ConsistentAnswer answer = c.consistent(0, 2);
  for (const MatchedPair& m : answer.pairs) EXPECT_EQ(m.p == 0, m.q == 0) << m.p << "-" << m.q;
  EXPECT_EQ(pairs_of(answer), (Pairs{{2, 2}}));
}

TEST(CollectionConsistency, APairWithoutItsOwnAnswerIsComposed) {
  CollectionConsistencyOptions options;
  options.min_support = 1;
  for (const CollectionConsistencyOptions& o : {options, CollectionConsistencyOptions{}}) {
    CorrespondenceCollection c({{2, 1}, {2, 1}, {2, 1}}, o);
    c.add(0, 1, matched({{0, 0}, {1, 1}}));
    c.add(1, 2, matched({{0, 0}, {1, 1}}));
    EXPECT_FALSE(c.has(0, 2));
    const ConsistentAnswer answer = c.consistent(0, 2);
    if (o.min_support == 1) {
      EXPECT_EQ(pairs_of(answer), (Pairs{{0, 0}, {1, 1}}));
      EXPECT_EQ(answer.kept, 0);
    } else {
      // One third model is less support than the default minimum (the direct weight).
      EXPECT_TRUE(answer.pairs.empty());
    }
  }
}

TEST(CollectionConsistency, PairsBelowTheMinimumSupportAreDropped) {
  // Model 0's terminal 2 is unmatched in the direct answer (0, 1); three third models map it to
  // terminal 2 of model 1, which takes min_support 3 to come back, not 4.
  const Pairs identity = {{0, 0}, {1, 1}, {2, 2}};
  for (const int min_support : {3, 4}) {
    CollectionConsistencyOptions options;
    options.min_support = min_support;
    CorrespondenceCollection c(std::vector<CollectionModel>(5, CollectionModel{3, 1}), options);
    c.add(0, 1, matched({{0, 0}, {1, 1}}));
    for (int a = 0; a < 5; ++a)
      for (int b = std::max(a + 1, 2); b < 5; ++b) c.add(a, b, matched(identity));
    const Pairs expected = min_support == 3 ? identity : Pairs{{0, 0}, {1, 1}};
    EXPECT_EQ(pairs_of(c.consistent(0, 1)), expected);
  }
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
std::map<std::pair<int, int>, std::vector<MatchedPair>> random_answers(int n) {
  std::map<std::pair<int, int>, std::vector<MatchedPair>> answers;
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
      answers[{a, b}] = matched(answer);
    }
  }
  return answers;
}

// The collection of random_answers(n) under `options`, its models in an order other than their
// indices (order_key).
CorrespondenceCollection random_collection(int n, const CollectionConsistencyOptions& options) {
  std::vector<CollectionModel> models(n, CollectionModel{6, 2});
  for (int i = 0; i < n; ++i) models[i].order_key = static_cast<std::uint64_t>((i * 7 + 3) % n);
  CorrespondenceCollection c(std::move(models), options);
  for (const auto& [ab, pairs] : random_answers(n)) c.add(ab.first, ab.second, pairs);
  return c;
}

// The direct answer of (a, b) in random_answers, either order.
std::vector<MatchedPair> direct_answer(const std::map<std::pair<int, int>, std::vector<MatchedPair>>& answers,
                                       int a, int b) {
  const auto it = answers.find({std::min(a, b), std::max(a, b)});
  if (it == answers.end()) return {};
  std::vector<MatchedPair> out = it->second;
  if (a > b) {
    for (MatchedPair& m : out) std::swap(m.p, m.q);
  }
  return out;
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
  CollectionConsistencyOptions full, limited;
  full.max_third_models = 0;
  limited.max_third_models = n - 2;
  const CorrespondenceCollection all = random_collection(n, full), k = random_collection(n, limited);
  EXPECT_EQ(k.third_model_order().size(), static_cast<std::size_t>(n));
  int composed = 0;
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b) {
      if (a == b) continue;
      SCOPED_TRACE(std::to_string(a) + "-" + std::to_string(b));
      const ConsistentAnswer expected = all.consistent(a, b);
      expect_same_answer(expected, k.consistent(a, b));
      composed += expected.composed_paths;
    }
  }
  EXPECT_GT(composed, 0);
}

TEST(CollectionConsistency, KThirdModelsAreAtMostKOfTheFirstKPlusTwoTheSameBothWays) {
  const int n = 12, k = 3;
  CollectionConsistencyOptions options, full;
  options.max_third_models = k;
  full.max_third_models = 0;
  const auto answers = random_answers(n);
  const CorrespondenceCollection limited = random_collection(n, options), all = random_collection(n, full);
  // The first k + 2 by order_key ((i * 7 + 3) mod 12 = 0, 1, 2, 3, 4 at i = 3, 10, 5, 0, 7).
  const std::vector<int> thirds = {3, 10, 5, 0, 7};
  EXPECT_EQ(limited.third_model_order(), thirds);
  EXPECT_EQ(all.third_model_order().size(), static_cast<std::size_t>(n));
  int limited_pairs = 0, kept = 0;
  for (int a = 0; a < n; ++a) {
    for (int b = a + 1; b < n; ++b) {
      SCOPED_TRACE(std::to_string(a) + "-" + std::to_string(b));
      const auto third = [&](int m) { return std::find(thirds.begin(), thirds.end(), m) != thirds.end(); };
      const bool hub = third(a) || third(b);
      EXPECT_EQ(limited.needs(a, b), hub);
      EXPECT_EQ(limited.has(a, b), hub && answers.count({a, b}) > 0);
      kept += limited.has(a, b) ? 1 : 0;
      const ConsistentAnswer ab = limited.consistent(a, b, direct_answer(answers, a, b));
      const ConsistentAnswer ba = limited.consistent(b, a, direct_answer(answers, b, a));
      EXPECT_LE(ab.third_models, k);
      EXPECT_EQ(ab.third_models, ba.third_models);
      EXPECT_EQ(ab.composed_paths, ba.composed_paths);  // the same third models, both ways
      const ConsistentAnswer whole = all.consistent(a, b);
      EXPECT_LE(ab.composed_paths, whole.composed_paths);
      limited_pairs += whole.third_models > k ? 1 : 0;
      // The kept answer gives the same as the one passed in.
      if (hub) expect_same_answer(ab, limited.consistent(a, b));
    }
  }
  EXPECT_GT(limited_pairs, 0);
  EXPECT_LT(kept, static_cast<int>(answers.size()));  // answers between other models are not kept
  // A pair whose answer is not kept has to be given its direct answer.
  EXPECT_THROW((void)limited.consistent(1, 2), std::logic_error);
}

TEST(CollectionConsistency, KThirdModelsFromTheFixedOrderOnlyMatchTheFullStageOnThoseModels) {
  // With k third models, a pair's support is the full stage's over a collection of the pair's
  // two models and the third models only.
  const int n = 12, k = 3;
  CollectionConsistencyOptions options, full;
  options.max_third_models = k;
  full.max_third_models = 0;
  const auto answers = random_answers(n);
  const CorrespondenceCollection limited = random_collection(n, options);
  const std::vector<int>& thirds = limited.third_model_order();
  for (const auto& [a, b] : std::vector<std::pair<int, int>>{{5, 6}, {4, 9}, {0, 7}, {2, 3}}) {
    SCOPED_TRACE(std::to_string(a) + "-" + std::to_string(b));
    // The sub-collection: a, b, then the third models in order, up to k with answers to both.
    std::vector<int> members = {a, b};
    for (const int c : thirds) {
      if (c == a || c == b || static_cast<int>(members.size()) == k + 2) continue;
      if (!direct_answer(answers, a, c).empty() && !direct_answer(answers, c, b).empty()) members.push_back(c);
    }
    CorrespondenceCollection sub(std::vector<CollectionModel>(members.size(), CollectionModel{6, 2}), full);
    for (std::size_t i = 0; i < members.size(); ++i) {
      for (std::size_t j = i + 1; j < members.size(); ++j) {
        const std::vector<MatchedPair> pairs = direct_answer(answers, members[i], members[j]);
        if (!pairs.empty()) sub.add(static_cast<int>(i), static_cast<int>(j), pairs);
      }
    }
    expect_same_answer(sub.consistent(0, 1), limited.consistent(a, b, direct_answer(answers, a, b)));
  }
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
  EXPECT_THROW((void)c.consistent(0, 1, matched({{0, 0}, {0, 1}})), std::invalid_argument);
  EXPECT_THROW((void)c.consistent(0, 1, matched({{3, 0}})), std::invalid_argument);
  CollectionConsistencyOptions bad;
  bad.min_support = 0;
  EXPECT_THROW(CorrespondenceCollection({{3, 1}, {3, 1}}, bad), std::invalid_argument);
  CollectionConsistencyOptions negative_k;
  negative_k.max_third_models = -1;
  EXPECT_THROW(CorrespondenceCollection({{3, 1}, {3, 1}}, negative_k), std::invalid_argument);
}

}  // namespace
}  // namespace evbatch
