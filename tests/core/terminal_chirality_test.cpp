#include "evbatch/core/terminal_chirality.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "synthetic_skeleton.h"

namespace evbatch {
namespace {

struct Chirality {
  std::vector<double> values;      // by feature index
  std::vector<std::string> names;  // by feature index
  double of(const std::string& name) const {
    for (std::size_t f = 0; f < names.size(); ++f) {
      if (names[f] == name) return values[f];
    }
    ADD_FAILURE() << "no feature " << name;
    return 0.0;
  }
};

Chirality chirality_of(const SkeletonGraph& skeleton, const std::vector<std::string>& node_names,
                       const TerminalChiralityOptions& options = {}) {
  const FeatureNodes features = find_feature_nodes(skeleton);
  Chirality out;
  out.values = terminal_chirality(skeleton, features, options);
  for (const int node : features.skeletal_index) out.names.push_back(node_names[node]);
  return out;
}

TEST(TerminalChirality, LeftAndRightFeetHaveOppositeClearSigns) {
  std::vector<std::string> names;
  const SkeletonGraph person = testing::make_person({}, &names);
  const Chirality c = chirality_of(person, names);
  EXPECT_GT(c.of("left_foot"), 0.3);
  EXPECT_LT(c.of("right_foot"), -0.3);
  EXPECT_NEAR(c.of("left_foot"), -c.of("right_foot"), 1e-12);  // the person is symmetric
  // Straight limbs carry no handedness: the hands hang straight, the head goes straight up.
  EXPECT_NEAR(c.of("left_hand"), 0.0, 1e-9);
  EXPECT_NEAR(c.of("head_top"), 0.0, 1e-9);
  EXPECT_EQ(c.of("pelvis_junction"), 0.0);
  EXPECT_EQ(c.of("neck_junction"), 0.0);
}

TEST(TerminalChirality, RigidMotionAndScaleKeepItAndAMirrorFlipsIt) {
  std::vector<std::string> names;
  const SkeletonGraph person = testing::make_person({}, &names);
  const Chirality c = chirality_of(person, names);
  const Eigen::Matrix3d rotation =
      Eigen::AngleAxisd(2.1, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
  const Chirality moved =
      chirality_of(testing::transformed(person, rotation, 3.7, Eigen::Vector3d(1, -2, 5)), names);
  const Chirality mirror = chirality_of(testing::mirrored(person), names);
  for (std::size_t f = 0; f < c.values.size(); ++f) {
    EXPECT_NEAR(moved.values[f], c.values[f], 1e-9) << c.names[f];
    EXPECT_NEAR(mirror.values[f], -c.values[f], 1e-9) << c.names[f];
  }
}

TEST(TerminalChirality, SignsSurviveASpreadStanceAndTurnedFeet) {
  std::vector<std::string> names;
  testing::PersonShape pose;
  pose.leg_spread = 0.3;
  pose.foot_turn = 0.5;
  const Chirality c = chirality_of(testing::make_person(pose, &names), names);
  EXPECT_GT(c.of("left_foot"), 0.2);
  EXPECT_LT(c.of("right_foot"), -0.2);
}

TEST(TerminalChirality, AChainWithoutJunctionHasNone) {
  SkeletonGraph chain;
  for (int i = 0; i < 5; ++i) chain.nodes.push_back({Eigen::Vector3d(i, i * i, 0.1 * i), 0.1});
  for (int i = 0; i + 1 < 5; ++i) chain.edges.emplace_back(i, i + 1);
  const FeatureNodes features = find_feature_nodes(chain);
  for (const double v : terminal_chirality(chain, features)) EXPECT_EQ(v, 0.0);
}

TEST(TerminalChirality, OptionsOutOfRangeThrow) {
  const SkeletonGraph person = testing::make_person({});
  const FeatureNodes features = find_feature_nodes(person);
  for (const double bad : {0.0, -0.1, 1.5}) {
    TerminalChiralityOptions tip;
    tip.tip_fraction = bad;
    EXPECT_THROW((void)terminal_chirality(person, features, tip), std::invalid_argument);
    TerminalChiralityOptions root;
    root.root_fraction = bad;
    EXPECT_THROW(root.validate(), std::invalid_argument);
  }
  FeatureNodes broken = features;
  broken.skeletal_index.back() = person.node_count();
  EXPECT_THROW((void)terminal_chirality(person, broken), std::invalid_argument);
}

}  // namespace
}  // namespace evbatch
