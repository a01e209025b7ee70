#pragma once
// Counts what is wrong with a triangle mesh (topology and geometry), without changing it.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "evbatch/mesh/triangle_mesh.h"

namespace evbatch::mesh {

// A triangle is degenerate when |cross product of two edges| <= this x bbox_diagonal^2.
inline constexpr double kDegenerateAreaRelative = 1e-12;

struct MeshCheck {
  int vertices = 0;
  int triangles = 0;
  // Connected components of triangles (sharing a vertex joins them); isolated vertices excluded.
  int components = 0;
  // Triangles with a repeated vertex index or (numerically) zero area (kDegenerateAreaRelative).
  int degenerate_triangles = 0;
  // Undirected edges with exactly one incident triangle.
  int boundary_edges = 0;
  // Undirected edges with three or more incident triangles.
  int non_manifold_edges = 0;
  // Vertices whose incident triangles form two or more fans (joined by edges through the vertex).
  int non_manifold_vertices = 0;
  // Vertices referenced by no triangle.
  int isolated_vertices = 0;
  // Two-triangle edges whose triangles traverse it in the same direction (orientation flips).
  int inconsistently_oriented_edges = 0;
  // Triangles with an index outside [0, vertices): such meshes are otherwise not analysed.
  int out_of_range_triangles = 0;
  // Identical triangles (same vertex set) beyond the first.
  int duplicate_triangles = 0;
  // Axis-aligned bounding box of all vertices and its diagonal length (model units).
  Eigen::Vector3d bbox_min = Eigen::Vector3d::Zero();
  Eigen::Vector3d bbox_max = Eigen::Vector3d::Zero();
  double bbox_diagonal = 0.0;

  // True when the mesh can be skeletonised as it is: at least one triangle, one component,
  // consistently oriented closed 2-manifold, no degenerate/duplicate triangles or isolated
  // vertices.
  [[nodiscard]] bool closed_manifold_single_component() const;
  // One human-readable line per problem found, e.g. "12 boundary edges"; empty when clean.
  [[nodiscard]] std::vector<std::string> problems() const;
};

[[nodiscard]] MeshCheck check_mesh(const TriangleMesh& mesh);

}  // namespace evbatch::mesh
