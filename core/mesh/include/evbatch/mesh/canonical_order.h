#pragma once
// The same surface whatever order its file lists vertices and triangles in. Every step of the
// extraction (repair, remeshing, mean curvature flow) visits vertices and faces in index order, and
// mean curvature flow turns small differences into different skeletons, so two files of one mesh
// written by two tools would give two answers. extract_skeleton works on this order instead.

#include <vector>

#include "evbatch/mesh/triangle_mesh.h"

namespace evbatch::mesh {

struct CanonicalOrder {
  // Vertices sorted by a hash of their position (then by x, y, z; vertices at one position by
  // the sorted positions of their triangles' other corners); each triangle rotated to start at
  // its smallest index (orientation kept), then triangles sorted. The hash leads so that the
  // order, like a random listing, has no direction in space: sorted by a coordinate, every
  // model's listing would be a sweep along one axis.
  TriangleMesh mesh;
  // input_vertex[c]: the input vertex that canonical vertex c is.
  std::vector<int> input_vertex;
};

// Any permutation of the input's vertices, of its triangles, and any rotation of a triangle's
// corners give the same mesh, except between vertices that share their position and their
// corners' positions too (a doubled sheet), which keep their input order. Throws MeshError for
// a triangle index outside the vertex list (as repair_mesh would, which runs after it).
[[nodiscard]] CanonicalOrder canonical_order(const TriangleMesh& input);

// The same surface in its `listing`-th order (listing >= 1): `order`'s vertices and triangles
// permuted, and each triangle's corners rotated (orientation kept), by splitmix64 seeded with
// `listing` (integer arithmetic only: the same listing on any build). input_vertex still names
// the input's vertices. Mean curvature flow on another listing is another draw of its chaos on
// the same surface. Throws std::invalid_argument for listing < 1.
[[nodiscard]] CanonicalOrder relisted(const CanonicalOrder& order, int listing);

}  // namespace evbatch::mesh
