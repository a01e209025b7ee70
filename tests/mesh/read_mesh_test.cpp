#include "evbatch/mesh/read_mesh.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "evbatch/mesh/check_mesh.h"
#include "mesh_test_support.h"

namespace evbatch::mesh {
namespace {

using testing::TempDir;

// Expects read_mesh(path) to throw a MeshError that names the file and contains `problem`.
void expect_mesh_error(const std::string& path, const std::string& problem) {
  try {
    (void)read_mesh(path);
    ADD_FAILURE() << "no MeshError for " << path;
  } catch (const MeshError& error) {
    EXPECT_NE(std::string(error.what()).find(path), std::string::npos) << error.what();
    EXPECT_NE(error.problem().find(problem), std::string::npos) << error.what();
  }
}

TEST(ReadMesh, MissingFile) {
  expect_mesh_error("/nonexistent/evbatch/mesh.off", "does not exist");
}

TEST(ReadMesh, EmptyFile) {
  TempDir dir;
  expect_mesh_error(dir.write("empty.off", ""), "empty file");
}

TEST(ReadMesh, UnknownExtension) {
  TempDir dir;
  expect_mesh_error(dir.write("mesh.xyz", "0 0 0\n"), "unknown mesh file extension");
}

TEST(ReadMesh, Garbage) {
  TempDir dir;
  expect_mesh_error(dir.write("garbage.off", "this is not a mesh\n\x01\x02 at all"),
                    "cannot parse");
  expect_mesh_error(dir.write("garbage.ply", "ply\nformat nonsense\n"), "cannot parse");
}

TEST(ReadMesh, NanCoordinate) {
  TempDir dir;
  expect_mesh_error(dir.write("nan.off", "OFF\n3 1 0\n0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n"), "NaN");
  expect_mesh_error(dir.write("inf.obj", "v 0 0 0\nv inf 0 0\nv 0 1 0\nf 1 2 3\n"),
                    "NaN or infinite");
}

TEST(ReadMesh, DeclaredCountsBeyondTheFileAreRefusedBeforeReading) {
  TempDir dir;
  expect_mesh_error(dir.write("corners.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2000000000 0 1 2\n"),
                    "declares 2000000000 corners");
  expect_mesh_error(dir.write("vertices.off", "OFF\n2000000000 1 0\n0 0 0\n3 0 1 2\n"),
                    "declares 2000000000 vertices");
  const std::string binary_counts = std::string("\x00\x00\x00\x01\x05\xf5\xe1\x00\x00\x00\x00\x00", 12);
  expect_mesh_error(dir.write("binary.off", "OFF BINARY\n" + binary_counts), "declares 100000000 faces");
  expect_mesh_error(dir.write("negative.off", "OFF BINARY\n" + std::string("\xff\xff\xff\xff\x00\x00\x00\x01\x00\x00\x00\x00", 12)),
                    "negative number of vertices");
  for (const char* index : {"1e20", "-1", "2.9"}) {
    expect_mesh_error(dir.write("index.off", std::string("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 ") + index + "\n"),
                      std::string("vertex index '") + index + "'");
  }
  // CGAL reads what follows the keyword in its word as counts (here -8, then an index -1).
  expect_mesh_error(dir.write("glued.off", "OFF-8 6 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"),
                    "header 'OFF-8' is not an OFF keyword");
  expect_mesh_error(dir.write("negative.ply", "ply\nformat ascii 1.0\nelement vertex -1\nend_header\n"),
                    "negative count");
  expect_mesh_error(dir.write("orphan.ply", "ply\nformat ascii 1.0\nproperty float x\nend_header\n"),
                    "before any element");
  expect_mesh_error(
      dir.write("many.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 900000000\nproperty "
                            "float x\nproperty float y\nproperty float z\nend_header\n"),
      "declares 900000000 elements");
}

TEST(ReadMesh, FuzzerFindingsAreNamedErrors) {
  // The inputs the fuzz harness (tests/fuzz) found, kept as regressions: each is refused with a
  // MeshError, without a crash or an allocation for the counts it declares.
  const std::filesystem::path findings = std::filesystem::path(EVBATCH_SOURCE_DIR) / "tests/fuzz/findings";
  int checked = 0;
  for (const auto& entry : std::filesystem::directory_iterator(findings)) {
    const std::string ext = entry.path().extension().string();
    if (ext != ".off" && ext != ".ply" && ext != ".obj" && ext != ".stl") continue;
    SCOPED_TRACE(entry.path().string());
    EXPECT_THROW((void)read_mesh(entry.path().string()), MeshError);
    ++checked;
  }
  EXPECT_GT(checked, 0);
}

TEST(ReadMesh, NoFaces) {
  TempDir dir;
  expect_mesh_error(dir.write("points.off", "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n"), "no faces");
}

TEST(ReadMesh, FaceIndexOutOfRange) {
  TempDir dir;
  const std::string path = dir.write("range.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n");
  try {
    (void)read_mesh(path);
    ADD_FAILURE() << "no MeshError";
  } catch (const MeshError& error) {
    // The index is checked before CGAL reads it.
    EXPECT_NE(error.problem().find("face 0 has vertex index '7', not a whole number from 0 to 2"),
              std::string::npos)
        << error.what();
    EXPECT_NE(std::string(error.what()).find(path), std::string::npos);
  }
}

TEST(ReadMesh, OffKeepsVertexOrderAndUnreferencedVertices) {
  TempDir dir;
  const auto mesh =
      read_mesh(dir.write("tri.off", "OFF\n4 1 0\n0 0 0\n1 0 0\n0 1 0\n5 5 5\n3 0 1 2\n"));
  ASSERT_EQ(mesh.vertices.size(), 4u);
  EXPECT_EQ(mesh.vertices[3], Eigen::Vector3d(5, 5, 5));
  ASSERT_EQ(mesh.triangles.size(), 1u);
  EXPECT_EQ(mesh.triangles[0], (std::array<int, 3>{0, 1, 2}));
}

TEST(ReadMesh, ObjQuadsAreFanTriangulated) {
  TempDir dir;
  // Unit cube with six quads.
  const std::string obj =
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
      "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";
  const auto mesh = read_mesh(dir.write("cube.OBJ", obj));
  EXPECT_EQ(mesh.vertices.size(), 8u);
  EXPECT_EQ(mesh.triangles.size(), 12u);
  const MeshCheck check = check_mesh(mesh);
  EXPECT_TRUE(check.closed_manifold_single_component()) << check.problems().size();
}

TEST(ReadMesh, PlyAndStl) {
  TempDir dir;
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
      "property float z\nelement face 4\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  const auto from_ply = read_mesh(dir.write("tet.ply", ply));
  EXPECT_EQ(from_ply.vertices.size(), 4u);
  EXPECT_EQ(from_ply.triangles.size(), 4u);
  EXPECT_TRUE(check_mesh(from_ply).closed_manifold_single_component());

  std::string stl = "solid tet\n";
  const double p[4][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const int faces[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  for (const auto& f : faces) {
    stl += "facet normal 0 0 0\nouter loop\n";
    for (int k = 0; k < 3; ++k) {
      stl += "vertex " + std::to_string(p[f[k]][0]) + " " + std::to_string(p[f[k]][1]) + " " +
             std::to_string(p[f[k]][2]) + "\n";
    }
    stl += "endloop\nendfacet\n";
  }
  stl += "endsolid tet\n";
  const auto from_stl = read_mesh(dir.write("tet.stl", stl));
  EXPECT_EQ(from_stl.vertices.size(), 4u);  // STL corners are merged into shared vertices
  EXPECT_EQ(from_stl.triangles.size(), 4u);
  EXPECT_TRUE(check_mesh(from_stl).closed_manifold_single_component());
}

}  // namespace
}  // namespace evbatch::mesh
