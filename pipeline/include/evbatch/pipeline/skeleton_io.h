#pragma once
// Serialisation of curve skeletons: a JSON round trip (the skeleton cache payload and the
// pipeline's intermediate files), OBJ for viewing in MeshLab/Blender, and a JSON listing of the
// feature nodes. Doubles round-trip exactly (shortest round-trip decimal form). Deterministic:
// the same graph always gives the same bytes.
//
// Skeleton JSON schema (version 1):
//   { "format": "evbatch.skeleton", "version": 1,
//     "nodes": [ {"position": [x, y, z], "radius": r}, ... ],
//     "edges": [ [a, b], ... ],                  // 0-based node indices
//     "node_vertices": [ [v, ...], ... ] }       // [] or one list per node

#include <nlohmann/json.hpp>
#include <string>

#include "evbatch/core/skeleton_graph.h"

namespace evbatch::pipeline {

inline constexpr const char* kSkeletonJsonFormat = "evbatch.skeleton";
// Bump when the schema above changes (and include it in skeleton cache keys).
inline constexpr int kSkeletonJsonVersion = 1;

// Throws std::invalid_argument (from SkeletonGraph::validate) when the graph is invalid, since
// non-finite numbers have no JSON form.
[[nodiscard]] nlohmann::json skeleton_to_json(const SkeletonGraph& graph);

// Parses and validates; throws std::runtime_error "<source>: <JSON pointer>: <problem>", e.g.
// "cat.skel.json: /edges/3/1: node index 12 out of range [0, 10)". `source` names where the JSON
// came from (a file path or cache entry) for the message only.
[[nodiscard]] SkeletonGraph skeleton_from_json(const nlohmann::json& json,
                                               const std::string& source);

// Wavefront OBJ: a comment header, `o skeleton` with `v x y z` per node and `l a b` per edge
// (1-based). With `features`, also lists them in comments and adds point groups `o junctions` and
// `o terminals` (`p i` per feature) so viewers can show them. Throws std::invalid_argument when
// `features` does not fit `graph`.
[[nodiscard]] std::string skeleton_to_obj(const SkeletonGraph& graph,
                                          const FeatureNodes* features = nullptr);

// {"skeleton_node_count", "junction_count", "terminal_count", "features": [{"index", "kind"
// ("junction"/"terminal"), "node", "position", "radius"}, ...]} in feature index order.
// Throws std::invalid_argument when `features` does not fit `graph`.
[[nodiscard]] nlohmann::json feature_graph_to_json(const SkeletonGraph& graph,
                                                   const FeatureNodes& features);

}  // namespace evbatch::pipeline
