#pragma once
// Curve skeleton of a mesh by mean curvature flow (Tagliasacchi et al. 2012, CGAL
// Mean_curvature_flow_skeletonization), converted to evbatch::SkeletonGraph.

#include <string>

#include "evbatch/core/skeleton_graph.h"
#include "evbatch/mesh/check_mesh.h"
#include "evbatch/mesh/decimate_mesh.h"
#include "evbatch/mesh/remesh_mesh.h"
#include "evbatch/mesh/repair_mesh.h"
#include "evbatch/mesh/triangle_mesh.h"

namespace evbatch::mesh {

// Parameters of CGAL::Mean_curvature_flow_skeletonization; defaults are CGAL's unless noted.
struct McfSkeletonOptions {
  // Local remeshing splits triangles with an angle above this (degrees; CGAL 110).
  double max_triangle_angle_degrees = 110.0;
  // Local remeshing collapses edges shorter than this fraction of the skeletonised mesh's
  // bounding-box diagonal (CGAL 0.002).
  double min_edge_length_relative = 0.002;
  // Contraction iterations at most (CGAL 500).
  int max_iterations = 500;
  // Stop when the area shrinks by less than this fraction of the original area (CGAL 1e-4).
  double area_variation_factor = 0.0001;
  // Velocity weight w_H of the flow: larger = better mesh quality, slower (CGAL 0.1).
  double quality_speed_tradeoff = 0.1;
  // Medial attraction weight w_M (CGAL 0.2); used when is_medially_centered. 0.8 with the
  // adaptive remeshing (RemeshOptions), chosen on SMAL_r half A; MCF is chaotic in it
  // (docs/skeletons.md, "Defaults chosen with the adaptive remeshing").
  double medially_centered_speed_tradeoff = 0.8;
  // Attract the flow to the Voronoi poles so the skeleton is medially centred (CGAL true).
  bool is_medially_centered = true;
};

struct SkeletonExtractionOptions {
  // Which listing of the surface the extraction works on: 0 = its canonical order
  // (canonical_order.h), k >= 1 = relisted(canonical, k). Every listing is the same surface and
  // another draw of mean curvature flow's chaos; consensus runs use listings k .. k + n - 1.
  int listing = 0;
  RepairOptions repair;
  RemeshOptions remesh;
  McfSkeletonOptions mcf;
  // The display proxy (the surface the skeletoniser saw, decimated) that the report draws in 3D.
  DecimateOptions display;
};

struct SkeletonExtractionResult {
  // Node radius = distance from the node to the INPUT mesh (AABB tree over its triangles).
  // node_vertices = INPUT-mesh vertex indices per node, ascending; every input vertex is in
  // exactly one node (see docs/skeletons.md for the mapping used after wrapping).
  SkeletonGraph skeleton;
  MeshCheck input_check;
  // What repair_mesh did and why (action, reason, holes, alpha); its mesh is not kept.
  RepairResult repair;
  bool wrapped = false;
  std::string wrap_reason;
  // What remesh_mesh did (target edge length, vertices before and after); its mesh is not kept.
  RemeshResult remesh;
  // The skeletonised surface decimated to options.display's budget, in the input's frame: what
  // the report draws in 3D.
  TriangleMesh display_mesh;
  int skeletonised_vertices = 0;  // vertices of the mesh given to the skeletoniser
  int skeletonised_triangles = 0;
  double repair_seconds = 0.0;   // repair and remeshing
  double skeleton_seconds = 0.0;
  double radius_seconds = 0.0;
};

// Throws MeshError for meshes repair_mesh refuses, or when the skeletoniser returns no nodes.
[[nodiscard]] SkeletonExtractionResult extract_skeleton(
    const TriangleMesh& input, const SkeletonExtractionOptions& options = {});

}  // namespace evbatch::mesh
