#include "evbatch/mesh/repair_mesh.h"

#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/border.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/repair_degeneracies.h>
#include <CGAL/Polygon_mesh_processing/repair_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/repair_self_intersections.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/alpha_wrap_3.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <numeric>
#include <optional>
#include <set>
#include <stdexcept>

#include "internal/surface_mesh.h"

namespace evbatch::mesh {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = internal::SurfaceMesh;
// The union runs on exact constructions: with inexact ones CGAL rounds the intersection points
// from lazily evaluated intervals, whose width depends on what else forced an exact evaluation
// (assertions do in a Debug build), so two builds would cut the parts at different doubles.
using ExactKernel = CGAL::Exact_predicates_exact_constructions_kernel;
using ExactMesh = CGAL::Surface_mesh<ExactKernel::Point_3>;
namespace PMP = CGAL::Polygon_mesh_processing;

std::string join(const std::vector<std::string>& parts) {
  std::string out;
  for (const auto& part : parts) out += (out.empty() ? "" : ", ") + part;
  return out;
}

// The wrap's or the filled mesh's soup; every face of both is a triangle.
TriangleMesh to_soup(const Mesh& mesh) {
  std::optional<TriangleMesh> soup = internal::to_triangle_mesh(mesh);
  if (!soup) throw MeshError("<mesh>", "repair_mesh: a face that is not a triangle");
  return std::move(*soup);
}

// Lengths of the boundary loops of a soup: connected pieces of its one-triangle edges.
std::vector<double> boundary_loop_lengths(const TriangleMesh& soup) {
  std::map<std::pair<int, int>, int> uses;
  for (const auto& t : soup.triangles) {
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      if (a != b) ++uses[{std::min(a, b), std::max(a, b)}];
    }
  }
  std::vector<int> parent(soup.vertices.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  std::vector<std::pair<int, int>> edges;
  for (const auto& [edge, count] : uses) {
    if (count != 1) continue;
    edges.push_back(edge);
    parent[find(edge.first)] = find(edge.second);
  }
  std::map<int, double> length_of_root;
  for (const auto& [a, b] : edges) {
    length_of_root[find(a)] += (soup.vertices[a] - soup.vertices[b]).norm();
  }
  std::vector<double> lengths;
  for (const auto& [root, length] : length_of_root) lengths.push_back(length);
  return lengths;
}

// The soup mended into a halfedge mesh by CGAL's soup repair (merged duplicate points, removed
// degenerate and duplicate triangles) and orientation (non-manifold edges and vertices are cut
// apart, which leaves small holes); false when it still is not a polygon mesh.
bool mend_soup(const TriangleMesh& soup, Mesh* mesh) {
  std::vector<Point> points;
  points.reserve(soup.vertices.size());
  for (const auto& p : soup.vertices) points.emplace_back(p.x(), p.y(), p.z());
  std::vector<std::vector<std::size_t>> polygons;
  polygons.reserve(soup.triangles.size());
  for (const auto& t : soup.triangles) {
    polygons.push_back({static_cast<std::size_t>(t[0]), static_cast<std::size_t>(t[1]),
                        static_cast<std::size_t>(t[2])});
  }
  PMP::repair_polygon_soup(points, polygons);
  PMP::orient_polygon_soup(points, polygons);
  if (polygons.empty() || !PMP::is_polygon_soup_a_polygon_mesh(polygons)) return false;
  mesh->clear();
  PMP::polygon_soup_to_polygon_mesh(points, polygons, *mesh);
  return mesh->number_of_faces() > 0;
}

// Drops every piece but the largest (by area) when the others hold at most `max_share` of the
// area together; returns how many were dropped, or -1 when they hold more (mesh untouched).
int drop_small_pieces(Mesh* mesh, double max_share) {
  auto component = mesh->add_property_map<Mesh::Face_index, std::size_t>("f:piece", 0).first;
  const std::size_t pieces = PMP::connected_components(*mesh, component);
  if (pieces <= 1) {
    mesh->remove_property_map(component);
    return 0;
  }
  std::vector<double> area(pieces, 0.0);
  double total = 0.0;
  for (Mesh::Face_index f : mesh->faces()) {
    const double a = CGAL::to_double(PMP::face_area(f, *mesh));
    area[component[f]] += a;
    total += a;
  }
  const double largest = *std::max_element(area.begin(), area.end());
  mesh->remove_property_map(component);
  if (total - largest > max_share * total) return -1;
  PMP::keep_largest_connected_components(*mesh, 1);  // largest by faces: the body
  return static_cast<int>(pieces) - 1;
}

// Length of the boundary loop through halfedge h (model units).
double loop_length(const Mesh& mesh, Mesh::Halfedge_index h) {
  double length = 0.0;
  for (Mesh::Halfedge_index e : CGAL::halfedges_around_face(h, mesh)) {
    length += std::sqrt(CGAL::to_double(
        CGAL::squared_distance(mesh.point(mesh.source(e)), mesh.point(mesh.target(e)))));
  }
  return length;
}

// Closes the boundary loop through h on the surface around it; true when faces were added.
bool fill_loop(Mesh* mesh, Mesh::Halfedge_index h, const RepairOptions& options) {
  std::vector<Mesh::Face_index> faces;
  std::vector<Mesh::Vertex_index> vertices;
  if (options.fair_holes) {
    // A failed fairing leaves the refined triangulation in place, which still closes the hole.
    (void)PMP::triangulate_refine_and_fair_hole(*mesh, h, std::back_inserter(faces),
                                                std::back_inserter(vertices));
  } else {
    PMP::triangulate_and_refine_hole(*mesh, h, std::back_inserter(faces),
                                     std::back_inserter(vertices));
  }
  return !faces.empty();
}

// Fills every hole of the mesh on its own surface when the longest is at most `max_length`.
// Returns "" on success, else why not (result untouched but for the hole figures). With `mend`,
// the soup goes through mend_soup and drop_small_pieces first (vertex indices change); without,
// it must be an oriented manifold already (indices kept, new ones appended).
std::string fill_small_holes(const TriangleMesh& soup, bool mend, const RepairOptions& options,
                             double max_length, RepairResult* result) {
  Mesh mesh;
  if (!(mend ? mend_soup(soup, &mesh) : internal::build_surface_mesh(soup, &mesh))) {
    return "the soup could not be mended";
  }
  if (mend) {
    const int dropped = drop_small_pieces(&mesh, options.max_dropped_area_share);
    if (dropped < 0) return "mending cut off pieces too large to drop";
    if (dropped > 0) mesh.collect_garbage();
    result->pieces_dropped = dropped;
  }
  std::vector<Mesh::Halfedge_index> loops;
  PMP::extract_boundary_cycles(mesh, std::back_inserter(loops));
  result->holes = static_cast<int>(loops.size());
  for (Mesh::Halfedge_index h : loops) {
    result->largest_hole_boundary = std::max(result->largest_hole_boundary, loop_length(mesh, h));
  }
  if (result->largest_hole_boundary > max_length) return "a hole is too large to fill";
  for (Mesh::Halfedge_index h : loops) {
    if (fill_loop(&mesh, h, options)) ++result->holes_filled;
  }
  result->mesh = to_soup(mesh);
  return "";
}

// A part closed on its own surface and oriented outward; "" on success, else why not.
std::string close_part(Mesh* part, const RepairOptions& options, double max_length,
                       RepairResult* result) {
  std::vector<Mesh::Halfedge_index> loops;
  PMP::extract_boundary_cycles(*part, std::back_inserter(loops));
  result->holes += static_cast<int>(loops.size());
  double largest = 0.0;
  for (Mesh::Halfedge_index h : loops) largest = std::max(largest, loop_length(*part, h));
  result->largest_hole_boundary = std::max(result->largest_hole_boundary, largest);
  if (!loops.empty() && !options.fill_holes) return "a part is open";
  if (largest > max_length) return "a part has a hole too large to fill";
  for (Mesh::Halfedge_index h : loops) {
    if (fill_loop(part, h, options)) ++result->holes_filled;
  }
  if (!CGAL::is_closed(*part)) return "a part stays open after hole filling";
  // Outward by the sign of the enclosed volume: real meshes often intersect themselves away
  // from where the parts meet (a closed mouth, a folded ear), which the union tolerates but
  // orient_to_bound_a_volume does not.
  if (CGAL::to_double(PMP::volume(*part)) < 0.0) PMP::reverse_face_orientations(*part);
  return "";
}

// `mesh` on another point type, each point through `convert` (vertex and face order kept).
template <class Out, class In, class Convert>
Out with_points(const In& mesh, Convert convert) {
  Out out;
  std::vector<typename Out::Vertex_index> vertex(mesh.number_of_vertices() +
                                                 mesh.number_of_removed_vertices());
  for (typename In::Vertex_index v : mesh.vertices()) {
    vertex[v.idx()] = out.add_vertex(convert(mesh.point(v)));
  }
  for (typename In::Face_index f : mesh.faces()) {
    std::vector<typename Out::Vertex_index> corners;
    for (typename In::Vertex_index v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) {
      corners.push_back(vertex[v.idx()]);
    }
    out.add_face(corners);
  }
  return out;
}

ExactMesh to_exact(const Mesh& mesh) {
  return with_points<ExactMesh>(
      mesh, [](const Point& p) { return ExactKernel::Point_3(p.x(), p.y(), p.z()); });
}

// Each coordinate rounded from its exact value: the same bits from any build.
Mesh to_inexact(const ExactMesh& mesh) {
  return with_points<Mesh>(mesh, [](const ExactKernel::Point_3& p) {
    return Point(CGAL::to_double(CGAL::exact(p.x())), CGAL::to_double(CGAL::exact(p.y())),
                 CGAL::to_double(CGAL::exact(p.z())));
  });
}

// Removes the triangles of (numerically) zero area that a union leaves where two parts meet
// along edges in one plane (mirror-symmetric parts modelled apart both have edges in the
// symmetry plane): CGAL flips caps and collapses needles among them, collapses no longer than
// diagonal / 1000. The caller's check_mesh says whether any is left.
void remove_slivers(Mesh* mesh, double diagonal) {
  const double tolerance = kDegenerateAreaRelative * diagonal * diagonal;
  std::vector<Mesh::Face_index> slivers;
  for (Mesh::Face_index f : mesh->faces()) {
    const auto h = mesh->halfedge(f);
    const Point& a = mesh->point(mesh->source(h));
    const Point& b = mesh->point(mesh->target(h));
    const Point& c = mesh->point(mesh->target(mesh->next(h)));
    const auto cross = CGAL::cross_product(b - a, c - a);
    if (std::sqrt(CGAL::to_double(cross.squared_length())) <= tolerance) slivers.push_back(f);
  }
  if (slivers.empty()) return;
  constexpr double kCapCosine = -0.996;  // an angle above ~175 degrees makes a cap
  constexpr double kNeedleRatio = 100.0;  // longest / shortest edge above this makes a needle
  (void)PMP::experimental::remove_almost_degenerate_faces(slivers, *mesh, kCapCosine,
                                                          kNeedleRatio, 1e-3 * diagonal);
}

constexpr const char* kSelfIntersectionWhereTheyMeet =
    "the parts intersect themselves where they meet";

// The corefinement union of the closed parts (`closed`: area and index, largest first) on exact
// constructions; "" on success, else why not.
std::string union_of_parts(const std::vector<Mesh>& parts,
                           const std::vector<std::pair<double, std::size_t>>& closed,
                           ExactMesh* united) {
  ExactMesh exact_union = to_exact(parts[closed.front().second]);
  for (std::size_t k = 1; k < closed.size(); ++k) {
    ExactMesh part = to_exact(parts[closed[k].second]);
    ExactMesh out;
    try {
      if (!PMP::corefine_and_compute_union(exact_union, part, out,
                                           CGAL::parameters::throw_on_self_intersection(true))) {
        return "the union of the parts is not a manifold";
      }
    } catch (const PMP::Corefinement::Self_intersection_exception&) {
      return kSelfIntersectionWhereTheyMeet;
    }
    exact_union = std::move(out);
  }
  *united = std::move(exact_union);
  return "";
}

// The box around face f and the faces that share a vertex with it: a margin around f, since the
// corefinement checks for self-intersections among the faces whose boxes meet the other part's
// edges, which a test of f's own triangle alone can miss.
CGAL::Bbox_3 one_ring_box(const Mesh& mesh, Mesh::Face_index f) {
  CGAL::Bbox_3 box;
  for (Mesh::Vertex_index v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) {
    for (Mesh::Face_index g : CGAL::faces_around_target(mesh.halfedge(v), mesh)) {
      if (g == Mesh::null_face()) continue;
      for (Mesh::Vertex_index w : CGAL::vertices_around_face(mesh.halfedge(g), mesh)) {
        box += mesh.point(w).bbox();
      }
    }
  }
  return box;
}

// Treats, on each closed part, the self-intersecting face pairs of which a face's one-ring box
// meets another closed part's triangles, by CGAL's remove_self_intersections (which smooths the
// region or cuts it out and refills it, growing it where needed; the genus may change).
// Self-intersections away from the other parts (a closed mouth, a folded ear) are left as they
// are: the union tolerates them. Returns the number of faces selected for treatment, or -1 when
// a part does not stay closed.
int remove_self_intersections_where_parts_meet(
    std::vector<Mesh>* parts, const std::vector<std::pair<double, std::size_t>>& closed) {
  using Primitive = CGAL::AABB_face_graph_triangle_primitive<Mesh>;
  using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;
  int treated = 0;
  for (const auto& [area, k] : closed) {
    Mesh& part = (*parts)[k];
    std::vector<std::pair<Mesh::Face_index, Mesh::Face_index>> pairs;
    PMP::self_intersections(part, std::back_inserter(pairs));
    if (pairs.empty()) continue;
    std::vector<Tree> others;
    others.reserve(closed.size());
    for (const auto& [other_area, j] : closed) {
      if (j == k) continue;
      const Mesh& other = (*parts)[j];
      others.emplace_back(faces(other).first, faces(other).second, other);
    }
    auto near_another_part = [&](Mesh::Face_index f) {
      const CGAL::Bbox_3 box = one_ring_box(part, f);
      for (const Tree& tree : others) {
        if (tree.do_intersect(box)) return true;
      }
      return false;
    };
    std::set<Mesh::Face_index> faces_to_treat;
    for (const auto& [f, g] : pairs) {
      if (near_another_part(f) || near_another_part(g)) {
        faces_to_treat.insert(f);
        faces_to_treat.insert(g);
      }
    }
    if (faces_to_treat.empty()) continue;
    treated += static_cast<int>(faces_to_treat.size());
    (void)PMP::experimental::remove_self_intersections(faces_to_treat, part,
                                                       CGAL::parameters::preserve_genus(false));
    part.collect_garbage();
    if (!CGAL::is_closed(part) || part.is_empty()) return -1;
  }
  return treated;
}

// One surface from several overlapping parts (a head or limbs modelled apart, eyes inside the
// head): each part's holes are filled on its own surface, and the closed parts are united by
// CGAL's corefinement, which keeps their triangles outside the others and cuts them where they
// meet. The union checks for self-intersections only near where the parts meet; those are
// removed on the parts and the union tried once more (a second failure goes to the wrap). Parts
// that cannot be closed are dropped when they hold at most max_dropped_area_share of the area,
// and so are pieces left apart from the largest (nothing overlaps them). `diagonal`: the input's
// bounding-box diagonal, which scales the hole bound and the sliver removal. Returns "" on
// success, else why not.
std::string unite_parts(const TriangleMesh& soup, const RepairOptions& options, double diagonal,
                        RepairResult* result) {
  const double max_length = options.max_hole_boundary_relative * diagonal;
  Mesh mesh;
  if (!internal::build_surface_mesh(soup, &mesh) && !mend_soup(soup, &mesh)) {
    return "the parts could not be mended";
  }
  std::vector<Mesh> parts;
  PMP::split_connected_components(mesh, parts);
  double total_area = 0.0, dropped_area = 0.0;
  std::string first_failure;
  std::vector<std::pair<double, std::size_t>> closed;  // (area, part), largest first
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const double area = CGAL::to_double(PMP::area(parts[k]));
    total_area += area;
    const std::string failure = close_part(&parts[k], options, max_length, result);
    if (failure.empty()) {
      closed.emplace_back(area, k);
    } else {
      dropped_area += area;
      ++result->pieces_dropped;
      if (first_failure.empty()) first_failure = failure;
    }
  }
  if (closed.empty() || dropped_area > options.max_dropped_area_share * total_area) {
    return first_failure.empty() ? "no part could be closed" : first_failure;
  }
  std::stable_sort(closed.begin(), closed.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  ExactMesh exact_union;
  std::string failure = union_of_parts(parts, closed, &exact_union);
  if (failure == kSelfIntersectionWhereTheyMeet) {
    // A surface that meets itself where the parts meet (a skin fold at a neck, a fill patch
    // through a nearby wall): those self-intersections are treated on each part, and the union
    // is tried once more.
    const int treated = remove_self_intersections_where_parts_meet(&parts, closed);
    if (treated < 0) return "removing the self-intersections where the parts meet failed";
    if (treated == 0) return failure + " (none close enough to another part to treat)";
    result->self_intersection_faces_removed = treated;
    failure = union_of_parts(parts, closed, &exact_union);
    if (failure == kSelfIntersectionWhereTheyMeet) {
      failure += ", still after treating " + std::to_string(treated) + " faces";
    }
  }
  if (!failure.empty()) return failure;
  Mesh united = to_inexact(exact_union);
  remove_slivers(&united, diagonal);
  const int apart = drop_small_pieces(&united, options.max_dropped_area_share);
  if (apart < 0) return "parts that do not overlap hold too much of the surface";
  united.collect_garbage();  // the union's output and the sliver removal leave removed elements
  result->pieces_dropped += apart;
  result->parts_united = static_cast<int>(closed.size());
  result->mesh = to_soup(united);
  return "";
}

}  // namespace

