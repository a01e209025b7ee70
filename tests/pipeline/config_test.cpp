// The run configuration: what a good config turns into, and that every problem is an error
// naming the config file and the JSON path of the offending value.

#include "evbatch/pipeline/config.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "test_dir.h"

namespace evbatch::pipeline {
namespace {

namespace fs = std::filesystem;

class ConfigTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::fresh_test_dir("evbatch-config-test");
    fs::create_directories(dir_ / "cfg");
    fs::create_directories(dir_ / "meshes");
    fs::create_directories(dir_ / "lm");
    for (const char* name : {"cow.off", "ant.off", "bee.off", "notes.txt"})
      touch(dir_ / "meshes" / name);
  }
  void TearDown() override {
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
  }

  static void touch(const fs::path& path) { std::ofstream(path) << "placeholder\n"; }

  // Writes cfg/run.json and returns its path.
  std::string write_config(const std::string& text) const {
    const fs::path path = dir_ / "cfg" / "run.json";
    std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
    return path.string();
  }

  std::string abs(const std::string& relative) const {
    return (dir_ / relative).lexically_normal().string();
  }

  // Loads the file at `path` and expects a ConfigError naming it and containing `problem`.
  static void expect_error_at_file(const std::string& path, const std::string& problem) {
    try {
      (void)load_config(path);
      FAIL() << "no ConfigError for " << path;
    } catch (const ConfigError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind(path + ": ", 0), 0u) << what;
      EXPECT_NE(what.find(problem), std::string::npos) << what;
    }
  }

  // Loads `text` and expects a ConfigError at `json_path` whose message names the file, the
  // path and contains `problem`.
  void expect_error(const std::string& text, const std::string& json_path,
                    const std::string& problem) {
    SCOPED_TRACE(text);
    const std::string path = write_config(text);
    try {
      (void)load_config(path);
      FAIL() << "no ConfigError; expected one at " << json_path;
    } catch (const ConfigError& e) {
      const std::string what = e.what();
      EXPECT_EQ(e.json_path(), json_path) << what;
      EXPECT_EQ(what.rfind(path + ": ", 0), 0u) << "does not start with the file: " << what;
      if (!json_path.empty())
        EXPECT_NE(what.find(": " + json_path + ": "), std::string::npos) << what;
      EXPECT_NE(what.find(problem), std::string::npos) << what;
    }
  }

  fs::path dir_;
};

// A minimal valid config with `models` and extra top-level members spliced in.
std::string config_with(const std::string& models, const std::string& extra = "") {
  return R"({"name": "t", "output_dir": "../out", "models": )" + models + extra + "}";
}

const std::string kTwoModels =
    R"([{"id": "cow", "mesh": "../meshes/cow.off"}, {"id": "ant", "mesh": "../meshes/ant.off"}])";

TEST_F(ConfigTest, GoodConfigParses) {
  const std::string path = write_config(R"({
    "name": "good",
    "models": [
      {"id": "cow", "mesh": "../meshes/cow.off", "landmarks": "../lm/cow.json", "class": "quad"},
      {"id": "ant", "mesh": "../meshes/ant.off", "class": "insect"},
      {"id": "bee", "mesh": ")" + abs("meshes/bee.off") +
                                        R"(", "class": "insect"}
    ],
    "pairs": "all",
    "output_dir": "../out/good",
    "skeleton": {"mcf": {"max_iterations": 7}, "simplify": {"prune_ratio": 0.25}},
    "matching": {"search": {"epsilon_c": 0.3}, "run_assignment": false},
    "eval": {"tau": 0.05}
  })");
  const RunConfig config = load_config(path);
  EXPECT_EQ(config.source, path);
  EXPECT_EQ(config.name, "good");
  ASSERT_EQ(config.models.size(), 3u);
  // Sorted by id, whatever the file's order.
  EXPECT_EQ(config.models[0].id, "ant");
  EXPECT_EQ(config.models[1].id, "bee");
  EXPECT_EQ(config.models[2].id, "cow");
  // Relative paths resolve against the config's folder; absolute ones stay.
  EXPECT_EQ(config.models[0].mesh, abs("meshes/ant.off"));
  EXPECT_EQ(config.models[1].mesh, abs("meshes/bee.off"));
  EXPECT_EQ(config.models[2].mesh, abs("meshes/cow.off"));
  EXPECT_EQ(config.models[2].landmarks, abs("lm/cow.json"));
  EXPECT_EQ(config.models[0].landmarks, "");
  EXPECT_EQ(config.models[0].model_class, "insect");
  EXPECT_EQ(config.models[2].model_class, "quad");
  EXPECT_EQ(config.output_dir, abs("out/good"));
  EXPECT_EQ(config.cache_dir, abs("out/cache"));  // default: beside the output folder
  // Options: the given values, defaults elsewhere.
  EXPECT_EQ(config.skeleton.extraction.mcf.max_iterations, 7);
  EXPECT_EQ(config.skeleton.simplify.prune_ratio, 0.25);
  EXPECT_EQ(config.skeleton.simplify.merge_ratio, SimplifySkeletonOptions{}.merge_ratio);
  EXPECT_EQ(config.matching.search.epsilon_c, 0.3);
  EXPECT_FALSE(config.matching.run_assignment);
  EXPECT_EQ(config.matching.search.epsilon_rd, ElectorsSearchOptions{}.epsilon_rd);
  EXPECT_EQ(config.eval.tau, 0.05);
}

