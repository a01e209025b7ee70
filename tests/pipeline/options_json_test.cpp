// The options JSON binding: what options_to_json writes, read_options reads back unchanged, and
// the written JSON shows every default (it is the run record and part of the cache keys).

#include "evbatch/pipeline/options_json.h"

#include <gtest/gtest.h>

#include <string>

namespace evbatch::pipeline {
namespace {

using nlohmann::json;

// Every leaf changed to a different valid value of the same type: numbers grow, booleans flip.
// Reading this back proves each written field is also read (into a field that writes it again).
json perturbed(const json& j) {
  if (j.is_object()) {
    json out = json::object();
    for (const auto& [key, value] : j.items()) out[key] = perturbed(value);
    return out;
  }
  if (j.is_boolean()) return !j.get<bool>();
  if (j.is_number_integer()) return j.get<std::int64_t>() + 3;
  if (j.is_number_float()) return j.get<double>() * 2.0 + 0.25;
  return j;
}

int leaf_count(const json& j) {
  if (!j.is_object()) return 1;
  int n = 0;
  for (const auto& [key, value] : j.items()) n += leaf_count(value);
  return n;
}

template <class Options>
void expect_round_trip(const std::string& name) {
  SCOPED_TRACE(name);
  const json defaults = options_to_json(Options{});
  ASSERT_TRUE(defaults.is_object());
  ASSERT_GT(leaf_count(defaults), 0);

  // Defaults: reading the written JSON into a default struct changes nothing.
  Options from_defaults;
  read_options(defaults, "test", "/" + name, from_defaults);
  EXPECT_EQ(options_to_json(from_defaults), defaults);

  // Non-defaults: all fields at once.
  const json changed = perturbed(defaults);
  ASSERT_NE(changed, defaults);
  Options options;
  read_options(changed, "test", "/" + name, options);
  EXPECT_EQ(options_to_json(options), changed);

  // Reading starts from the struct's current values: an empty object keeps them all.
  read_options(json::object(), "test", "/" + name, options);
  EXPECT_EQ(options_to_json(options), changed);
}

TEST(OptionsJson, SkeletonStageRoundTrip) { expect_round_trip<SkeletonStageOptions>("skeleton"); }
TEST(OptionsJson, MatchingRoundTrip) { expect_round_trip<MatchingOptions>("matching"); }
TEST(OptionsJson, EvalRoundTrip) { expect_round_trip<eval::LabellingOptions>("eval"); }

// perturbed() leaves strings alone: every name of each option enum, read and written back.
TEST(OptionsJson, EveryEnumNameRoundTrips) {
  for (const char* name : {"max", "median", "rank"}) {
    SkeletonStageOptions options;
    const json in = {{"features", {{"descriptors", {{"path_radius_scale", name}}}}}};
    read_options(in, "test", "/skeleton", options);
    EXPECT_EQ(options_to_json(options).at("features").at("descriptors").at("path_radius_scale"),
              name);
  }
  for (const char* name : {"greedy", "assignment"}) {
    MatchingOptions options;
    read_options(json{{"voting", {{"selection", name}}}}, "test", "/matching", options);
    EXPECT_EQ(options_to_json(options).at("voting").at("selection"), name);
  }
}

TEST(OptionsJson, ExtractionOptionsMatchTheStageOptionsSubset) {
  SkeletonStageOptions stage;
  stage.extraction.mcf.max_iterations = 77;
  stage.extraction.repair.always_wrap = !stage.extraction.repair.always_wrap;
  stage.extraction.listing = 3;
  const json extraction = options_to_json(stage.extraction);
  const json whole = options_to_json(stage);
  EXPECT_EQ(extraction.at("mcf"), whole.at("mcf"));
  EXPECT_EQ(extraction.at("repair"), whole.at("repair"));
  EXPECT_EQ(extraction.at("remesh"), whole.at("remesh"));
  EXPECT_EQ(extraction.at("display"), whole.at("display"));
  EXPECT_EQ(extraction.at("listing"), whole.at("listing"));
  EXPECT_EQ(extraction.at("listing"), 3);
  EXPECT_EQ(extraction.size(), 5u);  // only what the cached extraction depends on
}

TEST(OptionsJson, DefaultsAppearInTheJson) {
  const SkeletonStageOptions skeleton;
  const json s = options_to_json(skeleton);
  EXPECT_EQ(s.at("mcf").at("max_iterations").get<int>(), skeleton.extraction.mcf.max_iterations);
  EXPECT_EQ(s.at("mcf").at("max_triangle_angle_degrees").get<double>(),
            skeleton.extraction.mcf.max_triangle_angle_degrees);
  EXPECT_EQ(s.at("mcf").at("is_medially_centered").get<bool>(),
            skeleton.extraction.mcf.is_medially_centered);
  EXPECT_EQ(s.at("repair").at("alpha_relative").get<double>(),
            skeleton.extraction.repair.alpha_relative);
  EXPECT_EQ(s.at("simplify").at("prune_ratio").get<double>(), skeleton.simplify.prune_ratio);
  EXPECT_EQ(s.at("features").at("mds").at("max_iterations").get<int>(),
            skeleton.features.mds.max_iterations);
  EXPECT_EQ(s.at("extraction_timeout_seconds").get<double>(), skeleton.extraction_timeout_seconds);

  const MatchingOptions matching;
  const json m = options_to_json(matching);
  EXPECT_EQ(m.at("search").at("epsilon_c").get<double>(), matching.search.epsilon_c);
  EXPECT_EQ(m.at("search").at("epsilon_rd").get<double>(), matching.search.epsilon_rd);
  EXPECT_EQ(m.at("search").at("t4_pair_count").get<int>(), matching.search.t4_pair_count);
  EXPECT_EQ(m.at("search").at("enable_t4").get<bool>(), matching.search.enable_t4);
  EXPECT_EQ(m.at("search").at("max_electors").get<std::int64_t>(), matching.search.max_electors);
  EXPECT_EQ(m.at("voting").at("topology_check").get<bool>(), matching.voting.topology_check);
  EXPECT_EQ(m.at("voting").at("min_votes").get<std::int64_t>(), matching.voting.min_votes);
  EXPECT_EQ(m.at("assignment").at("radius_weight").get<double>(),
            matching.assignment.radius_weight);
  EXPECT_EQ(m.at("run_best_elector").get<bool>(), matching.run_best_elector);
  EXPECT_EQ(m.at("run_assignment").get<bool>(), matching.run_assignment);

  const eval::LabellingOptions eval;
  EXPECT_EQ(options_to_json(eval).at("tau").get<double>(), eval.tau);
}

TEST(OptionsJson, NamesMapToTheirFields) {
  MatchingOptions matching;
  read_options(json::parse(R"({"search": {"epsilon_c": 0.125, "t4_pair_count": 5},
                               "voting": {"topology_check": false},
                               "assignment": {"profile_weight": 3.5},
                               "run_assignment": false})"),
               "test", "/matching", matching);
  EXPECT_EQ(matching.search.epsilon_c, 0.125);
  EXPECT_EQ(matching.search.t4_pair_count, 5);
  EXPECT_FALSE(matching.voting.topology_check);
  EXPECT_EQ(matching.assignment.profile_weight, 3.5);
  EXPECT_FALSE(matching.run_assignment);
  EXPECT_EQ(matching.search.epsilon_rd, MatchingOptions{}.search.epsilon_rd);  // untouched

