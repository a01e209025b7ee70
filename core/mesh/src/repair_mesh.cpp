#include "evbatch/mesh/repair_mesh.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/alpha_wrap_3.h>

#include <chrono>

namespace evbatch::mesh {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;

std::string join(const std::vector<std::string>& parts) {
  std::string out;
  for (const auto& part : parts) out += (out.empty() ? "" : ", ") + part;
  return out;
}

}  // namespace

RepairResult repair_mesh(const TriangleMesh& mesh, const MeshCheck& check,
                         const RepairOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const std::string source = "<mesh>";
  if (mesh.triangles.empty()) throw MeshError(source, "repair_mesh: mesh has no triangles");
  if (check.out_of_range_triangles > 0) {
    throw MeshError(source, "repair_mesh: triangle vertex index out of range");
  }
  for (const auto& p : mesh.vertices) {
    if (!p.allFinite()) throw MeshError(source, "repair_mesh: NaN or infinite vertex coordinate");
  }
  if (!(options.alpha_relative > 0.0) || !(options.offset_relative > 0.0)) {
    throw MeshError(source, "repair_mesh: alpha_relative and offset_relative must be positive");
  }

  RepairResult result;
  const bool clean = check.closed_manifold_single_component();
  if (clean && !options.always_wrap) {
    result.mesh = mesh;
    result.reason = "clean closed manifold";
    result.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return result;
  }
  result.wrapped = true;
  result.reason = clean ? "always_wrap requested" : join(check.problems());
  if (check.bbox_diagonal <= 0.0) throw MeshError(source, "repair_mesh: zero-size bounding box");
  result.alpha = check.bbox_diagonal / options.alpha_relative;
  result.offset = check.bbox_diagonal / options.offset_relative;

  std::vector<Point> points;
  points.reserve(mesh.vertices.size());
  for (const auto& p : mesh.vertices) points.emplace_back(p.x(), p.y(), p.z());
  std::vector<std::array<std::size_t, 3>> faces;
  faces.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) {
    faces.push_back({static_cast<std::size_t>(t[0]), static_cast<std::size_t>(t[1]),
                     static_cast<std::size_t>(t[2])});
  }
  Mesh wrap;
  CGAL::alpha_wrap_3(points, faces, result.alpha, result.offset, wrap);
  if (wrap.number_of_faces() == 0) {
    throw MeshError(source,
                    "repair_mesh: alpha wrap produced an empty mesh (all triangles degenerate?)");
  }
  // MCF needs one component; interior pieces (eyes, teeth) can wrap separately.
  const std::size_t before = CGAL::Polygon_mesh_processing::connected_components(
      wrap, wrap.add_property_map<Mesh::Face_index, std::size_t>("f:cc", 0).first);
  if (before > 1) {
    CGAL::Polygon_mesh_processing::keep_largest_connected_components(wrap, 1);
    wrap.collect_garbage();
    result.wrap_components_dropped = static_cast<int>(before) - 1;
  }

  result.mesh.vertices.reserve(wrap.number_of_vertices());
  for (Mesh::Vertex_index v : wrap.vertices()) {
    const Point& p = wrap.point(v);
    result.mesh.vertices.emplace_back(p.x(), p.y(), p.z());
  }
  result.mesh.triangles.reserve(wrap.number_of_faces());
  for (Mesh::Face_index f : wrap.faces()) {
    std::array<int, 3> tri{};
    int k = 0;
    for (Mesh::Vertex_index v : CGAL::vertices_around_face(wrap.halfedge(f), wrap)) {
      if (k < 3) tri[k] = static_cast<int>(v.idx());
      ++k;
    }
    if (k != 3) throw MeshError(source, "repair_mesh: alpha wrap produced a non-triangle face");
    result.mesh.triangles.push_back(tri);
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace evbatch::mesh
