#include "evbatch/mesh/canonical_order.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>
#include <stdexcept>
#include <vector>

#include "mesh_test_support.h"

namespace evbatch::mesh {
namespace {

using testing::ellipsoid;
using testing::shuffled;

TEST(CanonicalOrder, AnyListingOfTheSameMeshGivesTheSameMesh) {
  const TriangleMesh mesh = ellipsoid(3, 1, 1, 10, 14);
  const CanonicalOrder reference = canonical_order(mesh);
  ASSERT_EQ(reference.mesh.vertices.size(), mesh.vertices.size());
  ASSERT_EQ(reference.mesh.triangles.size(), mesh.triangles.size());
  for (unsigned seed : {1u, 2u, 3u}) {
    SCOPED_TRACE(seed);
    std::vector<int> new_index;
    const TriangleMesh other = shuffled(mesh, seed, &new_index);
    ASSERT_NE(other.vertices, mesh.vertices);
    const CanonicalOrder result = canonical_order(other);
    EXPECT_EQ(result.mesh.vertices, reference.mesh.vertices);
    EXPECT_EQ(result.mesh.triangles, reference.mesh.triangles);
    // input_vertex names the shuffled mesh's own vertices.
    for (std::size_t c = 0; c < result.input_vertex.size(); ++c) {
      EXPECT_EQ(other.vertices[result.input_vertex[c]], result.mesh.vertices[c]);
    }
  }
}

// Two vertices at one position (a seam whose sides touch) are ordered by their neighbours,
// not by their input numbers.
TEST(CanonicalOrder, VerticesAtOnePositionAreOrderedByTheirNeighbours) {
  TriangleMesh mesh = ellipsoid(3, 1, 1, 10, 14);
  const int v = mesh.triangles[40][0];
  const int twin = static_cast<int>(mesh.vertices.size());
  mesh.vertices.push_back(mesh.vertices[v]);
  int moved = 0;
  for (auto& t : mesh.triangles) {
    for (int& corner : t) {
      if (corner == v && moved < 3) {
        corner = twin;
        ++moved;
      }
    }
  }
  ASSERT_EQ(moved, 3);
  const CanonicalOrder reference = canonical_order(mesh);
  for (unsigned seed : {4u, 5u, 6u, 7u}) {
    SCOPED_TRACE(seed);
    const CanonicalOrder result = canonical_order(shuffled(mesh, seed));
    EXPECT_EQ(result.mesh.vertices, reference.mesh.vertices);
    EXPECT_EQ(result.mesh.triangles, reference.mesh.triangles);
  }
}

TEST(CanonicalOrder, TrianglesKeepTheirOrientationAndStartAtTheirSmallestIndex) {
  const TriangleMesh mesh = ellipsoid(2, 1, 0.5, 6, 9);
  const CanonicalOrder result = canonical_order(mesh);
  std::vector<int> canonical_index(mesh.vertices.size());
  for (std::size_t c = 0; c < result.input_vertex.size(); ++c) {
    canonical_index[result.input_vertex[c]] = static_cast<int>(c);
  }
  std::vector<std::array<int, 3>> expected;
  for (const auto& t : mesh.triangles) {
    std::array<int, 3> c = {canonical_index[t[0]], canonical_index[t[1]], canonical_index[t[2]]};
    std::rotate(c.begin(), std::min_element(c.begin(), c.end()), c.end());
    expected.push_back(c);
  }
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(result.mesh.triangles, expected);
  for (const auto& t : result.mesh.triangles) EXPECT_TRUE(t[0] < t[1] && t[0] < t[2]);
}

// Another listing of the canonical order is the same surface: its canonical order is the
// canonical order again, its vertices still name the input's, and each listing number gives
// its own order, the same every time.
TEST(CanonicalOrder, RelistingsAreTheSameSurfaceInTheirOwnOrder) {
  const TriangleMesh mesh = ellipsoid(3, 1, 1, 10, 14);
  const CanonicalOrder canonical = canonical_order(mesh);
  const CanonicalOrder one = relisted(canonical, 1);
  const CanonicalOrder two = relisted(canonical, 2);
  EXPECT_NE(one.mesh.vertices, canonical.mesh.vertices);
  EXPECT_NE(one.mesh.vertices, two.mesh.vertices);
  EXPECT_NE(one.mesh.triangles, two.mesh.triangles);
  const CanonicalOrder again = relisted(canonical, 1);
  EXPECT_EQ(again.mesh.vertices, one.mesh.vertices);
  EXPECT_EQ(again.mesh.triangles, one.mesh.triangles);
  EXPECT_EQ(again.input_vertex, one.input_vertex);
  for (const CanonicalOrder* listing : {&one, &two}) {
    for (std::size_t c = 0; c < listing->input_vertex.size(); ++c) {
      EXPECT_EQ(mesh.vertices[listing->input_vertex[c]], listing->mesh.vertices[c]);
    }
    const CanonicalOrder back = canonical_order(listing->mesh);
    EXPECT_EQ(back.mesh.vertices, canonical.mesh.vertices);
    EXPECT_EQ(back.mesh.triangles, canonical.mesh.triangles);
  }
  EXPECT_THROW((void)relisted(canonical, 0), std::invalid_argument);
}

TEST(CanonicalOrder, AnOutOfRangeIndexThrows) {
  TriangleMesh mesh = ellipsoid(1, 1, 1, 4, 6);
  mesh.triangles[0][1] = static_cast<int>(mesh.vertices.size());
  EXPECT_THROW((void)canonical_order(mesh), MeshError);
}

}  // namespace
}  // namespace evbatch::mesh