void RepairOptions::validate() const {
  auto positive = [](double value, const char* field) {
    if (!(value > 0.0) || !std::isfinite(value)) {
      throw std::invalid_argument(std::string(field) + " must be a finite number > 0");
    }
  };
  positive(max_hole_boundary_relative, "max_hole_boundary_relative");
  positive(alpha_relative, "alpha_relative");
  positive(min_alpha_relative, "min_alpha_relative");
  positive(offset_relative, "offset_relative");
  if (!(max_dropped_area_share >= 0.0) || !(max_dropped_area_share < 1.0)) {
    throw std::invalid_argument("max_dropped_area_share must be in [0, 1)");
  }
  if (!(alpha_hole_factor >= 0.0) || !std::isfinite(alpha_hole_factor)) {
    throw std::invalid_argument("alpha_hole_factor must be a finite number >= 0");
  }
  if (min_alpha_relative > alpha_relative) {
    throw std::invalid_argument(
        "min_alpha_relative (the coarsest alpha) must be <= alpha_relative (the finest)");
  }
}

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
  try {
    options.validate();
  } catch (const std::invalid_argument& e) {
    throw MeshError(source, std::string("repair_mesh: ") + e.what());
  }
  auto finish = [&](RepairResult& result) {
    result.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };

  RepairResult result;
  const bool clean = check.closed_manifold_single_component();
  if (clean && !options.always_wrap) {
    result.input_vertices_kept = true;
    result.mesh = mesh;
    result.reason = "clean closed manifold";
    finish(result);
    return result;
  }
  if (check.bbox_diagonal <= 0.0) throw MeshError(source, "repair_mesh: zero-size bounding box");
  result.reason = clean ? "always_wrap requested" : join(check.problems());

  // One component: mend it on its own surface. Holes only: fill them, vertex indices kept.
  // Local defects (non-manifold spots, flipped, degenerate or duplicate triangles, unreferenced
  // vertices): CGAL's soup repair and orientation first, then fill what that opened.
  const bool holes_only = !clean && check.boundary_edges > 0 && check.components == 1 &&
                          check.non_manifold_edges == 0 && check.non_manifold_vertices == 0 &&
                          check.inconsistently_oriented_edges == 0 &&
                          check.degenerate_triangles == 0 && check.duplicate_triangles == 0 &&
                          check.isolated_vertices == 0;
  if (!clean && check.components == 1 && options.fill_holes && !options.always_wrap) {
    RepairResult filled = result;
    const bool mend = !holes_only;
    const std::string failure = fill_small_holes(
        mesh, mend, options, options.max_hole_boundary_relative * check.bbox_diagonal, &filled);
    if (failure.empty()) {
      if (check_mesh(filled.mesh).closed_manifold_single_component()) {
        filled.action = mend ? "mended" : "filled";
        filled.input_vertices_kept = !mend;
        finish(filled);
        return filled;
      }
      result.reason += mend ? "; mending left defects" : "; hole filling left defects";
    } else {
      result.reason += "; " + failure;
    }
    result.holes = filled.holes;
    result.largest_hole_boundary = filled.largest_hole_boundary;
  }

  // Several components: fill and unite them on their own surfaces.
  if (!clean && check.components > 1 && options.unite_parts && !options.always_wrap) {
    RepairResult united = result;
    std::string failure;
    try {
      failure = unite_parts(mesh, options, check.bbox_diagonal, &united);
    } catch (const std::exception& e) {
      failure = std::string("uniting the parts failed: ") + e.what();
    }
    if (failure.empty()) {
      const MeshCheck united_check = check_mesh(united.mesh);
      if (united_check.closed_manifold_single_component()) {
        united.action = "united";
        united.input_vertices_kept = false;
        finish(united);
        return united;
      }
      failure = "the united parts left defects (" + join(united_check.problems()) + ")";
    }
    result.reason += "; " + failure;
    result.holes = united.holes;
    result.largest_hole_boundary = united.largest_hole_boundary;
    result.self_intersection_faces_removed = united.self_intersection_faces_removed;
  }

  // Wrap, at the finest alpha that keeps the ball out of the holes left open.
  result.action = "wrapped";
  result.wrapped = true;
  result.input_vertices_kept = false;
  const double finest = check.bbox_diagonal / options.alpha_relative;
  const double coarsest = check.bbox_diagonal / options.min_alpha_relative;
  result.alpha = finest;
  result.alpha_rule = "finest";
  if (check.components == 1 && check.boundary_edges > 0) {
    const std::vector<double> loops = boundary_loop_lengths(mesh);
    const double largest = loops.empty() ? 0.0 : *std::max_element(loops.begin(), loops.end());
    if (result.holes == 0) result.holes = static_cast<int>(loops.size());
    result.largest_hole_boundary = std::max(result.largest_hole_boundary, largest);
    const double hole_alpha = options.alpha_hole_factor * largest / (2.0 * CGAL_PI);
    if (hole_alpha > result.alpha) {
      result.alpha = std::min(hole_alpha, coarsest);
      result.alpha_rule = hole_alpha > coarsest ? "coarsest" : "open_hole";
    }
  }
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
  const std::size_t before = PMP::connected_components(
      wrap, wrap.add_property_map<Mesh::Face_index, std::size_t>("f:cc", 0).first);
  if (before > 1) {
    PMP::keep_largest_connected_components(wrap, 1);
    wrap.collect_garbage();
    result.wrap_components_dropped = static_cast<int>(before) - 1;
  }
  result.mesh = to_soup(wrap);
  finish(result);
  return result;
}

}  // namespace evbatch::mesh
