#include "evbatch/pipeline/skeleton_io.h"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <system_error>

namespace evbatch::pipeline {
namespace {

using nlohmann::json;

// Mesh vertex indices are stored as int: any value in [0, INT_MAX] is representable.
constexpr std::int64_t kVertexIndexLimit = std::int64_t{std::numeric_limits<int>::max()} + 1;

// Where in the document a value sits, as a JSON pointer, for error messages.
class JsonPath {
 public:
  JsonPath() = default;
  [[nodiscard]] JsonPath operator/(const std::string& key) const {
    return JsonPath(text_ + "/" + key);
  }
  [[nodiscard]] JsonPath operator/(std::size_t index) const {
    return JsonPath(text_ + "/" + std::to_string(index));
  }
  [[nodiscard]] std::string str() const { return text_.empty() ? "(document root)" : text_; }

 private:
  explicit JsonPath(std::string text) : text_(std::move(text)) {}
  std::string text_;
};

class SkeletonJsonReader {
 public:
  explicit SkeletonJsonReader(const std::string& source) : source_(source) {}

  [[noreturn]] void fail(const JsonPath& path, const std::string& problem) const {
    throw std::runtime_error(source_ + ": " + path.str() + ": " + problem);
  }

  const json& member(const json& object, const JsonPath& path, const std::string& key) const {
    const auto it = object.find(key);
    if (it == object.end()) fail(path / key, "missing required member");
    return *it;
  }

  const json& array(const json& value, const JsonPath& path) const {
    if (!value.is_array()) fail(path, std::string("expected an array, got ") + value.type_name());
    return value;
  }

  double finite_number(const json& value, const JsonPath& path) const {
    if (!value.is_number()) fail(path, std::string("expected a number, got ") + value.type_name());
    const double number = value.get<double>();
    if (!std::isfinite(number)) fail(path, "number is not finite");
    return number;
  }

  // An integer in [0, limit); `what` names it in the message.
  int index(const json& value, const JsonPath& path, std::int64_t limit, const char* what) const {
    if (!value.is_number_integer()) {
      fail(path, std::string("expected an integer ") + what + ", got " +
                     (value.is_number() ? "a fractional number" : value.type_name()));
    }
    const bool too_large = value.is_number_unsigned()
                               ? value.get<std::uint64_t>() >= static_cast<std::uint64_t>(limit)
                               : value.get<std::int64_t>() >= limit;
    if (too_large || (!value.is_number_unsigned() && value.get<std::int64_t>() < 0)) {
      fail(path, std::string(what) + " " + value.dump() + " out of range [0, " +
                     std::to_string(limit) + ")");
    }
    return static_cast<int>(value.get<std::int64_t>());
  }

  SkeletonGraph read(const json& document) const {
    const JsonPath root;
    if (!document.is_object()) {
      fail(root, std::string("expected a skeleton object, got ") + document.type_name());
    }
    const json& format = member(document, root, "format");
    if (!format.is_string() || format.get<std::string>() != kSkeletonJsonFormat) {
      fail(root / "format",
           "expected \"" + std::string(kSkeletonJsonFormat) + "\", got " + format.dump());
    }
    const json& version = member(document, root, "version");
    if (!version.is_number_integer() || version.get<std::int64_t>() != kSkeletonJsonVersion) {
      fail(root / "version", "unsupported skeleton format version " + version.dump() +
                                 " (this build reads " + std::to_string(kSkeletonJsonVersion) +
                                 ")");
    }

    SkeletonGraph graph;
    const JsonPath nodes_path = root / "nodes";
    const json& nodes = array(member(document, root, "nodes"), nodes_path);
    if (nodes.size() > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
      fail(nodes_path, "too many nodes");
    }
    graph.nodes.resize(nodes.size());
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      const JsonPath node_path = nodes_path / i;
      const json& node = nodes[i];
      if (!node.is_object()) {
        fail(node_path, std::string("expected a node object, got ") + node.type_name());
      }
      const JsonPath position_path = node_path / "position";
      const json& position = array(member(node, node_path, "position"), position_path);
      if (position.size() != 3) {
        fail(position_path, "expected 3 coordinates, got " + std::to_string(position.size()));
      }
      for (int axis = 0; axis < 3; ++axis) {
        graph.nodes[i].position[axis] =
            finite_number(position[axis], position_path / static_cast<std::size_t>(axis));
      }
      const JsonPath radius_path = node_path / "radius";
      const double radius = finite_number(member(node, node_path, "radius"), radius_path);
      if (radius < 0.0) fail(radius_path, "radius " + std::to_string(radius) + " is negative");
      graph.nodes[i].radius = radius;
    }
    const auto node_count = static_cast<std::int64_t>(nodes.size());

