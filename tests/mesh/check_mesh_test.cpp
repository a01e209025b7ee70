#include "evbatch/mesh/check_mesh.h"

#include <gtest/gtest.h>

#include "evbatch/mesh/read_mesh.h"
#include "mesh_test_support.h"

namespace evbatch::mesh {
namespace {

using testing::append;
using testing::tetrahedron;

bool mentions(const MeshCheck& check, const std::string& text) {
  for (const auto& line : check.problems()) {
    if (line.find(text) != std::string::npos) return true;
  }
  return false;
}

TEST(CheckMesh, CleanTetrahedron) {
  const MeshCheck check = check_mesh(tetrahedron());
  EXPECT_TRUE(check.closed_manifold_single_component());
  EXPECT_TRUE(check.problems().empty());
  EXPECT_EQ(check.vertices, 4);
  EXPECT_EQ(check.triangles, 4);
  EXPECT_EQ(check.components, 1);
  EXPECT_NEAR(check.bbox_diagonal, std::sqrt(3.0), 1e-12);
}

TEST(CheckMesh, DegenerateTriangle) {
  TriangleMesh mesh = tetrahedron();
  mesh.vertices.emplace_back(0.5, 0, 0);  // on edge 0-1: a zero-area triangle
  mesh.triangles.push_back({0, 1, 4});
  mesh.triangles.push_back({0, 0, 2});  // repeated index
  const MeshCheck check = check_mesh(mesh);
  EXPECT_EQ(check.degenerate_triangles, 2);
  EXPECT_FALSE(check.closed_manifold_single_component());
  EXPECT_TRUE(mentions(check, "2 degenerate triangles"));
}

TEST(CheckMesh, BoundaryEdges) {
  TriangleMesh mesh = tetrahedron();
  mesh.triangles.pop_back();  // open one face: its three edges become boundary
  const MeshCheck check = check_mesh(mesh);
  EXPECT_EQ(check.boundary_edges, 3);
  EXPECT_EQ(check.non_manifold_edges, 0);
  EXPECT_TRUE(mentions(check, "3 boundary edges"));
  EXPECT_FALSE(check.closed_manifold_single_component());
}

TEST(CheckMesh, NonManifoldEdge) {
  TriangleMesh mesh = tetrahedron();
  mesh.vertices.emplace_back(1, 1, -1);
  mesh.triangles.push_back({0, 1, 4});  // a fin on edge 0-1: three triangles there
  const MeshCheck check = check_mesh(mesh);
  EXPECT_EQ(check.non_manifold_edges, 1);
  EXPECT_EQ(check.boundary_edges, 2);
  EXPECT_TRUE(mentions(check, "1 non-manifold edge"));
}

TEST(CheckMesh, NonManifoldVertex) {
  // Two tetrahedra sharing only vertex 0 (a bow tie in 3-D).
  TriangleMesh mesh = tetrahedron();
  TriangleMesh other = tetrahedron(-1, -1, -1);
  other.vertices[3] = Eigen::Vector3d(-1, -1, 0);
  append(&mesh, other);
  // Glue: replace the second tetrahedron's apex (index 4 + 3 = 7) by vertex 0.
  mesh.vertices[7] = mesh.vertices[0];
  for (auto& t : mesh.triangles) {
    for (int& v : t) {
      if (v == 7) v = 0;
    }
  }
  const MeshCheck check = check_mesh(mesh);
  EXPECT_EQ(check.non_manifold_vertices, 1);
  EXPECT_EQ(check.non_manifold_edges, 0);
  EXPECT_EQ(check.boundary_edges, 0);
  EXPECT_EQ(check.components, 1);
  EXPECT_EQ(check.isolated_vertices, 1);  // the replaced apex is now unreferenced
  EXPECT_FALSE(check.closed_manifold_single_component());
}

TEST(CheckMesh, TwoComponents) {
  TriangleMesh mesh = tetrahedron();
  append(&mesh, tetrahedron(5, 0, 0));
  const MeshCheck check = check_mesh(mesh);
  EXPECT_EQ(check.components, 2);
  EXPECT_EQ(check.boundary_edges, 0);
  EXPECT_TRUE(mentions(check, "2 connected components"));
  EXPECT_FALSE(check.closed_manifold_single_component());
}

TEST(CheckMesh, FlippedTriangleIsInconsistentlyOriented) {
  TriangleMesh mesh = tetrahedron();
  std::swap(mesh.triangles[0][1], mesh.triangles[0][2]);
  const MeshCheck check = check_mesh(mesh);
  EXPECT_EQ(check.inconsistently_oriented_edges, 3);
  EXPECT_FALSE(check.closed_manifold_single_component());
}

TEST(CheckMesh, OutOfRangeAndDuplicates) {
  TriangleMesh mesh = tetrahedron();
  mesh.triangles.push_back({0, 1, 9});
  mesh.triangles.push_back(mesh.triangles[0]);
  const MeshCheck check = check_mesh(mesh);
  EXPECT_EQ(check.out_of_range_triangles, 1);
  EXPECT_EQ(check.duplicate_triangles, 1);
  EXPECT_GE(check.non_manifold_edges, 1);
}

TEST(CheckMesh, RealSmalMeshIfPresent) {
  const std::string path = std::string(EVBATCH_SHARED_DIR) + "/datasets/smal_r/meshes/dog2.off";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "SMAL data absent: " << path;
  const MeshCheck check = check_mesh(read_mesh(path));
  EXPECT_EQ(check.vertices, 5213);
  EXPECT_EQ(check.triangles, 10422);
  // Measured: the remeshed SMAL_r meshes are closed genus-0 single components (V - E + F = 2).
  EXPECT_EQ(check.boundary_edges, 0);
  EXPECT_EQ(check.components, 1);
  EXPECT_GT(check.bbox_diagonal, 0.0);
}

}  // namespace
}  // namespace evbatch::mesh
