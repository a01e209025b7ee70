#include "evbatch/pipeline/config.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>

#include "evbatch/core/electors_search.h"
#include "evbatch/eval/json_parse.h"
#include "evbatch/pipeline/file_util.h"

namespace evbatch::pipeline {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Larger config files are refused unread (a config lists models, not data).
constexpr std::uint64_t kMaxConfigBytes = std::uint64_t{64} << 20;

std::string resolve(const std::string& base_dir, const std::string& path) {
  const fs::path p(path);
  return (p.is_absolute() ? p : fs::path(base_dir) / p).lexically_normal().string();
}

const json& require(const json& object, const char* key, const std::string& source,
                    const std::string& path) {
  const auto it = object.find(key);
  if (it == object.end()) throw ConfigError(source, path + "/" + key, "missing");
  return *it;
}

std::string require_string(const json& object, const char* key, const std::string& source,
                           const std::string& path) {
  const json& value = require(object, key, source, path);
  if (!value.is_string() || value.get<std::string>().empty()) {
    throw ConfigError(source, path + "/" + key, "expected a non-empty string");
  }
  return value.get<std::string>();
}

void check_keys(const json& object, std::initializer_list<const char*> allowed,
                const std::string& source, const std::string& path) {
  if (!object.is_object()) throw ConfigError(source, path, "expected an object");
  for (const auto& [key, unused] : object.items()) {
    if (std::none_of(allowed.begin(), allowed.end(), [&](const char* a) { return key == a; })) {
      throw ConfigError(source, path + "/" + key, "unknown key");
    }
  }
}

bool valid_id(const std::string& id) {
  static const std::regex pattern("[A-Za-z0-9._-]+");
  return id.size() <= kMaxModelIdLength && std::regex_match(id, pattern) && id != "." && id != "..";
}

std::string id_rule() {
  return "may use only A-Z a-z 0-9 . _ - and at most " + std::to_string(kMaxModelIdLength) +
         " characters (it names output files, two ids per pair)";
}

// Minimal glob: '*' and '?' in the file-name part only (the folder is literal).
std::vector<std::string> expand_glob(const std::string& pattern) {
  const fs::path p(pattern);
  const fs::path folder = p.parent_path();
  std::string expression;
  for (char c : p.filename().string()) {
    if (c == '*') {
      expression += ".*";
    } else if (c == '?') {
      expression += '.';
    } else if (std::isalnum(static_cast<unsigned char>(c))) {
      expression += c;
    } else {
      expression += '\\';
      expression += c;
    }
  }
  const std::regex re(expression);
  std::vector<std::string> matches;
  std::error_code error;
  for (const auto& entry : fs::directory_iterator(folder, error)) {
    if (entry.is_regular_file() && std::regex_match(entry.path().filename().string(), re)) {
      matches.push_back(entry.path().string());
    }
  }
  std::sort(matches.begin(), matches.end());
  return matches;
}

enum class ErrorPath { kField, kStruct };

// Runs an options struct's validate(); its std::invalid_argument becomes a ConfigError at `path`,
// or with kField at `path` + "/" + the field the message names: its first word, after an
// "<algorithm>: " prefix when there is one (a ": " inside parentheses is not a prefix).
template <class Validate>
void validated(const std::string& source, const std::string& path, Validate&& validate,
               ErrorPath error_path = ErrorPath::kField) {
  try {
    validate();
  } catch (const std::invalid_argument& e) {
    if (error_path == ErrorPath::kStruct) throw ConfigError(source, path, e.what());
    std::string message = e.what();
    const std::size_t colon = message.find(": ");
    if (colon != std::string::npos && colon < message.find('(')) message = message.substr(colon + 2);
    const std::string field = message.substr(0, message.find(' '));
    throw ConfigError(source, path + "/" + field, message);
  }
}

std::string substitute_stem(std::string text, const std::string& stem) {
  const std::string token = "{stem}";
  for (std::size_t at = text.find(token); at != std::string::npos; at = text.find(token)) {
    text.replace(at, token.size(), stem);
  }
  return text;
}

}  // namespace

