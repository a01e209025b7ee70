#include "evbatch/pipeline/collection_stage.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <string>
#include <vector>

namespace evbatch::pipeline {
namespace {

// n models m0 .. m(n-1).
RunConfig models_config(int n) {
  RunConfig config;
  for (int m = 0; m < n; ++m) config.models.push_back({"m" + std::to_string(m), "", "", "animal"});
  return config;
}

// Seven labelled models of one junction and three terminals; every answer is right except
// m0-m1's, which swaps the two ears.
RunConfig seven_models() { return models_config(7); }

// The records of `config`'s models: ok, one junction and three terminals each.
std::vector<eval::ModelRecord> records(const RunConfig& config) {
  std::vector<eval::ModelRecord> out;
  for (const ModelSpec& m : config.models) {
    eval::ModelRecord r;
    r.id = m.id;
    r.ok = true;
    r.features = 4;
    r.junctions = 1;
    out.push_back(r);
  }
  return out;
}

// The answers of `answered` (in pair order), held in memory; it must outlive the source.
AnswerSource answers_in_memory(const std::vector<AnsweredPair>& answered) {
  return [&answered](const std::vector<std::string>* /*models*/,
                     const std::function<void(const AnsweredPair&)>& visit) {
    for (const AnsweredPair& r : answered) visit(r);
  };
}

// The collection stage over answers held in memory.
CollectionStageResult run_stage(const RunConfig& config, const std::vector<AnsweredPair>& totals) {
  const AnswerSource answers = answers_in_memory(totals);
  return run_collection_stage(config, records(config), answers, answers);
}

// The answers of all pairs of models_config(n): each model one junction and three labelled
// terminals, every answer right except those `swapped(a, b)` picks, which swap the two ears.
std::vector<AnsweredPair> star_answers(int n, const std::function<bool(int, int)>& swapped,
                                       bool scored = true) {
  const auto labels = std::make_shared<const std::vector<std::string>>(
      std::vector<std::string>{"head_junction", "nose", "left_ear", "right_ear"});
  std::vector<AnsweredPair> totals;
  for (int a = 0; a < n; ++a) {
    for (int b = a + 1; b < n; ++b) {
      AnsweredPair r;
      r.a = "m" + std::to_string(a);
      r.b = "m" + std::to_string(b);
      r.scored = scored;
      r.answer = {{{0, 0, 10}, {1, 1, 9}, {2, 2, 8}, {3, 3, 7}}, 4, 1, 4, 1, labels, labels};
      if (swapped(a, b)) r.answer.pairs = {{0, 0, 10}, {1, 1, 9}, {2, 3, 8}, {3, 2, 7}};
      totals.push_back(r);
    }
  }
  return totals;
}

std::vector<AnsweredPair> seven_answers(bool scored = true) {
  return star_answers(7, [](int a, int b) { return a == 0 && b == 1; }, scored);
}

TEST(CollectionStage, RepairsTheInconsistentPairAndScoresIt) {
  const CollectionStageResult result = run_stage(seven_models(), seven_answers());
  EXPECT_EQ(result.pairs, 21);
  EXPECT_EQ(result.pairs_changed, 1);
  const eval::MatchCounts& repaired = result.counts.at({"m0", "m1"});
  EXPECT_EQ(repaired.correct, 4);
  EXPECT_EQ(repaired.judged, 4);
  EXPECT_EQ(repaired.ground_truth, 4);
  EXPECT_EQ(result.counts.at({"m2", "m5"}).correct, 4);

  const nlohmann::json file = nlohmann::json::parse(result.text);
  // The text is built pair by pair; it is exactly what dump(1) of its own tree writes.
  EXPECT_EQ(file.dump(1) + "\n", result.text);
  EXPECT_EQ(file.at("format"), "evbatch.collection");
  EXPECT_EQ(file.at("pairs_changed"), 1);
  ASSERT_EQ(file.at("pairs").size(), 21u);
  const nlohmann::json& first = file.at("pairs").at(0);
  EXPECT_EQ(first.at("a"), "m0");
  EXPECT_EQ(first.at("b"), "m1");
  EXPECT_EQ(first.at("kept"), 2);
  for (const nlohmann::json& p : first.at("pairs")) {
    EXPECT_EQ(p.at("verdict"), "correct") << p.dump();
    EXPECT_EQ(p.at("label_a"), p.at("label_b"));
  }
  ASSERT_EQ(result.entries.size(), 21u);
  EXPECT_EQ(eval::to_json(result.entries.at("m0|m1")), first);
  // And the typed reader gives back every entry.
  const eval::CollectionFile typed = eval::collection_file_from_json(file, "collection.json");
  EXPECT_EQ(eval::to_json(typed), file);
  EXPECT_EQ(typed.pairs_changed, 1);
}

TEST(CollectionStage, AnEmptyCollectionIsStillTheCanonicalText) {
  const CollectionStageResult result = run_stage(seven_models(), std::vector<AnsweredPair>{});
  EXPECT_EQ(nlohmann::json::parse(result.text).dump(1) + "\n", result.text);
  EXPECT_TRUE(nlohmann::json::parse(result.text).at("pairs").empty());
}

TEST(CollectionStage, UnscoredPairsGetAnswersButNoCounts) {
  const CollectionStageResult result = run_stage(seven_models(), seven_answers(false));
  EXPECT_TRUE(result.counts.empty());
  const nlohmann::json file = nlohmann::json::parse(result.text);
  EXPECT_EQ(file.dump(1) + "\n", result.text);
  EXPECT_EQ(file.at("pairs").at(0).at("pairs").at(2).at("verdict"), "not_judged");
  EXPECT_FALSE(file.at("pairs").at(0).contains("counts"));
}

TEST(CollectionStage, AModelMissingFromTheConfigIsAnError) {
  RunConfig config = seven_models();
  config.models.pop_back();
  EXPECT_THROW((void)run_stage(config, seven_answers()), std::runtime_error);
  std::vector<AnsweredPair> broken = seven_answers();
  broken[3].answer.pairs.push_back({0, 1, 1});  // node 0 matched twice
  try {
    (void)run_stage(seven_models(), broken);
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("pair m0__m4"), std::string::npos) << e.what();
  }
}

TEST(CollectionStage, TheThirdModelsAnswersAreAllItHoldsBesidesEachPairsOwn) {
  // k = 2 of 12 models: the stage asks the third-model source for the pairs of its k + 2 models
  // only; a source that gives just those yields the same answers as one that gives every pair.
  RunConfig config = models_config(12);
  config.collection.consistency.max_third_models = 2;
  config.collection.consistency.min_support = 1;
  config.collection.consistency.direct_weight = 1;  // two agreeing third models outvote it
  const std::vector<AnsweredPair> totals = star_answers(12, [](int a, int b) { return (a + b) % 3 == 0; });
  const std::vector<std::string> thirds = collection_third_models(config, records(config));
  ASSERT_EQ(thirds.size(), 4u);
  std::vector<std::string> asked_for;
  int given = 0;
  const AnswerSource only_thirds = [&](const std::vector<std::string>* models,
                                       const std::function<void(const AnsweredPair&)>& visit) {
    ASSERT_NE(models, nullptr);
    asked_for = *models;
    for (const AnsweredPair& r : totals) {
      const auto in = [&](const std::string& id) {
        return std::find(models->begin(), models->end(), id) != models->end();
      };
      if (in(r.a) || in(r.b)) {
        visit(r);
        ++given;
      }
    }
  };
  const AnswerSource all = answers_in_memory(totals);
  const CollectionStageResult full = run_collection_stage(config, records(config), all, all);
  const CollectionStageResult limited = run_collection_stage(config, records(config), only_thirds, all);
  EXPECT_EQ(asked_for, thirds);
  EXPECT_LT(given, static_cast<int>(totals.size()));
  EXPECT_EQ(limited.text, full.text);
  EXPECT_GT(full.pairs_changed, 0);
  // Every pair sees at most k third models.
  for (const nlohmann::json& entry : nlohmann::json::parse(full.text).at("pairs")) {
    EXPECT_LE(entry.at("composed_paths").get<int>(), 2 * 4) << entry.dump();
  }
}

TEST(CollectionStage, AnAnswerWhoseFeatureCountsAreNotItsModelsIsAnError) {
  std::vector<AnsweredPair> totals = seven_answers();
  totals[5].answer.features_b = 5;
  try {
    (void)run_stage(seven_models(), totals);
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("feature counts"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace evbatch::pipeline