TEST_F(ConfigTest, DefaultsWhenOptionalMembersAreAbsent) {
  const RunConfig config =
      load_config(write_config(config_with(kTwoModels, R"(, "cache_dir": "c")")));
  EXPECT_EQ(config.pair_selection, PairSelection::kAll);
  EXPECT_EQ(config.cache_dir, abs("cfg/c"));
  EXPECT_EQ(config.models[0].model_class, "default");
  EXPECT_EQ(options_to_json(config.skeleton), options_to_json(SkeletonStageOptions{}));
  EXPECT_EQ(options_to_json(config.matching), options_to_json(MatchingOptions{}));
  EXPECT_EQ(options_to_json(config.eval), options_to_json(eval::LabellingOptions{}));
}

TEST_F(ConfigTest, GlobFormWithStemLandmarks) {
  const RunConfig config = load_config(write_config(config_with(
      R"([{"glob": "../meshes/*.off", "landmarks": "../lm/{stem}.landmarks.json", "class": "c"},
          {"id": "zebra", "mesh": "../meshes/cow.off"}])")));
  ASSERT_EQ(config.models.size(), 4u);  // notes.txt does not match *.off
  const std::vector<std::string> ids = {config.models[0].id, config.models[1].id,
                                        config.models[2].id, config.models[3].id};
  EXPECT_EQ(ids, (std::vector<std::string>{"ant", "bee", "cow", "zebra"}));
  for (int i = 0; i < 3; ++i) {
    const ModelSpec& m = config.models[i];
    EXPECT_EQ(m.mesh, abs("meshes/" + m.id + ".off"));
    EXPECT_EQ(m.landmarks, abs("lm/" + m.id + ".landmarks.json"));
    EXPECT_EQ(m.model_class, "c");
  }
  EXPECT_EQ(config.models[3].landmarks, "");
  EXPECT_EQ(config.models[3].model_class, "default");

  // '?' matches one character; without "landmarks" the models have none.
  const RunConfig one =
      load_config(write_config(config_with(R"([{"glob": "../meshes/?ow.off"}])")));
  ASSERT_EQ(one.models.size(), 1u);
  EXPECT_EQ(one.models[0].id, "cow");
  EXPECT_EQ(one.models[0].landmarks, "");
}

TEST_F(ConfigTest, PairSelections) {
  const std::string models = R"([
    {"id": "d", "mesh": "../meshes/cow.off", "class": "x"},
    {"id": "a", "mesh": "../meshes/cow.off", "class": "x"},
    {"id": "c", "mesh": "../meshes/cow.off", "class": "y"},
    {"id": "b", "mesh": "../meshes/cow.off", "class": "y"}])";
  // Models sorted: a(x) b(y) c(y) d(x).
  const RunConfig all = load_config(write_config(config_with(models, R"(, "pairs": "all")")));
  EXPECT_EQ(all.pair_selection, PairSelection::kAll);
  EXPECT_EQ(select_pairs(all),
            (std::vector<std::pair<int, int>>{{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}}));

  const RunConfig within =
      load_config(write_config(config_with(models, R"(, "pairs": "within_class")")));
  EXPECT_EQ(within.pair_selection, PairSelection::kWithinClass);
  EXPECT_EQ(select_pairs(within), (std::vector<std::pair<int, int>>{{0, 3}, {1, 2}}));

  // Listed pairs: either order, duplicates dropped, sorted.
  const RunConfig list = load_config(
      write_config(config_with(models, R"(, "pairs": [["d", "b"], ["a", "c"], ["b", "d"]])")));
  EXPECT_EQ(list.pair_selection, PairSelection::kList);
  EXPECT_EQ(list.pair_list,
            (std::vector<std::pair<std::string, std::string>>{{"a", "c"}, {"b", "d"}}));
  EXPECT_EQ(select_pairs(list), (std::vector<std::pair<int, int>>{{0, 2}, {1, 3}}));
}

TEST_F(ConfigTest, ReportSection) {
  const RunConfig defaults = load_config(write_config(config_with(kTwoModels, "")));
  EXPECT_TRUE(defaults.report.enabled);
  EXPECT_TRUE(defaults.report.pair_pages);
  const RunConfig config = load_config(
      write_config(config_with(kTwoModels, R"(, "report": {"pair_pages": false})")));
  EXPECT_TRUE(config.report.enabled);
  EXPECT_FALSE(config.report.pair_pages);
  expect_error(config_with(kTwoModels, R"(, "report": {"pages": false})"), "/report/pages",
               "unknown key");
  expect_error(config_with(kTwoModels, R"(, "report": {"enabled": 1})"), "/report/enabled",
               "expected true or false");
}

TEST_F(ConfigTest, UnknownTopLevelKey) {
  expect_error(config_with(kTwoModels, R"(, "modles": [])"), "/modles", "unknown key");
}

TEST_F(ConfigTest, UnknownNestedOptionKey) {
  expect_error(config_with(kTwoModels, R"(, "matching": {"search": {"epsilon_cc": 0.5}})"),
               "/matching/search/epsilon_cc", "unknown key");
  expect_error(config_with(kTwoModels, R"(, "skeleton": {"mcf": {"iterations": 5}})"),
               "/skeleton/mcf/iterations", "unknown key");
  expect_error(config_with(R"([{"id": "a", "mesh": "../meshes/cow.off", "colour": "red"}])"),
               "/models/0/colour", "unknown key");
  expect_error(config_with(kTwoModels, R"(, "collection": {"weight": 1})"), "/collection/weight",
               "unknown key");
}

TEST_F(ConfigTest, OutOfRangeSearchOptionsAreConfigErrors) {
  // Caught at load time, not as one failure per pair.
  expect_error(config_with(kTwoModels, R"(, "matching": {"search": {"t4_lanes": 3}})"),
               "/matching/search", "t4_lanes must be 0, 1, 2, 4 or 8");
  expect_error(config_with(kTwoModels, R"(, "matching": {"search": {"t4_pair_count": 2}})"),
               "/matching/search", "t4_pair_count (d) must be >= 3");
  expect_error(config_with(kTwoModels, R"(, "matching": {"search": {"epsilon_rd": -1}})"),
               "/matching/search", "non-negative");
  expect_error(
      config_with(kTwoModels, R"(, "matching": {"refine_siblings": {"max_group_size": 0}})"),
      "/matching/refine_siblings/max_group_size", "must be >= 1");
  expect_error(
      config_with(kTwoModels, R"(, "matching": {"refine_siblings": {"handedness_weight": -1}})"),
      "/matching/refine_siblings/handedness_weight", "must be >= 0");
  expect_error(config_with(kTwoModels, R"(, "collection": {"direct_weight": -1})"),
               "/collection/direct_weight", "must be >= 0");
  expect_error(config_with(kTwoModels, R"(, "collection": {"min_support": 0})"),
               "/collection/min_support", "must be >= 1");
  // In range: loads.
  (void)load_config(
      write_config(config_with(kTwoModels, R"(, "matching": {"search": {"t4_lanes": 8}})")));
}

// Every options struct's validate() runs at load, its error at the field's JSON path.
TEST_F(ConfigTest, EveryStagesOptionsAreValidatedAtLoad) {
  struct Case {
    const char* options;  // spliced into the config
    const char* json_path;
    const char* problem;
  };
  for (const Case& c : {
           Case{R"("matching": {"voting": {"min_votes": -1}})", "/matching/voting/min_votes", "must be >= 0"},
           Case{R"("matching": {"assignment": {"radius_weight": -2}})",
                "/matching/assignment/radius_weight", "finite and >= 0"},
           Case{R"("skeleton": {"features": {"geodesic_weight": 2}})",
                "/skeleton/features/geodesic_weight", "in [0, 1]"},
           Case{R"("skeleton": {"features": {"mds": {"max_iterations": -1}}})",
                "/skeleton/features/mds/max_iterations", "must be >= 0"},
           Case{R"("eval": {"tau": -0.5})", "/eval/tau", "finite and > 0"},
           Case{R"("skeleton": {"consensus_runs": 0})", "/skeleton/consensus_runs", "consensus_runs must be 1..9"},
           Case{R"("skeleton": {"listing": -1})", "/skeleton/listing", "listing must be 0..1000000"},
           Case{R"("skeleton": {"consensus_radius": 0})", "/skeleton/consensus_radius",
                "consensus_radius must be a positive number"},
           Case{R"("skeleton": {"remesh": {"thickness_range": 0.5}})", "/skeleton/remesh",
                "thickness_range must be 0 (off) or a finite number >= 1"},
       }) {
    expect_error(config_with(kTwoModels, std::string(", ") + c.options), c.json_path, c.problem);
  }
}

// The assignment baseline keeps the search's eps_C unless the config gives it its own.
TEST_F(ConfigTest, AssignmentFollowsTheSearchsEpsilonC) {
  const RunConfig follows = load_config(
      write_config(config_with(kTwoModels, R"(, "matching": {"search": {"epsilon_c": 0.3}})")));
  EXPECT_DOUBLE_EQ(follows.matching.assignment.epsilon_c, 0.3);
  const RunConfig own = load_config(write_config(config_with(
      kTwoModels, R"(, "matching": {"search": {"epsilon_c": 0.3}, "assignment": {"epsilon_c": 0.7}})")));
  EXPECT_DOUBLE_EQ(own.matching.assignment.epsilon_c, 0.7);
  const RunConfig defaults = load_config(write_config(config_with(kTwoModels)));
  EXPECT_DOUBLE_EQ(defaults.matching.assignment.epsilon_c, defaults.matching.search.epsilon_c);
}

TEST_F(ConfigTest, WrongType) {
  expect_error(config_with(kTwoModels, R"(, "skeleton": {"mcf": {"max_iterations": "x"}})"),
               "/skeleton/mcf/max_iterations", "expected an integer");
  expect_error(config_with(kTwoModels, R"(, "eval": {"tau": true})"), "/eval/tau",
               "expected a number");
  expect_error(config_with(kTwoModels, R"(, "matching": {"voting": {"topology_check": 1}})"),
               "/matching/voting/topology_check", "expected true or false");
  expect_error(config_with(kTwoModels, R"(, "matching": {"voting": {"selection": "best"}})"),
               "/matching/voting/selection", R"(expected "greedy" or "assignment")");
  expect_error(
      config_with(kTwoModels,
                  R"(, "skeleton": {"features": {"descriptors": {"path_radius_scale": 1}}})"),
      "/skeleton/features/descriptors/path_radius_scale",
      R"(expected "max", "median" or "rank")");
  expect_error(config_with(R"([{"id": 5, "mesh": "../meshes/cow.off"}])"), "/models/0/id",
               "non-empty string");
  expect_error(config_with(kTwoModels, R"(, "pairs": "some")"), "/pairs", "expected");
  expect_error(config_with(kTwoModels, R"(, "pairs": [["ant"]])"), "/pairs/0", "pair of model ids");
}

TEST_F(ConfigTest, MissingModels) {
  expect_error(R"({"name": "t", "output_dir": "o"})", "/models", "missing");
  expect_error(config_with("[]"), "/models", "non-empty array");
  expect_error(config_with(R"([{"id": "a"}])"), "/models/0/mesh", "missing");
}

TEST_F(ConfigTest, DuplicateIds) {
  expect_error(config_with(R"([{"id": "a", "mesh": "../meshes/cow.off"},
                               {"id": "b", "mesh": "../meshes/ant.off"},
                               {"id": "a", "mesh": "../meshes/bee.off"}])"),
               "/models", "duplicate model id 'a'");
  // A glob's stems collide with listed ids too.
  expect_error(
      config_with(R"([{"glob": "../meshes/*.off"}, {"id": "cow", "mesh": "../meshes/cow.off"}])"),
      "/models", "duplicate model id 'cow'");
}

TEST_F(ConfigTest, BadIdCharacters) {
  for (const char* id : {"a b", "../up", "x/y", "..", "caf\\u00e9"}) {
    expect_error(
        config_with(std::string(R"([{"id": ")") + id + R"(", "mesh": "../meshes/cow.off"}])"),
        "/models/0/id", "may use only");
  }
}

TEST_F(ConfigTest, IdsLongerThanAFileNameAllowsAreRejected) {
  // Two ids name a pair's files ("<a>__<b>.json.tmp.<pid>.<n>"): an id over the limit would fail
  // after all the work, so it is refused at load.
  const std::string longest(kMaxModelIdLength, 'a');
  EXPECT_NO_THROW((void)load_config(write_config(config_with(
      R"([{"id": ")" + longest + R"(", "mesh": "../meshes/cow.off"}])"))));
  expect_error(config_with(R"([{"id": ")" + longest + R"(a", "mesh": "../meshes/cow.off"}])"),
               "/models/0/id", "at most 100 characters");
}

TEST_F(ConfigTest, DuplicateKeysAreRejectedNamingTheKey) {
  expect_error(R"({"name": "t", "name": "u", "output_dir": "o", "models": [{"id": "cow", "mesh": "../meshes/cow.off"}]})",
               "/name", "duplicate key \"name\"");
  expect_error(config_with(R"([{"id": "cow", "mesh": "../meshes/cow.off", "id": "ant"}])"),
               "/models/0/id", "duplicate key");
  expect_error(config_with(kTwoModels, R"(, "matching": {"search": {"epsilon_c": 0.5, "epsilon_c": 0.7}})"),
               "/matching/search/epsilon_c", "duplicate key");
}

TEST_F(ConfigTest, IntegersOutsideTheFieldsRangeAreErrorsNotWrapped) {
  expect_error(config_with(kTwoModels, R"(, "matching": {"search": {"t4_pair_count": 4294967299}})"),
               "/matching/search/t4_pair_count", "expected an integer from");
  expect_error(config_with(kTwoModels, R"(, "matching": {"search": {"t4_pair_count": -9223372036854775808}})"),
               "/matching/search/t4_pair_count", "expected an integer from");
}

TEST_F(ConfigTest, ExtractionLimitsMustBePositive) {
  for (const char* value : {"0", "-5"}) {
    expect_error(config_with(kTwoModels, std::string(R"(, "skeleton": {"extraction_timeout_seconds": )") + value + "}"),
                 "/skeleton/extraction_timeout_seconds", "must be a positive number");
    expect_error(config_with(kTwoModels, std::string(R"(, "skeleton": {"max_mesh_megabytes": )") + value + "}"),
                 "/skeleton/max_mesh_megabytes", "must be a positive number");
  }
  expect_error(config_with(kTwoModels, R"(, "skeleton": {"extraction_memory_megabytes": -1})"),
               "/skeleton/extraction_memory_megabytes", "must be >= 0");
  const RunConfig config = load_config(write_config(config_with(kTwoModels, "")));
  // The automatic memory limit grows with the mesh and stops at the cap.
  EXPECT_EQ(config.skeleton.extraction_memory_bytes(0), 2048ull << 20);
  EXPECT_EQ(config.skeleton.extraction_memory_bytes(1ull << 20), (2048ull + 256) << 20);
  EXPECT_EQ(config.skeleton.extraction_memory_bytes(1ull << 40), 16384ull << 20);
}

TEST_F(ConfigTest, AConfigThatIsNotARegularFileIsRefusedWithoutBlocking) {
  const fs::path fifo = dir_ / "cfg" / "fifo.json";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  expect_error_at_file(fifo.string(), "not a regular file");
}

TEST_F(ConfigTest, GlobStemsMustBeValidIds) {
  // Ids name output files: a stem from a glob obeys the same rule as a listed id.
  touch(dir_ / "meshes" / "my cow.off");
  expect_error(config_with(R"([{"glob": "../meshes/*.off"}])"), "/models/0/glob", "may use only");
}

TEST_F(ConfigTest, GlobMatchingNothing) {
  expect_error(config_with(R"([{"glob": "../meshes/*.ply"}])"), "/models/0/glob",
               "matches no file");
  expect_error(config_with(R"([{"glob": "../nowhere/*.off"}])"), "/models/0/glob",
               "matches no file");
}

TEST_F(ConfigTest, UnknownIdInPairs) {
  expect_error(config_with(kTwoModels, R"(, "pairs": [["ant", "cow"], ["ant", "yak"]])"),
               "/pairs/1", "unknown model id 'yak'");
  expect_error(config_with(kTwoModels, R"(, "pairs": [["cow", "cow"]])"), "/pairs/0", "itself");
}

TEST_F(ConfigTest, AnEmptyPairListIsRefused) {
  // It would load no model and write empty results without a word.
  expect_error(config_with(kTwoModels, R"(, "pairs": [])"), "/pairs", "selects no pair");
}

TEST_F(ConfigTest, InvalidJson) {
  expect_error(R"({"name": "t", "models": [)", "", "invalid JSON");
  expect_error(R"({"name": "t",, })", "", "invalid JSON");
  expect_error(R"([1, 2])", "", "expected an object");
}

TEST_F(ConfigTest, MissingFile) {
  const std::string path = (dir_ / "cfg" / "absent.json").string();
  try {
    (void)load_config(path);
    FAIL() << "no ConfigError for a missing file";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(path + ": ", 0), 0u) << what;
    EXPECT_NE(what.find("cannot open"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace evbatch::pipeline
