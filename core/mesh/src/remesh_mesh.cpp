#include "evbatch/mesh/remesh_mesh.h"

#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/compute_normal.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_simplification/Edge_collapse_visitor_base.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Count_stop_predicate.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/LindstromTurk_cost.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/LindstromTurk_placement.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "evbatch/mesh/check_mesh.h"
#include "internal/surface_mesh.h"

namespace evbatch::mesh {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = internal::SurfaceMesh;
namespace PMP = CGAL::Polygon_mesh_processing;
namespace SMS = CGAL::Surface_mesh_simplification;

// Edge length of a closed equilateral triangle mesh of `vertices` vertices and surface `area`.
double edge_length_for(double area, double vertices) {
  return std::sqrt(2.0 * area / (std::sqrt(3.0) * vertices));
}

using Vertex = Mesh::Vertex_index;
using ThicknessMap = Mesh::Property_map<Vertex, double>;

struct Thickness {
  ThicknessMap map;
  double median = 0.0;
  double missed_share = 0.0;
};

// Per vertex: the distance from the vertex along its inward normal to the first face hit that
// is not incident to it (the local thickness of the solid), averaged twice with the 1-ring, then
// clamped to [median / range, median]. A vertex whose ray finds nothing (or has no normal) takes
// the median.
Thickness vertex_thickness(Mesh& mesh, double range) {
  using Primitive = CGAL::AABB_face_graph_triangle_primitive<Mesh>;
  using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;
  Thickness result;
  result.map = mesh.add_property_map<Vertex, double>("v:evbatch_thickness", 0.0).first;
  Tree tree(faces(mesh).first, faces(mesh).second, mesh);
  std::vector<double> raw(mesh.number_of_vertices(), -1.0);
  for (Vertex v : mesh.vertices()) {
    const Kernel::Vector_3 normal = PMP::compute_vertex_normal(v, mesh);
    if (!(normal.squared_length() > 0.0)) continue;
    const Kernel::Point_3& p = mesh.point(v);
    const Kernel::Ray_3 ray(p, -normal);
    const auto incident = [&](Mesh::Face_index f) {
      for (Vertex w : vertices_around_face(mesh.halfedge(f), mesh)) {
        if (w == v) return true;
      }
      return false;
    };
    const auto hit = tree.first_intersection(ray, incident);
    if (!hit) continue;
    if (const Kernel::Point_3* q = boost::get<Kernel::Point_3>(&hit->first)) {
      raw[v.idx()] = std::sqrt(CGAL::to_double(CGAL::squared_distance(p, *q)));
    }
  }
  std::vector<double> found;
  for (double t : raw) {
    if (t > 0.0) found.push_back(t);
  }
  result.missed_share =
      raw.empty() ? 0.0 : 1.0 - static_cast<double>(found.size()) / static_cast<double>(raw.size());
  if (found.empty()) {
    for (Vertex v : mesh.vertices()) result.map[v] = 1.0;
    result.median = 1.0;
    return result;
  }
  std::nth_element(found.begin(), found.begin() + found.size() / 2, found.end());
  result.median = found[found.size() / 2];
  for (double& t : raw) t = t > 0.0 ? t : result.median;
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<double> next(raw.size());
    for (Vertex v : mesh.vertices()) {
      double sum = raw[v.idx()];
      int count = 1;
      for (Vertex w : vertices_around_target(mesh.halfedge(v), mesh)) {
        sum += raw[w.idx()];
        ++count;
      }
      next[v.idx()] = sum / count;
    }
    raw.swap(next);
  }
  for (Vertex v : mesh.vertices()) {
    result.map[v] = std::clamp(raw[v.idx()], result.median / range, result.median);
  }
  return result;
}

// Collapse order: squared edge length over the squared thickness at the edge (its thinner end).
struct ThicknessCost {
  ThicknessMap thickness;
  template <typename Profile, typename T>
  boost::optional<typename Profile::FT> operator()(const Profile& profile, const T& /*placement*/) const {
    const double t = std::min(thickness[profile.v0()], thickness[profile.v1()]);
    return CGAL::to_double(CGAL::squared_distance(profile.p0(), profile.p1())) / (t * t);
  }
};

