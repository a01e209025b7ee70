// Writes the generated seed inputs of the fuzz targets: `evbatch_fuzz_seeds DIR` fills
// DIR/<target>/ for read_mesh, config, skeleton_json and skeleton_cache (scripts/fuzz.sh adds the
// repository's landmark and config files). The seeds are small, valid inputs that reach deep
// into each reader: every mesh format and encoding CGAL reads, skeleton JSON written by
// skeleton_to_json, cache entries written by SkeletonCache::store, and a config that sets every
// option (from options_to_json). Deterministic: the same bytes on every run.

#include <array>
#include <bit>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "evbatch/pipeline/config.h"
#include "evbatch/pipeline/extract_worker.h"
#include "evbatch/pipeline/options_json.h"
#include "evbatch/pipeline/skeleton_cache.h"
#include "evbatch/pipeline/skeleton_io.h"
#include "fuzz_support.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Polygons {
  std::vector<std::array<double, 3>> vertices;
  std::vector<std::vector<int>> faces;
};

Polygons tetrahedron() {
  return {{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}},
          {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}}};
}

Polygons cube() {  // quads: exercises the fan triangulation
  return {{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}},
          {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}}};
}

std::string number(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

// The body OFF and ASCII PLY share: one "x y z" line per vertex, one "n i j k" line per face.
std::string vertex_and_face_lines(const Polygons& mesh) {
  std::string out;
  for (const auto& p : mesh.vertices) {
    out += number(p[0]) + " " + number(p[1]) + " " + number(p[2]) + "\n";
  }
  for (const auto& f : mesh.faces) {
    out += std::to_string(f.size());
    for (int v : f) out += " " + std::to_string(v);
    out += "\n";
  }
  return out;
}

std::string to_off(const Polygons& mesh, bool comments) {
  std::string out = comments ? "OFF\n# a comment\n\n" : "OFF\n";
  out += std::to_string(mesh.vertices.size()) + " " + std::to_string(mesh.faces.size()) + " 0\n";
  return out + vertex_and_face_lines(mesh);
}

std::string to_obj(const Polygons& mesh, bool with_normals) {
  std::string out = "# evbatch fuzz seed\no seed\n";
  for (const auto& p : mesh.vertices) {
    out += "v " + number(p[0]) + " " + number(p[1]) + " " + number(p[2]) + "\n";
  }
  if (with_normals) out += "vt 0 0\nvn 0 0 1\n";
  for (const auto& f : mesh.faces) {
    out += "f";
    for (int v : f) out += " " + std::to_string(v + 1) + (with_normals ? "/1/1" : "");
    out += "\n";
  }
  return out;
}

std::string to_ply_ascii(const Polygons& mesh) {
  std::string out = "ply\nformat ascii 1.0\ncomment evbatch fuzz seed\nelement vertex " +
                    std::to_string(mesh.vertices.size()) +
                    "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
                    std::to_string(mesh.faces.size()) +
                    "\nproperty list uchar int vertex_indices\nend_header\n";
  return out + vertex_and_face_lines(mesh);
}

template <class T>
void put(std::string* out, T value, bool big_endian) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  if (big_endian == (std::endian::native == std::endian::little)) {
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(bytes[i], bytes[sizeof(T) - 1 - i]);
  }
  out->append(bytes, sizeof(T));
}

std::string to_ply_binary(const Polygons& mesh, bool big_endian) {
  std::string out =
      std::string("ply\nformat ") + (big_endian ? "binary_big_endian" : "binary_little_endian") +
      " 1.0\nelement vertex " + std::to_string(mesh.vertices.size()) +
      "\nproperty double x\nproperty double y\nproperty double z\n"
      "property uchar red\nelement face " +
      std::to_string(mesh.faces.size()) + "\nproperty list uchar uint vertex_indices\nend_header\n";
  for (const auto& p : mesh.vertices) {
    for (double c : p) put(&out, c, big_endian);
    put(&out, std::uint8_t{200}, big_endian);
  }
  for (const auto& f : mesh.faces) {
    put(&out, static_cast<std::uint8_t>(f.size()), big_endian);
    for (int v : f) put(&out, static_cast<std::uint32_t>(v), big_endian);
  }
  return out;
}

std::vector<std::array<int, 3>> triangles(const Polygons& mesh) {
  std::vector<std::array<int, 3>> out;
  for (const auto& f : mesh.faces) {
    for (std::size_t k = 1; k + 1 < f.size(); ++k) out.push_back({f[0], f[k], f[k + 1]});
  }
  return out;
}

std::string to_stl_ascii(const Polygons& mesh) {
  std::string out = "solid seed\n";
  for (const auto& t : triangles(mesh)) {
    out += "facet normal 0 0 0\nouter loop\n";
    for (int v : t) {
      const auto& p = mesh.vertices[v];
      out += "vertex " + number(p[0]) + " " + number(p[1]) + " " + number(p[2]) + "\n";
    }
    out += "endloop\nendfacet\n";
  }
  return out + "endsolid seed\n";
}

std::string to_stl_binary(const Polygons& mesh) {
  std::string out(80, ' ');
  out.replace(0, 19, "evbatch fuzz seed  ");
  const auto tris = triangles(mesh);
  put(&out, static_cast<std::uint32_t>(tris.size()), false);
  for (const auto& t : tris) {
    for (int i = 0; i < 3; ++i) put(&out, 0.0f, false);
    for (int v : t) {
      for (double c : mesh.vertices[v]) put(&out, static_cast<float>(c), false);
    }
    put(&out, std::uint16_t{0}, false);
  }
  return out;
}

