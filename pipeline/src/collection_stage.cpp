#include "evbatch/pipeline/collection_stage.h"

#include <algorithm>
#include <chrono>
#include <stdexcept>

#include "evbatch/core/collection_consistency.h"
#include "evbatch/pipeline/options_json.h"
#include "evbatch/pipeline/pair_stage.h"

namespace evbatch::pipeline {
using nlohmann::json;

namespace {

// `text` (a dump(1) of one value: no raw newline inside its strings) with `depth` spaces before
// every line, or every line but the first.
std::string indented(const std::string& text, int depth, bool first_line = true) {
  const std::string pad(static_cast<std::size_t>(depth), ' ');
  std::string out = first_line ? pad : "";
  out.reserve(text.size() + text.size() / 8);
  for (const char c : text) {
    out += c;
    if (c == '\n') out += pad;
  }
  return out;
}

}  // namespace

CollectionStageResult run_collection_stage(const RunConfig& config, const PairTotals& totals) {
  const auto start = std::chrono::steady_clock::now();
  std::map<std::string, int> index;
  for (const ModelSpec& m : config.models) index.emplace(m.id, static_cast<int>(index.size()));
  const auto model_index = [&](const std::string& id) {
    const auto it = index.find(id);
    if (it == index.end()) throw std::runtime_error("a pair names model '" + id + "', not in the config");
    return it->second;
  };
  std::vector<CollectionModel> models(config.models.size());
  for (const PairTotals::Answered& r : totals.answered) {
    models[model_index(r.a)] = {r.answer.features_a, r.answer.junctions_a};
    models[model_index(r.b)] = {r.answer.features_b, r.answer.junctions_b};
  }
  CorrespondenceCollection collection(models);
  for (const PairTotals::Answered& r : totals.answered) {
    try {
      collection.add(model_index(r.a), model_index(r.b), r.answer.pairs);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error("pair " + r.a + "__" + r.b + ": " + e.what());
    }
  }

  CollectionStageResult result;
  // collection.json's text, written in nlohmann's (sorted) key order with each value as dump(1)
  // writes it at its depth; "pairs" grows entry by entry below.
  result.text = "{\n \"format\": \"evbatch.collection\",\n \"options\": " +
                indented(options_to_json(config.collection).dump(1), 1, false) + ",\n \"pairs\": [";
  bool first_entry = true;
  for (const PairTotals::Answered& r : totals.answered) {
    const ConsistentAnswer answer =
        collection.consistent(model_index(r.a), model_index(r.b), config.collection.consistency);
    std::vector<std::pair<int, int>> returned;
    for (const MatchedPair& m : answer.pairs) returned.emplace_back(m.p, m.q);
    // Both answers are 1-1, so they are the same set exactly when every pair of each is kept.
    const std::size_t direct = r.answer.pairs.size();
    ++result.pairs;
    result.pairs_changed +=
        static_cast<std::size_t>(answer.kept) == direct && answer.pairs.size() == direct ? 0 : 1;

    eval::PairScore score;
    if (r.scored) score = eval::score_pair(r.answer.labels_a, r.answer.labels_b, returned);
    json list = json::array();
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
      list.push_back({{"p", m.p},
                      {"q", m.q},
                      {"support", m.votes},
                      {"confidence", confidence},
                      {"label_a", r.answer.labels_a.at(m.p)},
                      {"label_b", r.answer.labels_b.at(m.q)},
                      {"verdict", r.scored ? verdict_name(score.verdicts[i]) : "not_judged"}});
    }
    json entry = {{"a", r.a},
                  {"b", r.b},
                  {"scored", r.scored},
                  {"kept", answer.kept},
                  {"composed_paths", answer.composed_paths},
                  {"pairs", list}};
    if (r.scored) {
      entry["counts"] = counts_json(score.counts);
      result.counts[{r.a, r.b}] = score.counts;
      result.rated[{r.a, r.b}] = std::move(rated);
    }
    result.text += first_entry ? "\n" : ",\n";
    result.text += indented(entry.dump(1), 2);
    first_entry = false;
    result.entries[r.a + "|" + r.b] = entry.dump();
  }
  result.text += first_entry ? "]" : "\n ]";
  result.text += ",\n \"pairs_changed\": " + std::to_string(result.pairs_changed) +
                 ",\n \"version\": 1\n}\n";
  result.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace evbatch::pipeline
