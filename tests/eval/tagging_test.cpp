#include "evbatch/eval/tagging.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "evbatch/core/feature_graph.h"
#include "evbatch/core/match_feature_graphs.h"
#include "synthetic_skeleton.h"

namespace evbatch::eval {
namespace {

using Rows = std::vector<std::vector<std::string>>;

TEST(Tagging, MajorityOfAtLeastHalfTheTrainingSetTags) {
  // Four training answers for five features.
  const Rows answers = {{"a", "a", "a", "", "c"},
                        {"a", "b", "a", "", "c"},
                        {"b", "", "b", "", "c"},
                        {"", "", "b", "", "c"}};
  const TaggingResult r = tag_features(5, answers);
  ASSERT_EQ(r.features.size(), 5u);
  EXPECT_EQ(r.training_size, 4);
  // f0: a 2, b 1 -> 2 >= 4/2: tagged a (unmatched answers count in the size, not as votes).
  EXPECT_FALSE(r.features[0].uncertain);
  EXPECT_EQ(r.features[0].tag, "a");
  EXPECT_EQ(r.features[0].majority_votes, 2);
  EXPECT_EQ(r.features[0].tagged_votes, 3);
  ASSERT_EQ(r.features[0].votes.size(), 2u);
  EXPECT_EQ(r.features[0].votes[1], (std::pair<std::string, int>{"b", 1}));
  // f1: a 1, b 1 -> 1 < 2: uncertain.
  EXPECT_TRUE(r.features[1].uncertain);
  EXPECT_EQ(r.features[1].tag, "");
  // f2: a 2, b 2 -> strong enough but tied: uncertain, counted as a tie.
  EXPECT_TRUE(r.features[2].uncertain);
  EXPECT_EQ(r.ties, 1);
  // f3: never tagged.
  EXPECT_TRUE(r.features[3].uncertain);
  EXPECT_EQ(r.features[3].majority_votes, 0);
  // f4: unanimous.
  EXPECT_EQ(r.features[4].tag, "c");
  EXPECT_EQ(r.tagged, 2);
  EXPECT_EQ(r.uncertain, 3);
}

TEST(Tagging, OddTrainingSetNeedsMoreThanHalfRoundedDown) {
  // 5 answers: 2 votes < 2.5 -> uncertain; 3 votes -> tagged.
  const Rows answers = {{"a", "b"}, {"a", "b"}, {"", "b"}, {"", ""}, {"", ""}};
  const TaggingResult r = tag_features(2, answers);
  EXPECT_TRUE(r.features[0].uncertain);
  EXPECT_EQ(r.features[1].tag, "b");
  // A lower threshold tags the first too.
  TaggingOptions lenient;
  lenient.min_majority_fraction = 0.4;
  EXPECT_EQ(tag_features(2, answers, lenient).features[0].tag, "a");
}

TEST(Tagging, EmptyTrainingSetLeavesEverythingUncertain) {
  const TaggingResult r = tag_features(3, {});
  EXPECT_EQ(r.uncertain, 3);
  EXPECT_EQ(r.tagged, 0);
}

TEST(Tagging, RejectsRowsOfTheWrongSize) {
  EXPECT_THROW((void)tag_features(3, {{"a", "b"}}), std::invalid_argument);
}

TEST(Tagging, ScoresAgainstOwnLabels) {
  const Rows answers = {{"a", "b", "x", "a", ""}, {"a", "b", "y", "a", ""}};
  const TaggingResult r = tag_features(5, answers);
  // Own labels: f0 a (correct), f1 c (wrong: tagged b), f2 d (uncertain: x/y tie),
  // f3 unlabelled but tagged, f4 unlabelled and uncertain.
  const TaggingScore s = score_tagging(r, {"a", "c", "d", "", ""});
  EXPECT_EQ(s.labelled.correct, 1);
  EXPECT_EQ(s.labelled.wrong, 1);
  EXPECT_EQ(s.labelled.uncertain, 1);
  EXPECT_EQ(s.unlabelled_tagged, 1);
  EXPECT_EQ(s.unlabelled_uncertain, 1);
  EXPECT_EQ(s.by_label.at("a").correct, 1);
  EXPECT_EQ(s.by_label.at("c").wrong, 1);
  EXPECT_EQ(s.by_label.at("d").uncertain, 1);
  EXPECT_DOUBLE_EQ(s.accuracy(), 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.precision(), 0.5);
  TaggingScore sum = s;
  sum += s;
  EXPECT_EQ(sum.labelled.total(), 6);
  EXPECT_EQ(sum.by_label.at("a").correct, 2);
  const std::string table = tagging_table_markdown(s);
  EXPECT_NE(table.find("| a | 1 | 0 | 0 | 1.000 | 1.000 |"), std::string::npos) << table;
  EXPECT_THROW((void)score_tagging(r, {"a"}), std::invalid_argument);
}

// §7 end to end on synthetic data: a training set of rigidly moved (rotated, scaled, shifted)
// copies of a quadruped tags every feature node of the quadruped with its own name.
TEST(Tagging, RigidCopiesAsTrainingSetTagEveryNodeCorrectly) {
  std::vector<std::string> names;  // per skeletal node
  const SkeletonGraph model = testing::make_quadruped({}, &names);
  const FeatureGraph query = build_feature_graph(model).graph;
  std::vector<std::string> own;
  for (const int node : query.skeletal_index) own.push_back(names[node]);

  Rows answers;
  const double angles[] = {0.3, 1.2, 2.5, -0.8};
  for (int t = 0; t < 4; ++t) {
    const Eigen::Matrix3d rotation =
        Eigen::AngleAxisd(angles[t], Eigen::Vector3d(1, 2 - t, 0.5 * t).normalized())
            .toRotationMatrix();
    const SkeletonGraph copy =
        testing::transformed(model, rotation, 0.5 + 0.4 * t, Eigen::Vector3d(t, -2.0 * t, 1.0));
    const FeatureGraph training = build_feature_graph(copy).graph;
    const MatchResult match = match_feature_graphs(query, training);
    std::vector<std::string> row(query.size());
    for (const MatchedPair& m : match.electors_voting.pairs) {
      row[m.p] = names[training.skeletal_index[m.q]];  // the copy keeps node order and names
    }
    answers.push_back(row);
  }
  const TaggingResult tags = tag_features(query.size(), answers);
  const TaggingScore score = score_tagging(tags, own);
  EXPECT_EQ(score.labelled.total(), 11);
  EXPECT_EQ(score.labelled.correct, 11) << tagging_table_markdown(score);
  EXPECT_EQ(tags.uncertain, 0);
}

}  // namespace
}  // namespace evbatch::eval
