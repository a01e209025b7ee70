#include "evbatch/pipeline/pair_stage.h"

#include <chrono>
#include <filesystem>

#include "evbatch/core/match_shapes.h"
#include "evbatch/eval/score_pair.h"
#include "evbatch/pipeline/content_hash.h"
#include "evbatch/pipeline/file_util.h"

namespace evbatch::pipeline {
using nlohmann::json;

namespace {

json features_json(const PreparedModel& m) {
  json out = json::array();
  for (int f = 0; f < m.features.size(); ++f) {
    const auto p = m.features.position.col(f);
    const auto e = m.features.embedded.col(f);
    out.push_back({{"index", f},
                   {"kind", feature_kind_name(m.features.kind[f])},
                   {"position", {p.x(), p.y(), p.z()}},
                   {"embedded", {e.x(), e.y(), e.z()}},
                   {"radius", m.features.radius[f]},
                   {"centricity", m.features.centricity[f]},
                   {"chirality", m.features.chirality.empty() ? 0.0 : m.features.chirality[f]},
                   {"label", m.labels[f]}});
  }
  return out;
}

eval::MatchCounts counts_from_json(const json& j) {
  eval::MatchCounts c;
  c.correct = j.at("correct").get<long>();
  c.judged = j.at("judged").get<long>();
  c.returned = j.at("returned").get<long>();
  c.ground_truth = j.at("ground_truth").get<long>();
  return c;
}

}  // namespace

eval::Verdict verdict_from_name(const std::string& name) {
  if (name == "correct") return eval::Verdict::kCorrect;
  if (name == "wrong") return eval::Verdict::kWrong;
  if (name == "not_judged") return eval::Verdict::kNotJudged;
  throw std::runtime_error("unknown verdict '" + name + "'");
}

const char* verdict_name(eval::Verdict verdict) {
  switch (verdict) {
    case eval::Verdict::kCorrect: return "correct";
    case eval::Verdict::kWrong: return "wrong";
    case eval::Verdict::kNotJudged: return "not_judged";
  }
  return "";
}

json counts_json(const eval::MatchCounts& c) {
  auto ratio = [](std::optional<double> v) { return v ? json(*v) : json(nullptr); };
  return {{"correct", c.correct},
          {"judged", c.judged},
          {"returned", c.returned},
          {"ground_truth", c.ground_truth},
          {"precision", ratio(c.precision())},
          {"recall", ratio(c.recall())},
          {"strict_precision", ratio(c.strict_precision())}};
}

std::string pair_file_name(const std::string& a, const std::string& b) {
  return a + "__" + b + ".json";
}

std::string pair_fingerprint(const PreparedModel& a, const PreparedModel& b, const RunConfig& config) {
  json inputs = {{"a", a.spec.id},
                 {"b", b.spec.id},
                 {"skeleton_a", a.cache_key},
                 {"skeleton_b", b.cache_key},
                 {"landmarks_a", a.landmarks_hash},
                 {"landmarks_b", b.landmarks_hash},
                 {"class_a", a.spec.model_class},
                 {"class_b", b.spec.model_class},
                 {"skeleton", options_to_json(config.skeleton)},
                 {"matching", options_to_json(config.matching)},
                 {"eval", options_to_json(config.eval)},
                 {"pair_format", 3}};
  return content_hash_hex(inputs.dump());
}

// A returned pair's confidence in [0, 1]: its vote margin over the strongest competitor, the best
// other pair in its row or column of the vote matrix ((v - v2) / v, 0 when v2 >= v or v = 0),
// divided by 1 + the search step that answered (a relaxed search's electors are weaker
// evidence). Chosen over the vote share (votes / electors) on SMAL_r: at precision 0.95 the margin
// keeps recall 0.57, the share 0.29; on the humans at precision 0.88, 0.35 against 0.10.
double pair_confidence(const MatchResult& match, int nq, const MatchedPair& pair) {
  const std::vector<std::int64_t>& votes = match.search.votes;
  const int np = nq > 0 ? static_cast<int>(votes.size()) / nq : 0;
  const std::int64_t v = votes[static_cast<std::size_t>(pair.p) * nq + pair.q];
  if (v <= 0) return 0.0;
  std::int64_t rival = 0;
  for (int q = 0; q < nq; ++q) {
    if (q != pair.q) rival = std::max(rival, votes[static_cast<std::size_t>(pair.p) * nq + q]);
  }
  for (int p = 0; p < np; ++p) {
    if (p != pair.p) rival = std::max(rival, votes[static_cast<std::size_t>(p) * nq + pair.q]);
  }
  const double margin = std::max(0.0, static_cast<double>(v - rival) / static_cast<double>(v));
  return margin / (1.0 + match.search_step);
}

PairOutcome match_pair(int sequence, const PreparedModel& a, const PreparedModel& b,
                       const RunConfig& config) {
  PairOutcome out;
  out.sequence = sequence;
  out.a = a.spec.id;
  out.b = b.spec.id;
  out.scored_pair.a = a.spec.id;
  out.scored_pair.b = b.spec.id;
  out.scored_pair.class_a = a.spec.model_class;
  out.scored_pair.class_b = b.spec.model_class;
  if (!a.ok || !b.ok) {
    out.error = "model " + (a.ok ? b.spec.id : a.spec.id) + " failed";
    return out;
  }
  out.fingerprint = pair_fingerprint(a, b, config);
  const int np = a.features.size(), nq = b.features.size();
  std::vector<std::uint8_t> correct(static_cast<std::size_t>(np) * nq, 0);
  for (int p = 0; p < np; ++p)
    for (int q = 0; q < nq; ++q)
      correct[static_cast<std::size_t>(p) * nq + q] = !a.labels[p].empty() && a.labels[p] == b.labels[q];
  const auto start = std::chrono::steady_clock::now();
  MatchResult match;
  try {
    match = match_feature_graphs(a.features, b.features, config.matching, &correct);
  } catch (const std::exception& e) {
    out.error = std::string("matching failed: ") + e.what();
    return out;
  }
  out.match_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  out.electors = match.search.electors;
  out.truncated = match.search.truncated;
  out.search_step = match.search_step;
  out.scored = a.has_ground_truth && b.has_ground_truth;

  json methods = json::object();
  auto add_method = [&](const std::string& name, const std::vector<MatchedPair>& pairs) {
    std::vector<std::pair<int, int>> returned;
    for (const MatchedPair& m : pairs) returned.emplace_back(m.p, m.q);
    const eval::PairScore score = eval::score_pair(a.labels, b.labels, returned);
    json list = json::array();
    for (std::size_t i = 0; i < pairs.size(); ++i) {
      const double confidence = pair_confidence(match, nq, pairs[i]);
      list.push_back({{"p", pairs[i].p},
                      {"q", pairs[i].q},
                      {"votes", pairs[i].votes},
                      {"confidence", confidence},
                      {"label_a", a.labels[pairs[i].p]},
                      {"label_b", b.labels[pairs[i].q]},
                      {"verdict", out.scored ? verdict_name(score.verdicts[i]) : "not_judged"}});
    }
    json method = {{"pairs", list}};
    if (out.scored) {
      method["counts"] = counts_json(score.counts);
      out.scored_pair.by_method[name] = score.counts;
      if (name == "electors_voting") {
        std::vector<eval::RatedVerdict>& rated = out.scored_pair.rated[name];
        for (std::size_t i = 0; i < pairs.size(); ++i) {
          rated.push_back({list[i].at("confidence").get<double>(), score.verdicts[i]});
        }
      }
    }
    methods[name] = method;
  };
  add_method("electors_voting", match.electors_voting.pairs);
  out.answer = {match.electors_voting.pairs, a.features.size(), a.features.junction_count,
                b.features.size(), b.features.junction_count, a.labels, b.labels};
  if (config.matching.refine_siblings.enabled) {
    methods["electors_voting"]["refine_siblings"] = {
        {"groups", match.refinement.groups},
        {"groups_changed", match.refinement.groups_changed},
        {"pairs_changed", match.refinement.pairs_changed}};
  }
  if (config.matching.mirror_flips.enabled) {
    methods["electors_voting"]["mirror_flips"] = {{"candidates", match.mirror_flips.candidates},
                                                  {"flips", match.mirror_flips.flips}};
  }
  if (config.matching.run_best_elector) add_method("best_elector", match.best_elector);
  if (config.matching.run_assignment) add_method("assignment", match.assignment.pairs);

  json levels = json::array();
  for (const LevelStatistics& s : match.search.levels) {
    if (s.candidates == 0 && s.tree_nodes == 0) continue;
    levels.push_back({{"level", s.level},
                      {"candidates", s.candidates},
                      {"rejected_t1", s.rejected_t1},
                      {"rejected_t2", s.rejected_t2},
                      {"rejected_t3", s.rejected_t3},
                      {"rejected_t4", s.rejected_t4},
                      {"t4_degenerate", s.t4_degenerate},
                      {"tree_nodes", s.tree_nodes},
                      {"pairs_in_sets", s.pairs_in_sets},
                      {"correct_pairs", s.correct_pairs}});
    out.levels.push_back({s.level, static_cast<long>(s.tree_nodes), static_cast<long>(s.pairs_in_sets),
                          static_cast<long>(s.correct_pairs)});
  }
  json votes = json::array();
  for (int p = 0; p < np; ++p) {
    json row = json::array();
    for (int q = 0; q < nq; ++q) row.push_back(match.search.votes[static_cast<std::size_t>(p) * nq + q]);
    votes.push_back(row);
  }
  json pair = {{"format", "evbatch.pair"},
                     {"version", 1},
                     {"fingerprint", out.fingerprint},
                     {"a", {{"id", a.spec.id}, {"class", a.spec.model_class}, {"features", features_json(a)}}},
                     {"b", {{"id", b.spec.id}, {"class", b.spec.model_class}, {"features", features_json(b)}}},
                     {"scored", out.scored},
                     {"electors", match.search.electors},
                     {"mirror_electors", match.search.mirror_electors},
                     {"tree_nodes", match.search.tree_nodes},
                     {"truncated", match.search.truncated},
                     {"truncation_reason", match.search.truncation_reason},
                     {"search",
                      {{"step", match.search_step},
                       {"epsilon_c", match.epsilon_c_used},
                       {"epsilon_rd", match.epsilon_rd_used},
                       {"elector_min_level", match.elector_min_level_used}}},
                     {"methods", methods},
                     {"levels", levels},
                     {"votes", votes}};
  // The checksum covers the rest of the file, so that --resume never reuses a pair file whose
  // answer or counts were edited after it was written.
  pair["checksum"] = content_hash_hex(pair.dump(1));
  out.pair_json = pair.dump(1) + "\n";
  out.ok = true;
  return out;
}

bool load_pair_outcome(const std::string& path, const std::string& fingerprint, int sequence,
                       PairOutcome& outcome) {
  std::error_code error;
  if (!std::filesystem::exists(path, error)) return false;
  try {
    std::string text = read_file(path);
    json pair = json::parse(text);
    if (pair.value("format", "") != "evbatch.pair" || pair.value("fingerprint", "") != fingerprint) {
      return false;
    }
    const std::string checksum = pair.value("checksum", "");
    pair.erase("checksum");
    if (checksum != content_hash_hex(pair.dump(1))) return false;  // edited: recompute
    PairOutcome out;
    out.sequence = sequence;
    out.fingerprint = fingerprint;
    out.a = pair.at("a").at("id").get<std::string>();
    out.b = pair.at("b").at("id").get<std::string>();
    out.scored_pair.a = out.a;
    out.scored_pair.b = out.b;
    out.scored_pair.class_a = pair.at("a").at("class").get<std::string>();
    out.scored_pair.class_b = pair.at("b").at("class").get<std::string>();
    out.scored = pair.at("scored").get<bool>();
    out.electors = pair.at("electors").get<std::int64_t>();
    out.truncated = pair.at("truncated").get<bool>();
    out.search_step = pair.at("search").at("step").get<int>();
    for (const auto& [name, method] : pair.at("methods").items()) {
      if (out.scored) out.scored_pair.by_method[name] = counts_from_json(method.at("counts"));
    }
    const auto read_side = [](const json& features, std::vector<std::string>& labels,
                              int& feature_count, int& junction_count) {
      for (const json& f : features) {
        labels.push_back(f.at("label").get<std::string>());
        junction_count += f.at("kind").get<std::string>() == "junction" ? 1 : 0;
      }
      feature_count = static_cast<int>(labels.size());
    };
    read_side(pair.at("a").at("features"), out.answer.labels_a, out.answer.features_a,
              out.answer.junctions_a);
    read_side(pair.at("b").at("features"), out.answer.labels_b, out.answer.features_b,
              out.answer.junctions_b);
    for (const json& m : pair.at("methods").at("electors_voting").at("pairs")) {
      out.answer.pairs.push_back(
          {m.at("p").get<int>(), m.at("q").get<int>(), m.at("votes").get<std::int64_t>()});
      if (out.scored) {
        out.scored_pair.rated["electors_voting"].push_back(
            {m.at("confidence").get<double>(), verdict_from_name(m.at("verdict").get<std::string>())});
      }
    }
    for (const json& level : pair.at("levels")) {
      out.levels.push_back({level.at("level").get<int>(), level.at("tree_nodes").get<long>(),
                            level.at("pairs_in_sets").get<long>(), level.at("correct_pairs").get<long>()});
    }
    out.pair_json = std::move(text);
    out.ok = true;
    outcome = std::move(out);
    return true;
  } catch (const std::exception&) {
    return false;  // unreadable or partial: recompute
  }
}

}  // namespace evbatch::pipeline
