#include "evbatch/mesh/extract_skeleton.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "evbatch/mesh/canonical_order.h"
#include "internal/deterministic_mcf.h"
#include "internal/surface_mesh.h"

namespace evbatch::mesh {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Triangle = Kernel::Triangle_3;
using Mesh = internal::McfInputMesh;
using Skeletonization = internal::Skeletonization;
using Skeleton = Skeletonization::Skeleton;
using TriangleIterator = std::vector<Triangle>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, TriangleIterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

Point to_point(const Eigen::Vector3d& p) { return Point(p.x(), p.y(), p.z()); }

std::vector<Triangle> non_degenerate_triangles(const TriangleMesh& mesh,
                                               std::vector<int>* source_index) {
  std::vector<Triangle> triangles;
  triangles.reserve(mesh.triangles.size());
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    Triangle triangle(to_point(mesh.vertices[tri[0]]), to_point(mesh.vertices[tri[1]]),
                      to_point(mesh.vertices[tri[2]]));
    if (triangle.is_degenerate()) continue;
    triangles.push_back(triangle);
    if (source_index != nullptr) source_index->push_back(static_cast<int>(t));
  }
  return triangles;
}

}  // namespace

SkeletonExtractionResult extract_skeleton(const TriangleMesh& input_mesh,
                                          const SkeletonExtractionOptions& options) {
  // 0. Work on the canonical order of the input (or the listing options.listing names), so that
  //    the order its file lists vertices and triangles in changes nothing; node_vertices go back
  //    to the input's numbering (step 4).
  if (options.listing < 0) throw std::invalid_argument("extract_skeleton: listing must be >= 0");
  const CanonicalOrder canonical = options.listing == 0
                                       ? canonical_order(input_mesh)
                                       : relisted(canonical_order(input_mesh), options.listing);
  const TriangleMesh& input = canonical.mesh;
  SkeletonExtractionResult result;
  result.input_check = check_mesh(input);

  // 1. Repair by defect (pass, fill holes, wrap), then remesh to the fixed vertex budget.
  auto start = std::chrono::steady_clock::now();
  RepairResult repair = repair_mesh(input, result.input_check, options.repair);
  Mesh mesh;
  if (!internal::build_surface_mesh(repair.mesh, &mesh)) {
    if (repair.wrapped) {
      throw MeshError("<mesh>",
                      "extract_skeleton: alpha wrap output is not an oriented 2-manifold");
    }
    RepairOptions forced = options.repair;
    forced.always_wrap = true;
    repair = repair_mesh(input, result.input_check, forced);
    repair.reason = "halfedge construction failed";
  }
  RemeshResult remesh = remesh_mesh(repair.mesh, options.remesh);
  if (!internal::build_surface_mesh(remesh.mesh, &mesh)) {
    throw MeshError("<mesh>", "extract_skeleton: repaired mesh is not an oriented 2-manifold");
  }
  const TriangleMesh& skeletonised = remesh.mesh;
  // Input vertex v is skeletonised vertex v when neither repair nor remeshing rebuilt the surface
  // (hole filling only appends vertices).
  const bool input_vertices_kept = repair.input_vertices_kept && !remesh.remeshed;
  result.wrapped = repair.wrapped;
  result.wrap_reason = repair.reason;
  result.skeletonised_vertices = static_cast<int>(skeletonised.vertices.size());
  result.skeletonised_triangles = static_cast<int>(skeletonised.triangles.size());
  result.repair_seconds = seconds_since(start);

  // 2. Mean curvature flow skeleton.
  start = std::chrono::steady_clock::now();
  Skeleton skeleton;
  {
    const MeshCheck skeletonised_check = check_mesh(skeletonised);
    const McfSkeletonOptions& mcf = options.mcf;
    Skeletonization skeletonizer(mesh);
    skeletonizer.set_max_triangle_angle(mcf.max_triangle_angle_degrees * CGAL_PI / 180.0);
    skeletonizer.set_min_edge_length(mcf.min_edge_length_relative *
                                     skeletonised_check.bbox_diagonal);
    skeletonizer.set_max_iterations(static_cast<std::size_t>(std::max(1, mcf.max_iterations)));
    skeletonizer.set_area_variation_factor(mcf.area_variation_factor);
    skeletonizer.set_quality_speed_tradeoff(mcf.quality_speed_tradeoff);
    skeletonizer.set_medially_centered_speed_tradeoff(mcf.medially_centered_speed_tradeoff);
    skeletonizer.set_is_medially_centered(mcf.is_medially_centered);
    skeletonizer(skeleton);
  }
  result.skeleton_seconds = seconds_since(start);

  const int node_count = static_cast<int>(boost::num_vertices(skeleton));
  if (node_count == 0)
    throw MeshError("<mesh>", "extract_skeleton: skeletoniser returned no nodes");

  // 3. Convert: node i = skeleton vertex i (vecS, so index order is the creation order).
  start = std::chrono::steady_clock::now();
  SkeletonGraph& graph = result.skeleton;
  graph.nodes.resize(node_count);
  std::vector<int> owner(skeletonised.vertices.size(), -1);  // skeletonised vertex -> node
  for (int i = 0; i < node_count; ++i) {
    const auto& vertex = skeleton[static_cast<Skeleton::vertex_descriptor>(i)];
    graph.nodes[i].position = Eigen::Vector3d(vertex.point.x(), vertex.point.y(), vertex.point.z());
    for (const auto& mesh_vertex : vertex.vertices) {
      const std::size_t index = static_cast<std::size_t>(mesh_vertex.idx());
      if (index < owner.size()) owner[index] = i;
    }
  }
  for (const auto& e : boost::make_iterator_range(boost::edges(skeleton))) {
    const int a = static_cast<int>(boost::source(e, skeleton));
    const int b = static_cast<int>(boost::target(e, skeleton));
    if (a != b) graph.edges.emplace_back(std::min(a, b), std::max(a, b));
  }
  std::sort(graph.edges.begin(), graph.edges.end());
  graph.edges.erase(std::unique(graph.edges.begin(), graph.edges.end()), graph.edges.end());

  // Any skeletonised vertex the skeletoniser did not report goes to the nearest node.
  for (std::size_t v = 0; v < owner.size(); ++v) {
    if (owner[v] >= 0) continue;
    double best = std::numeric_limits<double>::infinity();
    for (int i = 0; i < node_count; ++i) {
      const double d = (graph.nodes[i].position - skeletonised.vertices[v]).squaredNorm();
      if (d < best) {
        best = d;
        owner[v] = i;
      }
    }
  }

  // 4. Input vertices per node. On a rebuilt surface (wrapped or remeshed), each input vertex
  //    goes to the node of the skeletonised vertex that is the nearest corner of the skeletonised
  //    triangle closest to it.
  graph.node_vertices.assign(node_count, {});
  if (input_vertices_kept) {
    for (std::size_t v = 0; v < input.vertices.size(); ++v) {
      graph.node_vertices[owner[v]].push_back(canonical.input_vertex[v]);
    }
  } else {
    std::vector<int> wrap_triangle_index;
    const std::vector<Triangle> wrap_triangles =
        non_degenerate_triangles(skeletonised, &wrap_triangle_index);
    Tree wrap_tree(wrap_triangles.cbegin(), wrap_triangles.cend());
    wrap_tree.accelerate_distance_queries();
    for (std::size_t v = 0; v < input.vertices.size(); ++v) {
      const Eigen::Vector3d& p = input.vertices[v];
      const auto closest = wrap_tree.closest_point_and_primitive(to_point(p));
      const auto& tri =
          skeletonised.triangles[wrap_triangle_index[closest.second - wrap_triangles.cbegin()]];
      int nearest_corner = tri[0];
      for (int k = 1; k < 3; ++k) {
        if ((skeletonised.vertices[tri[k]] - p).squaredNorm() <
            (skeletonised.vertices[nearest_corner] - p).squaredNorm()) {
          nearest_corner = tri[k];
        }
      }
      graph.node_vertices[owner[nearest_corner]].push_back(canonical.input_vertex[v]);
    }
  }
  for (auto& vertices : graph.node_vertices) std::sort(vertices.begin(), vertices.end());

  // 5. Radius: distance from each node to the input surface.
  const std::vector<Triangle> input_triangles = non_degenerate_triangles(input, nullptr);
  if (input_triangles.empty()) {
    throw MeshError("<mesh>", "extract_skeleton: input has no non-degenerate triangle");
  }
  Tree input_tree(input_triangles.cbegin(), input_triangles.cend());
  input_tree.accelerate_distance_queries();
  for (auto& node : graph.nodes) {
    node.radius = std::sqrt(input_tree.squared_distance(to_point(node.position)));
  }
  result.radius_seconds = seconds_since(start);
  graph.validate();
  repair.mesh = {};
  result.repair = std::move(repair);
  result.display_mesh = decimate_mesh(remesh.mesh, options.display);
  remesh.mesh = {};
  result.remesh = std::move(remesh);
  return result;
}

}  // namespace evbatch::mesh
