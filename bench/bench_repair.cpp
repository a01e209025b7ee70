// Repair of a mesh made of several parts against the part count: a body with N small closed
// spheres, half sunk through its surface and half inside it (teeth, eyes, modelled-apart
// pieces), so every part goes through one corefinement union.

#include <benchmark/benchmark.h>

#include <cmath>
#include <string>

#include "bench_registry.h"
#include "evbatch/mesh/check_mesh.h"
#include "evbatch/mesh/repair_mesh.h"
#include "mesh_test_support.h"

namespace evbatch::bench {
namespace {

// Body ellipsoid (3, 1, 1) and `parts` spheres of radius 0.15 spread along its long axis,
// alternately centred on the surface and halfway inside it, off the body's symmetry planes.
mesh::TriangleMesh body_with_parts(int parts) {
  mesh::TriangleMesh mesh = mesh::testing::ellipsoid(3, 1, 1, 32, 48);
  for (int k = 0; k < parts; ++k) {
    const double x = -2.4 + 4.8 * (k + 0.5) / parts;
    const double angle = 0.37 + 2.0 * M_PI * k / 7.0;
    const double reach = std::sqrt(1.0 - (x / 3.0) * (x / 3.0)) * (k % 2 == 0 ? 1.0 : 0.5);
    mesh::TriangleMesh sphere = mesh::testing::ellipsoid(0.15, 0.15, 0.15, 8, 12);
    for (auto& p : sphere.vertices) {
      p += Eigen::Vector3d(x, reach * std::cos(angle), reach * std::sin(angle));
    }
    mesh::testing::append(&mesh, sphere);
  }
  return mesh;
}

void repair_parts(benchmark::State& state) {
  const mesh::TriangleMesh input = body_with_parts(static_cast<int>(state.range(0)));
  const mesh::MeshCheck check = mesh::check_mesh(input);
  mesh::RepairResult last;
  for (auto _ : state) {
    last = mesh::repair_mesh(input, check);
    benchmark::DoNotOptimize(last.mesh.triangles.data());
  }
  state.counters["triangles"] = static_cast<double>(input.triangles.size());
  state.counters["parts_united"] = last.parts_united;
  state.counters["wrapped"] = last.wrapped ? 1 : 0;
}

}  // namespace

void register_repair_benchmarks() {
  benchmark::RegisterBenchmark("repair_mesh/unite_parts", repair_parts)
      ->Arg(1)
      ->Arg(4)
      ->Arg(16)
      ->Arg(64)
      ->Unit(benchmark::kMillisecond);
}

}  // namespace evbatch::bench
