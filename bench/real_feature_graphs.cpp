#include "real_feature_graphs.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "evbatch/pipeline/skeleton_io.h"

namespace evbatch::bench {

const FeatureGraph& RealModel::features() const {
  std::call_once(lazy_->once, [this] { lazy_->graph = build_feature_graph(skeleton).graph; });
  return lazy_->graph;
}

RealDataSet load_real_data_set(const std::string& dir) {
  namespace fs = std::filesystem;
  RealDataSet set;
  set.dir = dir;
  set.name = fs::path(dir).lexically_normal().filename().string();
  if (set.name.empty())
    set.name = fs::path(dir).lexically_normal().parent_path().filename().string();
  const fs::path skeletons = fs::path(dir) / "skeletons";
  std::error_code error;
  if (!fs::is_directory(skeletons, error)) return set;
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(skeletons, error)) {
    if (entry.path().extension() == ".json") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  for (const fs::path& file : files) {
    try {
      std::ifstream in(file);
      const nlohmann::json json = nlohmann::json::parse(in);
      RealModel model;
      model.source = file.string();
      model.id = json.contains("id") ? json.at("id").get<std::string>() : file.stem().string();
      model.skeleton = pipeline::skeleton_from_json(json.at("skeleton"), file.string());
      model.feature_nodes = find_feature_nodes(model.skeleton);
      set.models.push_back(std::move(model));
    } catch (const std::exception& e) {
      set.problems.push_back(file.string() + ": " + e.what());
    }
  }
  return set;
}

}  // namespace evbatch::bench