    const JsonPath edges_path = root / "edges";
    const json& edges = array(member(document, root, "edges"), edges_path);
    graph.edges.reserve(edges.size());
    for (std::size_t e = 0; e < edges.size(); ++e) {
      const JsonPath edge_path = edges_path / e;
      const json& edge = array(edges[e], edge_path);
      if (edge.size() != 2) {
        fail(edge_path, "expected 2 node indices, got " + std::to_string(edge.size()));
      }
      const int a = index(edge[0], edge_path / std::size_t{0}, node_count, "node index");
      const int b = index(edge[1], edge_path / std::size_t{1}, node_count, "node index");
      if (a == b) fail(edge_path, "self loop on node " + std::to_string(a));
      graph.edges.emplace_back(a, b);
    }

    const JsonPath vertices_path = root / "node_vertices";
    const json& node_vertices = array(member(document, root, "node_vertices"), vertices_path);
    if (!node_vertices.empty() && node_vertices.size() != nodes.size()) {
      fail(vertices_path, "expected [] or one list per node (" + std::to_string(nodes.size()) +
                              "), got " + std::to_string(node_vertices.size()) + " lists");
    }
    graph.node_vertices.resize(node_vertices.size());
    for (std::size_t i = 0; i < node_vertices.size(); ++i) {
      const JsonPath list_path = vertices_path / i;
      const json& list = array(node_vertices[i], list_path);
      graph.node_vertices[i].reserve(list.size());
      for (std::size_t k = 0; k < list.size(); ++k) {
        graph.node_vertices[i].push_back(
            index(list[k], list_path / k, kVertexIndexLimit, "mesh vertex index"));
      }
    }

    try {
      graph.validate();  // belt and braces: the checks above should already cover it
    } catch (const std::invalid_argument& error) {
      fail(root, error.what());
    }
    return graph;
  }

 private:
  const std::string& source_;
};

void validate_features(const SkeletonGraph& graph, const FeatureNodes& features) {
  const int count = features.size();
  if (features.kind.size() != features.skeletal_index.size()) {
    throw std::invalid_argument("feature nodes: " + std::to_string(features.kind.size()) +
                                " kinds for " + std::to_string(count) + " features");
  }
  if (features.junction_count < 0 || features.junction_count > count) {
    throw std::invalid_argument("feature nodes: junction_count " +
                                std::to_string(features.junction_count) + " outside [0, " +
                                std::to_string(count) + "]");
  }
  for (int f = 0; f < count; ++f) {
    const int node = features.skeletal_index[f];
    if (node < 0 || node >= graph.node_count()) {
      throw std::invalid_argument("feature node " + std::to_string(f) + ": skeletal node " +
                                  std::to_string(node) + " out of range [0, " +
                                  std::to_string(graph.node_count()) + ")");
    }
    const FeatureKind expected =
        features.is_junction(f) ? FeatureKind::kJunction : FeatureKind::kTerminal;
    if (features.kind[f] != expected) {
      throw std::invalid_argument("feature node " + std::to_string(f) +
                                  ": kind disagrees with junction_count " +
                                  std::to_string(features.junction_count));
    }
  }
}

// Shortest decimal that reads back as the same double; locale independent.
void append_number(std::string* out, double value) {
  char buffer[32];
  const auto [end, error] = std::to_chars(buffer, buffer + sizeof(buffer), value);
  if (error != std::errc()) throw std::logic_error("to_chars failed for a double");
  out->append(buffer, end);
}

json position_json(const SkeletonNode& node) {
  return json::array({node.position.x(), node.position.y(), node.position.z()});
}

}  // namespace

