// One test per repair path (left alone, holes filled, mended, parts united, wrapped) and the
// remeshing step.
#include "evbatch/mesh/repair_mesh.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

#include "evbatch/mesh/check_mesh.h"
#include "evbatch/mesh/extract_skeleton.h"
#include "evbatch/mesh/remesh_mesh.h"
#include "mesh_test_support.h"

namespace evbatch::mesh {
namespace {

using testing::append;
using testing::ellipsoid;
using testing::tetrahedron;

// The mesh without the given triangles: one small hole per triangle when they share no vertex.
TriangleMesh punch_holes(const TriangleMesh& mesh, const std::set<int>& triangles) {
  TriangleMesh out;
  out.vertices = mesh.vertices;
  for (int t = 0; t < static_cast<int>(mesh.triangles.size()); ++t) {
    if (triangles.count(t) == 0) out.triangles.push_back(mesh.triangles[t]);
  }
  return out;
}

// The mesh without the triangles around the given vertices, which are left unreferenced.
TriangleMesh punch_rings(const TriangleMesh& mesh, const std::set<int>& centres) {
  TriangleMesh out = mesh;
  out.triangles.erase(std::remove_if(out.triangles.begin(), out.triangles.end(),
                                     [&](const std::array<int, 3>& t) {
                                       return centres.count(t[0]) || centres.count(t[1]) ||
                                              centres.count(t[2]);
                                     }),
                      out.triangles.end());
  return out;
}

TEST(RepairMesh, CleanMeshIsLeftAlone) {
  const TriangleMesh mesh = ellipsoid(3, 1, 1, 12, 16);
  const RepairResult repaired = repair_mesh(mesh, check_mesh(mesh));
  EXPECT_EQ(repaired.action, "none");
  EXPECT_FALSE(repaired.wrapped);
  EXPECT_EQ(repaired.mesh.vertices, mesh.vertices);
  EXPECT_EQ(repaired.mesh.triangles, mesh.triangles);
}

TEST(RepairMesh, SmallHolesAreFilledOnTheOriginalSurface) {
  const TriangleMesh base = ellipsoid(3, 1, 1, 16, 24);
  // Three one-triangle holes far apart on the surface.
  const TriangleMesh holed = punch_holes(base, {40, 300, 600});
  const MeshCheck check = check_mesh(holed);
  ASSERT_GT(check.boundary_edges, 0);
  ASSERT_EQ(check.components, 1);
  const RepairResult repaired = repair_mesh(holed, check);
  EXPECT_EQ(repaired.action, "filled") << repaired.reason;
  EXPECT_FALSE(repaired.wrapped);
  EXPECT_EQ(repaired.holes, 3);
  EXPECT_EQ(repaired.holes_filled, 3);
  EXPECT_GT(repaired.largest_hole_boundary, 0.0);
  EXPECT_TRUE(check_mesh(repaired.mesh).closed_manifold_single_component());
  // The original vertices keep their indices and positions; the patches only append.
  ASSERT_GE(repaired.mesh.vertices.size(), holed.vertices.size());
  for (std::size_t v = 0; v < holed.vertices.size(); ++v) {
    EXPECT_EQ(repaired.mesh.vertices[v], holed.vertices[v]) << "vertex " << v;
  }
  // The filled surface stays on the ellipsoid: no patch vertex far from it.
  for (std::size_t v = holed.vertices.size(); v < repaired.mesh.vertices.size(); ++v) {
    const Eigen::Vector3d& p = repaired.mesh.vertices[v];
    const double level = (p.x() / 3) * (p.x() / 3) + p.y() * p.y() + p.z() * p.z();
    EXPECT_NEAR(level, 1.0, 0.15) << "patch vertex " << v;
  }
}

TEST(RepairMesh, LocalDefectsAreMendedOnTheOriginalSurface) {
  const TriangleMesh base = ellipsoid(3, 1, 1, 16, 24);
  // Holes that leave their centre vertices unreferenced, plus a duplicate and a flipped triangle.
  TriangleMesh broken = punch_rings(base, {30, 250});
  broken.triangles.push_back(broken.triangles[100]);
  std::swap(broken.triangles[200][1], broken.triangles[200][2]);
  const MeshCheck check = check_mesh(broken);
  ASSERT_GT(check.isolated_vertices, 0);
  ASSERT_GT(check.duplicate_triangles, 0);
  ASSERT_EQ(check.components, 1);
  const RepairResult repaired = repair_mesh(broken, check);
  EXPECT_EQ(repaired.action, "mended") << repaired.reason;
  EXPECT_FALSE(repaired.wrapped);
  EXPECT_FALSE(repaired.input_vertices_kept);
  EXPECT_GE(repaired.holes_filled, 2);
  EXPECT_TRUE(check_mesh(repaired.mesh).closed_manifold_single_component());
}

TEST(RepairMesh, ATinyFinIsCutOffAndDropped) {
  TriangleMesh mesh = ellipsoid(3, 1, 1, 16, 24);
  // A small triangle on an existing edge: that edge becomes non-manifold.
  const auto edge = mesh.triangles[100];
  const Eigen::Vector3d mid = 0.5 * (mesh.vertices[edge[0]] + mesh.vertices[edge[1]]);
  mesh.vertices.push_back(mid * 1.01);
  mesh.triangles.push_back({edge[1], edge[0], static_cast<int>(mesh.vertices.size()) - 1});
  const MeshCheck check = check_mesh(mesh);
  ASSERT_EQ(check.non_manifold_edges, 1);
  const RepairResult repaired = repair_mesh(mesh, check);
  EXPECT_EQ(repaired.action, "mended") << repaired.reason;
  EXPECT_EQ(repaired.pieces_dropped, 1);
  EXPECT_TRUE(check_mesh(repaired.mesh).closed_manifold_single_component());
}

TEST(RepairMesh, HoleTooLargeToFillIsWrapped) {
  const TriangleMesh base = ellipsoid(3, 1, 1, 16, 24);
  const TriangleMesh holed = punch_holes(base, {40});
  RepairOptions options;
  options.max_hole_boundary_relative = 1e-6;  // every hole counts as large
  const RepairResult repaired = repair_mesh(holed, check_mesh(holed), options);
  EXPECT_EQ(repaired.action, "wrapped");
  EXPECT_TRUE(repaired.wrapped);
  EXPECT_NE(repaired.reason.find("too large"), std::string::npos) << repaired.reason;
  EXPECT_TRUE(check_mesh(repaired.mesh).closed_manifold_single_component());
  // The open hole sets the alpha above the finest one (the ball must not enter through it).
  const double diagonal = check_mesh(holed).bbox_diagonal;
  EXPECT_GE(repaired.alpha, diagonal / options.alpha_relative);
  EXPECT_LE(repaired.alpha, diagonal / options.min_alpha_relative + 1e-12);
  EXPECT_TRUE(repaired.alpha_rule == "open_hole" || repaired.alpha_rule == "coarsest")
      << repaired.alpha_rule;
}

// The mesh moved by (x, y, z).
TriangleMesh translated(TriangleMesh mesh, double x, double y, double z) {
  for (auto& p : mesh.vertices) p += Eigen::Vector3d(x, y, z);
  return mesh;
}

// Value of the implicit ellipsoid ((p - c) / (a, b, c))^2: 1 on the surface, < 1 inside.
double ellipsoid_level(const Eigen::Vector3d& p, const Eigen::Vector3d& centre,
                       const Eigen::Vector3d& axes) {
  return ((p - centre).array() / axes.array()).square().sum();
}

// The repair of a mesh of `components` components, which must come out united and closed.
RepairResult expect_united(const TriangleMesh& mesh, int components) {
  const MeshCheck check = check_mesh(mesh);
  EXPECT_EQ(check.components, components);
  RepairResult repaired = repair_mesh(mesh, check);
  EXPECT_EQ(repaired.action, "united") << repaired.reason;
  EXPECT_FALSE(repaired.wrapped);
  EXPECT_TRUE(check_mesh(repaired.mesh).closed_manifold_single_component());
  return repaired;
}

TEST(RepairMesh, OverlappingPartsAreUnitedOnTheirOwnSurfaces) {
  // A body and a head modelled apart, the head sunk into the body's end (off its axis, so
  // that no sliver needs removing: PartsWithEdgesInOnePlaneAreUnitedWithoutSlivers).
  TriangleMesh mesh = ellipsoid(3, 1, 1, 16, 24);
  const TriangleMesh head = translated(ellipsoid(0.8, 0.8, 0.8, 12, 16), 3.2, 0.11, 0.07);
  append(&mesh, head);
  const RepairResult repaired = expect_united(mesh, 2);
  EXPECT_EQ(repaired.parts_united, 2);
  EXPECT_EQ(repaired.holes, 0);
  EXPECT_EQ(repaired.pieces_dropped, 0);
  EXPECT_EQ(repaired.self_intersection_faces_removed, 0);  // united at the first try
  // Every vertex lies on one of the parts and inside neither: the union's surface. The
  // polyhedral parts lie within a few percent of their implicit surfaces.
  const Eigen::Vector3d body_centre(0, 0, 0), body_axes(3, 1, 1);
  const Eigen::Vector3d head_centre(3.2, 0.11, 0.07), head_axes(0.8, 0.8, 0.8);
  int on_body = 0, on_head = 0;
  for (const Eigen::Vector3d& p : repaired.mesh.vertices) {
    const double body = ellipsoid_level(p, body_centre, body_axes);
    const double head_level = ellipsoid_level(p, head_centre, head_axes);
    EXPECT_GT(body, 0.9) << p.transpose();
    EXPECT_GT(head_level, 0.9) << p.transpose();
    EXPECT_TRUE(std::abs(body - 1.0) < 0.05 || std::abs(head_level - 1.0) < 0.05) << p.transpose();
    on_body += std::abs(body - 1.0) < 0.05;
    on_head += std::abs(head_level - 1.0) < 0.05;
  }
  EXPECT_GT(on_body, 300);  // most of the body's 362 vertices (those inside the head are gone)
  EXPECT_GT(on_head, 100);  // and of the head's 178
}

TEST(RepairMesh, PartsWithEdgesInOnePlaneAreUnitedWithoutSlivers) {
  // The head on the body's axis: both meshes have edges in the planes y = 0 and z = 0, and the
  // cut along them leaves triangles of zero area, which are flipped or collapsed away.
  TriangleMesh mesh = ellipsoid(3, 1, 1, 16, 24);
  append(&mesh, translated(ellipsoid(0.8, 0.8, 0.8, 12, 16), 3.2, 0, 0));
  const RepairResult repaired = expect_united(mesh, 2);
  EXPECT_EQ(repaired.parts_united, 2);
  EXPECT_EQ(check_mesh(repaired.mesh).degenerate_triangles, 0);
}

TEST(RepairMesh, SelfIntersectionsWhereThePartsMeetAreRemovedBeforeTheUnion) {
  // A fold in the head's surface where it passes through the body's: two neighbouring vertices
  // on that seam swap places, so the triangles around them cross each other. The union refuses a
  // self-intersection where the parts meet; the fold is cut out and refilled, and the parts unite.
  const Eigen::Vector3d body_axes(3, 1, 1), head_centre(3.2, 0.11, 0.07), head_axes(0.8, 0.8, 0.8);
  TriangleMesh mesh = ellipsoid(3, 1, 1, 16, 24);
  TriangleMesh head = translated(ellipsoid(0.8, 0.8, 0.8, 12, 16), 3.2, 0.11, 0.07);
  int v = 0;  // the head's vertex closest to the body's surface
  for (int k = 1; k < static_cast<int>(head.vertices.size()); ++k) {
    if (std::abs(ellipsoid_level(head.vertices[k], {0, 0, 0}, body_axes) - 1.0) <
        std::abs(ellipsoid_level(head.vertices[v], {0, 0, 0}, body_axes) - 1.0)) {
      v = k;
    }
  }
  const auto& first = *std::find_if(head.triangles.begin(), head.triangles.end(),
                                    [v](const std::array<int, 3>& t) {
                                      return t[0] == v || t[1] == v || t[2] == v;
                                    });
  const int w = first[0] == v ? first[1] : first[0];
  std::swap(head.vertices[v], head.vertices[w]);
  append(&mesh, head);
  const RepairResult repaired = expect_united(mesh, 2);
  EXPECT_EQ(repaired.parts_united, 2);
  // The fold's faces, not the head's: its two vertices touch at most a dozen triangles.
  EXPECT_GT(repaired.self_intersection_faces_removed, 0);
  EXPECT_LE(repaired.self_intersection_faces_removed, 12);
  // Every vertex lies inside neither part and about on one of them: the union's surface, with
  // about as much of each part as the plain union keeps (OverlappingPartsAreUnited...).
  int on_body = 0, on_head = 0;
  for (const Eigen::Vector3d& p : repaired.mesh.vertices) {
    const double body = ellipsoid_level(p, {0, 0, 0}, body_axes);
    const double head_level = ellipsoid_level(p, head_centre, head_axes);
    EXPECT_GT(std::min(body, head_level), 0.9) << p.transpose();
    EXPECT_LT(std::min(body, head_level), 1.1) << p.transpose();
    on_body += std::abs(body - 1.0) < 0.05;
    on_head += std::abs(head_level - 1.0) < 0.05;
  }
  EXPECT_GT(on_body, 300);
  EXPECT_GT(on_head, 100);
}

TEST(RepairMesh, APartWithASmallHoleIsFilledBeforeTheUnion) {
  TriangleMesh mesh = ellipsoid(3, 1, 1, 16, 24);
  append(&mesh, translated(punch_holes(ellipsoid(0.8, 0.8, 0.8, 12, 16), {100}), 3.2, 0.11, 0.07));
  ASSERT_EQ(check_mesh(mesh).boundary_edges, 3);
  const RepairResult repaired = expect_united(mesh, 2);
  EXPECT_EQ(repaired.holes, 1);
  EXPECT_EQ(repaired.holes_filled, 1);
}

TEST(RepairMesh, ATinyPieceApartIsDroppedFromTheUnion) {
  TriangleMesh mesh = ellipsoid(3, 1, 1, 16, 24);
  append(&mesh, translated(ellipsoid(0.8, 0.8, 0.8, 12, 16), 3.2, 0.11, 0.07));
  TriangleMesh speck = tetrahedron(0, 3, 0);  // far from both parts: 0.1 units across
  for (auto& p : speck.vertices) p = Eigen::Vector3d(0, 3, 0) + 0.1 * (p - Eigen::Vector3d(0, 3, 0));
  append(&mesh, speck);
  const RepairResult repaired = expect_united(mesh, 3);
  EXPECT_EQ(repaired.parts_united, 3);
  EXPECT_EQ(repaired.pieces_dropped, 1);
}

TEST(RepairMesh, APartInsideAnotherDisappearsInTheUnion) {
  // An eye modelled as a closed sphere inside the head: the union's surface is the body alone.
  const TriangleMesh body = ellipsoid(3, 1, 1, 16, 24);
  TriangleMesh mesh = body;
  append(&mesh, translated(ellipsoid(0.3, 0.3, 0.3, 8, 12), 2.0, 0.1, 0.2));
  const RepairResult repaired = expect_united(mesh, 2);
  EXPECT_EQ(repaired.parts_united, 2);
  EXPECT_EQ(repaired.mesh.vertices.size(), body.vertices.size());
  EXPECT_EQ(repaired.mesh.triangles.size(), body.triangles.size());
}

TEST(RepairMesh, PartsThatDoNotOverlapAreWrapped) {
  // Two bodies side by side: a union leaves two pieces, too large to drop; the wrap decides.
  TriangleMesh mesh = ellipsoid(3, 1, 1, 12, 16);
  append(&mesh, translated(ellipsoid(3, 1, 1, 12, 16), 0, 2.5, 0));
  const MeshCheck check = check_mesh(mesh);
  ASSERT_EQ(check.components, 2);
  const RepairResult repaired = repair_mesh(mesh, check);
  EXPECT_EQ(repaired.action, "wrapped");
  EXPECT_NE(repaired.reason.find("do not overlap"), std::string::npos) << repaired.reason;
  EXPECT_EQ(repaired.parts_united, 0);
}

TEST(RepairMesh, SeveralComponentsAreWrappedAtTheFinestAlphaWhenUnitingIsOff) {
  TriangleMesh mesh = ellipsoid(3, 1, 1, 12, 16);
  append(&mesh, tetrahedron(2.5, 0, 0));  // overlapping a part, as a separately modelled head
  const MeshCheck check = check_mesh(mesh);
  ASSERT_EQ(check.components, 2);
  RepairOptions options;
  options.unite_parts = false;
  const RepairResult repaired = repair_mesh(mesh, check, options);
  EXPECT_EQ(repaired.action, "wrapped");
  EXPECT_EQ(repaired.alpha_rule, "finest");
  EXPECT_DOUBLE_EQ(repaired.alpha, check.bbox_diagonal / RepairOptions{}.alpha_relative);
  EXPECT_TRUE(check_mesh(repaired.mesh).closed_manifold_single_component());
}

TEST(RepairMesh, FillingOffWrapsHoles) {
  const TriangleMesh holed = punch_holes(ellipsoid(3, 1, 1, 16, 24), {40});
  RepairOptions options;
  options.fill_holes = false;
  const RepairResult repaired = repair_mesh(holed, check_mesh(holed), options);
  EXPECT_EQ(repaired.action, "wrapped");
  EXPECT_TRUE(check_mesh(repaired.mesh).closed_manifold_single_component());
}

TEST(RepairMesh, OptionsValidateThemselves) {
  RepairOptions options;
  EXPECT_NO_THROW(options.validate());
  options.alpha_relative = 10.0;  // finer bound coarser than the coarsest (40)
  EXPECT_THROW(options.validate(), std::invalid_argument);
  options = {};
  options.max_hole_boundary_relative = 0.0;
  EXPECT_THROW(options.validate(), std::invalid_argument);
  const TriangleMesh mesh = ellipsoid(3, 1, 1, 12, 16);
  EXPECT_THROW((void)repair_mesh(mesh, check_mesh(mesh), options), MeshError);
}

TEST(RemeshMesh, ReachesTheVertexBudgetAndStaysClosed) {
  const TriangleMesh mesh = ellipsoid(3, 1, 1, 40, 60);  // ~2.3k vertices, bunched at the poles
  for (bool adaptive : {false, true}) {
    SCOPED_TRACE(adaptive ? "adaptive" : "uniform");
    RemeshOptions options;
    options.target_vertices = 800;
    options.adaptive = adaptive;
    const RemeshResult result = remesh_mesh(mesh, options);
    ASSERT_TRUE(result.remeshed) << result.note;
    EXPECT_EQ(result.vertices_before, static_cast<int>(mesh.vertices.size()));
    // Adaptive: the edge collapse stops at the budget. Uniform: "about" (CGAL keeps edges in
    // [0.8 L, 1.33 L], so the count lands above the budget, more so without relaxation).
    if (adaptive) {
      EXPECT_NEAR(result.vertices_after, 800, 800 * 0.05);
    } else {
      EXPECT_GE(result.vertices_after, 800 * 0.8);
      EXPECT_LE(result.vertices_after, 800 * 1.5);
    }
    EXPECT_EQ(result.vertices_after, static_cast<int>(result.mesh.vertices.size()));
    EXPECT_GT(result.target_edge_length, 0.0);
    EXPECT_TRUE(check_mesh(result.mesh).closed_manifold_single_component());
    // Deterministic: the same input gives the same mesh.
    const RemeshResult again = remesh_mesh(mesh, options);
    EXPECT_EQ(again.mesh.vertices, result.mesh.vertices);
    EXPECT_EQ(again.mesh.triangles, result.mesh.triangles);
  }
}

// Mean length of the edges whose midpoint satisfies `where`.
template <class Where>
double mean_edge_length(const TriangleMesh& mesh, Where where) {
  double sum = 0.0;
  int count = 0;
  for (const auto& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d& p = mesh.vertices[t[k]];
      const Eigen::Vector3d& q = mesh.vertices[t[(k + 1) % 3]];
      if (!where(0.5 * (p + q))) continue;
      sum += (p - q).norm();
      ++count;
    }
  }
  return count > 0 ? sum / count : 0.0;
}

TEST(RemeshMesh, ThicknessSizingSpendsTheBudgetOnThinParts) {
  // A flat ellipsoid: 0.4 thick at its centre, thinning to nothing towards x = +-3.
  const TriangleMesh mesh = ellipsoid(3, 1, 0.2, 40, 60);
  RemeshOptions options;
  options.target_vertices = 800;
  options.thickness_range = 8.0;
  const RemeshResult result = remesh_mesh(mesh, options);
  ASSERT_TRUE(result.remeshed) << result.note;
  EXPECT_NEAR(result.vertices_after, 800, 800 * 0.05);
  EXPECT_TRUE(check_mesh(result.mesh).closed_manifold_single_component());
  // Every inward ray of a closed surface meets its other side; the median is about the
  // ellipsoid's typical thickness (between its rim's and its centre's 0.4).
  EXPECT_EQ(result.rays_missed_share, 0.0);
  EXPECT_GT(result.median_thickness, 0.05);
  EXPECT_LT(result.median_thickness, 0.4);
  const auto tips = [](const Eigen::Vector3d& p) { return std::abs(p.x()) > 2.4; };
  const auto centre = [](const Eigen::Vector3d& p) { return std::abs(p.x()) < 1.0; };
  const double tip_edges = mean_edge_length(result.mesh, tips);
  const double centre_edges = mean_edge_length(result.mesh, centre);
  ASSERT_GT(tip_edges, 0.0);
  EXPECT_LT(tip_edges, 0.7 * centre_edges) << "tips " << tip_edges << ", centre " << centre_edges;
  // At range 1 every thickness is clamped to the median: plain shortest-edge-first collapse,
  // which spends the budget evenly.
  options.thickness_range = 1.0;
  const RemeshResult even = remesh_mesh(mesh, options);
  ASSERT_TRUE(even.remeshed) << even.note;
  EXPECT_GT(mean_edge_length(even.mesh, tips), 0.7 * mean_edge_length(even.mesh, centre));
  // Deterministic.
  options.thickness_range = 8.0;
  const RemeshResult again = remesh_mesh(mesh, options);
  EXPECT_EQ(again.mesh.vertices, result.mesh.vertices);
  EXPECT_EQ(again.mesh.triangles, result.mesh.triangles);
  options.thickness_range = 0.5;
  EXPECT_THROW(options.validate(), std::invalid_argument);
}

TEST(RemeshMesh, OffPassesThrough) {
  const TriangleMesh mesh = ellipsoid(3, 1, 1, 12, 16);
  RemeshOptions options;
  options.target_vertices = 0;
  const RemeshResult result = remesh_mesh(mesh, options);
  EXPECT_FALSE(result.remeshed);
  EXPECT_EQ(result.note, "off");
  EXPECT_EQ(result.mesh.vertices, mesh.vertices);
  options.target_vertices = 50;
  EXPECT_THROW(options.validate(), std::invalid_argument);
}

TEST(ExtractSkeleton, HoledMeshIsFilledAndEveryInputVertexHasANode) {
  const TriangleMesh holed = punch_holes(ellipsoid(3, 1, 1, 24, 32), {40, 700});
  const SkeletonExtractionResult result = extract_skeleton(holed, {});
  EXPECT_EQ(result.repair.action, "filled");
  EXPECT_FALSE(result.wrapped);
  std::vector<int> seen(holed.vertices.size(), 0);
  for (const auto& list : result.skeleton.node_vertices) {
    for (int v : list) {
      ASSERT_LT(v, static_cast<int>(holed.vertices.size()));
      ++seen[v];
    }
  }
  for (std::size_t v = 0; v < seen.size(); ++v) EXPECT_EQ(seen[v], 1) << "input vertex " << v;
}

}  // namespace
}  // namespace evbatch::mesh
