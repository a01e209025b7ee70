#include "evbatch/core/voting.h"

#include <gtest/gtest.h>

namespace evbatch {
namespace {

// Two junctions then two terminals per model; each terminal hangs off one junction.
FeatureGraph two_junction_graph() {
  FeatureGraph g;
  g.kind = {FeatureKind::kJunction, FeatureKind::kJunction, FeatureKind::kTerminal,
            FeatureKind::kTerminal};
  g.junction_count = 2;
  g.skeletal_index = {0, 1, 2, 3};
  g.centricity = {0.5, 0.5, 1.0, 1.0};
  g.path_length.resize(4, 4);
  // Terminal 2 is next to junction 0, terminal 3 next to junction 1.
  g.path_length << 0, 1, 0.2, 1.2, 1, 0, 1.2, 0.2, 0.2, 1.2, 0, 1.4, 1.2, 0.2, 1.4, 0;
  g.path_radius = Eigen::MatrixXd::Constant(4, 4, 0.5);
  g.radius.assign(4, 1.0);
  g.position = Eigen::Matrix3Xd::Zero(3, 4);
  g.embedded = g.position;
  return g;
}

std::vector<std::int64_t> table(std::initializer_list<std::int64_t> values) { return values; }

using Pairs = std::vector<std::pair<int, int>>;

// The (p, q) of the chosen pairs, in the order they were chosen.
Pairs chosen(const VotingResult& r) {
  Pairs out;
  for (const MatchedPair& m : r.pairs) out.emplace_back(m.p, m.q);
  return out;
}

TEST(Voting, GreedyByDescendingVotesWithOneToOne) {
  const FeatureGraph g = two_junction_graph();
  // Rows p, columns q.
  const auto votes = table({9, 1, 0, 0,  //
                            2, 8, 0, 0,  //
                            0, 0, 7, 5,  //
                            0, 0, 6, 4});
  const VotingResult r = select_by_votes(g, g, votes);
  // 3-2 (6 votes) breaks one-to-one (2-2 has q = 2), so 3-3 (4 votes).
  ASSERT_EQ(chosen(r), (Pairs{{0, 0}, {1, 1}, {2, 2}, {3, 3}}));
  EXPECT_EQ(r.pairs[0].votes, 9);
}

TEST(Voting, TopologyConditionBlocksACrossedTerminal) {
  const FeatureGraph g = two_junction_graph();
  // Terminal 2 prefers terminal 3 (8 votes), but 2's nearest chosen junction is 0 and 3's is 1,
  // which are not a chosen pair: rejected; 3-3 (3 votes) and then 2-2 (2 votes) are taken.
  const auto votes = table({9, 0, 0, 0,  //
                            0, 9, 0, 0,  //
                            0, 0, 2, 8,  //
                            0, 0, 1, 3});
  const VotingResult r = select_by_votes(g, g, votes);
  EXPECT_EQ(chosen(r), (Pairs{{0, 0}, {1, 1}, {3, 3}, {2, 2}}));
  EXPECT_GT(r.rejected_by_topology, 0);
  VotingOptions no_topology;
  no_topology.topology_check = false;
  const VotingResult loose = select_by_votes(g, g, votes, no_topology);
  EXPECT_EQ(loose.pairs[2].p, 2);
  EXPECT_EQ(loose.pairs[2].q, 3);
}

TEST(Voting, PairsWithoutVotesAreNeverReturnedAndTiesAreDeterministic) {
  const FeatureGraph g = two_junction_graph();
  const auto votes = table({5, 5, 0, 0,  //
                            5, 0, 0, 0,  //
                            0, 0, 0, 0,  //
                            0, 0, 0, 3});
  const VotingResult r = select_by_votes(g, g, votes);
  // Tie at 5: the lowest (p, q) wins, 0-0; then 0-1 and 1-0 break 1-1; 3-3 has votes; nothing
  // else has any, so two pairs although four features are free on each side.
  EXPECT_EQ(chosen(r), (Pairs{{0, 0}, {3, 3}}));
}

TEST(Voting, AssignmentSelectionMaximisesTotalVotes) {
  const FeatureGraph g = two_junction_graph();
  // Greedy takes 2-3 (6) first and must then pair 3-2 (1): 7 in total for the terminals.
  // The assignment rule takes 2-2 (5) and 3-3 (5): 10.
  const auto votes = table({9, 0, 0, 0,  //
                            0, 9, 0, 0,  //
                            0, 0, 5, 6,  //
                            0, 0, 1, 5});
  VotingOptions greedy, assignment;
  greedy.topology_check = assignment.topology_check = false;
  assignment.selection = SelectionRule::kAssignment;
  const VotingResult g1 = select_by_votes(g, g, votes, greedy);
  const VotingResult a1 = select_by_votes(g, g, votes, assignment);
  auto total = [](const VotingResult& r) {
    std::int64_t sum = 0;
    for (const MatchedPair& m : r.pairs) sum += m.votes;
    return sum;
  };
  EXPECT_EQ(total(g1), 9 + 9 + 6 + 1);
  EXPECT_EQ(total(a1), 9 + 9 + 5 + 5);
  ASSERT_EQ(a1.pairs.size(), 4u);
}

}  // namespace
}  // namespace evbatch
