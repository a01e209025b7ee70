#pragma once
// Reads OFF, OBJ, PLY and STL files (CGAL::IO::read_polygon_soup) into a TriangleMesh.

#include <string>

#include "evbatch/mesh/triangle_mesh.h"

namespace evbatch::mesh {

// Polygons with more than three sides are fan-triangulated from their first corner. The vertex
// list is kept exactly as in the file (same order, unreferenced vertices kept), so vertex indices
// in landmark files stay valid.
// Throws MeshError (naming `path`) for: missing or unreadable file, empty file, unknown extension,
// unparsable content, NaN or infinite coordinates, no faces, a face with fewer than three
// corners, a face index out of range.
[[nodiscard]] TriangleMesh read_mesh(const std::string& path);

}  // namespace evbatch::mesh
