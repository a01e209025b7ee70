#include "evbatch/pipeline/pair_stage.h"

#include <chrono>
#include <filesystem>

#include "evbatch/core/match_feature_graphs.h"
#include "evbatch/eval/score_pair.h"
#include "evbatch/pipeline/content_hash.h"
#include "evbatch/pipeline/file_util.h"
#include "evbatch/pipeline/run_files.h"

namespace evbatch::pipeline {
using nlohmann::json;

namespace {

eval::PairSide pair_side(const PreparedModel& m) {
  eval::PairSide side;
  side.id = m.spec.id;
  side.model_class = m.spec.model_class;
  for (int f = 0; f < m.features.size(); ++f) {
    const auto p = m.features.position.col(f);
    const auto e = m.features.embedded.col(f);
    side.features.push_back({m.features.kind[f],
                             {p.x(), p.y(), p.z()},
                             {e.x(), e.y(), e.z()},
                             m.features.radius[f],
                             m.features.centricity[f],
                             m.features.chirality.empty() ? 0.0 : m.features.chirality[f],
                             m.labels[f]});
  }
  return side;
}

}  // namespace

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
  if (!a.ok || !b.ok) {
    out.error = "model " + (a.ok ? b.spec.id : a.spec.id) + " failed";
    return out;
  }
  const std::string fingerprint = pair_fingerprint(a, b, config);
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
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  eval::PairFile file;
  file.fingerprint = fingerprint;
  file.a = pair_side(a);
  file.b = pair_side(b);
  file.scored = a.has_ground_truth && b.has_ground_truth;
  file.electors = match.search.electors;
  file.mirror_electors = match.search.mirror_electors;
  file.tree_nodes = match.search.tree_nodes;
  file.truncated = match.search.truncated;
  file.truncation_reason = match.search.truncation_reason;
  file.search = {match.search_step, match.epsilon_c_used, match.epsilon_rd_used,
                 match.elector_min_level_used};
  auto add_method = [&](eval::Method method, const std::vector<MatchedPair>& pairs) {
    std::vector<std::pair<int, int>> returned;
    for (const MatchedPair& m : pairs) returned.emplace_back(m.p, m.q);
    const eval::PairScore score = eval::score_pair(a.labels, b.labels, returned);
    eval::PairMethodResult& result = file.methods[method];
    for (std::size_t i = 0; i < pairs.size(); ++i) {
      result.pairs.push_back({pairs[i].p, pairs[i].q, pairs[i].votes,
                              pair_confidence(match, nq, pairs[i]), a.labels[pairs[i].p],
                              b.labels[pairs[i].q],
                              file.scored ? score.verdicts[i] : eval::Verdict::kNotJudged});
    }
    if (file.scored) result.counts = score.counts;
    return &result;
  };
  eval::PairMethodResult* voting = add_method(eval::Method::kElectorsVoting, match.electors_voting.pairs);
  if (config.matching.refine_siblings.enabled) {
    voting->refine_siblings = eval::PairMethodResult::Refinement{
        match.refinement.groups, match.refinement.groups_changed, match.refinement.pairs_changed};
  }
  if (config.matching.mirror_flips.enabled) {
    voting->mirror_flips =
        eval::PairMethodResult::MirrorFlips{match.mirror_flips.candidates, match.mirror_flips.flips};
  }
  if (config.matching.run_best_elector) add_method(eval::Method::kBestElector, match.best_elector);
  if (config.matching.run_assignment) add_method(eval::Method::kAssignment, match.assignment.pairs);
  for (const LevelStatistics& s : match.search.levels) {
    if (s.candidates != 0 || s.tree_nodes != 0) file.levels.push_back(s);
  }
  file.votes.assign(static_cast<std::size_t>(np), std::vector<std::int64_t>(static_cast<std::size_t>(nq)));
  for (int p = 0; p < np; ++p)
    for (int q = 0; q < nq; ++q)
      file.votes[p][q] = match.search.votes[static_cast<std::size_t>(p) * nq + q];

  out.ok = true;
  out.match_seconds = seconds;
  out.file = std::move(file);
  return out;
}

bool load_pair_outcome(const std::string& path, const std::string& fingerprint, int sequence,
                       PairOutcome& outcome) {
  std::optional<eval::PairFile> file = read_pair_file_if_current(path, fingerprint);
  if (!file) return false;
  outcome = PairOutcome{};
  outcome.sequence = sequence;
  outcome.a = file->a.id;
  outcome.b = file->b.id;
  outcome.ok = true;
  outcome.file = std::move(file);
  return true;
}

}  // namespace evbatch::pipeline
