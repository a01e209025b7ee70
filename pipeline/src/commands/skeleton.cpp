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
  return 0;
}

}  // namespace evbatch::pipeline::commands
