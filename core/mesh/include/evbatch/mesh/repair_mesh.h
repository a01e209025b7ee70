#pragma once
// Makes a mesh skeletonisable: clean meshes pass through, anything else is alpha-wrapped
// (CGAL::alpha_wrap_3) into a closed, single-component, 2-manifold surface.

#include <string>

#include "evbatch/mesh/check_mesh.h"
#include "evbatch/mesh/triangle_mesh.h"

namespace evbatch::mesh {

struct RepairOptions {
  // Wrap alpha = bbox_diagonal / alpha_relative (model units). Larger values follow the input
  // more closely (thin ears and legs survive) but give more wrap vertices and a slower skeleton.
  double alpha_relative = 50.0;
  // Wrap offset = bbox_diagonal / offset_relative (model units): how far outside the input the
  // wrap surface lies.
  double offset_relative = 600.0;
  // Wrap even a clean closed manifold (for uniform processing of a batch).
  bool always_wrap = false;
};

struct RepairResult {
  TriangleMesh mesh;  // closed single-component 2-manifold (or the input, when passed through)
  bool wrapped = false;
  std::string reason;   // why it was wrapped (the MeshCheck problems) or "clean closed manifold"
  double alpha = 0.0;   // absolute wrap alpha used (model units); 0 when not wrapped
  double offset = 0.0;  // absolute wrap offset used (model units); 0 when not wrapped
  int wrap_components_dropped = 0;  // extra wrap components removed (largest one kept)
  double seconds = 0.0;
};

// Preconditions (MeshError): triangles present, indices in range, finite coordinates.
[[nodiscard]] RepairResult repair_mesh(const TriangleMesh& mesh, const MeshCheck& check,
                                       const RepairOptions& options = {});

}  // namespace evbatch::mesh