json skeleton_to_json(const SkeletonGraph& graph) {
  graph.validate();
  json nodes = json::array();
  for (const SkeletonNode& node : graph.nodes) {
    nodes.push_back({{"position", position_json(node)}, {"radius", node.radius}});
  }
  json edges = json::array();
  for (const auto& [a, b] : graph.edges) edges.push_back(json::array({a, b}));
  json node_vertices = json::array();
  for (const std::vector<int>& list : graph.node_vertices) node_vertices.push_back(list);
  return {{"format", kSkeletonJsonFormat},
          {"version", kSkeletonJsonVersion},
          {"nodes", std::move(nodes)},
          {"edges", std::move(edges)},
          {"node_vertices", std::move(node_vertices)}};
}

SkeletonGraph skeleton_from_json(const json& json_document, const std::string& source) {
  return SkeletonJsonReader(source).read(json_document);
}

std::string skeleton_to_obj(const SkeletonGraph& graph, const FeatureNodes* features) {
  graph.validate();
  if (features != nullptr) validate_features(graph, *features);
  std::string out = "# evbatch curve skeleton\n";
  out += "# nodes " + std::to_string(graph.node_count()) + " edges " +
         std::to_string(graph.edges.size()) + "\n";
  if (features != nullptr) {
    out += "# features " + std::to_string(features->junction_count) + " junctions " +
           std::to_string(features->size() - features->junction_count) + " terminals\n";
    for (int f = 0; f < features->size(); ++f) {
      const int node = features->skeletal_index[f];
      out += "# feature " + std::to_string(f) + " " + feature_kind_name(features->kind[f]) + " node " +
             std::to_string(node) + " radius ";
      append_number(&out, graph.nodes[node].radius);
      out += "\n";
    }
  }
  out += "o skeleton\n";
  for (const SkeletonNode& node : graph.nodes) {
    out += "v ";
    append_number(&out, node.position.x());
    out += " ";
    append_number(&out, node.position.y());
    out += " ";
    append_number(&out, node.position.z());
    out += "\n";
  }
  for (const auto& [a, b] : graph.edges) {
    out += "l " + std::to_string(a + 1) + " " + std::to_string(b + 1) + "\n";
  }
  if (features != nullptr) {
    for (const bool junctions : {true, false}) {
      const int begin = junctions ? 0 : features->junction_count;
      const int end = junctions ? features->junction_count : features->size();
      if (begin == end) continue;
      out += junctions ? "o junctions\n" : "o terminals\n";
      for (int f = begin; f < end; ++f) {
        out += "p " + std::to_string(features->skeletal_index[f] + 1) + "\n";
      }
    }
  }
  return out;
}

json feature_graph_to_json(const SkeletonGraph& graph, const FeatureNodes& features) {
  validate_features(graph, features);
  json list = json::array();
  for (int f = 0; f < features.size(); ++f) {
    const SkeletonNode& node = graph.nodes[features.skeletal_index[f]];
    list.push_back({{"index", f},
                    {"kind", feature_kind_name(features.kind[f])},
                    {"node", features.skeletal_index[f]},
                    {"position", position_json(node)},
                    {"radius", node.radius}});
  }
  return {{"skeleton_node_count", graph.node_count()},
          {"junction_count", features.junction_count},
          {"terminal_count", features.size() - features.junction_count},
          {"features", std::move(list)}};
}

}  // namespace evbatch::pipeline