// The vertex a collapse keeps takes the thinner of the two thicknesses.
struct KeepThinner : SMS::Edge_collapse_visitor_base<Mesh> {
  ThicknessMap thickness;
  explicit KeepThinner(ThicknessMap map) : thickness(map) {}
  template <typename Profile>
  void OnCollapsed(const Profile& profile, Vertex kept) {
    thickness[kept] = std::min(thickness[profile.v0()], thickness[profile.v1()]);
  }
};

}  // namespace

void RemeshOptions::validate() const {
  if (target_vertices < 0) throw std::invalid_argument("target_vertices must be >= 0");
  if (target_vertices > 0 && target_vertices < 100) {
    throw std::invalid_argument("target_vertices must be 0 (off) or >= 100");
  }
  if (iterations < 1) throw std::invalid_argument("iterations must be >= 1");
  if (relaxation_steps < 0) throw std::invalid_argument("relaxation_steps must be >= 0");
  if (!(refine_factor >= 1.0) || !std::isfinite(refine_factor)) {
    throw std::invalid_argument("refine_factor must be a finite number >= 1");
  }
  if (!std::isfinite(thickness_range) || (thickness_range != 0.0 && thickness_range < 1.0)) {
    throw std::invalid_argument("thickness_range must be 0 (off) or a finite number >= 1");
  }
}

RemeshResult remesh_mesh(const TriangleMesh& input, const RemeshOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  try {
    options.validate();
  } catch (const std::invalid_argument& e) {
    throw MeshError("<mesh>", std::string("remesh_mesh: ") + e.what());
  }
  RemeshResult result;
  result.vertices_before = result.vertices_after = static_cast<int>(input.vertices.size());
  auto keep_input = [&](std::string note) {
    result.mesh = input;
    result.note = std::move(note);
    result.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return result;
  };
  if (options.target_vertices == 0) return keep_input("off");

  Mesh mesh;
  if (!internal::build_surface_mesh(input, &mesh)) return keep_input("not an oriented 2-manifold");
  const double area = CGAL::to_double(PMP::area(mesh));
  if (!(area > 0.0) || !std::isfinite(area)) return keep_input("zero surface area");
  result.target_edge_length = edge_length_for(area, options.target_vertices);
  const double fine_edge =
      options.adaptive ? edge_length_for(area, options.refine_factor * options.target_vertices)
                       : result.target_edge_length;
  PMP::isotropic_remeshing(
      faces(mesh), fine_edge, mesh,
      PMP::parameters::number_of_iterations(options.iterations)
          .number_of_relaxation_steps(static_cast<unsigned int>(options.relaxation_steps)));
  mesh.collect_garbage();
  if (options.adaptive) {
    // A closed genus-0 triangle mesh has E = 3V - 6 edges.
    const SMS::Count_stop_predicate<Mesh> stop(3 * static_cast<std::size_t>(options.target_vertices));
    if (options.thickness_range > 0.0) {
      Thickness thickness = vertex_thickness(mesh, options.thickness_range);
      result.median_thickness = thickness.median;
      result.rays_missed_share = thickness.missed_share;
      SMS::edge_collapse(mesh, stop,
                         CGAL::parameters::get_cost(ThicknessCost{thickness.map})
                             .get_placement(SMS::LindstromTurk_placement<Mesh>())
                             .visitor(KeepThinner(thickness.map)));
      mesh.remove_property_map(thickness.map);
    } else {
      SMS::edge_collapse(mesh, stop,
                         CGAL::parameters::get_cost(SMS::LindstromTurk_cost<Mesh>())
                             .get_placement(SMS::LindstromTurk_placement<Mesh>()));
    }
    mesh.collect_garbage();
  }

  std::optional<TriangleMesh> remeshed = internal::to_triangle_mesh(mesh);
  if (!remeshed) return keep_input("remeshing produced a non-triangle face");
  TriangleMesh& out = *remeshed;
  if (!check_mesh(out).closed_manifold_single_component()) {
    return keep_input("remeshed surface is not a closed single-component manifold");
  }
  result.mesh = std::move(out);
  result.remeshed = true;
  result.vertices_after = static_cast<int>(result.mesh.vertices.size());
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace evbatch::mesh
