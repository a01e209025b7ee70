#pragma once
// The halfedge mesh the mesh module's CGAL code works on, and its conversions from and to the
// plain TriangleMesh of the module's public headers. Internal: only core/mesh/src includes it.

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>

#include <array>
#include <optional>
#include <string>

#include "evbatch/mesh/triangle_mesh.h"

namespace evbatch::mesh::internal {

using SurfaceMesh = CGAL::Surface_mesh<CGAL::Exact_predicates_inexact_constructions_kernel::Point_3>;

// Halfedge mesh with the soup's vertex indices; false when a face cannot be added (the soup is
// not an oriented 2-manifold).
inline bool build_surface_mesh(const TriangleMesh& soup, SurfaceMesh* mesh) {
  mesh->clear();
  mesh->reserve(soup.vertices.size(), soup.triangles.size() * 3 / 2, soup.triangles.size());
  for (const auto& p : soup.vertices) mesh->add_vertex({p.x(), p.y(), p.z()});
  for (const auto& t : soup.triangles) {
    const auto f = mesh->add_face(SurfaceMesh::Vertex_index(t[0]), SurfaceMesh::Vertex_index(t[1]),
                                  SurfaceMesh::Vertex_index(t[2]));
    if (f == SurfaceMesh::null_face()) return false;
  }
  return true;
}

// Vertices in index order and triangles in face order (collect garbage first if anything was
// removed); nullopt when a face is not a triangle.
inline std::optional<TriangleMesh> to_triangle_mesh(const SurfaceMesh& mesh) {
  TriangleMesh out;
  out.vertices.reserve(mesh.number_of_vertices());
  for (SurfaceMesh::Vertex_index v : mesh.vertices()) {
    const auto& p = mesh.point(v);
    out.vertices.emplace_back(p.x(), p.y(), p.z());
  }
  out.triangles.reserve(mesh.number_of_faces());
  for (SurfaceMesh::Face_index f : mesh.faces()) {
    std::array<int, 3> tri{};
    int k = 0;
    for (SurfaceMesh::Vertex_index v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) {
      if (k < 3) tri[k] = static_cast<int>(v.idx());
      ++k;
    }
    if (k != 3) return std::nullopt;
    out.triangles.push_back(tri);
  }
  return out;
}

}  // namespace evbatch::mesh::internal
