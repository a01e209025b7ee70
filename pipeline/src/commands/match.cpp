// evbatch match A B: electors voting between two meshes, printed as JSON.
#include <CLI/CLI.hpp>
#include <charconv>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "evbatch/core/match_feature_graphs.h"
#include "evbatch/pipeline/file_util.h"

namespace evbatch::pipeline::commands {

namespace {

// A whole decimal number 0 <= value <= INT_MAX, nothing else.
bool parse_feature_index(const std::string& text, int* value) {
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), *value);
  return error == std::errc() && end == text.data() + text.size() && *value >= 0;
}

// --require P:Q as a feature pair; UsageError naming the argument otherwise.
FeaturePair required_pair(const std::string& text) {
  const auto colon = text.find(':');
  if (colon == std::string::npos) throw UsageError("--require expects P:Q, got '" + text + "'");
  int p = -1, q = -1;
  if (!parse_feature_index(text.substr(0, colon), &p) ||
      !parse_feature_index(text.substr(colon + 1), &q)) {
    throw UsageError("--require expects P:Q with feature indices >= 0, got '" + text + "'");
  }
  return {p, q};
}

}  // namespace

void add_match(CLI::App& app, MatchCommand& c) {
  c.app = app.add_subcommand("match", "match two meshes directly and print the correspondence");
  c.app->add_option("mesh_a", c.mesh_a, "first mesh")->required()->check(CLI::ExistingFile);
  c.app->add_option("mesh_b", c.mesh_b, "second mesh")->required()->check(CLI::ExistingFile);
  c.app->add_option("--config", c.config, "take skeleton and matching options from a run config");
  c.app->add_option("--out", c.out, "also write the result as JSON");
  add_cache_options(*c.app, c.cache);
  c.app->add_option("--require", c.required_pairs,
                    "feature pair P:Q (feature indices) that every elector must contain (§6)");
}

int run_match(const MatchCommand& c, const std::string& executable) {
  std::vector<FeaturePair> required;
  for (const std::string& text : c.required_pairs) required.push_back(required_pair(text));
  DirectContext direct = direct_context(c.config, c.cache);
  MatchingOptions& matching = direct.config.matching;
  matching.search.required_pairs.insert(matching.search.required_pairs.end(), required.begin(),
                                        required.end());
  const PreparedModel a = prepare_direct(c.mesh_a, direct, executable);
  const PreparedModel b = prepare_direct(c.mesh_b, direct, executable);
  const MatchResult r = match_feature_graphs(a.features, b.features, matching);
  nlohmann::json pairs = nlohmann::json::array();
  for (const MatchedPair& m : r.electors_voting.pairs) {
    pairs.push_back({{"p", m.p}, {"q", m.q}, {"votes", m.votes},
                     {"kind", feature_kind_name(a.features.kind[m.p])}});
  }
  const nlohmann::json out = {{"a", c.mesh_a}, {"b", c.mesh_b}, {"features_a", a.features.size()},
                              {"features_b", b.features.size()}, {"electors", r.search.electors},
                              {"truncated", r.search.truncated}, {"pairs", pairs}};
  std::printf("%s\n", out.dump(1).c_str());
  if (!c.out.empty()) write_file_atomic(c.out, out.dump(1) + "\n");
  return 0;
}

}  // namespace evbatch::pipeline::commands
