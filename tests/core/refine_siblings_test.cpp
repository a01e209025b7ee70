#include "evbatch/core/refine_siblings.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <string>

#include "evbatch/core/feature_graph.h"
#include "synthetic_skeleton.h"
#include "test_graphs.h"

namespace evbatch {
namespace {

using Named = testing::NamedFeatureGraph;

Named quadruped(const Eigen::Matrix3d& rotation = Eigen::Matrix3d::Identity()) {
  std::vector<std::string> node_names;
  const SkeletonGraph s = testing::make_quadruped({}, &node_names);
  return testing::named_feature_graph(
      testing::transformed(s, rotation, 1.4, Eigen::Vector3d(1, 2, 3)), node_names);
}

// The identity correspondence between two copies, every pair with `votes` votes.
std::vector<MatchedPair> identity(const Named& a, const Named& b) {
  std::vector<MatchedPair> pairs;
  for (int p = 0; p < a.graph.size(); ++p) pairs.push_back({p, b.index(a.names[p]), 10});
  return pairs;
}

std::vector<std::int64_t> uniform_votes(const Named& a, const Named& b, std::int64_t value) {
  return std::vector<std::int64_t>(static_cast<std::size_t>(a.graph.size()) * b.graph.size(), value);
}

void swap_partners(std::vector<MatchedPair>& pairs, int p1, int p2) {
  auto find = [&](int p) { return std::find_if(pairs.begin(), pairs.end(), [&](const MatchedPair& m) { return m.p == p; }); };
  std::swap(find(p1)->q, find(p2)->q);
}

TEST(RefineSiblings, DisabledReturnsTheInput) {
  const Named a = quadruped(), b = quadruped();
  std::vector<MatchedPair> pairs = identity(a, b);
  swap_partners(pairs, a.index("nose"), a.index("left_ear"));
  SiblingRefinementOptions off;
  off.enabled = false;
  const SiblingRefinementResult r = refine_siblings(a.graph, b.graph, pairs, uniform_votes(a, b, 1), off);
  ASSERT_EQ(r.pairs.size(), pairs.size());
  for (std::size_t i = 0; i < pairs.size(); ++i) EXPECT_EQ(r.pairs[i].q, pairs[i].q);
  EXPECT_EQ(r.groups, 0);
}

TEST(RefineSiblings, UndoesANoseEarSwapOnARotatedCopy) {
  const Named a = quadruped();
  const Named b = quadruped(Eigen::AngleAxisd(1.1, Eigen::Vector3d(0.3, 1, 0.2).normalized()).toRotationMatrix());
  std::vector<MatchedPair> pairs = identity(a, b);
  swap_partners(pairs, a.index("nose"), a.index("left_ear"));
  // The default (original positions, rotation fitted to the pairs) and the MDS embedding.
  for (const bool use_embedding : {false, true}) {
    SCOPED_TRACE(use_embedding ? "embedding" : "original positions");
    SiblingRefinementOptions options;
    options.enabled = true;
    options.use_embedding = use_embedding;
    const SiblingRefinementResult r =
        refine_siblings(a.graph, b.graph, pairs, uniform_votes(a, b, 3), options);
    for (const MatchedPair& m : r.pairs) EXPECT_EQ(a.names[m.p], b.names[m.q]) << a.names[m.p];
    EXPECT_EQ(r.groups_changed, 1);
    EXPECT_EQ(r.pairs_changed, 2);
    EXPECT_GE(r.groups, 3);  // head, shoulders, hips
    // The changed pairs report their own votes.
    for (const MatchedPair& m : r.pairs) {
      EXPECT_EQ(m.votes, m.p == a.index("nose") || m.p == a.index("left_ear") ? 3 : 10);
    }
  }
}

// Two identical copies answered with nose and left ear swapped, every pair with one vote but the
// two swapped pairs, which get `swapped_votes`.
struct SwappedHead {
  Named a = quadruped(), b = quadruped();
  std::vector<MatchedPair> pairs = identity(a, b);
  int nose = a.index("nose"), ear = a.index("left_ear");
  std::vector<std::int64_t> votes = uniform_votes(a, b, 1);
  explicit SwappedHead(std::int64_t swapped_votes) {
    swap_partners(pairs, nose, ear);
    votes[static_cast<std::size_t>(nose) * b.graph.size() + b.index("left_ear")] = swapped_votes;
    votes[static_cast<std::size_t>(ear) * b.graph.size() + b.index("nose")] = swapped_votes;
  }
};

TEST(RefineSiblings, BranchLengthsOverturnVotesThatFavourASwap) {
  // Votes that favour a nose/ear swap strongly enough that the directions alone keep it; the
  // branch-length term (the nose is the head's longest tip, an ear under half as long) undoes it.
  const SwappedHead h(10);
  SiblingRefinementOptions options;
  options.vote_weight = 10.0;
  options.length_weight = 0.0;
  const SiblingRefinementResult kept =
      refine_siblings(h.a.graph, h.b.graph, h.pairs, h.votes, options);
  EXPECT_EQ(h.b.names[std::find_if(kept.pairs.begin(), kept.pairs.end(), [&](const MatchedPair& m) {
                        return m.p == h.nose;
                      })->q],
            "left_ear");
  options.length_weight = 50.0;
  const SiblingRefinementResult fixed =
      refine_siblings(h.a.graph, h.b.graph, h.pairs, h.votes, options);
  for (const MatchedPair& m : fixed.pairs) {
    EXPECT_EQ(h.a.names[m.p], h.b.names[m.q]) << h.a.names[m.p];
  }
  EXPECT_EQ(fixed.pairs_changed, 2);
}

TEST(RefineSiblings, GroupsUnderTheNearestMatchedJunctionOnRequest) {
  // The head junction pair is missing from the answer: by default the head's tips form no
  // group (their nearest junction is unmatched) and a nose/ear swap stays; grouped under their
  // nearest matched junction (the shoulders) the swap is undone.
  const Named a = quadruped(), b = quadruped();
  std::vector<MatchedPair> pairs;
  for (const MatchedPair& m : identity(a, b)) {
    if (m.p != a.index("head_junction")) pairs.push_back(m);
  }
  ASSERT_EQ(pairs.size() + 1, identity(a, b).size());
  swap_partners(pairs, a.index("nose"), a.index("left_ear"));
  SiblingRefinementOptions options;
  const auto nose_partner = [&](const SiblingRefinementResult& r) {
    return b.names[std::find_if(r.pairs.begin(), r.pairs.end(), [&](const MatchedPair& m) {
                     return m.p == a.index("nose");
                   })->q];
  };
  EXPECT_EQ(nose_partner(refine_siblings(a.graph, b.graph, pairs, uniform_votes(a, b, 3), options)),
            "left_ear");
  options.group_by_matched_junctions = true;
  const SiblingRefinementResult r =
      refine_siblings(a.graph, b.graph, pairs, uniform_votes(a, b, 3), options);
  for (const MatchedPair& m : r.pairs) EXPECT_EQ(a.names[m.p], b.names[m.q]) << a.names[m.p];
}

TEST(RefineSiblings, UndoesAFootSwapAndKeepsACorrectAnswer) {
  const Named a = quadruped(), b = quadruped();
  SiblingRefinementOptions options;
  options.enabled = true;
  const std::vector<MatchedPair> correct = identity(a, b);
  const SiblingRefinementResult kept = refine_siblings(a.graph, b.graph, correct, uniform_votes(a, b, 1), options);
  EXPECT_EQ(kept.groups_changed, 0);
  std::vector<MatchedPair> pairs = correct;
  swap_partners(pairs, a.index("left_hind_foot"), a.index("right_hind_foot"));
  const SiblingRefinementResult fixed = refine_siblings(a.graph, b.graph, pairs, uniform_votes(a, b, 1), options);
  for (const MatchedPair& m : fixed.pairs) EXPECT_EQ(a.names[m.p], b.names[m.q]) << a.names[m.p];
}

TEST(RefineSiblings, NeverIntroducesAPairWithoutVotes) {
  const Named a = quadruped(), b = quadruped();
  std::vector<MatchedPair> pairs = identity(a, b);
  swap_partners(pairs, a.index("nose"), a.index("left_ear"));
  std::vector<std::int64_t> votes = uniform_votes(a, b, 2);
  votes[static_cast<std::size_t>(a.index("nose")) * b.graph.size() + b.index("nose")] = 0;
  SiblingRefinementOptions options;
  options.enabled = true;
  const SiblingRefinementResult r = refine_siblings(a.graph, b.graph, pairs, votes, options);
  for (const MatchedPair& m : r.pairs) {
    EXPECT_GT(votes[static_cast<std::size_t>(m.p) * b.graph.size() + m.q], 0);
  }
}

TEST(RefineSiblings, VoteWeightKeepsAClearVoteWinner) {
  // Strong votes for the swapped answer outweigh the directions when vote_weight is large.
  const SwappedHead h(100);
  SiblingRefinementOptions options;
  options.enabled = true;
  options.vote_weight = 10.0;
  EXPECT_EQ(refine_siblings(h.a.graph, h.b.graph, h.pairs, h.votes, options).groups_changed, 0);
  options.vote_weight = 0.0;
  EXPECT_EQ(refine_siblings(h.a.graph, h.b.graph, h.pairs, h.votes, options).groups_changed, 1);
}

TEST(RefineSiblings, HandednessOverturnsVotesForALeftRightSwap) {
  // The votes strongly favour the hind feet swapped; only the handedness term (the sign of
  // det[spine, d_left, d_right] flips under the swap) is strong enough to undo it.
  const Named a = quadruped(), b = quadruped();
  std::vector<MatchedPair> pairs = identity(a, b);
  const int left = a.index("left_hind_foot"), right = a.index("right_hind_foot");
  swap_partners(pairs, left, right);
  std::vector<std::int64_t> votes = uniform_votes(a, b, 10);
  votes[static_cast<std::size_t>(left) * b.graph.size() + b.index("right_hind_foot")] = 100;
  votes[static_cast<std::size_t>(right) * b.graph.size() + b.index("left_hind_foot")] = 100;
  SiblingRefinementOptions options;
  options.enabled = true;
  options.handedness_weight = 0.0;
  options.leaving_weight = 0.0;  // the leaving directions would undo it too
  const SiblingRefinementResult votes_win = refine_siblings(a.graph, b.graph, pairs, votes, options);
  EXPECT_EQ(votes_win.groups_changed, 0);
  options.handedness_weight = 1000.0;
  const SiblingRefinementResult fixed = refine_siblings(a.graph, b.graph, pairs, votes, options);
  EXPECT_EQ(fixed.pairs_changed, 2);
  for (const MatchedPair& m : fixed.pairs) EXPECT_EQ(a.names[m.p], b.names[m.q]) << a.names[m.p];
  // A correct answer has nothing to fix, however large the weight.
  const SiblingRefinementResult kept =
      refine_siblings(a.graph, b.graph, identity(a, b), uniform_votes(a, b, 1), options);
  EXPECT_EQ(kept.groups_changed, 0);
}

TEST(RefineSiblings, LeavingDirectionsKeepCrossedLimbsApart) {
  // Copy b has its fore feet crossed: each tip lies where the other's is on a, so the tip
  // directions from the junction favour the swap, while each leg still leaves the shoulders to
  // its own side (FeatureGraph::leaving, from the skeleton near the junction).
  const Named a = quadruped();
  Named b = quadruped();
  const int left = b.index("left_fore_foot"), right = b.index("right_fore_foot");
  ASSERT_EQ(b.graph.leaving.cols(), b.graph.size());
  EXPECT_GT(b.graph.leaving.col(left).norm(), 0.99);
  const Eigen::Vector3d left_tip = b.graph.position.col(left);
  b.graph.position.col(left) = b.graph.position.col(right);
  b.graph.position.col(right) = left_tip;
  SiblingRefinementOptions options;
  options.enabled = true;
  options.vote_weight = options.length_weight = options.handedness_weight = 0.0;
  options.leaving_weight = 0.0;
  const std::vector<MatchedPair> correct = identity(a, b);
  const SiblingRefinementResult directions = refine_siblings(a.graph, b.graph, correct, uniform_votes(a, b, 1), options);
  EXPECT_EQ(directions.pairs_changed, 2);  // the tip directions alone swap them
  options.leaving_weight = 4.0;
  const SiblingRefinementResult kept = refine_siblings(a.graph, b.graph, correct, uniform_votes(a, b, 1), options);
  EXPECT_EQ(kept.groups_changed, 0);
  // And a swapped answer is undone by the leaving directions, against the tip directions.
  std::vector<MatchedPair> swapped = correct;
  swap_partners(swapped, a.index("left_fore_foot"), a.index("right_fore_foot"));
  const SiblingRefinementResult fixed = refine_siblings(a.graph, b.graph, swapped, uniform_votes(a, b, 1), options);
  EXPECT_EQ(fixed.pairs_changed, 2);
  for (const MatchedPair& m : fixed.pairs) EXPECT_EQ(a.names[m.p], b.names[m.q]) << a.names[m.p];
  options.leaving_weight = -1.0;
  EXPECT_THROW((void)refine_siblings(a.graph, b.graph, correct, uniform_votes(a, b, 1), options),
               std::invalid_argument);
}

TEST(RefineSiblings, RejectsAMisshapenVoteTableAndANegativeHandednessWeight) {
  const Named a = quadruped(), b = quadruped();
  SiblingRefinementOptions options;
  options.enabled = true;
  EXPECT_THROW((void)refine_siblings(a.graph, b.graph, identity(a, b), {1, 2, 3}, options),
               std::invalid_argument);
  options.handedness_weight = -1.0;  // would break the search's pruning
  EXPECT_THROW(
      (void)refine_siblings(a.graph, b.graph, identity(a, b), uniform_votes(a, b, 1), options),
      std::invalid_argument);
}

}  // namespace
}  // namespace evbatch
