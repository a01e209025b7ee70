// Fuzzes the skeleton JSON reader (evbatch::pipeline::skeleton_from_json on nlohmann::json::parse of the
// input, as the pipeline reads skeleton files and cache payloads). A thrown std::exception is a
// rejection (fine). An accepted skeleton must be a valid graph that the writers accept and that
// round-trips exactly: skeleton_to_json, read again, gives the same graph and the same bytes.

#include <cstddef>
#include <cstdint>
#include <exception>
#include <nlohmann/json.hpp>
#include <string>

#include "evbatch/pipeline/skeleton_io.h"
#include "fuzz_support.h"

namespace {

bool same_graph(const evbatch::SkeletonGraph& a, const evbatch::SkeletonGraph& b) {
  if (a.nodes.size() != b.nodes.size() || a.edges != b.edges ||
      a.node_vertices != b.node_vertices) {
    return false;
  }
  for (std::size_t i = 0; i < a.nodes.size(); ++i) {
    if (a.nodes[i].position != b.nodes[i].position || a.nodes[i].radius != b.nodes[i].radius) {
      return false;
    }
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using evbatch::fuzz::invariant_failed;
  evbatch::SkeletonGraph graph;
  try {
    const nlohmann::json document = nlohmann::json::parse(data, data + size);
    graph = evbatch::pipeline::skeleton_from_json(document, "fuzz.skel.json");
  } catch (const std::exception&) {
    return 0;
  }
  try {
    graph.validate();
  } catch (const std::exception& e) {
    invariant_failed(std::string("accepted an invalid graph: ") + e.what());
  }
  nlohmann::json written;
  try {
    written = evbatch::pipeline::skeleton_to_json(graph);
    (void)evbatch::pipeline::skeleton_to_obj(graph);
  } catch (const std::exception& e) {
    invariant_failed(std::string("the writers reject an accepted graph: ") + e.what());
  }
  const std::string bytes = written.dump();
  evbatch::SkeletonGraph reread;
  try {
    reread = evbatch::pipeline::skeleton_from_json(nlohmann::json::parse(bytes), "written");
  } catch (const std::exception& e) {
    invariant_failed(std::string("the reader rejects the writer's JSON: ") + e.what());
  }
  if (!same_graph(graph, reread)) invariant_failed("round trip changed the graph");
  if (evbatch::pipeline::skeleton_to_json(reread).dump() != bytes) {
    invariant_failed("round trip changed the bytes");
  }
  return 0;
}
