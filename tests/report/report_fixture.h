#pragma once
// The report suites' view of a run folder: a RunView read from a run's files (what the pipeline
// holds in memory), and a helper that renders it into <dir>/report/ so the tests and the driver
// can look at real files.

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>

#include "evbatch/eval/render_report.h"
#include "evbatch/eval/run_files.h"

namespace evbatch::eval::testing {

inline nlohmann::json read_json_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot open");
  std::stringstream text;
  text << in.rdbuf();
  try {
    return nlohmann::json::parse(text.str());
  } catch (const std::exception& e) {
    throw std::runtime_error(path.string() + ": " + e.what());
  }
}

// summary.json, models.json, collection.json (when present), skeletons/<id>.json and
// .display.json, and the pair files of `dir`.
inline RunView load_run_view(const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  RunView view;
  view.summary = summary_from_json(read_json_file(dir / "summary.json"), (dir / "summary.json").string());
  view.models = models_file_from_json(read_json_file(dir / "models.json"), (dir / "models.json").string());
  if (fs::exists(dir / "collection.json")) {
    view.collection_pairs = collection_pairs_of(
        collection_file_from_json(read_json_file(dir / "collection.json"), "collection.json"));
  }
  for (const ModelRecord& m : view.models) {
    const fs::path skeleton = dir / "skeletons" / (m.id + ".json");
    if (fs::exists(skeleton)) view.skeletons[m.id] = read_json_file(skeleton);
    const fs::path display = dir / "skeletons" / (m.id + ".display.json");
    if (!fs::exists(display)) continue;
    view.displays[m.id] = display_from_json(read_json_file(display), display.string());
  }
  view.load_pair = [dir](const std::string& name) {
    return pair_file_from_json(read_json_file(dir / name), (dir / name).string());
  };
  if (fs::is_directory(dir / "pairs")) {
    for (const auto& entry : fs::directory_iterator(dir / "pairs")) {
      if (!entry.is_regular_file() || entry.path().extension() != ".json") continue;
      const std::string name = "pairs/" + entry.path().filename().string();
      const PairFile pair = view.load_pair(name);
      const auto found = view.collection_pairs.find(pair.a.id + "|" + pair.b.id);
      view.pairs.push_back(report_pair_of(
          name, pair, found != view.collection_pairs.end() ? &found->second : nullptr));
    }
  }
  return view;
}

// Renders the run in `dir` and writes <dir>/report/ (replacing an older one).
inline ReportResult write_html_report(const std::string& dir, const ReportMeshProvider& meshes,
                                      const ReportOptions& options = {}) {
  namespace fs = std::filesystem;
  ReportResult result = render_report(load_run_view(dir), meshes, options);
  const fs::path report = fs::path(dir) / "report";
  fs::remove_all(report);
  for (const auto& [name, bytes] : result.files) {
    const fs::path path = report / name;
    fs::create_directories(path.parent_path());
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!out) throw std::runtime_error(path.string() + ": write failed");
  }
  return result;
}

}  // namespace evbatch::eval::testing
