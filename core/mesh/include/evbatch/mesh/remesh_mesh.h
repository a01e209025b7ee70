#pragma once
// Remeshing to a fixed vertex budget, so that the skeletoniser and the simplification ratios see
// the same sampling whatever the mesh's source: a 28k-vertex scan, a 1.5k-vertex game asset and a
// wrapped soup all reach MCF with about the same number of vertices, spent the same way.
// Adaptive (default): a fine isotropic remesh (CGAL PMP isotropic_remeshing at refine_factor
// times the budget) decimated to the budget by Lindstrom-Turk edge collapse
// (Surface_mesh_simplification), which keeps vertices where the surface bends (ears, nose,
// paws) and spends few on flat flanks. Uniform: the isotropic remesh at the budget only.

#include "evbatch/mesh/triangle_mesh.h"

namespace evbatch::mesh {

struct RemeshOptions {
  // The remeshed surface gets about this many vertices: target edge length
  // L = sqrt(2 A / (sqrt(3) target_vertices)) for surface area A (model units), the edge of a
  // closed equilateral mesh with that many vertices. 0 turns remeshing off.
  int target_vertices = 5000;
  // Split/collapse/flip/smooth passes of CGAL's isotropic_remeshing (CGAL's default is 1).
  int iterations = 3;
  // Tangential relaxation steps per pass (CGAL number_of_relaxation_steps, default 1). 0 by
  // default: the adaptive edge collapse places the vertices itself, and CGAL 5.5's relaxation
  // dereferences a null halfedge when every face around a vertex degenerates mid-pass (CGAL
  // issue 7345; seen on a stretched-triangle variant of a SMAL_r cow).
  int relaxation_steps = 0;
  // Curvature-adaptive sampling (fine isotropic remesh, then edge collapse to the budget);
  // false: uniform isotropic remeshing at the budget.
  bool adaptive = true;
  // Adaptive: the fine isotropic remesh has about refine_factor x target_vertices vertices
  // before the edge collapse (dimensionless, >= 1).
  double refine_factor = 4.0;
  // Adaptive: 0 spends the budget by Lindstrom-Turk cost (where the surface bends). > 0 spends it
  // by local thickness instead: the collapse order is edge length relative to the surface's
  // thickness at the edge (the distance along the inward normal to the opposite side, smoothed
  // over two rings), clamped to [median / thickness_range, median]; so parts thinner than the
  // median (ears, tails, a nose) get up to thickness_range x shorter edges, whatever the source
  // tessellation was. Dimensionless, 0 or >= 1.
  double thickness_range = 0.0;

  // Throws std::invalid_argument naming the field for a value out of range.
  void validate() const;
};

struct RemeshResult {
  TriangleMesh mesh;          // the remeshed surface, or the input when not remeshed
  bool remeshed = false;
  std::string note;           // why not remeshed ("off", or the problem met); "" when remeshed
  double target_edge_length = 0.0;  // model units; 0 when off
  int vertices_before = 0;
  int vertices_after = 0;
  // Thickness sizing: the median vertex thickness (model units) and the share of the fine
  // mesh's vertices whose inward ray found no opposite side (they take the median); 0 otherwise.
  double median_thickness = 0.0;
  double rays_missed_share = 0.0;
  double seconds = 0.0;
};

// `mesh` must be a closed, consistently oriented 2-manifold (repair_mesh's output). A result
// that is not one again (not seen in practice) is discarded: the input comes back with a note.
[[nodiscard]] RemeshResult remesh_mesh(const TriangleMesh& mesh, const RemeshOptions& options = {});

}  // namespace evbatch::mesh
