#include "evbatch/pipeline/collection_stage.h"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <stdexcept>

#include "evbatch/core/collection_consistency.h"
#include "evbatch/pipeline/options_json.h"
#include "evbatch/pipeline/pair_stage.h"

namespace evbatch::pipeline {
using nlohmann::json;

namespace {

// FNV-1a of the id, then SplitMix64's finaliser: a model's place in the order of third models,
// the same on every platform and independent of the other models.
std::uint64_t order_key(const std::string& id) {
  std::uint64_t h = 1469598103934665603ULL;
  for (const unsigned char c : id) h = (h ^ c) * 1099511628211ULL;
  h += 0x9e3779b97f4a7c15ULL;
  h = (h ^ (h >> 30)) * 0xbf58476d1ce4e5b9ULL;
  h = (h ^ (h >> 27)) * 0x94d049bb133111ebULL;
  return h ^ (h >> 31);
}

CorrespondenceCollection empty_collection(const RunConfig& config,
                                          const std::vector<eval::ModelRecord>& models) {
  std::vector<CollectionModel> collection_models;
  for (const eval::ModelRecord& m : models) {
    collection_models.push_back({m.ok ? m.features : 0, m.ok ? m.junctions : 0, order_key(m.id)});
  }
  return CorrespondenceCollection(std::move(collection_models), config.collection.consistency);
}

// The ids of the collection's third models, in order.
std::vector<std::string> third_model_ids(const CorrespondenceCollection& collection,
                                         const std::vector<eval::ModelRecord>& models) {
  std::vector<std::string> ids;
  for (const int i : collection.third_model_order()) ids.push_back(models.at(i).id);
  return ids;
}

}  // namespace

std::vector<std::string> collection_third_models(const RunConfig& config,
                                                 const std::vector<eval::ModelRecord>& models) {
  return third_model_ids(empty_collection(config, models), models);
}

CollectionStageResult run_collection_stage(const RunConfig& config,
                                           const std::vector<eval::ModelRecord>& models,
                                           const AnswerSource& third_model_answers,
                                           const AnswerSource& pairs,
                                           const CollectionStageOutputs& outputs) {
  const auto start = std::chrono::steady_clock::now();
  std::map<std::string, int> index;
  for (const eval::ModelRecord& m : models) index.emplace(m.id, static_cast<int>(index.size()));
  const auto model_index = [&](const std::string& id) {
    const auto it = index.find(id);
    if (it == index.end()) throw std::runtime_error("a pair names model '" + id + "', not in the config");
    return it->second;
  };
  const auto check_counts = [&](const AnsweredPair& r) {
    const eval::ModelRecord& a = models[model_index(r.a)];
    const eval::ModelRecord& b = models[model_index(r.b)];
    if (r.answer.features_a != a.features || r.answer.junctions_a != a.junctions ||
        r.answer.features_b != b.features || r.answer.junctions_b != b.junctions) {
      throw std::runtime_error("pair " + r.a + "__" + r.b +
                               ": its feature counts are not its models' records'");
    }
  };
  CorrespondenceCollection collection = empty_collection(config, models);
  const std::vector<std::string> thirds = third_model_ids(collection, models);
  third_model_answers(&thirds, [&](const AnsweredPair& r) {
    const int a = model_index(r.a), b = model_index(r.b);
    if (!collection.needs(a, b)) return;
    check_counts(r);
    try {
      collection.add(a, b, r.answer.pairs);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error("pair " + r.a + "__" + r.b + ": " + e.what());
    }
  });

  CollectionStageResult result;
  // collection.json grows entry by entry: no tree of the whole file is held.
  eval::CollectionFileWriter file(options_to_json(config.collection));
  pairs(nullptr, [&](const AnsweredPair& r) {
    check_counts(r);
    ConsistentAnswer answer;
    try {
      answer = collection.consistent(model_index(r.a), model_index(r.b), r.answer.pairs);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error("pair " + r.a + "__" + r.b + ": " + e.what());
    }
    std::vector<std::pair<int, int>> returned;
    for (const MatchedPair& m : answer.pairs) returned.emplace_back(m.p, m.q);
    // Both answers are 1-1, so they are the same set exactly when every pair of each is kept.
    const std::size_t direct = r.answer.pairs.size();
    ++result.pairs;
    result.pairs_changed +=
        static_cast<std::size_t>(answer.kept) == direct && answer.pairs.size() == direct ? 0 : 1;

    eval::PairScore score;
    if (r.scored) score = eval::score_pair(*r.answer.labels_a, *r.answer.labels_b, returned);
    eval::CollectionEntry entry;
    entry.a = r.a;
    entry.b = r.b;
    entry.scored = r.scored;
    entry.kept = answer.kept;
    entry.composed_paths = answer.composed_paths;
    // The largest support a pair can get: the direct answer and every consulted third model.
    const int k = config.collection.consistency.max_third_models;
    const double third_models = static_cast<double>(config.models.size()) - 2.0;
    const double most_support = config.collection.consistency.direct_weight +
                                (k > 0 ? std::min(third_models, static_cast<double>(k)) : third_models);
    std::vector<eval::RatedVerdict> rated;
    for (std::size_t i = 0; i < answer.pairs.size(); ++i) {
      const MatchedPair& m = answer.pairs[i];
      const double confidence =
          most_support > 0 ? std::min(1.0, static_cast<double>(m.votes) / most_support) : 0.0;
      if (r.scored) rated.push_back({confidence, score.verdicts[i]});
      entry.pairs.push_back({m.p, m.q, m.votes, confidence, r.answer.labels_a->at(m.p),
                             r.answer.labels_b->at(m.q),
                             r.scored ? score.verdicts[i] : eval::Verdict::kNotJudged});
    }
    if (r.scored) {
      entry.counts = score.counts;
      result.counts[{r.a, r.b}] = score.counts;
      result.rated[{r.a, r.b}] = std::move(rated);
    }
    if (outputs.text) file.add(entry);
    if (outputs.on_entry) outputs.on_entry(entry);
    if (outputs.entries) {
      const std::string key = r.a + "|" + r.b;
      result.entries[key] = std::move(entry);
    }
  });
  if (outputs.text) result.text = file.finish(result.pairs_changed);
  result.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace evbatch::pipeline
