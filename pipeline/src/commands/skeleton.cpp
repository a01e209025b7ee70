// evbatch skeleton MESH: one mesh's skeleton and feature nodes, exported as JSON and OBJ.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "evbatch/pipeline/file_util.h"
#include "evbatch/pipeline/skeleton_io.h"

namespace evbatch::pipeline::commands {

void add_skeleton(CLI::App& app, SkeletonCommand& c) {
  c.app = app.add_subcommand("skeleton", "extract one mesh's skeleton and export it");
  c.app->add_option("mesh", c.mesh, "mesh file (OFF, OBJ, PLY, STL)")->required()->check(CLI::ExistingFile);
  c.app->add_option("--json", c.json, "write skeleton and feature graph as JSON");
  c.app->add_option("--obj", c.obj, "write OBJ polylines (MeshLab, Blender)");
  c.app->add_option("--config", c.config, "take skeleton options from a run config");
  add_cache_options(*c.app, c.cache);
}

namespace {

// What the extraction decided, as models.json records it: the repair and its reason, the
// remeshing's vertex counts, what simplification did, and whether the cache answered.
std::string extraction_line(const PreparedModel& model) {
  const nlohmann::json& e = model.extraction;
  const nlohmann::json repair = e.value("repair", nlohmann::json::object());
  const nlohmann::json remesh = e.value("remesh", nlohmann::json::object());
  std::string line = "  repair " + repair.value("action", std::string("?"));
  const std::string reason = repair.value("reason", std::string());
  if (!reason.empty()) line += " (" + reason + ")";
  const int refilled = repair.value("self_intersection_faces_removed", 0);
  if (refilled > 0) {
    line += ", " + std::to_string(refilled) +
            " self-intersecting faces where the parts meet treated (smoothed, or cut out and "
            "refilled)";
  }
  if (remesh.value("remeshed", false)) {
    line += "; remeshed " + std::to_string(remesh.value("vertices_before", 0)) + " -> " +
            std::to_string(remesh.value("vertices_after", 0)) + " vertices";
  } else {
    line += "; not remeshed";
  }
  const SimplifySkeletonResult& s = model.simplified;
  line += "; " + std::to_string(model.raw_skeleton_nodes) + " raw nodes, junctions " +
          std::to_string(s.junctions_before) + " -> " + std::to_string(s.junctions_after) +
          ", terminals " + std::to_string(s.terminals_before) + " -> " +
          std::to_string(s.terminals_after);
  line += model.cache_hit ? "; from the cache" : "";
  return line;
}

}  // namespace

int run_skeleton(const SkeletonCommand& c, const std::string& executable) {
  const DirectContext direct = direct_context(c.config, c.cache);
  const PreparedModel model = prepare_direct(c.mesh, direct, executable);
  const FeatureNodes nodes = model.features.feature_nodes();
  const nlohmann::json out = {{"skeleton", skeleton_to_json(model.simplified.skeleton)},
                              {"features", feature_graph_to_json(model.simplified.skeleton, nodes)}};
  if (!c.json.empty()) write_file_atomic(c.json, out.dump() + "\n");
  if (!c.obj.empty()) write_file_atomic(c.obj, skeleton_to_obj(model.simplified.skeleton, &nodes));
  std::printf("%s: %d skeletal nodes, %d junctions, %d terminals\n", c.mesh.c_str(),
              model.simplified.skeleton.node_count(), model.features.junction_count,
              model.features.size() - model.features.junction_count);
  std::printf("%s\n", extraction_line(model).c_str());
  return 0;
}

}  // namespace evbatch::pipeline::commands
