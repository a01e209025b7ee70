#include "evbatch/eval/label_feature_nodes.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>

namespace evbatch::eval {
namespace {

constexpr FeatureKind kT = FeatureKind::kTerminal;
constexpr FeatureKind kJ = FeatureKind::kJunction;

LandmarkSet make_landmarks(const std::vector<std::pair<std::string, FeatureKind>>& entries) {
  LandmarkSet set;
  set.model = "toy";
  for (const auto& [name, kind] : entries) {
    Landmark landmark;
    landmark.name = name;
    landmark.kind = kind;
    landmark.point = Eigen::Vector3d::Zero();  // positions come from the points argument
    set.landmarks.push_back(landmark);
  }
  return set;
}

Eigen::Vector3d x(double value) { return {value, 0.0, 0.0}; }

TEST(LabelFeatureNodesTest, GreedyResolvesConflictByGlobalDistanceOrder) {
  // "a" at 0 and "b" at 1. Node 0 at 0.7 is nearest to both, but the pair (b, node 0) at 0.3 comes
  // first, so "a" falls back to node 1 at distance 2.0 (within 0.1 x 25 = 2.5).
  const LandmarkSet landmarks = make_landmarks({{"a", kT}, {"b", kT}});
  const LabellingResult result = label_feature_nodes_with_diagnostics(
      {x(0.7), x(2.0)}, {kT, kT}, landmarks, {x(0.0), x(1.0)}, 25.0, {});
  EXPECT_EQ(result.labels, (std::vector<std::string>{"b", "a"}));
  EXPECT_EQ(result.feature_of_landmark, (std::vector<int>{1, 0}));
  EXPECT_EQ(result.landmark_of_feature, (std::vector<int>{1, 0}));
  EXPECT_DOUBLE_EQ(result.distance[0], 0.3);
  EXPECT_DOUBLE_EQ(result.distance[1], 2.0);
  EXPECT_DOUBLE_EQ(result.max_distance, 2.5);
  EXPECT_EQ(result.candidate_pairs, 4);
  EXPECT_EQ(result.labelled_count, 2);
}

TEST(LabelFeatureNodesTest, EachLandmarkLabelsAtMostOneNode) {
  const LandmarkSet landmarks = make_landmarks({{"a", kT}});
  const std::vector<std::string> labels =
      label_feature_nodes({x(0.2), x(0.1), x(0.3)}, {kT, kT, kT}, landmarks, {x(0.0)}, 10.0, {});
  EXPECT_EQ(labels, (std::vector<std::string>{"", "a", ""}));
}

TEST(LabelFeatureNodesTest, TauCutOffIsInclusive) {
  const LandmarkSet landmarks = make_landmarks({{"a", kT}, {"b", kT}});
  LabellingOptions options;
  options.tau = 0.25;  // x 10 = 2.5, exactly representable
  const std::vector<std::string> labels = label_feature_nodes(
      {x(2.5), x(10.0 + 2.5000001)}, {kT, kT}, landmarks, {x(0.0), x(10.0)}, 10.0, options);
  EXPECT_EQ(labels, (std::vector<std::string>{"a", ""}));

  options.tau = 0.1;  // max 1.0: node 0 at 2.5 is now too far
  EXPECT_EQ(
      label_feature_nodes({x(2.5)}, {kT}, make_landmarks({{"a", kT}}), {x(0.0)}, 10.0, options),
      (std::vector<std::string>{""}));
}

TEST(LabelFeatureNodesTest, DefaultTauIsTenthOfDiagonal) {
  const LandmarkSet landmarks = make_landmarks({{"a", kT}, {"b", kT}});
  const std::vector<std::string> labels =
      label_feature_nodes({x(0.9), x(11.1)}, {kT, kT}, landmarks, {x(0.0), x(10.0)}, 10.0);
  EXPECT_EQ(labels, (std::vector<std::string>{"a", ""}));  // 0.9 <= 1.0 < 1.1
}

TEST(LabelFeatureNodesTest, KindMismatchIsNeverLabelled) {
  // Each landmark sits exactly on a node of the other kind (distance 0), yet labels the nearest
  // node of its own kind: "hip" the junction node 1 at 0.5, "paw" the terminal node 0 at 5.
  const LandmarkSet landmarks = make_landmarks({{"hip", kJ}, {"paw", kT}});
  const std::vector<std::string> labels = label_feature_nodes(
      {x(0.0), x(0.5), x(5.0)}, {kT, kJ, kJ}, landmarks, {x(0.0), x(5.0)}, 100.0, {});
  EXPECT_EQ(labels, (std::vector<std::string>{"paw", "hip", ""}));
  // With only nodes of the other kind, nothing is labelled however close.
  EXPECT_EQ(label_feature_nodes({x(0.0)}, {kJ}, make_landmarks({{"paw", kT}}), {x(0.0)}, 100.0, {}),
            (std::vector<std::string>{""}));
}

TEST(LabelFeatureNodesTest, TiesGoToLowerLandmarkThenLowerFeatureIndex) {
  // Two landmarks at the same distance from one node: the first landmark wins.
  const LandmarkSet two = make_landmarks({{"a", kT}, {"b", kT}});
  EXPECT_EQ(label_feature_nodes({x(0.0)}, {kT}, two, {x(-1.0), x(1.0)}, 10.0, {}),
            (std::vector<std::string>{"a"}));
  // Two nodes at the same distance from one landmark: the first node wins.
  const LandmarkSet one = make_landmarks({{"a", kT}});
  EXPECT_EQ(label_feature_nodes({x(1.0), x(-1.0)}, {kT, kT}, one, {x(0.0)}, 10.0, {}),
            (std::vector<std::string>{"a", ""}));
}

TEST(LabelFeatureNodesTest, NoFeaturesOrNoLandmarks) {
  EXPECT_TRUE(label_feature_nodes({}, {}, make_landmarks({{"a", kT}}), {x(0)}, 1.0, {}).empty());
  EXPECT_EQ(label_feature_nodes({x(0)}, {kT}, make_landmarks({}), {}, 1.0, {}),
            (std::vector<std::string>{""}));
}

TEST(LabelFeatureNodesTest, RejectsBadPreconditions) {
  const LandmarkSet landmarks = make_landmarks({{"a", kT}});
  EXPECT_THROW((void)label_feature_nodes({x(0)}, {}, landmarks, {x(0)}, 1.0, {}),
               std::invalid_argument);
  EXPECT_THROW((void)label_feature_nodes({x(0)}, {kT}, landmarks, {}, 1.0, {}),
               std::invalid_argument);
  EXPECT_THROW((void)label_feature_nodes({x(0)}, {kT}, landmarks, {x(0)}, 0.0, {}),
               std::invalid_argument);
  LabellingOptions negative;
  negative.tau = -0.1;
  EXPECT_THROW((void)label_feature_nodes({x(0)}, {kT}, landmarks, {x(0)}, 1.0, negative),
               std::invalid_argument);
  EXPECT_THROW((void)label_feature_nodes({x(std::nan(""))}, {kT}, landmarks, {x(0)}, 1.0, {}),
               std::invalid_argument);
}

// Real landmarks: same-kind landmarks are often closer than tau x diagonal (the ears are 0.05-0.1
// diagonals apart), so nodes placed exactly at the landmarks, listed in reverse, must still get
// their own names (distance 0 beats every cross pair).
TEST(LabelFeatureNodesTest, SmalLandmarksLabelNodesPlacedOnThem) {
  const std::filesystem::path file = std::filesystem::path(EVBATCH_SHARED_DIR) / "datasets" /
                                     "smal_r" / "landmarks" / "dog2.landmarks.json";
  if (!std::filesystem::exists(file)) GTEST_SKIP() << "SMAL_r landmarks not found: " << file;
  const LandmarkSet landmarks = read_landmarks_file(file.string());
  const std::vector<Eigen::Vector3d> points = resolve_landmark_points(landmarks, {}, file.string());
  std::vector<Eigen::Vector3d> positions(points.rbegin(), points.rend());
  std::vector<FeatureKind> kinds;
  for (auto it = landmarks.landmarks.rbegin(); it != landmarks.landmarks.rend(); ++it) {
    kinds.push_back(it->kind);
  }
  const double diagonal = 1.218;  // dog2.off's bounding-box diagonal
  const std::vector<std::string> labels =
      label_feature_nodes(positions, kinds, landmarks, points, diagonal, {});
  ASSERT_EQ(labels.size(), landmarks.landmarks.size());
  for (std::size_t f = 0; f < labels.size(); ++f) {
    EXPECT_EQ(labels[f], landmarks.landmarks[labels.size() - 1 - f].name);
  }
}

}  // namespace
}  // namespace evbatch::eval