evbatch::SkeletonGraph y_skeleton(bool with_vertices) {
  evbatch::SkeletonGraph graph;
  const double positions[4][3] = {{0, 0, 0}, {1, 0, 0}, {-0.5, 0.8, 0}, {-0.5, -0.8, 0.25}};
  for (int i = 0; i < 4; ++i) {
    evbatch::SkeletonNode node;
    node.position = {positions[i][0], positions[i][1], positions[i][2]};
    node.radius = 0.1 + 0.05 * i;
    graph.nodes.push_back(node);
  }
  graph.edges = {{0, 1}, {0, 2}, {0, 3}};
  if (with_vertices) graph.node_vertices = {{0, 1}, {2}, {3, 4, 5}, {}};
  return graph;
}

json extraction_payload(const evbatch::SkeletonGraph& graph) {
  return {{"format", "evbatch.skeleton_extraction"},
          {"version", evbatch::pipeline::kExtractionPayloadVersion},
          {"skeleton", evbatch::pipeline::skeleton_to_json(graph)},
          {"input_check", {{"vertices", 6}, {"triangles", 8}, {"bbox_diagonal", 2.5}}},
          {"wrapped", false}};
}

void write(const fs::path& path, const std::string& bytes) {
  fs::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
  if (!out) {
    std::fprintf(stderr, "evbatch_fuzz_seeds: cannot write %s\n", path.c_str());
    std::exit(1);
  }
}

std::string read(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: evbatch_fuzz_seeds DIR\n");
    return 2;
  }
  const fs::path out = argv[1];

  const fs::path meshes = out / "read_mesh";
  const std::pair<std::string, Polygons> shapes[] = {{"tetrahedron", tetrahedron()},
                                                     {"cube", cube()}};
  for (const auto& [stem, mesh] : shapes) {
    write(meshes / (stem + ".off"), to_off(mesh, false));
    write(meshes / (stem + ".comments.off"), to_off(mesh, true));
    write(meshes / (stem + ".obj"), to_obj(mesh, false));
    write(meshes / (stem + ".normals.obj"), to_obj(mesh, true));
    write(meshes / (stem + ".ascii.ply"), to_ply_ascii(mesh));
    write(meshes / (stem + ".le.ply"), to_ply_binary(mesh, false));
    write(meshes / (stem + ".be.ply"), to_ply_binary(mesh, true));
    write(meshes / (stem + ".ascii.stl"), to_stl_ascii(mesh));
    write(meshes / (stem + ".binary.stl"), to_stl_binary(mesh));
  }

  // Every option at its default, so each key appears once; plus each models/pairs form.
  const evbatch::pipeline::RunConfig defaults;
  const json models =
      json::array({{{"id", "cow"},
                    {"mesh", "meshes/cow.off"},
                    {"landmarks", "landmarks/cow.landmarks.json"},
                    {"class", "quadruped"}},
                   {{"id", "pig"}, {"mesh", "meshes/pig.off"}, {"class", "quadruped"}},
                   {{"id", "man"}, {"mesh", "/abs/man.ply"}, {"class", "biped"}}});
  const json every_option = {
      {"name", "every-option"},
      {"models", models},
      {"pairs", json::array({{"cow", "pig"}, {"man", "cow"}})},
      {"output_dir", "out"},
      {"cache_dir", "cache"},
      {"skeleton", evbatch::pipeline::options_to_json(defaults.skeleton)},
      {"matching", evbatch::pipeline::options_to_json(defaults.matching)},
      {"collection", evbatch::pipeline::options_to_json(defaults.collection)},
      {"eval", evbatch::pipeline::options_to_json(defaults.eval)},
      {"report", evbatch::pipeline::options_to_json(defaults.report)}};
  write(out / "config" / "every_option.json", every_option.dump(1));
  // One small config per option section, so that mutations land on option values more often.
  for (const char* section : {"skeleton", "matching", "collection", "eval", "report"}) {
    const json one = {{"name", section},
                      {"models", json::array({models[0]})},
                      {"output_dir", "out"},
                      {section, every_option.at(section)}};
    write(out / "config" / (std::string("section_") + section + ".json"), one.dump());
  }
  const json globbed = {{"name", "globbed"},
                        {"models", json::array({{{"glob", "meshes/*.off"},
                                                 {"landmarks", "landmarks/{stem}.landmarks.json"},
                                                 {"class", "animal"}},
                                                {{"glob", "meshes/h?rse.obj"}}})},
                        {"pairs", "within_class"},
                        {"output_dir", "out"}};
  write(out / "config" / "globbed.json", globbed.dump(1));

  const fs::path skeletons = out / "skeleton_json";
  write(skeletons / "y.json", evbatch::pipeline::skeleton_to_json(y_skeleton(true)).dump());
  write(skeletons / "y_no_vertices.json", evbatch::pipeline::skeleton_to_json(y_skeleton(false)).dump(2));
  evbatch::SkeletonGraph single;
  single.nodes.resize(1);
  write(skeletons / "single_node.json", evbatch::pipeline::skeleton_to_json(single).dump());

  // Cache entries exactly as store() writes them, and bare payloads.
  const fs::path caches = out / "skeleton_cache";
  const fs::path scratch = out / ".cache-scratch";
  {
    const evbatch::pipeline::SkeletonCache cache(scratch.string(), {.sync_to_disk = false});
    const std::string key = evbatch::fuzz::kCacheKey;
    int n = 0;
    for (const bool with_vertices : {true, false}) {
      const std::string payload = extraction_payload(y_skeleton(with_vertices)).dump();
      cache.store(key, payload);
      write(caches / ("entry" + std::to_string(n) + ".skel"), read(cache.entry_path(key)));
      write(caches / ("payload" + std::to_string(n) + ".json"), payload);
      ++n;
    }
  }
  fs::remove_all(scratch);
  return 0;
}
