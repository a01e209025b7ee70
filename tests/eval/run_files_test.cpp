#include "evbatch/eval/run_files.h"

#include <gtest/gtest.h>

#include "evbatch/eval/tag_leave_one_out.h"

namespace evbatch::eval {
namespace {
using nlohmann::json;

PairFile sample_pair_file() {
  PairFile f;
  f.fingerprint = "0123456789abcdef0123456789abcdef";
  f.a = {"cat", "feline",
         {{FeatureKind::kJunction, {0.1, 0.2, 0.3}, {1, 2, 3}, 0.05, 0.9, 0.0, "front_junction"},
          {FeatureKind::kTerminal, {0.4, 0.5, 0.6}, {4, 5, 6}, 0.01, 0.2, -0.7, "nose"}}};
  f.b = {"dog", "canine",
         {{FeatureKind::kJunction, {1.1, 1.2, 1.3}, {7, 8, 9}, 0.06, 0.8, 0.0, "front_junction"},
          {FeatureKind::kTerminal, {1.4, 1.5, 1.6}, {1, 1, 1}, 0.02, 0.3, 0.5, ""}}};
  f.scored = true;
  f.electors = 12;
  f.mirror_electors = 3;
  f.tree_nodes = 40;
  f.search = {1, 0.75, 1.5, 4};
  PairMethodResult& voting = f.methods[Method::kElectorsVoting];
  voting.pairs = {{0, 0, 12, 1.0, "front_junction", "front_junction", Verdict::kCorrect},
                  {1, 1, 7, 0.25, "nose", "", Verdict::kWrong}};
  voting.counts = MatchCounts{1, 2, 2, 1};
  voting.refine_siblings = PairMethodResult::Refinement{2, 1, 2};
  voting.mirror_flips = PairMethodResult::MirrorFlips{1, 0};
  f.methods[Method::kAssignment].pairs = {{1, 1, 0, 0.0, "nose", "", Verdict::kNotJudged}};
  f.levels = {LevelStatistics{.level = 4, .candidates = 9, .rejected = {1, 2, 3, 1}, .tree_nodes = 2}};
  f.votes = {{12, 0}, {0, 7}};
  return f;
}

TEST(RunFiles, PairFileRoundTripsThroughItsJson) {
  const json j = to_json(sample_pair_file());
  const PairFile back = pair_file_from_json(j, "pairs/cat__dog.json");
  EXPECT_EQ(to_json(back), j);
  EXPECT_EQ(back.a.junction_count(), 1);
  EXPECT_EQ(back.b.labels(), (std::vector<std::string>{"front_junction", ""}));
  ASSERT_NE(back.method(Method::kElectorsVoting), nullptr);
  EXPECT_EQ(back.method(Method::kBestElector), nullptr);
  EXPECT_EQ(back.levels.front(), sample_pair_file().levels.front());
  // The file's member names are the ones every reader and script uses.
  EXPECT_EQ(j.at("methods").at("electors_voting").at("pairs").at(1).at("verdict"), "wrong");
  EXPECT_EQ(j.at("levels").at(0).at("rejected_t3"), 3);
  EXPECT_EQ(j.at("a").at("features").at(1).at("kind"), "terminal");
  EXPECT_FALSE(j.contains("checksum"));
}

TEST(RunFiles, PairFileReaderNamesTheFileAndTheProblem) {
  json j = to_json(sample_pair_file());
  j["methods"]["no_such_method"] = j["methods"]["assignment"];
  try {
    (void)pair_file_from_json(j, "pairs/cat__dog.json");
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("pairs/cat__dog.json: unknown method 'no_such_method'"),
              std::string::npos)
        << e.what();
  }
  json missing = to_json(sample_pair_file());
  missing.erase("votes");
  try {
    (void)pair_file_from_json(missing, "pairs/cat__dog.json");
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("pairs/cat__dog.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("votes"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)pair_file_from_json(json{{"format", "evbatch.other"}}, "x"), std::runtime_error);
}

TEST(RunFiles, ModelRecordsRoundTripOkAndFailed) {
  ModelRecord ok;
  ok.id = "cat";
  ok.model_class = "feline";
  ok.mesh = "/data/cat.off";
  ok.ok = true;
  ok.extraction = {{"format", "evbatch.skeleton_extraction"}, {"wrapped", false}};
  ok.skeleton_cache_key = "abc";
  ok.raw_skeleton_nodes = 300;
  ok.simplification = {3, 6, 2, 5, 1, 1, 0, 1, 2, 1};
  ok.features = 7;
  ok.junctions = 2;
  ok.mds = {12, true, 0.5, 0.1};
  ok.ground_truth = true;
  ok.labelled_features = 6;
  ok.landmarks = 8;
  ok.coverage = 0.75;
  ModelRecord failed;
  failed.id = "rock";
  failed.mesh = "rock.off";
  failed.stage = "check";
  failed.reason = "no triangles";
  const std::string text = models_file_text({ok, failed});
  const std::vector<ModelRecord> back = models_file_from_json(json::parse(text), "models.json");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(models_file_text(back), text);
  EXPECT_FALSE(json::parse(text).at(1).contains("features"));  // a failed model has no figures
  EXPECT_TRUE(json::parse(text).at(0).at("coverage").is_number());
}

TEST(RunFiles, SummaryRoundTripsThroughItsJson) {
  Summary s;
  s.name = "zoo";
  s.method = Method::kCollectionConsistency;
  s.counts = {3, 4, 5, 6};
  s.scored_pairs = 2;
  s.pairs = 3;
  s.pairs_matched = 2;
  s.failed_pairs = {{"a", "b", "model b failed"}};
  s.models = 3;
  s.failed_models = {{"b", "check", "empty"}};
  s.methods["electors_voting"] = {{{3, 4, 5, 6}, 2}, 1, {{0.0, 5, 0.75, 0.5}, {0.9, 0, std::nullopt, std::nullopt}}};
  s.classes["cat|dog"]["electors_voting"] = {{3, 4, 5, 6}, 2};
  s.empty_pairs = {"a__c"};
  s.search_steps = {{0, 1}, {2, 1}};
  s.coverage = {2, 10, 8};
  s.collection_pairs_changed = 1;
  s.options = {{"matching", {{"search", {{"elector_min_level", 4}}}}}};
  const json j = to_json(s);
  const Summary back = summary_from_json(j, "summary.json");
  EXPECT_EQ(to_json(back), j);
  EXPECT_EQ(summary_file_text(back), j.dump(2) + "\n");
  EXPECT_EQ(j.at("method"), "collection_consistency");
  EXPECT_TRUE(j.at("methods").at("electors_voting").at("confidence_curve").at(1).at("precision").is_null());
  EXPECT_EQ(j.at("search_steps").at("2"), 1);
  Summary without = s;
  without.collection_pairs_changed.reset();
  EXPECT_FALSE(to_json(without).contains("collection_pairs_changed"));
}

TEST(RunFiles, CollectionWriterGivesTheDumpOfTheWholeFile) {
  CollectionFile file;
  file.options = {{"enabled", true}, {"min_support", 4}};
  file.pairs_changed = 1;
  CollectionEntry e;
  e.a = "cat";
  e.b = "dog";
  e.scored = true;
  e.kept = 1;
  e.composed_paths = 5;
  e.pairs = {{0, 0, 7, 0.875, "front_junction", "front_junction", Verdict::kCorrect}};
  e.counts = MatchCounts{1, 1, 1, 2};
  file.pairs = {e, e};
  file.pairs[1].b = "emu";
  file.pairs[1].counts.reset();
  CollectionFileWriter writer(file.options);
  for (const CollectionEntry& entry : file.pairs) writer.add(entry);
  const std::string text = writer.finish(file.pairs_changed);
  EXPECT_EQ(text, to_json(file).dump(1) + "\n");
  EXPECT_EQ(to_json(collection_file_from_json(json::parse(text), "collection.json")), to_json(file));
  CollectionFileWriter empty(file.options);
  CollectionFile none;
  none.options = file.options;
  EXPECT_EQ(empty.finish(0), to_json(none).dump(1) + "\n");
}

TEST(RunFiles, MethodNamesAndTitles) {
  for (const Method m : kAllMethods) EXPECT_EQ(method_from_name(name(m)), m);
  EXPECT_FALSE(method_from_name("electors voting").has_value());
  EXPECT_EQ(method_title("best_elector"), "best elector");
  EXPECT_EQ(method_title("some_new_method"), "some new method");
}

TEST(LeaveOneOut, TagsEveryModelFromTheOthersAnswers) {
  std::map<std::string, LeaveOneOutModel> models;
  for (const char* id : {"a", "b", "c"}) models[id] = {id, std::string(id) == "c" ? "dog" : "cat", {"nose", "tail"}, {}};
  add_pair_answers(models["a"], models["b"], {{0, 0}, {1, 1}});
  add_pair_answers(models["a"], models["c"], {{0, 1}, {1, 0}});  // c's answer is swapped
  add_pair_answers(models["b"], models["c"], {{0, 0}, {1, 1}});
  EXPECT_THROW(add_pair_answers(models["a"], models["b"], {{2, 0}}), std::invalid_argument);
  TaggingOptions options;
  options.min_majority_fraction = 0.5;
  const LeaveOneOutResult r = tag_leave_one_out(models, options);
  ASSERT_EQ(r.models.size(), 3u);
  EXPECT_EQ(r.models[0].training, (std::vector<std::string>{"b", "c"}));
  // a: b says right, c says swapped: a tie, so uncertain.
  EXPECT_EQ(r.models[0].score.labelled.uncertain, 2);
  EXPECT_EQ(r.models[1].score.labelled.correct, 2);
  EXPECT_EQ(r.overall.labelled.total(), 6);
  EXPECT_EQ(r.by_class.size(), 2u);
  EXPECT_EQ(leave_one_out_models_markdown(r).substr(0, 8), "| model ");
  EXPECT_NE(leave_one_out_classes_markdown(r).find("| dog | "), std::string::npos);
}

}  // namespace
}  // namespace evbatch::eval