RunConfig parse_config(const json& j, const std::string& source, const std::string& base_dir) {
  check_keys(j, {"name", "models", "pairs", "output_dir", "cache_dir", "skeleton", "matching",
                 "collection", "eval", "report", "outputs"},
             source, "");
  RunConfig config;
  config.source = source;
  config.name = require_string(j, "name", source, "");
  config.output_dir = resolve(base_dir, require_string(j, "output_dir", source, ""));
  config.cache_dir = j.contains("cache_dir")
                         ? resolve(base_dir, require_string(j, "cache_dir", source, ""))
                         : resolve(config.output_dir, "../cache");
  const json& models = require(j, "models", source, "");
  if (!models.is_array() || models.empty()) {
    throw ConfigError(source, "/models", "expected a non-empty array");
  }
  for (std::size_t i = 0; i < models.size(); ++i) {
    const std::string path = "/models/" + std::to_string(i);
    const json& m = models[i];
    if (m.is_object() && m.contains("glob")) {
      check_keys(m, {"glob", "landmarks", "class"}, source, path);
      const std::string pattern = resolve(base_dir, require_string(m, "glob", source, path));
      const std::vector<std::string> files = expand_glob(pattern);
      if (files.empty()) throw ConfigError(source, path + "/glob", "matches no file: " + pattern);
      const std::string landmarks =
          m.contains("landmarks") ? require_string(m, "landmarks", source, path) : "";
      const std::string model_class =
          m.contains("class") ? require_string(m, "class", source, path) : "default";
      for (const std::string& file : files) {
        const std::string stem = fs::path(file).stem().string();
        if (!valid_id(stem)) {  // the stem becomes the id, which names output files
          throw ConfigError(source, path + "/glob",
                            "'" + file + "' gives the model id '" + stem + "', which " + id_rule());
        }
        config.models.push_back(
            {stem, file, landmarks.empty() ? "" : resolve(base_dir, substitute_stem(landmarks, stem)),
             model_class});
      }
      continue;
    }
    check_keys(m, {"id", "mesh", "landmarks", "class"}, source, path);
    ModelSpec spec;
    spec.id = require_string(m, "id", source, path);
    spec.mesh = resolve(base_dir, require_string(m, "mesh", source, path));
    if (m.contains("landmarks")) {
      spec.landmarks = resolve(base_dir, require_string(m, "landmarks", source, path));
    }
    spec.model_class = m.contains("class") ? require_string(m, "class", source, path) : "default";
    if (!valid_id(spec.id)) {
      throw ConfigError(source, path + "/id", "'" + spec.id + "' " + id_rule());
    }
    config.models.push_back(std::move(spec));
  }
  std::sort(config.models.begin(), config.models.end(),
            [](const ModelSpec& a, const ModelSpec& b) { return a.id < b.id; });
  for (std::size_t i = 1; i < config.models.size(); ++i) {
    if (config.models[i].id == config.models[i - 1].id) {
      throw ConfigError(source, "/models", "duplicate model id '" + config.models[i].id + "'");
    }
  }
  if (j.contains("pairs")) {
    const json& pairs = j["pairs"];
    if (pairs.is_string() && pairs.get<std::string>() == "all") {
      config.pair_selection = PairSelection::kAll;
    } else if (pairs.is_string() && pairs.get<std::string>() == "within_class") {
      config.pair_selection = PairSelection::kWithinClass;
    } else if (pairs.is_array()) {
      // An empty list would select no pair and load no model, and the run would write empty
      // results without a word: almost always a generated config that lost its pairs.
      if (pairs.empty()) {
        throw ConfigError(source, "/pairs",
                          "an empty list selects no pair and no model; list pairs or use \"all\"");
      }
      config.pair_selection = PairSelection::kList;
      std::set<std::string> ids;
      for (const ModelSpec& m : config.models) ids.insert(m.id);
      for (std::size_t i = 0; i < pairs.size(); ++i) {
        const std::string path = "/pairs/" + std::to_string(i);
        const json& p = pairs[i];
        if (!p.is_array() || p.size() != 2 || !p[0].is_string() || !p[1].is_string()) {
          throw ConfigError(source, path, "expected a pair of model ids [\"a\", \"b\"]");
        }
        std::string a = p[0].get<std::string>(), b = p[1].get<std::string>();
        for (const std::string& id : {a, b}) {
          if (ids.count(id) == 0) throw ConfigError(source, path, "unknown model id '" + id + "'");
        }
        if (a == b) throw ConfigError(source, path, "a model is not paired with itself");
        if (b < a) std::swap(a, b);
        config.pair_list.emplace_back(a, b);
      }
      std::sort(config.pair_list.begin(), config.pair_list.end());
      config.pair_list.erase(std::unique(config.pair_list.begin(), config.pair_list.end()),
                             config.pair_list.end());
    } else {
      throw ConfigError(source, "/pairs", "expected \"all\", \"within_class\" or a list of id pairs");
    }
  }
  if (j.contains("skeleton")) read_options(j["skeleton"], source, "/skeleton", config.skeleton);
  if (j.contains("matching")) {
    read_options(j["matching"], source, "/matching", config.matching);
    // The assignment baseline keeps the search's T1 bound unless the config sets its own.
    const json& m = j["matching"];
    if (m.is_object() && m.contains("search") && m["search"].contains("epsilon_c") &&
        !(m.contains("assignment") && m["assignment"].contains("epsilon_c"))) {
      config.matching.assignment.epsilon_c = config.matching.search.epsilon_c;
    }
  }
  // Out-of-range extraction options would fail every model one by one, and search options every
  // pair: say so once, up front.
  validated(source, "/skeleton", [&] { config.skeleton.validate(); });
  validated(source, "/skeleton/repair", [&] { config.skeleton.extraction.repair.validate(); },
            ErrorPath::kStruct);
  validated(source, "/skeleton/remesh", [&] { config.skeleton.extraction.remesh.validate(); },
            ErrorPath::kStruct);
  validated(source, "/skeleton/display", [&] { config.skeleton.extraction.display.validate(); },
            ErrorPath::kStruct);
  validated(source, "/matching/search", [&] { config.matching.search.validate(); },
            ErrorPath::kStruct);
  validated(source, "/matching/adaptive", [&] { config.matching.adaptive.validate(); },
            ErrorPath::kStruct);
  validated(source, "/matching/refine_siblings", [&] { config.matching.refine_siblings.validate(); });
  validated(source, "/matching/mirror_flips", [&] { config.matching.mirror_flips.validate(); });
  validated(source, "/skeleton/simplify", [&] { config.skeleton.simplify.validate(); });
  validated(source, "/skeleton/features/chirality",
            [&] { config.skeleton.features.chirality.validate(); });
  validated(source, "/skeleton/features/mds", [&] { config.skeleton.features.mds.validate(); });
  validated(source, "/skeleton/features", [&] { config.skeleton.features.validate(); });
  validated(source, "/matching/voting", [&] { config.matching.voting.validate(); });
  validated(source, "/matching/assignment", [&] { config.matching.assignment.validate(); });
  if (j.contains("collection")) read_options(j["collection"], source, "/collection", config.collection);
  validated(source, "/collection", [&] { config.collection.consistency.validate(); });
  if (j.contains("eval")) read_options(j["eval"], source, "/eval", config.eval);
  validated(source, "/eval", [&] { config.eval.validate(); });
  if (j.contains("report")) read_options(j["report"], source, "/report", config.report);
  if (j.contains("outputs")) read_options(j["outputs"], source, "/outputs", config.outputs);
  validated(source, "/outputs", [&] { config.outputs.validate(); });
  return config;
}

