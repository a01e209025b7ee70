#include "evbatch/eval/run_files.h"

#include <stdexcept>

namespace evbatch::eval {
using nlohmann::json;

namespace {

json ratio_json(const std::optional<double>& value) { return value ? json(*value) : json(nullptr); }

std::optional<double> ratio_from_json(const json& value) {
  return value.is_null() ? std::nullopt : std::optional<double>(value.get<double>());
}

// Throws unless `j` is an object whose "format" is `format` (a `what` of evbatch).
void check_format(const json& j, const char* format, const std::string& source, const char* what) {
  if (!j.is_object() || j.value("format", "") != format) {
    throw std::runtime_error(source + ": not an evbatch " + what);
  }
}

// Runs `read`, turning a JSON access error into one that names `source`.
template <typename Read>
auto reading(const std::string& source, Read&& read) {
  try {
    return read();
  } catch (const json::exception& e) {
    throw std::runtime_error(source + ": " + e.what());
  }
}

FeatureKind feature_kind_from_name(const std::string& name, const std::string& source) {
  if (name == feature_kind_name(FeatureKind::kJunction)) return FeatureKind::kJunction;
  if (name == feature_kind_name(FeatureKind::kTerminal)) return FeatureKind::kTerminal;
  throw std::runtime_error(source + ": unknown feature kind '" + name + "'");
}

Method method_of(const std::string& text, const std::string& source) {
  const std::optional<Method> m = method_from_name(text);
  if (!m) throw std::runtime_error(source + ": unknown method '" + text + "' (" + method_names() + ")");
  return *m;
}

std::array<double, 3> point_from_json(const json& j) {
  return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()};
}

json side_to_json(const PairSide& side) {
  json features = json::array();
  for (std::size_t f = 0; f < side.features.size(); ++f) {
    const PairFeature& x = side.features[f];
    features.push_back({{"index", f},
                        {"kind", feature_kind_name(x.kind)},
                        {"position", x.position},
                        {"embedded", x.embedded},
                        {"radius", x.radius},
                        {"centricity", x.centricity},
                        {"chirality", x.chirality},
                        {"label", x.label}});
  }
  return {{"id", side.id}, {"class", side.model_class}, {"features", features}};
}

PairSide side_from_json(const json& j, const std::string& source) {
  PairSide side;
  side.id = j.at("id").get<std::string>();
  side.model_class = j.at("class").get<std::string>();
  for (const json& f : j.at("features")) {
    PairFeature x;
    x.kind = feature_kind_from_name(f.at("kind").get<std::string>(), source);
    x.position = point_from_json(f.at("position"));
    x.embedded = point_from_json(f.at("embedded"));
    x.radius = f.at("radius").get<double>();
    x.centricity = f.at("centricity").get<double>();
    x.chirality = f.value("chirality", 0.0);
    x.label = f.at("label").get<std::string>();
    side.features.push_back(std::move(x));
  }
  return side;
}

// A method's returned pairs (PairMatch, with "votes") or the collection stage's
// (CollectionMatch, with "support"): the same members but for that count.
template <class Match>
json matches_to_json(const std::vector<Match>& pairs, std::int64_t Match::*count, const char* count_name) {
  json list = json::array();
  for (const Match& m : pairs) {
    list.push_back({{"p", m.p},
                    {"q", m.q},
                    {count_name, m.*count},
                    {"confidence", m.confidence},
                    {"label_a", m.label_a},
                    {"label_b", m.label_b},
                    {"verdict", verdict_name(m.verdict)}});
  }
  return list;
}

template <class Match>
std::vector<Match> matches_from_json(const json& list, std::int64_t Match::*count, const char* count_name) {
  std::vector<Match> out;
  for (const json& j : list) {
    Match m;
    m.p = j.at("p").get<int>();
    m.q = j.at("q").get<int>();
    m.*count = j.at(count_name).get<std::int64_t>();
    m.confidence = j.at("confidence").get<double>();
    m.label_a = j.at("label_a").get<std::string>();
    m.label_b = j.at("label_b").get<std::string>();
    m.verdict = verdict_from_name(j.at("verdict").get<std::string>());
    out.push_back(std::move(m));
  }
  return out;
}

json level_to_json(const LevelStatistics& s) {
  json out = {{"level", s.level},
              {"candidates", s.candidates},
              {"t4_degenerate", s.t4_degenerate},
              {"tree_nodes", s.tree_nodes},
              {"pairs_in_sets", s.pairs_in_sets},
              {"correct_pairs", s.correct_pairs}};
  for (int t = 0; t < kPruningTestCount; ++t) {
    out[std::string("rejected_") + pruning_test_name(static_cast<PruningTest>(t))] = s.rejected[t];
  }
  return out;
}

LevelStatistics level_from_json(const json& j) {
  LevelStatistics s;
  s.level = j.at("level").get<int>();
  s.candidates = j.at("candidates").get<std::int64_t>();
  for (int t = 0; t < kPruningTestCount; ++t) {
    s.rejected[t] =
        j.at(std::string("rejected_") + pruning_test_name(static_cast<PruningTest>(t))).get<std::int64_t>();
  }
  s.t4_degenerate = j.at("t4_degenerate").get<std::int64_t>();
  s.tree_nodes = j.at("tree_nodes").get<std::int64_t>();
  s.pairs_in_sets = j.at("pairs_in_sets").get<std::int64_t>();
  s.correct_pairs = j.at("correct_pairs").get<std::int64_t>();
  return s;
}

json pooled_to_json(const PooledFigures& figures) {
  json out = counts_to_json(figures.counts);
  out["pairs"] = figures.pairs;
  return out;
}

PooledFigures pooled_from_json(const json& j, const std::string& source) {
  return {counts_from_json(j, source), j.at("pairs").get<long>()};
}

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

const char* verdict_name(Verdict verdict) {
  switch (verdict) {
    case Verdict::kCorrect: return "correct";
    case Verdict::kWrong: return "wrong";
    case Verdict::kNotJudged: return "not_judged";
  }
  return "";
}

Verdict verdict_from_name(const std::string& name) {
  if (name == "correct") return Verdict::kCorrect;
  if (name == "wrong") return Verdict::kWrong;
  if (name == "not_judged") return Verdict::kNotJudged;
  throw std::runtime_error("unknown verdict '" + name + "'");
}

json counts_to_json(const MatchCounts& c) {
  return {{"correct", c.correct},
          {"judged", c.judged},
          {"returned", c.returned},
          {"ground_truth", c.ground_truth},
          {"precision", ratio_json(c.precision())},
          {"recall", ratio_json(c.recall())},
          {"strict_precision", ratio_json(c.strict_precision())}};
}

MatchCounts counts_from_json(const json& j, const std::string& source) {
  return reading(source, [&] {
    MatchCounts c;
    c.correct = j.at("correct").get<long>();
    c.judged = j.at("judged").get<long>();
    c.returned = j.at("returned").get<long>();
    c.ground_truth = j.at("ground_truth").get<long>();
    return c;
  });
}

// ---- pair files ---------------------------------------------------------------------------------

int PairSide::junction_count() const {
  int n = 0;
  for (const PairFeature& f : features) n += f.kind == FeatureKind::kJunction ? 1 : 0;
  return n;
}

std::vector<std::string> PairSide::labels() const {
  std::vector<std::string> out;
  out.reserve(features.size());
  for (const PairFeature& f : features) out.push_back(f.label);
  return out;
}

const PairMethodResult* PairFile::method(Method m) const {
  const auto it = methods.find(m);
  return it == methods.end() ? nullptr : &it->second;
}

json to_json(const PairFile& file) {
  json methods = json::object();
  for (const auto& [method, result] : file.methods) {
    json entry = {{"pairs", matches_to_json(result.pairs, &PairMatch::votes, "votes")}};
    if (result.counts) entry["counts"] = counts_to_json(*result.counts);
    if (result.refine_siblings) {
      entry["refine_siblings"] = {{"groups", result.refine_siblings->groups},
                                  {"groups_changed", result.refine_siblings->groups_changed},
                                  {"pairs_changed", result.refine_siblings->pairs_changed}};
    }
    if (result.mirror_flips) {
      entry["mirror_flips"] = {{"candidates", result.mirror_flips->candidates},
                               {"flips", result.mirror_flips->flips}};
    }
    methods[name(method)] = std::move(entry);
  }
  json levels = json::array();
  for (const LevelStatistics& s : file.levels) levels.push_back(level_to_json(s));
  return {{"format", PairFile::kFormat},
          {"version", PairFile::kVersion},
          {"fingerprint", file.fingerprint},
          {"a", side_to_json(file.a)},
          {"b", side_to_json(file.b)},
          {"scored", file.scored},
          {"electors", file.electors},
          {"mirror_electors", file.mirror_electors},
          {"tree_nodes", file.tree_nodes},
          {"truncated", file.truncated},
          {"truncation_reason", file.truncation_reason},
          {"search",
           {{"step", file.search.step},
            {"epsilon_c", file.search.epsilon_c},
            {"epsilon_rd", file.search.epsilon_rd},
            {"elector_min_level", file.search.elector_min_level}}},
          {"methods", methods},
          {"levels", levels},
          {"votes", file.votes}};
}

PairFile pair_file_from_json(const json& j, const std::string& source) {
  return reading(source, [&] {
    check_format(j, PairFile::kFormat, source, "pair file");
    PairFile file;
    file.fingerprint = j.at("fingerprint").get<std::string>();
    file.a = side_from_json(j.at("a"), source);
    file.b = side_from_json(j.at("b"), source);
    file.scored = j.at("scored").get<bool>();
    file.electors = j.at("electors").get<std::int64_t>();
    file.mirror_electors = j.value("mirror_electors", std::int64_t{0});
    file.tree_nodes = j.at("tree_nodes").get<std::int64_t>();
    file.truncated = j.at("truncated").get<bool>();
    file.truncation_reason = j.at("truncation_reason").get<std::string>();
    const json& search = j.at("search");
    file.search.step = search.at("step").get<int>();
    file.search.epsilon_c = search.at("epsilon_c").get<double>();
    file.search.epsilon_rd = search.at("epsilon_rd").get<double>();
    file.search.elector_min_level = search.at("elector_min_level").get<int>();
    for (const auto& [key, entry] : j.at("methods").items()) {
      PairMethodResult& result = file.methods[method_of(key, source)];
      result.pairs = matches_from_json(entry.at("pairs"), &PairMatch::votes, "votes");
      if (entry.contains("counts")) result.counts = counts_from_json(entry.at("counts"), source);
      if (entry.contains("refine_siblings")) {
        const json& r = entry.at("refine_siblings");
        result.refine_siblings = PairMethodResult::Refinement{
            r.at("groups").get<int>(), r.at("groups_changed").get<int>(), r.at("pairs_changed").get<int>()};
      }
      if (entry.contains("mirror_flips")) {
        const json& r = entry.at("mirror_flips");
        result.mirror_flips =
            PairMethodResult::MirrorFlips{r.at("candidates").get<int>(), r.at("flips").get<int>()};
      }
    }
    for (const json& level : j.at("levels")) file.levels.push_back(level_from_json(level));
    file.votes = j.at("votes").get<std::vector<std::vector<std::int64_t>>>();
    return file;
  });
}

// ---- models.json --------------------------------------------------------------------------------

json to_json(const ModelRecord& r) {
  json out = {{"id", r.id}, {"class", r.model_class}, {"mesh", r.mesh}, {"ok", r.ok}};
  if (!r.ok) {
    out["stage"] = r.stage;
    out["reason"] = r.reason;
    return out;
  }
  const ModelRecord::Simplification& s = r.simplification;
  out["extraction"] = r.extraction;
  out["skeleton_cache_key"] = r.skeleton_cache_key;
  out["raw_skeleton_nodes"] = r.raw_skeleton_nodes;
  out["simplification"] = {{"junctions_before", s.junctions_before},
                           {"terminals_before", s.terminals_before},
                           {"junctions_after", s.junctions_after},
                           {"terminals_after", s.terminals_after},
                           {"branches_pruned", s.branches_pruned},
                           {"junctions_merged", s.junctions_merged},
                           {"clusters_collapsed", s.clusters_collapsed},
                           {"components_before", s.components_before},
                           {"girdle_pairs_kept", s.girdle_pairs_kept},
                           {"cycles_broken", s.cycles_broken}};
  out["features"] = r.features;
  out["junctions"] = r.junctions;
  out["mds"] = {{"iterations", r.mds.iterations},
                {"converged", r.mds.converged},
                {"initial_stress", r.mds.initial_stress},
                {"final_stress", r.mds.final_stress}};
  out["ground_truth"] = r.ground_truth;
  out["labelled_features"] = r.labelled_features;
  out["landmarks"] = r.landmarks;
  out["coverage"] = ratio_json(r.coverage);
  return out;
}

ModelRecord model_record_from_json(const json& j, const std::string& source) {
  return reading(source, [&] {
    ModelRecord r;
    r.id = j.at("id").get<std::string>();
    r.model_class = j.at("class").get<std::string>();
    r.mesh = j.at("mesh").get<std::string>();
    r.ok = j.at("ok").get<bool>();
    if (!r.ok) {
      r.stage = j.at("stage").get<std::string>();
      r.reason = j.at("reason").get<std::string>();
      return r;
    }
    r.extraction = j.at("extraction");
    r.skeleton_cache_key = j.at("skeleton_cache_key").get<std::string>();
    r.raw_skeleton_nodes = j.at("raw_skeleton_nodes").get<int>();
    const json& s = j.at("simplification");
    ModelRecord::Simplification& t = r.simplification;
    t.junctions_before = s.at("junctions_before").get<int>();
    t.terminals_before = s.at("terminals_before").get<int>();
    t.junctions_after = s.at("junctions_after").get<int>();
    t.terminals_after = s.at("terminals_after").get<int>();
    t.branches_pruned = s.at("branches_pruned").get<int>();
    t.junctions_merged = s.at("junctions_merged").get<int>();
    t.clusters_collapsed = s.at("clusters_collapsed").get<int>();
    t.components_before = s.at("components_before").get<int>();
    t.girdle_pairs_kept = s.at("girdle_pairs_kept").get<int>();
    t.cycles_broken = s.at("cycles_broken").get<int>();
    r.features = j.at("features").get<int>();
    r.junctions = j.at("junctions").get<int>();
    const json& mds = j.at("mds");
    r.mds.iterations = mds.at("iterations").get<int>();
    r.mds.converged = mds.at("converged").get<bool>();
    r.mds.initial_stress = mds.at("initial_stress").get<double>();
    r.mds.final_stress = mds.at("final_stress").get<double>();
    r.ground_truth = j.at("ground_truth").get<bool>();
    r.labelled_features = j.at("labelled_features").get<int>();
    r.landmarks = j.at("landmarks").get<int>();
    r.coverage = ratio_from_json(j.at("coverage"));
    return r;
  });
}

std::string models_file_text(const std::vector<ModelRecord>& records) {
  json list = json::array();
  for (const ModelRecord& r : records) list.push_back(to_json(r));
  return list.dump(1) + "\n";
}

std::vector<ModelRecord> models_file_from_json(const json& j, const std::string& source) {
  if (!j.is_array()) throw std::runtime_error(source + ": expected an array of models");
  std::vector<ModelRecord> out;
  for (std::size_t k = 0; k < j.size(); ++k) {
    out.push_back(model_record_from_json(j[k], source + ": model " + std::to_string(k)));
  }
  return out;
}

// ---- collection.json ----------------------------------------------------------------------------

json to_json(const CollectionEntry& e) {
  json out = {{"a", e.a},
              {"b", e.b},
              {"scored", e.scored},
              {"kept", e.kept},
              {"composed_paths", e.composed_paths},
              {"pairs", matches_to_json(e.pairs, &CollectionMatch::support, "support")}};
  if (e.counts) out["counts"] = counts_to_json(*e.counts);
  return out;
}

CollectionEntry collection_entry_from_json(const json& j, const std::string& source) {
  return reading(source, [&] {
    CollectionEntry e;
    e.a = j.at("a").get<std::string>();
    e.b = j.at("b").get<std::string>();
    e.scored = j.at("scored").get<bool>();
    e.kept = j.at("kept").get<int>();
    e.composed_paths = j.at("composed_paths").get<int>();
    e.pairs = matches_from_json(j.at("pairs"), &CollectionMatch::support, "support");
    if (j.contains("counts")) e.counts = counts_from_json(j.at("counts"), source);
    return e;
  });
}

// nlohmann's dump(1) of the whole file, in its (sorted) key order: format, options, pairs,
// pairs_changed, version, each value as dump(1) writes it at its depth.
CollectionFileWriter::CollectionFileWriter(const json& options)
    : text_(std::string("{\n \"format\": \"") + CollectionFile::kFormat + "\",\n \"options\": " +
            indented(options.dump(1), 1, false) + ",\n \"pairs\": [") {}

void CollectionFileWriter::add(const CollectionEntry& entry) {
  text_ += first_ ? "\n" : ",\n";
  text_ += indented(to_json(entry).dump(1), 2);
  first_ = false;
}

std::string CollectionFileWriter::finish(int pairs_changed) {
  text_ += first_ ? "]" : "\n ]";
  text_ += ",\n \"pairs_changed\": " + std::to_string(pairs_changed) + ",\n \"version\": " +
           std::to_string(CollectionFile::kVersion) + "\n}\n";
  return std::move(text_);
}

json to_json(const CollectionFile& file) {
  json pairs = json::array();
  for (const CollectionEntry& e : file.pairs) pairs.push_back(to_json(e));
  return {{"format", CollectionFile::kFormat},
          {"version", CollectionFile::kVersion},
          {"options", file.options},
          {"pairs", pairs},
          {"pairs_changed", file.pairs_changed}};
}

CollectionFile collection_file_from_json(const json& j, const std::string& source) {
  return reading(source, [&] {
    check_format(j, CollectionFile::kFormat, source, "collection file");
    CollectionFile file;
    file.options = j.at("options");
    for (const json& e : j.at("pairs")) file.pairs.push_back(collection_entry_from_json(e, source));
    file.pairs_changed = j.at("pairs_changed").get<int>();
    return file;
  });
}

// ---- summary.json -------------------------------------------------------------------------------

json to_json(const Summary& s) {
  json methods = json::object();
  for (const auto& [m, figures] : s.methods) {
    json entry = pooled_to_json(figures.pooled);
    entry["empty_pairs"] = figures.empty_pairs;
    if (!figures.confidence_curve.empty()) {
      json curve = json::array();
      for (const MethodSummary::CurvePoint& p : figures.confidence_curve) {
        curve.push_back({{"threshold", p.threshold},
                         {"kept", p.kept},
                         {"precision", ratio_json(p.precision)},
                         {"recall", ratio_json(p.recall)}});
      }
      entry["confidence_curve"] = std::move(curve);
    }
    methods[m] = std::move(entry);
  }
  json classes = json::object();
  for (const auto& [key, by_method] : s.classes) {
    for (const auto& [m, figures] : by_method) classes[key][m] = pooled_to_json(figures);
  }
  json failed_pairs = json::array();
  for (const Summary::FailedPair& f : s.failed_pairs) {
    failed_pairs.push_back({{"a", f.a}, {"b", f.b}, {"reason", f.reason}});
  }
  json failed_models = json::array();
  for (const Summary::FailedModel& f : s.failed_models) {
    failed_models.push_back({{"id", f.id}, {"stage", f.stage}, {"reason", f.reason}});
  }
  json steps = json::object();
  for (const auto& [step, count] : s.search_steps) steps[std::to_string(step)] = count;
  json out = counts_to_json(s.counts);
  out["method"] = name(s.method);
  out["name"] = s.name;
  out["scored_pairs"] = s.scored_pairs;
  out["pairs"] = s.pairs;
  out["pairs_matched"] = s.pairs_matched;
  out["pairs_resumed"] = s.pairs_resumed;
  out["failed_pairs"] = failed_pairs;
  out["models"] = s.models;
  out["failed_models"] = failed_models;
  out["methods"] = methods;
  out["classes"] = classes;
  out["empty_pairs"] = s.empty_pairs;
  out["search_steps"] = steps;
  out["coverage"] = {{"models", s.coverage.models},
                     {"landmarks", s.coverage.landmarks},
                     {"labelled", s.coverage.labelled},
                     {"share", ratio_json(s.coverage.share())},
                     {"labelled_per_model", ratio_json(s.coverage.labelled_per_model())}};
  out["extractions"] = s.extractions;
  out["cache_hits"] = s.cache_hits;
  out["electors"] = s.electors;
  out["truncated_pairs"] = s.truncated_pairs;
  out["threads"] = s.threads;
  out["timings_seconds"] = s.timings_seconds;
  if (s.collection_pairs_changed) out["collection_pairs_changed"] = *s.collection_pairs_changed;
  out["options"] = s.options;
  return out;
}

Summary summary_from_json(const json& j, const std::string& source) {
  return reading(source, [&] {
    if (!j.is_object()) throw std::runtime_error(source + ": expected an object");
    Summary s;
    s.counts = counts_from_json(j, source);
    s.method = method_of(j.at("method").get<std::string>(), source);
    s.name = j.at("name").get<std::string>();
    s.scored_pairs = j.at("scored_pairs").get<long>();
    s.pairs = j.at("pairs").get<int>();
    s.pairs_matched = j.at("pairs_matched").get<int>();
    s.pairs_resumed = j.at("pairs_resumed").get<int>();
    for (const json& f : j.at("failed_pairs")) {
      s.failed_pairs.push_back(
          {f.at("a").get<std::string>(), f.at("b").get<std::string>(), f.at("reason").get<std::string>()});
    }
    s.models = j.at("models").get<int>();
    for (const json& f : j.at("failed_models")) {
      s.failed_models.push_back({f.at("id").get<std::string>(), f.at("stage").get<std::string>(),
                                 f.at("reason").get<std::string>()});
    }
    for (const auto& [m, entry] : j.at("methods").items()) {
      MethodSummary& figures = s.methods[m];
      figures.pooled = pooled_from_json(entry, source);
      figures.empty_pairs = entry.at("empty_pairs").get<long>();
      if (entry.contains("confidence_curve")) {
        for (const json& p : entry.at("confidence_curve")) {
          figures.confidence_curve.push_back({p.at("threshold").get<double>(), p.at("kept").get<long>(),
                                              ratio_from_json(p.at("precision")),
                                              ratio_from_json(p.at("recall"))});
        }
      }
    }
    for (const auto& [key, by_method] : j.at("classes").items()) {
      for (const auto& [m, entry] : by_method.items()) s.classes[key][m] = pooled_from_json(entry, source);
    }
    s.empty_pairs = j.at("empty_pairs").get<std::vector<std::string>>();
    for (const auto& [step, count] : j.at("search_steps").items()) {
      s.search_steps[std::stoi(step)] = count.get<int>();
    }
    const json& coverage = j.at("coverage");
    s.coverage.models = coverage.at("models").get<int>();
    s.coverage.landmarks = coverage.at("landmarks").get<long>();
    s.coverage.labelled = coverage.at("labelled").get<long>();
    s.extractions = j.at("extractions").get<int>();
    s.cache_hits = j.at("cache_hits").get<int>();
    s.electors = j.at("electors").get<std::int64_t>();
    s.truncated_pairs = j.at("truncated_pairs").get<int>();
    s.threads = j.at("threads").get<int>();
    s.timings_seconds = j.at("timings_seconds");
    if (j.contains("collection_pairs_changed")) {
      s.collection_pairs_changed = j.at("collection_pairs_changed").get<int>();
    }
    s.options = j.at("options");
    return s;
  });
}

std::string summary_file_text(const Summary& summary) { return to_json(summary).dump(2) + "\n"; }

}  // namespace evbatch::eval
