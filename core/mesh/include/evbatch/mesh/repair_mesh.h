#pragma once
// Makes a mesh skeletonisable, by defect: clean meshes pass through; a single-component mesh is
// mended on its own surface: small holes are filled (CGAL PMP: triangulate, refine, fair), and
// local defects (non-manifold spots, flipped, degenerate or duplicate triangles) go through CGAL's
// polygon-soup repair and orientation first, which cuts them open into small holes to fill.
// Several components (parts modelled apart and overlapping) are each closed the same way and
// united by CGAL's corefinement, after removing any self-intersections where the parts meet.
// What that cannot mend (large holes, self-intersections that removal does not mend, a fill or
// union that failed) is alpha-wrapped
// (CGAL::alpha_wrap_3) into a closed, single-component, 2-manifold surface at an alpha derived
// from the mesh's own scale.

#include <string>

#include "evbatch/mesh/check_mesh.h"
#include "evbatch/mesh/triangle_mesh.h"

namespace evbatch::mesh {

struct RepairOptions {
  // Fill small holes on the original surface instead of wrapping the mesh.
  bool fill_holes = true;
  // A hole is small when its boundary loop is at most this fraction of the bounding-box diagonal
  // long (dimensionless). Larger holes (an open neck, a missing limb) make the mesh go to the
  // wrap, which closes them with its offset surface.
  double max_hole_boundary_relative = 1.0;
  // Mending may cut small pieces off (a fin on a non-manifold edge, a part glued on at one
  // vertex): pieces that together hold at most this share of the surface area are dropped, so
  // the largest piece is mended alone (dimensionless). More than that goes to the wrap.
  double max_dropped_area_share = 0.01;
  // Smooth (fair) the patches that fill holes (CGAL triangulate_refine_and_fair_hole); off:
  // triangulate and refine only.
  bool fair_holes = true;
  // Finest wrap alpha: bbox_diagonal / alpha_relative (model units). The wrap follows parts
  // whose gaps are wider than 2 alpha (ears, legs); a finer alpha costs wrap time only, since the
  // remeshing step fixes the resolution MCF sees.
  double alpha_relative = 200.0;
  // Coarsest wrap alpha: bbox_diagonal / min_alpha_relative. The alpha grows from the finest
  // value to keep the wrap ball out of holes left open (alpha_hole_factor), never beyond this.
  double min_alpha_relative = 40.0;
  // On a single-component mesh, the alpha is at least this multiple of the radius of its largest
  // hole (loop length / 2 pi), so the ball does not enter the model through it
  // (dimensionless). Boundaries of a mesh with several components are taken to lie inside the
  // other components (overlapping parts), which keep the ball out.
  double alpha_hole_factor = 1.2;
  // Wrap offset = bbox_diagonal / offset_relative (model units): how far outside the input the
  // wrap surface lies.
  double offset_relative = 600.0;
  // Unite a mesh of several components on their own surfaces (each part's small holes filled,
  // the closed parts joined by a corefinement union) instead of wrapping it.
  bool unite_parts = true;
  // Wrap even a clean closed manifold (for uniform processing of a batch).
  bool always_wrap = false;

  // Throws std::invalid_argument naming the field for a value out of range.
  void validate() const;
};

struct RepairResult {
  TriangleMesh mesh;  // closed single-component 2-manifold (or the input, when passed through)
  // "none" (passed through), "filled" (holes filled on the original surface), "mended" (soup
  // repaired and oriented, then holes filled), "united" (several parts closed and united) or
  // "wrapped".
  std::string action = "none";
  // Input vertex v is vertex v of `mesh` ("none" and "filled": fill patches only append).
  bool input_vertices_kept = true;
  bool wrapped = false;
  std::string reason;   // why: the MeshCheck problems, or "clean closed manifold"
  int holes = 0;         // boundary loops of the input (0 unless the fill or unite path ran)
  int holes_filled = 0;  // loops filled on the original surface
  // Small pieces dropped (max_dropped_area_share): cut off by mending, or parts a union could
  // not close or that overlap nothing.
  int pieces_dropped = 0;
  // Closed parts joined into one surface ("united"; 1 when the others were dropped), else 0.
  int parts_united = 0;
  // Faces of the parts treated (smoothed, or cut out and refilled) because they intersected
  // their own part where the parts meet, which the union refuses; 0 when none was (the first
  // union succeeded, or no such face lay near another part). Also set when the retried union
  // failed too and the mesh was wrapped.
  int self_intersection_faces_removed = 0;
  double largest_hole_boundary = 0.0;  // longest boundary loop (model units), 0 without holes
  double alpha = 0.0;   // absolute wrap alpha used (model units); 0 when not wrapped
  // Which bound set the alpha: "finest", "open_hole" or "coarsest".
  std::string alpha_rule;
  double offset = 0.0;  // absolute wrap offset used (model units); 0 when not wrapped
  int wrap_components_dropped = 0;  // extra wrap components removed (largest one kept)
  double seconds = 0.0;
};

// Preconditions (MeshError): triangles present, indices in range, finite coordinates, valid
// options. When the mesh is filled, its vertices keep their indices (new ones are appended).
[[nodiscard]] RepairResult repair_mesh(const TriangleMesh& mesh, const MeshCheck& check,
                                       const RepairOptions& options = {});

}  // namespace evbatch::mesh
