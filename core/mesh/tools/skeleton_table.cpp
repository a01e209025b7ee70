// Measurement driver for docs/skeletons.md: extracts and simplifies the skeleton of each mesh
// given on the command line and prints one Markdown table row per mesh.
//
//   evbatch_skeleton_table [--alpha R] [--offset R] [--prune R] [--merge R] [--angle DEG]
//       [--min-edge R] [--quality W] [--medial W] [--no-medial] [--max-iter N]
//       [--landmarks DIR] MESH...
//
// With --landmarks DIR, DIR/<stem>.landmarks.json (evbatch.landmarks.v1) is read when present and
// the row reports how many landmarks label a feature node (greedy, tau = 0.1 x bbox diagonal),
// the README's scoring step 1. Run one mesh per process for deterministic MCF output.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <tuple>
#include <vector>

#include "evbatch/core/simplify_skeleton.h"
#include "evbatch/mesh/extract_skeleton.h"
#include "evbatch/mesh/read_mesh.h"

namespace {

struct Landmark {
  std::string name;
  Eigen::Vector3d point;
  bool terminal;
};

std::vector<Landmark> read_landmarks(const std::string& path,
                                     const evbatch::mesh::TriangleMesh& mesh) {
  std::vector<Landmark> out;
  std::ifstream in(path);
  if (!in) return out;
  const nlohmann::json doc = nlohmann::json::parse(in);
  for (const auto& item : doc.at("landmarks")) {
    Landmark landmark;
    landmark.name = item.at("name").get<std::string>();
    landmark.terminal = item.at("kind").get<std::string>() == "terminal";
    if (item.contains("point")) {
      const auto& p = item.at("point");
      landmark.point = Eigen::Vector3d(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
    } else {
      landmark.point = mesh.vertices.at(item.at("vertex").get<int>());
    }
    out.push_back(landmark);
  }
  return out;
}

// Scoring step 1: greedy labelling by increasing distance, same kind, within tau * diagonal.
int labelled_landmarks(const std::vector<Landmark>& landmarks, const evbatch::SkeletonGraph& graph,
                       double diagonal) {
  const evbatch::FeatureNodes features = evbatch::find_feature_nodes(graph);
  std::vector<std::tuple<double, int, int>> pairs;
  for (int l = 0; l < static_cast<int>(landmarks.size()); ++l) {
    for (int f = 0; f < features.size(); ++f) {
      if (landmarks[l].terminal == features.is_junction(f)) continue;
      const double d =
          (graph.nodes[features.skeletal_index[f]].position - landmarks[l].point).norm();
      if (d <= 0.1 * diagonal) pairs.emplace_back(d, l, f);
    }
  }
  std::sort(pairs.begin(), pairs.end());
  std::vector<bool> landmark_used(landmarks.size(), false);
  std::vector<bool> feature_used(features.size(), false);
  int labelled = 0;
  for (const auto& [d, l, f] : pairs) {
    if (landmark_used[l] || feature_used[f]) continue;
    landmark_used[l] = feature_used[f] = true;
    ++labelled;
  }
  return labelled;
}

}  // namespace

int main(int argc, char** argv) {
  evbatch::mesh::SkeletonExtractionOptions extraction;
  evbatch::SimplifySkeletonOptions simplify;
  std::string landmark_dir;
  std::vector<std::string> meshes;
  bool verbose = false;  // --verbose: list simplified feature nodes with the nearest landmark
  bool sweep = false;    // --sweep: grid over prune/merge ratios, summary per setting at the end
  const std::vector<double> prune_grid = {0.0, 0.5, 1.0, 1.5, 2.0, 3.0};
  const std::vector<double> merge_grid = {1.0, 1.5, 2.0, 2.5};
  const std::vector<double> sibling_grid = {0.0, 0.5, 1.0, 1.5, 2.0, 3.0};
  struct Tally {
    int models = 0, exact = 0, labelled = 0, feature_error = 0;
  };
  std::vector<Tally> tallies(prune_grid.size() * merge_grid.size() * sibling_grid.size());
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> double {
      if (i + 1 >= argc) {
        std::cerr << arg << " needs a value\n";
        std::exit(2);
      }
      return std::atof(argv[++i]);
    };
    if (arg == "--alpha")
      extraction.repair.alpha_relative = value();
    else if (arg == "--offset")
      extraction.repair.offset_relative = value();
    else if (arg == "--always-wrap")
      extraction.repair.always_wrap = true;
    else if (arg == "--prune")
      simplify.prune_ratio = value();
    else if (arg == "--merge")
      simplify.merge_ratio = value();
    else if (arg == "--sibling")
      simplify.sibling_ratio = value();
    else if (arg == "--angle")
      extraction.mcf.max_triangle_angle_degrees = value();
    else if (arg == "--min-edge")
      extraction.mcf.min_edge_length_relative = value();
    else if (arg == "--quality")
      extraction.mcf.quality_speed_tradeoff = value();
    else if (arg == "--medial")
      extraction.mcf.medially_centered_speed_tradeoff = value();
    else if (arg == "--no-medial")
      extraction.mcf.is_medially_centered = false;
    else if (arg == "--max-iter")
      extraction.mcf.max_iterations = static_cast<int>(value());
    else if (arg == "--area")
      extraction.mcf.area_variation_factor = value();
    else if (arg == "--landmarks")
      landmark_dir = argv[++i];
    else if (arg == "--sweep")
      sweep = true;
    else if (arg == "--verbose")
      verbose = true;
    else
      meshes.push_back(arg);
  }
  std::printf(
      "| mesh | vertices | wrapped | MCF vertices | repair s | MCF s | radius s | nodes | "
      "J/T raw | J/T simplified | pruned | merged | landmarks labelled |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const std::string& path : meshes) {
    try {
      const evbatch::mesh::TriangleMesh mesh = evbatch::mesh::read_mesh(path);
      const auto extracted = evbatch::mesh::extract_skeleton(mesh, extraction);
      const auto simplified = evbatch::simplify_skeleton(extracted.skeleton, simplify);
      std::string labelled = "-";
      if (sweep && !landmark_dir.empty()) {
        const std::string stem = std::filesystem::path(path).stem().string();
        const auto landmarks = read_landmarks(landmark_dir + "/" + stem + ".landmarks.json", mesh);
        for (std::size_t p = 0; p < prune_grid.size(); ++p) {
          for (std::size_t m = 0; m < merge_grid.size(); ++m) {
            for (std::size_t q = 0; q < sibling_grid.size(); ++q) {
              evbatch::SimplifySkeletonOptions setting = simplify;
              setting.sibling_ratio = sibling_grid[q];
              setting.prune_ratio = prune_grid[p];
              setting.merge_ratio = merge_grid[m];
              const auto s = evbatch::simplify_skeleton(extracted.skeleton, setting);
              Tally& tally = tallies[(p * merge_grid.size() + m) * sibling_grid.size() + q];
              ++tally.models;
              tally.exact += (s.junctions_after == 3 && s.terminals_after == 8) ? 1 : 0;
              tally.feature_error +=
                  std::abs(s.junctions_after - 3) + std::abs(s.terminals_after - 8);
              tally.labelled +=
                  labelled_landmarks(landmarks, s.skeleton, extracted.input_check.bbox_diagonal);
            }
          }
        }
      }
      if (!landmark_dir.empty()) {
        const std::string stem = std::filesystem::path(path).stem().string();
        const auto landmarks = read_landmarks(landmark_dir + "/" + stem + ".landmarks.json", mesh);
        if (!landmarks.empty()) {
          labelled = std::to_string(labelled_landmarks(landmarks, extracted.skeleton,
                                                       extracted.input_check.bbox_diagonal)) +
                     "->" +
                     std::to_string(labelled_landmarks(landmarks, simplified.skeleton,
                                                       extracted.input_check.bbox_diagonal)) +
                     "/" + std::to_string(landmarks.size());
        }
      }
      if (verbose && !landmark_dir.empty()) {
        const std::string stem = std::filesystem::path(path).stem().string();
        const auto landmarks = read_landmarks(landmark_dir + "/" + stem + ".landmarks.json", mesh);
        const auto& g = simplified.skeleton;
        const auto features = evbatch::find_feature_nodes(g);
        const double diag = extracted.input_check.bbox_diagonal;
        for (int f = 0; f < features.size(); ++f) {
          const auto& node = g.nodes[features.skeletal_index[f]];
          std::string nearest = "?";
          double best = 1e300;
          for (const auto& l : landmarks) {
            const double d = (l.point - node.position).norm();
            if (d < best) {
              best = d;
              nearest = l.name;
            }
          }
          std::printf("  %s node %d r=%.3f nearest %s at %.3f diag\n",
                      features.is_junction(f) ? "J" : "T", features.skeletal_index[f],
                      node.radius / diag, nearest.c_str(), best / diag);
        }
      }
      std::printf(
          "| %s | %d | %s | %d | %.2f | %.2f | %.2f | %d | %d/%d | %d/%d | %d | %d | %s |\n",
          std::filesystem::path(path).filename().string().c_str(), extracted.input_check.vertices,
          extracted.wrapped ? "yes" : "no", extracted.skeletonised_vertices,
          extracted.repair_seconds, extracted.skeleton_seconds, extracted.radius_seconds,
          extracted.skeleton.node_count(), simplified.junctions_before, simplified.terminals_before,
          simplified.junctions_after, simplified.terminals_after, simplified.branches_pruned,
          simplified.junctions_merged, labelled.c_str());
    } catch (const std::exception& error) {
      std::printf("| %s | error: %s |\n", path.c_str(), error.what());
    }
    std::fflush(stdout);
  }
  if (sweep) {
    std::printf(
        "\n| prune | merge | sibling | models | exactly 3 J / 8 T | mean abs(J-3)+abs(T-8) | "
        "mean landmarks labelled |\n|---|---|---|---|---|---|---|\n");
    for (std::size_t p = 0; p < prune_grid.size(); ++p) {
      for (std::size_t m = 0; m < merge_grid.size(); ++m) {
        for (std::size_t q = 0; q < sibling_grid.size(); ++q) {
          const Tally& t = tallies[(p * merge_grid.size() + m) * sibling_grid.size() + q];
          if (t.models == 0) continue;
          std::printf("| %.1f | %.1f | %.1f | %d | %d | %.2f | %.2f |\n", prune_grid[p],
                      merge_grid[m], sibling_grid[q], t.models, t.exact,
                      double(t.feature_error) / t.models, double(t.labelled) / t.models);
        }
      }
    }
  }
  return 0;
}