RunConfig load_config(const std::string& path) {
  std::string text;
  try {
    text = read_file(path, kMaxConfigBytes);
  } catch (const std::exception& e) {
    throw ConfigError(path, "", std::string("cannot read the config file: ") + e.what());
  }
  json j;
  try {
    j = eval::parse_json_strict(text, path);
  } catch (const eval::JsonParseError& e) {
    throw ConfigError(path, e.path(), "invalid JSON: " + e.message());
  }
  const std::string base_dir = fs::absolute(fs::path(path)).parent_path().string();
  return parse_config(j, path, base_dir);
}

bool writes_pair_files(const RunConfig& config) {
  return static_cast<long long>(config.models.size()) <= config.outputs.pair_files_max_models;
}

std::vector<std::pair<int, int>> select_pairs(const RunConfig& config) {
  std::vector<std::pair<int, int>> pairs;
  const int n = static_cast<int>(config.models.size());
  std::map<std::string, int> index;
  for (int i = 0; i < n; ++i) index[config.models[i].id] = i;
  if (config.pair_selection == PairSelection::kList) {
    for (const auto& [a, b] : config.pair_list) pairs.emplace_back(index.at(a), index.at(b));
    std::sort(pairs.begin(), pairs.end());
    return pairs;
  }
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      if (config.pair_selection == PairSelection::kWithinClass &&
          config.models[i].model_class != config.models[j].model_class) {
        continue;
      }
      pairs.emplace_back(i, j);
    }
  }
  return pairs;
}

std::vector<int> models_to_prepare(const RunConfig& config,
                                   const std::vector<std::pair<int, int>>& pairs) {
  std::vector<char> needed(config.models.size(), config.pair_selection != PairSelection::kList);
  for (const auto& [a, b] : pairs) needed[a] = needed[b] = 1;
  std::vector<int> models;
  for (int m = 0; m < static_cast<int>(config.models.size()); ++m) {
    if (needed[m]) models.push_back(m);
  }
  return models;
}

}  // namespace evbatch::pipeline