  SkeletonStageOptions skeleton;
  read_options(json::parse(R"({"mcf": {"max_iterations": 12}, "repair": {"always_wrap": true},
                               "extraction_timeout_seconds": 30})"),
               "test", "/skeleton", skeleton);
  EXPECT_EQ(skeleton.extraction.mcf.max_iterations, 12);
  EXPECT_TRUE(skeleton.extraction.repair.always_wrap);
  EXPECT_EQ(skeleton.extraction_timeout_seconds, 30.0);  // an integer is a valid number
}

void expect_error(const json& j, const std::string& expected_path, const std::string& problem) {
  SCOPED_TRACE(j.dump());
  MatchingOptions matching;
  try {
    read_options(j, "cfg.json", "/matching", matching);
    FAIL() << "no error for " << j.dump();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.json_path(), expected_path);
    const std::string what = e.what();
    EXPECT_NE(what.find("cfg.json"), std::string::npos) << what;
    EXPECT_NE(what.find(expected_path), std::string::npos) << what;
    EXPECT_NE(what.find(problem), std::string::npos) << what;
  }
}

TEST(OptionsJson, ErrorsNameTheJsonPath) {
  expect_error(json::parse(R"({"search": {"epsilon_cc": 1}})"), "/matching/search/epsilon_cc",
               "unknown key");
  expect_error(json::parse(R"({"serch": {}})"), "/matching/serch", "unknown key");
  expect_error(json::parse(R"({"search": {"epsilon_c": "x"}})"), "/matching/search/epsilon_c",
               "number");
  expect_error(json::parse(R"({"search": {"t4_pair_count": 2.5}})"),
               "/matching/search/t4_pair_count", "integer");
  expect_error(json::parse(R"({"run_assignment": 1})"), "/matching/run_assignment",
               "true or false");
  expect_error(json::parse(R"({"search": 3})"), "/matching/search", "object");
  expect_error(json::parse(R"([])"), "/matching", "object");

  // The binding checks types; ranges are the struct's validate() (the config calls it).
  eval::LabellingOptions eval;
  read_options(json::parse(R"({"tau": 0})"), "cfg.json", "/eval", eval);
  EXPECT_THROW(eval.validate(), std::invalid_argument);
  EXPECT_THROW(read_options(json::parse(R"({"tau": "x"})"), "cfg.json", "/eval", eval), ConfigError);
}

}  // namespace
}  // namespace evbatch::pipeline
