#include "evbatch/mesh/extract_skeleton.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

#include "evbatch/core/simplify_skeleton.h"
#include "evbatch/mesh/read_mesh.h"
#include "evbatch/mesh/repair_mesh.h"
#include "mesh_test_support.h"

namespace evbatch::mesh {
namespace {

using testing::append;
using testing::ellipsoid;
using testing::TempDir;
using testing::shuffled;
using testing::tetrahedron;

// Every input vertex appears in exactly one node's list.
void expect_vertex_partition(const SkeletonGraph& graph, int input_vertices) {
  std::vector<int> seen(input_vertices, 0);
  ASSERT_EQ(graph.node_vertices.size(), graph.nodes.size());
  for (const auto& list : graph.node_vertices) {
    EXPECT_TRUE(std::is_sorted(list.begin(), list.end()));
    for (int v : list) {
      ASSERT_GE(v, 0);
      ASSERT_LT(v, input_vertices);
      ++seen[v];
    }
  }
  for (int v = 0; v < input_vertices; ++v) EXPECT_EQ(seen[v], 1) << "input vertex " << v;
}

TEST(RepairMesh, CleanMeshPassesThroughUnchanged) {
  const TriangleMesh mesh = ellipsoid(3, 1, 1, 12, 16);
  const RepairResult repaired = repair_mesh(mesh, check_mesh(mesh));
  EXPECT_FALSE(repaired.wrapped);
  EXPECT_EQ(repaired.mesh.vertices, mesh.vertices);
  EXPECT_EQ(repaired.mesh.triangles, mesh.triangles);
}

TEST(RepairMesh, AlwaysWrapGivesClosedManifold) {
  const TriangleMesh mesh = ellipsoid(3, 1, 1, 12, 16);
  RepairOptions options;
  options.always_wrap = true;
  const RepairResult repaired = repair_mesh(mesh, check_mesh(mesh), options);
  EXPECT_TRUE(repaired.wrapped);
  EXPECT_NEAR(repaired.alpha, check_mesh(mesh).bbox_diagonal / options.alpha_relative, 1e-12);
  EXPECT_TRUE(check_mesh(repaired.mesh).closed_manifold_single_component());
}

TEST(RepairMesh, RejectsOutOfRangeIndex) {
  TriangleMesh mesh = tetrahedron();
  mesh.triangles.push_back({0, 1, 42});
  EXPECT_THROW((void)repair_mesh(mesh, check_mesh(mesh)), MeshError);
}

// Broken versions of an elongated ellipsoid: each is repaired (holes filled, mended on its own
// surface, parts united, or wrapped: `action`) and still gives a skeleton.
struct BrokenCase {
  const char* name;
  TriangleMesh mesh;
  const char* action;
};

std::vector<BrokenCase> broken_cases() {
  const TriangleMesh base = ellipsoid(3, 1, 1, 12, 16);
  std::vector<BrokenCase> cases;
  {
    TriangleMesh m = base;
    m.triangles.pop_back();
    cases.push_back({"boundary", m, "filled"});
  }
  {
    TriangleMesh m = base;
    m.triangles.push_back({m.triangles[5][0], m.triangles[5][0], m.triangles[5][1]});
    cases.push_back({"degenerate", m, "mended"});
  }
  {
    TriangleMesh m = base;
    m.vertices.emplace_back(0, 0, 3);
    m.triangles.push_back(
        {m.triangles[20][0], m.triangles[20][1], static_cast<int>(m.vertices.size()) - 1});
    cases.push_back({"non-manifold edge", m, "wrapped"});  // the fin is too large to drop
  }
  {
    TriangleMesh m = base;
    TriangleMesh small = tetrahedron(2.95, 0, 0);
    append(&m, small);
    // Glue the tetrahedron's first corner onto the ellipsoid's vertex nearest (3, 0, 0).
    int tip = 0;
    for (int v = 0; v < static_cast<int>(base.vertices.size()); ++v) {
      if (base.vertices[v].x() > base.vertices[tip].x()) tip = v;
    }
    const int corner = static_cast<int>(base.vertices.size());
    for (std::size_t t = base.triangles.size(); t < m.triangles.size(); ++t) {
      for (int& v : m.triangles[t]) {
        if (v == corner) v = tip;
      }
    }
    cases.push_back({"non-manifold vertex", m, "wrapped"});  // so is the glued part
  }
  {
    TriangleMesh m = base;
    append(&m, tetrahedron(10, 0, 0));
    cases.push_back({"two components", m, "wrapped"});  // apart and too large to drop
  }
  {
    TriangleMesh m = base;
    TriangleMesh head = ellipsoid(0.8, 0.8, 0.8, 8, 12);
    for (auto& p : head.vertices) p += Eigen::Vector3d(3.2, 0.11, 0.07);
    append(&m, head);
    cases.push_back({"overlapping parts", m, "united"});
  }
  return cases;
}

TEST(ExtractSkeleton, BrokenMeshesAreRepairedAndSkeletonised) {
  for (const auto& broken : broken_cases()) {
    SCOPED_TRACE(broken.name);
    const MeshCheck check = check_mesh(broken.mesh);
    EXPECT_FALSE(check.closed_manifold_single_component());
    const SkeletonExtractionResult result = extract_skeleton(broken.mesh, {});
    EXPECT_EQ(result.repair.action, broken.action) << result.repair.reason;
    EXPECT_EQ(result.wrapped, std::string(broken.action) == "wrapped");
    EXPECT_FALSE(result.wrap_reason.empty());
    EXPECT_GT(result.skeleton.node_count(), 0);
    EXPECT_NO_THROW(result.skeleton.validate());
    expect_vertex_partition(result.skeleton, static_cast<int>(broken.mesh.vertices.size()));
  }
}

TEST(ExtractSkeleton, EllipsoidGivesAPathAlongTheLongAxis) {
  const TriangleMesh mesh = ellipsoid(3, 1, 1, 24, 32);
  const SkeletonExtractionResult result = extract_skeleton(mesh, {});
  EXPECT_FALSE(result.wrapped);
  EXPECT_EQ(result.repair.action, "none");
  // MCF sees the remeshed surface; every input vertex still maps to a node.
  EXPECT_TRUE(result.remesh.remeshed) << result.remesh.note;
  EXPECT_EQ(result.remesh.vertices_before, static_cast<int>(mesh.vertices.size()));
  EXPECT_EQ(result.skeletonised_vertices, result.remesh.vertices_after);
  ASSERT_GT(result.skeleton.node_count(), 2);
  expect_vertex_partition(result.skeleton, static_cast<int>(mesh.vertices.size()));
  int components = 0;
  (void)connected_components(result.skeleton, &components);
  EXPECT_EQ(components, 1);
  double min_x = 1e9, max_x = -1e9;
  for (const auto& node : result.skeleton.nodes) {
    // Medial: close to the x axis, inside the body, radius = distance to the surface.
    EXPECT_LT(std::abs(node.position.y()), 0.3);
    EXPECT_LT(std::abs(node.position.z()), 0.3);
    EXPECT_GT(node.radius, 0.0);
    EXPECT_LE(node.radius, 1.0 + 1e-6);
    min_x = std::min(min_x, node.position.x());
    max_x = std::max(max_x, node.position.x());
  }
  EXPECT_GT(max_x - min_x, 3.0);  // spans much of the 6-long axis
  const auto simplified = simplify_skeleton(result.skeleton);
  EXPECT_EQ(simplified.junctions_after, 0);
  EXPECT_EQ(simplified.terminals_after, 2);
}

// The skeleton's bytes: every node position, radius and vertex list, and the edges.
std::string skeleton_bytes(const SkeletonGraph& graph) {
  std::string out;
  auto put = [&out](const void* data, std::size_t size) {
    out.append(static_cast<const char*>(data), size);
  };
  for (const auto& node : graph.nodes) {
    put(node.position.data(), 3 * sizeof(double));
    put(&node.radius, sizeof(double));
  }
  for (const auto& [a, b] : graph.edges) {
    put(&a, sizeof a);
    put(&b, sizeof b);
  }
  for (const auto& list : graph.node_vertices) {
    const std::size_t n = list.size();
    put(&n, sizeof n);
    put(list.data(), n * sizeof(int));
  }
  return out;
}

// MCF's edge collapses follow halfedge ids, not heap addresses (internal/deterministic_mcf.h):
// the same mesh gives the same skeleton bytes however the heap was used before, in the same
// process, and on another thread. A CGAL upgrade that changes the internals this relies on
// fails here.
TEST(ExtractSkeleton, DeterministicAcrossHeapLayouts) {
  const TriangleMesh mesh = ellipsoid(3, 1, 1, 20, 28);
  const std::string first = skeleton_bytes(extract_skeleton(mesh, {}).skeleton);
  // A different allocation history: blocks of many sizes kept alive across the next run.
  std::vector<std::vector<char>> clutter;
  for (int i = 0; i < 2000; ++i) clutter.emplace_back(static_cast<std::size_t>(16 + (i * 37) % 4000));
  const std::string second = skeleton_bytes(extract_skeleton(mesh, {}).skeleton);
  clutter.erase(clutter.begin(), clutter.begin() + 1000);
  std::string third;
  std::thread worker([&] { third = skeleton_bytes(extract_skeleton(mesh, {}).skeleton); });
  worker.join();
  EXPECT_FALSE(first.empty());
  EXPECT_EQ(first, second) << "after other allocations";
  EXPECT_EQ(first, third) << "on another thread";

  // The wrap and mend paths too (alpha wrap, soup repair, hole filling before remeshing).
  for (const auto& broken : broken_cases()) {
    SCOPED_TRACE(broken.name);
    const std::string once = skeleton_bytes(extract_skeleton(broken.mesh, {}).skeleton);
    clutter.emplace_back(std::size_t{12345});
    const std::string again = skeleton_bytes(extract_skeleton(broken.mesh, {}).skeleton);
    EXPECT_EQ(once, again);
  }
}

// A file that lists the same surface in another order (another tool's export) gives the same
// skeleton: extract_skeleton works on the canonical order (canonical_order.h), and node_vertices
// name the given file's vertices.
TEST(ExtractSkeleton, TheOrderOfTheFileChangesNothing) {
  const TriangleMesh body = ellipsoid(3, 1, 1, 16, 22);
  SkeletonExtractionOptions not_remeshed;
  not_remeshed.remesh.target_vertices = 0;
  struct Case {
    const char* name;
    TriangleMesh mesh;
    SkeletonExtractionOptions options;
  };
  std::vector<Case> cases = {{"remeshed", body, {}}, {"as given", body, not_remeshed}};
  for (auto& broken : broken_cases()) {
    if (broken.name == std::string("two components")) cases.push_back({"wrapped", broken.mesh, {}});
  }
  ASSERT_EQ(cases.size(), 3u);
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    std::vector<int> new_index;
    const TriangleMesh other = shuffled(c.mesh, 11, &new_index);
    const SkeletonExtractionResult a = extract_skeleton(c.mesh, c.options);
    const SkeletonExtractionResult b = extract_skeleton(other, c.options);
    EXPECT_EQ(a.repair.action, b.repair.action);
    EXPECT_EQ(a.remesh.remeshed, b.remesh.remeshed);
    ASSERT_EQ(a.skeleton.node_count(), b.skeleton.node_count());
    ASSERT_GT(a.skeleton.node_count(), 2);
    EXPECT_EQ(a.skeleton.edges, b.skeleton.edges);
    for (int i = 0; i < a.skeleton.node_count(); ++i) {
      EXPECT_EQ(a.skeleton.nodes[i].position, b.skeleton.nodes[i].position) << "node " << i;
      EXPECT_EQ(a.skeleton.nodes[i].radius, b.skeleton.nodes[i].radius) << "node " << i;
      std::vector<int> mapped;
      for (int v : a.skeleton.node_vertices[i]) mapped.push_back(new_index[v]);
      std::sort(mapped.begin(), mapped.end());
      EXPECT_EQ(mapped, b.skeleton.node_vertices[i]) << "node " << i;
    }
    expect_vertex_partition(b.skeleton, static_cast<int>(other.vertices.size()));
    EXPECT_EQ(a.display_mesh.vertices, b.display_mesh.vertices);
    EXPECT_EQ(a.display_mesh.triangles, b.display_mesh.triangles);
  }
}

// A bad index is a MeshError whichever step meets it first (the canonical order does now).
TEST(ExtractSkeleton, AnOutOfRangeIndexIsAMeshError) {
  TriangleMesh mesh = tetrahedron();
  mesh.triangles.push_back({0, 1, 42});
  EXPECT_THROW((void)extract_skeleton(mesh, {}), MeshError);
}

TEST(ExtractSkeleton, RealSmalMesh) {
  const std::string dir = std::string(EVBATCH_SHARED_DIR) + "/datasets/smal_r/meshes";
  if (!std::filesystem::exists(dir + "/dog2.off")) GTEST_SKIP() << "SMAL data absent: " << dir;
  const TriangleMesh mesh = read_mesh(dir + "/dog2.off");
  const auto result = extract_skeleton(mesh, {});
  EXPECT_GT(result.skeleton.node_count(), 50);
  expect_vertex_partition(result.skeleton, static_cast<int>(mesh.vertices.size()));
  for (const auto& node : result.skeleton.nodes) {
    EXPECT_LT(node.radius, 0.5 * result.input_check.bbox_diagonal);
  }
  const auto simplified = simplify_skeleton(result.skeleton);
  // Measured over all 32 SMAL_r models: 2-4 junctions and 6-10 terminals after simplification.
  EXPECT_GE(simplified.junctions_after, 2);
  EXPECT_LE(simplified.junctions_after, 5);
  EXPECT_GE(simplified.terminals_after, 6);
  EXPECT_LE(simplified.terminals_after, 11);
  expect_vertex_partition(simplified.skeleton, static_cast<int>(mesh.vertices.size()));
}

TEST(ExtractSkeleton, DebianCowIfPresent) {
  const std::string tarball = "/usr/share/doc/libcgal-dev/data.tar.gz";
  if (!std::filesystem::exists(tarball)) GTEST_SKIP() << "absent: " << tarball;
  TempDir dir;
  const std::string command =
      "tar -xzf " + tarball + " -C " + dir.path() + " data/meshes/cow.off 2>/dev/null";
  if (std::system(command.c_str()) != 0) GTEST_SKIP() << "could not extract cow.off";
  const TriangleMesh mesh = read_mesh(dir.path() + "/data/meshes/cow.off");
  const auto result = extract_skeleton(mesh, {});
  EXPECT_GT(result.skeleton.node_count(), 20);
  expect_vertex_partition(result.skeleton, static_cast<int>(mesh.vertices.size()));
  const auto simplified = simplify_skeleton(result.skeleton);
  EXPECT_GE(simplified.terminals_after, 6);  // 4 legs, head, tail at least
  EXPECT_GE(simplified.junctions_after, 2);
}

}  // namespace
}  // namespace evbatch::mesh
