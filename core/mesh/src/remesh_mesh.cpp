#include "evbatch/mesh/remesh_mesh.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Count_stop_predicate.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/LindstromTurk_cost.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/LindstromTurk_placement.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>

#include <chrono>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>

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
    SMS::edge_collapse(mesh, stop,
                       CGAL::parameters::get_cost(SMS::LindstromTurk_cost<Mesh>())
                           .get_placement(SMS::LindstromTurk_placement<Mesh>()));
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
