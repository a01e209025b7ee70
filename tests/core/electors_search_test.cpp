#include "evbatch/core/electors_search.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <map>

#include "evbatch/core/match_feature_graphs.h"
#include "synthetic_skeleton.h"
#include "test_graphs.h"

namespace evbatch {
namespace {

struct NamedGraph {
  FeatureGraph graph;
  std::vector<std::string> feature_names;  // by feature index
};

// The options every test in this file builds feature graphs with (switched to the paper's
// embedding by one test below).
FeatureGraphOptions& feature_options() {
  static FeatureGraphOptions options;
  return options;
}

// The feature graph of testing::make_random_tree(junctions, seed, extra_degree4).
FeatureGraph random_tree_graph(int junctions, std::uint32_t seed, int extra_degree4 = 0) {
  return build_feature_graph(testing::make_random_tree(junctions, seed, extra_degree4)).graph;
}

NamedGraph build(const SkeletonGraph& skeleton, const std::vector<std::string>& node_names) {
  NamedGraph out;
  out.graph = build_feature_graph(skeleton, feature_options()).graph;
  for (int skeletal : out.graph.skeletal_index) out.feature_names.push_back(node_names[skeletal]);
  return out;
}

std::vector<std::uint8_t> name_mask(const NamedGraph& a, const NamedGraph& b) {
  std::vector<std::uint8_t> mask(a.graph.size() * b.graph.size(), 0);
  for (int p = 0; p < a.graph.size(); ++p)
    for (int q = 0; q < b.graph.size(); ++q)
      mask[p * b.graph.size() + q] =
          !a.feature_names[p].empty() && a.feature_names[p] == b.feature_names[q];
  return mask;
}

NamedGraph quadruped(const testing::QuadrupedShape& shape, const Eigen::Matrix3d& rotation,
                     double scale, bool mirror = false) {
  std::vector<std::string> names;
  SkeletonGraph s = testing::make_quadruped(shape, &names);
  if (mirror) s = testing::mirrored(s);
  return build(testing::transformed(s, rotation, scale, Eigen::Vector3d(3, -1, 2)), names);
}

testing::QuadrupedShape bent_shape() {
  testing::QuadrupedShape bent;
  bent.fore_leg_swing = 0.5;
  bent.hind_leg_swing = -0.6;
  bent.tail_lift = 0.8;
  bent.neck_lift = 0.9;
  return bent;
}

TEST(ElectorsSearch, RotatedScaledBentCopyMatchesIdentityWithoutLeftRightSwitch) {
  const NamedGraph a = quadruped({}, Eigen::Matrix3d::Identity(), 1.0);
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(1.1, Eigen::Vector3d(0.3, -0.5, 1).normalized()).toRotationMatrix();
  const NamedGraph b = quadruped(bent_shape(), R, 2.5);
  ASSERT_EQ(a.graph.size(), 11);
  ASSERT_EQ(b.graph.size(), 11);
  const MatchResult r = match_feature_graphs(a.graph, b.graph);
  EXPECT_GT(r.search.electors, 0);
  EXPECT_FALSE(r.search.truncated);
  ASSERT_EQ(r.electors_voting.pairs.size(), 11u);
  for (const MatchedPair& pair : r.electors_voting.pairs) {
    EXPECT_EQ(a.feature_names[pair.p], b.feature_names[pair.q])
        << a.feature_names[pair.p] << " matched to " << b.feature_names[pair.q];
  }
}

TEST(ElectorsSearch, PaperSettingsAlsoMatchTheBentCopyWithIdentity) {
  feature_options().embed_all_skeletal_nodes = true;
  feature_options().geodesic_weight = 1.0;
  const NamedGraph a = quadruped({}, Eigen::Matrix3d::Identity(), 1.0);
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(-0.7, Eigen::Vector3d(1, 0.2, 0.4).normalized()).toRotationMatrix();
  const NamedGraph b = quadruped(bent_shape(), R, 0.6);
  feature_options() = FeatureGraphOptions{};
  MatchingOptions paper;
  paper.search.t4_all_pairs = false;
  const MatchResult r = match_feature_graphs(a.graph, b.graph, paper);
  ASSERT_EQ(r.electors_voting.pairs.size(), 11u);
  for (const MatchedPair& pair : r.electors_voting.pairs) {
    EXPECT_EQ(a.feature_names[pair.p], b.feature_names[pair.q]);
  }
}

TEST(ElectorsSearch, MirroredCopyFlipsLeftAndRightBecauseT4RejectsReflections) {
  // In a mirrored copy, the node named left_ear sits on the right. A correspondence that keeps
  // names would be a reflection; T4 rejects those, so electors voting pairs each left part with
  // the mirror's right part (geometrically the same side).
  const NamedGraph a = quadruped({}, Eigen::Matrix3d::Identity(), 1.0);
  const NamedGraph m = quadruped({}, Eigen::Matrix3d::Identity(), 1.0, /*mirror=*/true);
  const MatchResult r = match_feature_graphs(a.graph, m.graph);
  std::map<std::string, std::string> matched;
  for (const MatchedPair& pair : r.electors_voting.pairs) {
    matched[a.feature_names[pair.p]] = m.feature_names[pair.q];
  }
  EXPECT_EQ(matched["left_fore_foot"], "right_fore_foot");
  EXPECT_EQ(matched["right_hind_foot"], "left_hind_foot");
  EXPECT_EQ(matched["nose"], "nose");
  // And a name-keeping set of 4 non-coplanar pairs with a fifth is rejected by T4 directly.
  std::vector<FeaturePair> same_names;
  std::vector<std::string> wanted = {"front_junction", "left_fore_foot", "tail_tip", "nose"};
  for (const std::string& name : wanted) {
    int p = -1, q = -1;
    for (int i = 0; i < a.graph.size(); ++i) if (a.feature_names[i] == name) p = i;
    for (int i = 0; i < m.graph.size(); ++i) if (m.feature_names[i] == name) q = i;
    same_names.push_back({p, q});
  }
  const FeaturePair last = same_names.back();
  same_names.pop_back();
  EXPECT_GT(rotation_distortion(a.graph, m.graph, same_names, last, 3), 1.0);
}

void expect_same_search(const ElectorsSearchResult& dfs, const ElectorsSearchResult& bfs) {
  EXPECT_EQ(dfs.votes, bfs.votes);
  EXPECT_EQ(dfs.electors, bfs.electors);
  EXPECT_EQ(dfs.mirror_electors, bfs.mirror_electors);
  EXPECT_EQ(dfs.tree_nodes, bfs.tree_nodes);
  ASSERT_EQ(dfs.levels.size(), bfs.levels.size());
  for (std::size_t k = 0; k < dfs.levels.size(); ++k) {
    SCOPED_TRACE("level " + std::to_string(k + 1));
    EXPECT_EQ(dfs.levels[k].tree_nodes, bfs.levels[k].tree_nodes);
    EXPECT_EQ(dfs.levels[k].candidates, bfs.levels[k].candidates);
    EXPECT_EQ(dfs.levels[k].rejected, bfs.levels[k].rejected);
    EXPECT_EQ(dfs.levels[k].t4_degenerate, bfs.levels[k].t4_degenerate);
    EXPECT_EQ(dfs.levels[k].pairs_in_sets, bfs.levels[k].pairs_in_sets);
    EXPECT_EQ(dfs.levels[k].correct_pairs, bfs.levels[k].correct_pairs);
    EXPECT_TRUE(dfs.levels[k] == bfs.levels[k]);  // and any count added later
  }
}

TEST(ElectorsSearch, DepthFirstEqualsBreadthFirstOnManyConfigurations) {
  const NamedGraph a = quadruped({}, Eigen::Matrix3d::Identity(), 1.0);
  const NamedGraph b = quadruped(bent_shape(), Eigen::Matrix3d::Identity(), 1.7);
  const std::vector<std::uint8_t> mask = name_mask(a, b);
  const FeatureGraph t1 = random_tree_graph(4, 11);
  const FeatureGraph t2 = random_tree_graph(5, 12, 1);
  std::vector<ElectorsSearchOptions> configurations(12);
  configurations[7].t4_all_pairs = true;
  configurations[11].t4_pair_count = 4;  // a longer T4 window (its first d - 1 pairs are shared)
  configurations[11].t4_from_level = 5;
  configurations[8].vote_level_power = 2;
  configurations[1].enable_t3 = false;
  configurations[2].enable_t4 = false;
  configurations[3].allow_mixed_pairs = true;
  configurations[4].epsilon_c = 0.9;
  configurations[4].epsilon_rd = 2.0;
  configurations[5].required_pairs = {{0, 0}, {3, 3}};
  // Two junction pairs required, the later one ranked higher or lower: the search restarts at
  // rank 0 after them, so T3 must hold for candidates ranked below the required pairs too.
  configurations[9].required_pairs = {{0, 0}, {2, 2}};
  configurations[10].required_pairs = {{2, 1}, {0, 0}};
  configurations[6].enable_t2 = false;
  configurations[6].max_level = 6;
  for (std::size_t c = 0; c < configurations.size(); ++c) {
    SCOPED_TRACE("configuration " + std::to_string(c));
    expect_same_search(search_electors(a.graph, b.graph, configurations[c], &mask),
                       search_electors_breadth_first(a.graph, b.graph, configurations[c], &mask));
    expect_same_search(search_electors(t1, t2, configurations[c]),
                       search_electors_breadth_first(t1, t2, configurations[c]));
  }
}

// A standing person against itself turned round: its feature nodes lie near a plane, so T4
// passes the mirror image (feet and hands swapped together) as well as the truth.
TEST(ElectorsSearch, MirrorVetoSilencesMirrorImageElectors) {
  std::vector<std::string> node_names;
  const SkeletonGraph person = testing::make_person({}, &node_names);
  const testing::NamedFeatureGraph named_a = testing::named_feature_graph(person, node_names);
  const testing::NamedFeatureGraph named_b = testing::named_feature_graph(
      testing::transformed(person, Eigen::AngleAxisd(2.5, Eigen::Vector3d::UnitZ()).toRotationMatrix(),
                           1.2, Eigen::Vector3d(0, 1, 0)),
      node_names);
  const FeatureGraph& a = named_a.graph;
  const FeatureGraph& b = named_b.graph;
  ASSERT_LT(named_a.index("left_foot"), a.size());
  ASSERT_LT(named_b.index("right_foot"), b.size());
  ASSERT_LT(named_b.index("left_foot"), b.size());
  const std::size_t mirrored_feet =
      static_cast<std::size_t>(named_a.index("left_foot")) * b.size() + named_b.index("right_foot");
  const std::size_t true_feet =
      static_cast<std::size_t>(named_a.index("left_foot")) * b.size() + named_b.index("left_foot");
  ElectorsSearchOptions off;
  off.mirror_veto = -1.0;
  const ElectorsSearchResult unvetoed = search_electors(a, b, off);
  EXPECT_EQ(unvetoed.mirror_electors, 0);
  EXPECT_GT(unvetoed.votes[mirrored_feet], 0);  // the mirror votes without the veto
  const ElectorsSearchResult vetoed = search_electors(a, b);
  EXPECT_GT(vetoed.mirror_electors, 0);
  EXPECT_EQ(vetoed.votes[mirrored_feet], 0);
  EXPECT_GT(vetoed.votes[true_feet], 0);
  EXPECT_EQ(vetoed.electors + vetoed.mirror_electors, unvetoed.electors);
  for (const double bound : {0.0, 0.2, 1.0}) {
    ElectorsSearchOptions options;
    options.mirror_veto = bound;
    SCOPED_TRACE("mirror_veto " + std::to_string(bound));
    expect_same_search(search_electors(a, b, options), search_electors_breadth_first(a, b, options));
  }
  ElectorsSearchOptions bad;
  bad.mirror_veto = std::numeric_limits<double>::infinity();
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

TEST(ElectorsSearch, DepthFirstEqualsBreadthFirstWithRequiredJunctionPairs) {
  // After the required pairs the search starts again at rank 0, so candidates ranked below the
  // last required junction pair must still meet T3 against every required junction.
  int t3_rejections = 0;
  for (std::uint32_t seed = 1; seed <= 12; ++seed) {
    const FeatureGraph t1 = random_tree_graph(5, seed);
    const FeatureGraph t2 = random_tree_graph(5, seed + 100);
    ElectorsSearchOptions options;
    options.epsilon_c = 0.9;  // let more candidates reach T3
    options.required_pairs = {{0, 1}, {t1.junction_count - 1, t2.junction_count - 1}};
    SCOPED_TRACE("seed " + std::to_string(seed));
    const ElectorsSearchResult dfs = search_electors(t1, t2, options);
    expect_same_search(dfs, search_electors_breadth_first(t1, t2, options));
    for (const LevelStatistics& level : dfs.levels)
      t3_rejections += static_cast<int>(level.rejected_by(PruningTest::kT3));
  }
  EXPECT_GT(t3_rejections, 0);  // the cases exercise T3
}

TEST(ElectorsSearch, EveryT4VectorWidthGivesTheSameSearch) {
  // t4_lanes picks how many candidates T4 tests per vector (8, 4, 2 or 1; 0 = the default for
  // this CPU): votes, electors and every per-level count must not depend on it. Trees with many
  // candidates per node fill the wide kernels, the quadruped pair mostly the pair/single path.
  const NamedGraph a = quadruped({}, Eigen::Matrix3d::Identity(), 1.0);
  const NamedGraph b = quadruped(bent_shape(), Eigen::Matrix3d::Identity(), 1.7);
  const FeatureGraph t1 = random_tree_graph(6, 21);
  const FeatureGraph t2 = random_tree_graph(6, 22, 1);
  for (const bool all_pairs : {true, false}) {
    ElectorsSearchOptions reference_options;
    reference_options.t4_all_pairs = all_pairs;
    reference_options.epsilon_c = 0.8;
    reference_options.t4_lanes = 1;
    const ElectorsSearchResult quadruped_reference =
        search_electors(a.graph, b.graph, reference_options);
    const ElectorsSearchResult tree_reference = search_electors(t1, t2, reference_options);
    std::int64_t t4_tests = 0;
    for (const LevelStatistics& level : tree_reference.levels) {
      t4_tests += level.candidates - level.rejected_by(PruningTest::kT1) -
                  level.rejected_by(PruningTest::kT2) - level.rejected_by(PruningTest::kT3);
    }
    EXPECT_GT(t4_tests, 1000);
    EXPECT_GT(tree_reference.electors, 100);
    for (const int lanes : {0, 2, 4, 8}) {
      SCOPED_TRACE("lanes " + std::to_string(lanes) + (all_pairs ? " all pairs" : " last d"));
      ElectorsSearchOptions options = reference_options;
      options.t4_lanes = lanes;
      expect_same_search(search_electors(a.graph, b.graph, options), quadruped_reference);
      expect_same_search(search_electors(t1, t2, options), tree_reference);
    }
  }
  ElectorsSearchOptions bad;
  bad.t4_lanes = 3;
  EXPECT_THROW((void)search_electors(t1, t2, bad), std::invalid_argument);
}

TEST(ElectorsSearch, CorrectShareGrowsWithLevelOnTheBentCopy) {
  const NamedGraph a = quadruped({}, Eigen::Matrix3d::Identity(), 1.0);
  const NamedGraph b = quadruped(bent_shape(), Eigen::Matrix3d::Identity(), 1.3);
  const std::vector<std::uint8_t> mask = name_mask(a, b);
  const ElectorsSearchResult r = search_electors(a.graph, b.graph, {}, &mask);
  // Table 2's observation: deeper sets hold a larger share of correct pairs.
  const auto share = [&](int level) {
    const LevelStatistics& s = r.levels[level - 1];
    return static_cast<double>(s.correct_pairs) / static_cast<double>(s.pairs_in_sets);
  };
  ASSERT_GT(r.levels[5].tree_nodes, 0);
  EXPECT_GT(share(6), share(2));
}

TEST(ElectorsSearch, SymmetricMatchingAddsTheReverseSearchVotesTransposed) {
  const FeatureGraph t1 = random_tree_graph(4, 21);
  const FeatureGraph t2 = random_tree_graph(5, 22);
  MatchingOptions options;
  options.symmetric = true;
  const MatchResult both = match_feature_graphs(t1, t2, options);
  const ElectorsSearchResult forward = search_electors(t1, t2);
  const ElectorsSearchResult reverse = search_electors(t2, t1);
  EXPECT_EQ(both.search.electors, forward.electors + reverse.electors);
  for (int p = 0; p < t1.size(); ++p)
    for (int q = 0; q < t2.size(); ++q)
      EXPECT_EQ(both.search.votes[p * t2.size() + q],
                forward.votes[p * t2.size() + q] + reverse.votes[q * t1.size() + p]);
}

TEST(ElectorsSearch, LevelWeightedVotesCountEachElectorLevelTimes) {
  const FeatureGraph t1 = random_tree_graph(4, 21);
  const FeatureGraph t2 = random_tree_graph(5, 22);
  ElectorsSearchOptions weighted;
  weighted.vote_level_power = 1;
  const ElectorsSearchResult plain = search_electors(t1, t2);
  const ElectorsSearchResult r = search_electors(t1, t2, weighted);
  // Sum of votes: plain = sum over electors of L; weighted = sum of L^2. Both from the levels.
  std::int64_t plain_sum = 0, weighted_sum = 0, expected_plain = 0, expected_weighted = 0;
  for (std::int64_t v : plain.votes) plain_sum += v;
  for (std::int64_t v : r.votes) weighted_sum += v;
  for (const LevelStatistics& s : plain.levels) {
    if (s.level < 4) continue;
    expected_plain += s.tree_nodes * s.level;
    expected_weighted += s.tree_nodes * s.level * s.level;
  }
  EXPECT_EQ(plain_sum, expected_plain);
  EXPECT_EQ(weighted_sum, expected_weighted);
}

TEST(ElectorsSearch, RepeatedRunsAreIdentical) {
  const FeatureGraph t1 = random_tree_graph(6, 3);
  const FeatureGraph t2 = random_tree_graph(6, 4);
  ElectorsSearchOptions options;
  options.find_best_elector = true;
  const ElectorsSearchResult first = search_electors(t1, t2, options);
  const ElectorsSearchResult second = search_electors(t1, t2, options);
  EXPECT_EQ(first.votes, second.votes);
  EXPECT_EQ(first.best_elector, second.best_elector);
  EXPECT_EQ(first.best_elector_score, second.best_elector_score);
}

TEST(ElectorsSearch, CapsAreReportedNeverSilent) {
  const FeatureGraph t1 = random_tree_graph(6, 3);
  const FeatureGraph t2 = random_tree_graph(6, 4);
  const ElectorsSearchResult full = search_electors(t1, t2);
  ASSERT_GT(full.electors, 10);
  EXPECT_FALSE(full.truncated);
  ElectorsSearchOptions capped;
  capped.max_electors = 10;
  const ElectorsSearchResult r = search_electors(t1, t2, capped);
  EXPECT_TRUE(r.truncated);
  EXPECT_EQ(r.electors, 10);
  EXPECT_NE(r.truncation_reason.find("max_electors"), std::string::npos);
}

TEST(ElectorsSearch, RequiredPairsAppearInEveryElector) {
  const NamedGraph a = quadruped({}, Eigen::Matrix3d::Identity(), 1.0);
  const NamedGraph b = quadruped(bent_shape(), Eigen::Matrix3d::Identity(), 1.0);
  ElectorsSearchOptions options;
  options.required_pairs = {{1, 1}, {5, 5}};
  const ElectorsSearchResult r = search_electors(a.graph, b.graph, options);
  ASSERT_GT(r.electors, 0);
  EXPECT_EQ(r.votes[1 * b.graph.size() + 1], r.electors);
  EXPECT_EQ(r.votes[5 * b.graph.size() + 5], r.electors);
  options.required_pairs = {{1, 1}, {1, 2}};
  EXPECT_THROW((void)search_electors(a.graph, b.graph, options), std::invalid_argument);
}

TEST(ElectorsSearch, BestElectorHasTheLargestSummedScore) {
  const NamedGraph a = quadruped({}, Eigen::Matrix3d::Identity(), 1.0);
  const NamedGraph b = quadruped(bent_shape(), Eigen::Matrix3d::Identity(), 1.0);
  ElectorsSearchOptions options;
  options.find_best_elector = true;
  const ElectorsSearchResult r = search_electors(a.graph, b.graph, options);
  ASSERT_GE(r.best_elector.size(), 4u);
  std::int64_t sum = 0;
  for (const FeaturePair& pair : r.best_elector) sum += r.votes[pair.p * b.graph.size() + pair.q];
  EXPECT_EQ(sum, r.best_elector_score);
}

TEST(ElectorsSearch, LevelOneHoldsOnlyJunctionPairs) {
  const NamedGraph a = quadruped({}, Eigen::Matrix3d::Identity(), 1.0);
  ElectorsSearchOptions options;
  options.max_level = 1;
  options.elector_min_level = 1;
  const ElectorsSearchResult r = search_electors(a.graph, a.graph, options);
  std::int64_t votes_on_terminals = 0;
  for (int p = a.graph.junction_count; p < a.graph.size(); ++p)
    for (int q = 0; q < a.graph.size(); ++q) votes_on_terminals += r.votes[p * a.graph.size() + q];
  EXPECT_EQ(votes_on_terminals, 0);
  EXPECT_EQ(r.levels[0].candidates, 9);  // 3 x 3 junction pairs
}

}  // namespace
}  // namespace evbatch

namespace evbatch {
namespace {

// The adaptive search: when the paper's bounds find too few electors, the relaxed steps answer,
// and the result says which step did.
TEST(AdaptiveSearch, RelaxedStepAnswersWhenThePapersBoundsFindNoElector) {
  const NamedGraph a = quadruped({}, Eigen::Matrix3d::Identity(), 1.0);
  const NamedGraph b = quadruped(bent_shape(), Eigen::Matrix3d::Identity(), 1.0);
  MatchingOptions options;
  options.search.epsilon_rd = 1e-3;  // no bent copy is this rigid: T4 kills level 4
  options.adaptive.enabled = false;
  const MatchResult paper = match_feature_graphs(a.graph, b.graph, options);
  ASSERT_EQ(paper.search.electors, 0);
  EXPECT_EQ(paper.search_step, 0);
  EXPECT_TRUE(paper.electors_voting.pairs.empty());

  options.adaptive.enabled = true;
  options.adaptive.relax_factors = {10.0, 1000.0, 5000.0};
  const MatchResult adaptive = match_feature_graphs(a.graph, b.graph, options);
  EXPECT_GT(adaptive.search.electors, 0);
  ASSERT_GE(adaptive.search_step, 1);
  ASSERT_LE(adaptive.search_step, 3);
  const double factor = options.adaptive.relax_factors[adaptive.search_step - 1];
  EXPECT_DOUBLE_EQ(adaptive.epsilon_rd_used, 1e-3 * factor);
  EXPECT_DOUBLE_EQ(adaptive.epsilon_c_used, options.search.epsilon_c * factor);
  EXPECT_EQ(adaptive.elector_min_level_used, 4);
  EXPECT_FALSE(adaptive.electors_voting.pairs.empty());
}

TEST(AdaptiveSearch, PairsWithElectorsKeepThePapersAnswer) {
  const NamedGraph a = quadruped({}, Eigen::Matrix3d::Identity(), 1.0);
  const NamedGraph b = quadruped(bent_shape(), Eigen::Matrix3d::Identity(), 1.3);
  MatchingOptions off;
  off.adaptive.enabled = false;
  const MatchResult paper = match_feature_graphs(a.graph, b.graph, off);
  const MatchResult adaptive = match_feature_graphs(a.graph, b.graph, MatchingOptions{});
  ASSERT_GT(paper.search.electors, 0);
  EXPECT_EQ(adaptive.search_step, 0);
  EXPECT_EQ(adaptive.search.votes, paper.search.votes);
  EXPECT_EQ(adaptive.electors_voting.pairs.size(), paper.electors_voting.pairs.size());
}

TEST(AdaptiveSearch, LevelThreeFallbackIsTheLastStep) {
  const NamedGraph a = quadruped({}, Eigen::Matrix3d::Identity(), 1.0);
  const NamedGraph b = quadruped(bent_shape(), Eigen::Matrix3d::Identity(), 1.0);
  MatchingOptions options;
  options.search.epsilon_rd = 1e-9;
  options.adaptive.relax_factors = {1.5};  // still far too rigid for level 4
  options.adaptive.min_electors = 1;
  const MatchResult r = match_feature_graphs(a.graph, b.graph, options);
  EXPECT_EQ(r.search_step, 2);  // relax_factors.size() + 1
  EXPECT_EQ(r.elector_min_level_used, 3);
  EXPECT_GT(r.search.electors, 0);  // level-3 sets: T1-T3 only
}

TEST(AdaptiveSearch, OptionsValidateThemselves) {
  AdaptiveSearchOptions options;
  EXPECT_NO_THROW(options.validate());
  options.relax_factors = {2.0, 1.5};
  EXPECT_THROW(options.validate(), std::invalid_argument);
  options.relax_factors = {0.5};
  EXPECT_THROW(options.validate(), std::invalid_argument);
  options = {};
  options.min_electors = 0;
  EXPECT_THROW(options.validate(), std::invalid_argument);
}

TEST(LevelStatistics, PlusEqualsAddsEveryCountAndKeepsTheLevel) {
  LevelStatistics a;
  a.level = 5;
  a.candidates = 10;
  a.rejected = {1, 2, 3, 4};
  a.t4_degenerate = 1;
  a.tree_nodes = 6;
  a.pairs_in_sets = 30;
  a.correct_pairs = 20;
  LevelStatistics b = a;
  b.level = 7;
  b.rejected_by(PruningTest::kT2) = 9;
  a += b;
  EXPECT_EQ(a.level, 5);
  EXPECT_EQ(a.candidates, 20);
  EXPECT_EQ(a.rejected, (std::array<std::int64_t, kPruningTestCount>{2, 11, 6, 8}));
  EXPECT_EQ(a.t4_degenerate, 2);
  EXPECT_EQ(a.tree_nodes, 12);
  EXPECT_EQ(a.pairs_in_sets, 60);
  EXPECT_EQ(a.correct_pairs, 40);
  EXPECT_STREQ(pruning_test_name(PruningTest::kT4), "t4");
}

}  // namespace
}  // namespace evbatch
