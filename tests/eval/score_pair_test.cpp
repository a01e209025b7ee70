#include "evbatch/eval/score_pair.h"

#include <gtest/gtest.h>

#include <stdexcept>

#include "evbatch/eval/label_feature_nodes.h"

namespace evbatch::eval {
namespace {

const std::vector<std::string> kLabelsA = {"nose", "", "tail", "ear", ""};
const std::vector<std::string> kLabelsB = {"", "tail", "nose", "paw"};

TEST(ScorePairTest, JudgesEachReturnedPair) {
  const PairScore score = score_pair(kLabelsA, kLabelsB,
                                     {{0, 2},    // nose-nose: correct
                                      {2, 1},    // tail-tail: correct
                                      {3, 3},    // ear-paw: wrong
                                      {1, 0},    // unlabelled-unlabelled: not judged
                                      {4, 1},    // unlabelled-tail: wrong (one side named)
                                      {0, 0}});  // nose-unlabelled: wrong
  EXPECT_EQ(score.verdicts,
            (std::vector<Verdict>{Verdict::kCorrect, Verdict::kCorrect, Verdict::kWrong,
                                  Verdict::kNotJudged, Verdict::kWrong, Verdict::kWrong}));
  EXPECT_EQ(score.counts.correct, 2);
  EXPECT_EQ(score.counts.judged, 5);
  EXPECT_EQ(score.counts.returned, 6);
  EXPECT_EQ(score.counts.ground_truth, 2);  // nose and tail; ear and paw are in one model only
  EXPECT_DOUBLE_EQ(*score.counts.precision(), 2.0 / 5.0);
  EXPECT_DOUBLE_EQ(*score.counts.recall(), 1.0);
  EXPECT_DOUBLE_EQ(*score.counts.strict_precision(), 2.0 / 6.0);
}

TEST(ScorePairTest, NothingReturned) {
  const PairScore score = score_pair(kLabelsA, kLabelsB, {});
  EXPECT_TRUE(score.verdicts.empty());
  EXPECT_EQ(score.counts.ground_truth, 2);
  EXPECT_FALSE(score.counts.precision().has_value());
  EXPECT_FALSE(score.counts.strict_precision().has_value());
  EXPECT_DOUBLE_EQ(*score.counts.recall(), 0.0);
}

TEST(ScorePairTest, OnlyUnjudgedPairsLeavePrecisionUndefined) {
  const PairScore score = score_pair({"", "a"}, {"", "b"}, {{0, 0}});
  EXPECT_EQ(score.counts.returned, 1);
  EXPECT_EQ(score.counts.judged, 0);
  EXPECT_EQ(score.counts.ground_truth, 0);
  EXPECT_FALSE(score.counts.precision().has_value());
  EXPECT_FALSE(score.counts.recall().has_value());
  EXPECT_DOUBLE_EQ(*score.counts.strict_precision(), 0.0);
}

TEST(ScorePairTest, RejectsBadInput) {
  EXPECT_THROW((void)score_pair(kLabelsA, kLabelsB, {{5, 0}}), std::invalid_argument);
  EXPECT_THROW((void)score_pair(kLabelsA, kLabelsB, {{0, -1}}), std::invalid_argument);
  EXPECT_THROW((void)score_pair(kLabelsA, kLabelsB, {{0, 2}, {0, 2}}), std::invalid_argument);
  EXPECT_THROW((void)score_pair({"a", "a"}, kLabelsB, {}), std::invalid_argument);
}

TEST(MatchCountsTest, AdditionPoolsCounts) {
  MatchCounts total;
  total += MatchCounts{2, 5, 6, 2};
  total += MatchCounts{1, 1, 3, 4};
  EXPECT_EQ(total, (MatchCounts{3, 6, 9, 6}));
  EXPECT_DOUBLE_EQ(*total.precision(), 0.5);
  EXPECT_DOUBLE_EQ(*total.recall(), 0.5);
  EXPECT_DOUBLE_EQ(*total.strict_precision(), 3.0 / 9.0);
  EXPECT_FALSE(MatchCounts{}.precision().has_value());
}

// The worked example of docs/ground_truth.md, end to end.
TEST(ScorePairTest, WorkedExampleFromDocs) {
  LandmarkSet landmarks;
  landmarks.model = "A";
  for (const auto& [name, kind] :
       std::vector<std::pair<std::string, FeatureKind>>{{"nose", FeatureKind::kTerminal},
                                                        {"ear", FeatureKind::kTerminal},
                                                        {"hip", FeatureKind::kJunction},
                                                        {"tail", FeatureKind::kTerminal}}) {
    landmarks.landmarks.push_back({name, kind, Eigen::Vector3d::Zero(), std::nullopt});
  }
  const std::vector<Eigen::Vector3d> landmark_points = {
      {0, 0, 0}, {0.8, 0, 0}, {5.5, 0, 0}, {9.5, 0, 0}};
  const std::vector<Eigen::Vector3d> features = {{5, 0, 0}, {0.3, 0, 0}, {0.9, 0, 0}, {8, 0, 0}};
  const std::vector<FeatureKind> kinds = {FeatureKind::kJunction, FeatureKind::kTerminal,
                                          FeatureKind::kTerminal, FeatureKind::kTerminal};
  const std::vector<std::string> labels_a =
      label_feature_nodes(features, kinds, landmarks, landmark_points, 10.0, {});
  EXPECT_EQ(labels_a, (std::vector<std::string>{"hip", "nose", "ear", ""}));

  const PairScore score =
      score_pair(labels_a, {"hip", "", "nose", "tail", "ear"}, {{0, 0}, {1, 2}, {2, 3}, {3, 1}});
  EXPECT_EQ(score.verdicts, (std::vector<Verdict>{Verdict::kCorrect, Verdict::kCorrect,
                                                  Verdict::kWrong, Verdict::kNotJudged}));
  EXPECT_EQ(score.counts, (MatchCounts{2, 3, 4, 3}));
}

}  // namespace
}  // namespace evbatch::eval
