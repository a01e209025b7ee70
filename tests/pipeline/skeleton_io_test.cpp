#include "evbatch/pipeline/skeleton_io.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

namespace evbatch::pipeline {
namespace {

using nlohmann::json;

SkeletonNode node_at(double x, double y, double z, double radius) {
  SkeletonNode node;
  node.position = Eigen::Vector3d(x, y, z);
  node.radius = radius;
  return node;
}

// A star: centre 0 joined to 1, 2, 3 (one junction, three terminals).
SkeletonGraph tiny_star() {
  SkeletonGraph graph;
  graph.nodes = {node_at(0, 0, 0, 0.5), node_at(1, 0, 0, 0.25), node_at(0, 2, 0, 0.125),
                 node_at(0, 0, -3.5, 1)};
  graph.edges = {{0, 1}, {0, 2}, {3, 0}};
  return graph;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

void expect_identical(const SkeletonGraph& a, const SkeletonGraph& b) {
  ASSERT_EQ(a.node_count(), b.node_count());
  for (int i = 0; i < a.node_count(); ++i) {
    for (int axis = 0; axis < 3; ++axis) {
      EXPECT_TRUE(same_bits(a.nodes[i].position[axis], b.nodes[i].position[axis]))
          << "node " << i << " axis " << axis << ": " << a.nodes[i].position[axis] << " vs "
          << b.nodes[i].position[axis];
    }
    EXPECT_TRUE(same_bits(a.nodes[i].radius, b.nodes[i].radius)) << "radius of node " << i;
  }
  EXPECT_EQ(a.edges, b.edges);
  EXPECT_EQ(a.node_vertices, b.node_vertices);
}

TEST(SkeletonJson, RoundTripsDoublesBitExactlyThroughText) {
  const double awkward[] = {0.1,
                            1.0 / 3.0,
                            M_PI,
                            -0.0,
                            5e-324,  // smallest denormal
                            std::numeric_limits<double>::min(),
                            std::numeric_limits<double>::max(),
                            std::nextafter(1.0, 2.0),
                            -123456.78901234567,
                            1e300,
                            2.0 / 3.0 * 1e-10};
  SkeletonGraph graph;
  const int count = static_cast<int>(std::size(awkward));
  for (int i = 0; i < count; ++i) {
    graph.nodes.push_back(node_at(awkward[i], awkward[(i + 1) % count], -awkward[(i + 2) % count],
                                  std::fabs(awkward[(i + 3) % count])));
    graph.node_vertices.push_back({i, 10 * i, 2147483647});
    if (i > 0) graph.edges.emplace_back(i - 1, i);
  }
  graph.node_vertices[3].clear();

  const std::string text = skeleton_to_json(graph).dump();
  const SkeletonGraph parsed = skeleton_from_json(json::parse(text), "round-trip");
  expect_identical(graph, parsed);
  // Deterministic: serialising the parsed graph gives the same bytes.
  EXPECT_EQ(skeleton_to_json(parsed).dump(), text);
}

TEST(SkeletonJson, RoundTripsEmptyAndUnmappedGraphs) {
  const SkeletonGraph empty;
  expect_identical(empty, skeleton_from_json(json::parse(skeleton_to_json(empty).dump()), "e"));
  const SkeletonGraph star = tiny_star();  // node_vertices empty: no mapping recorded
  const SkeletonGraph parsed = skeleton_from_json(json::parse(skeleton_to_json(star).dump()), "s");
  expect_identical(star, parsed);
  EXPECT_TRUE(parsed.node_vertices.empty());
}

TEST(SkeletonJson, RejectsInvalidGraphOnWrite) {
  SkeletonGraph graph = tiny_star();
  graph.nodes[1].position.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW((void)skeleton_to_json(graph), std::invalid_argument);
}

// Applies `edit` to a valid document and expects an error naming source, path and problem.
void expect_error(const std::function<void(json&)>& edit, const std::string& path,
                  const std::string& problem) {
  json document = skeleton_to_json(tiny_star());
  document["node_vertices"] =
      json::array({json::array({0}), json::array({1, 2}), json::array(), json::array({3})});
  edit(document);
  try {
    (void)skeleton_from_json(document, "cat.skel.json");
    ADD_FAILURE() << "expected an error at " << path;
  } catch (const std::runtime_error& error) {
    const std::string message = error.what();
    EXPECT_EQ(message.rfind("cat.skel.json: " + path + ": ", 0), 0u) << message;
    EXPECT_NE(message.find(problem), std::string::npos) << message;
  }
}

TEST(SkeletonJson, ErrorsNameSourcePathAndProblem) {
  expect_error([](json& d) { d = json::array(); }, "(document root)", "expected a skeleton object");
  expect_error([](json& d) { d.erase("format"); }, "/format", "missing required member");
  expect_error([](json& d) { d["format"] = "mesh"; }, "/format", "expected \"evbatch.skeleton\"");
  expect_error([](json& d) { d["version"] = 7; }, "/version",
               "unsupported skeleton format version 7");
  expect_error([](json& d) { d["nodes"] = json::object(); }, "/nodes", "expected an array");
  expect_error([](json& d) { d["nodes"][2] = 5; }, "/nodes/2", "expected a node object");
  expect_error([](json& d) { d["nodes"][1].erase("radius"); }, "/nodes/1/radius",
               "missing required member");
  expect_error([](json& d) { d["nodes"][3]["position"][1] = "x"; }, "/nodes/3/position/1",
               "expected a number, got string");
  expect_error([](json& d) { d["nodes"][0]["position"].push_back(1.0); }, "/nodes/0/position",
               "expected 3 coordinates, got 4");
  expect_error([](json& d) { d["nodes"][2]["radius"] = -0.5; }, "/nodes/2/radius", "negative");
  expect_error([](json& d) { d["nodes"][2]["radius"] = std::nan(""); }, "/nodes/2/radius",
               "not finite");
  expect_error([](json& d) { d["edges"][1][1] = 4; }, "/edges/1/1",
               "node index 4 out of range [0, 4)");
  expect_error([](json& d) { d["edges"][0][0] = -1; }, "/edges/0/0", "out of range");
  expect_error([](json& d) { d["edges"][2][0] = 1.5; }, "/edges/2/0", "fractional");
  expect_error([](json& d) { d["edges"][2] = json::array({2, 2}); }, "/edges/2", "self loop");
  expect_error([](json& d) { d["edges"][0].push_back(3); }, "/edges/0",
               "expected 2 node indices, got 3");
  expect_error([](json& d) { d["node_vertices"].erase(0); }, "/node_vertices",
               "expected [] or one list per node (4), got 3");
  expect_error([](json& d) { d["node_vertices"][1][1] = -2; }, "/node_vertices/1/1",
               "mesh vertex index -2 out of range");
}

TEST(SkeletonObj, TinyGraphExactText) {
  const SkeletonGraph graph = tiny_star();
  const std::string expected_geometry =
      "o skeleton\n"
      "v 0 0 0\n"
      "v 1 0 0\n"
      "v 0 2 0\n"
      "v 0 0 -3.5\n"
      "l 1 2\n"
      "l 1 3\n"
      "l 4 1\n";
  EXPECT_EQ(skeleton_to_obj(graph),
            "# evbatch curve skeleton\n"
            "# nodes 4 edges 3\n" +
                expected_geometry);

  const FeatureNodes features = find_feature_nodes(graph);
  ASSERT_EQ(features.junction_count, 1);
  ASSERT_EQ(features.size(), 4);
  EXPECT_EQ(skeleton_to_obj(graph, &features),
            "# evbatch curve skeleton\n"
            "# nodes 4 edges 3\n"
            "# features 1 junctions 3 terminals\n"
            "# feature 0 junction node 0 radius 0.5\n"
            "# feature 1 terminal node 1 radius 0.25\n"
            "# feature 2 terminal node 2 radius 0.125\n"
            "# feature 3 terminal node 3 radius 1\n" +
                expected_geometry +
                "o junctions\n"
                "p 1\n"
                "o terminals\n"
                "p 2\n"
                "p 3\n"
                "p 4\n");
}

TEST(SkeletonObj, SkipsEmptyFeatureGroupsAndRejectsMismatchedFeatures) {
  SkeletonGraph path;  // a path has terminals but no junctions
  path.nodes = {node_at(0, 0, 0, 1), node_at(0.1, 0, 0, 1)};
  path.edges = {{0, 1}};
  const FeatureNodes features = find_feature_nodes(path);
  const std::string obj = skeleton_to_obj(path, &features);
  EXPECT_EQ(obj.find("o junctions"), std::string::npos) << obj;
  EXPECT_NE(obj.find("o terminals\np 1\np 2\n"), std::string::npos) << obj;
  EXPECT_NE(obj.find("v 0.1 0 0\n"), std::string::npos) << obj;

  FeatureNodes wrong = features;
  wrong.skeletal_index[1] = 9;
  EXPECT_THROW((void)skeleton_to_obj(path, &wrong), std::invalid_argument);
  EXPECT_THROW((void)feature_graph_to_json(path, wrong), std::invalid_argument);
}

TEST(FeatureGraphJson, ListsEveryFeatureWithNodeData) {
  const SkeletonGraph graph = tiny_star();
  const FeatureNodes features = find_feature_nodes(graph);
  const json document = feature_graph_to_json(graph, features);
  EXPECT_EQ(document["skeleton_node_count"], 4);
  EXPECT_EQ(document["junction_count"], 1);
  EXPECT_EQ(document["terminal_count"], 3);
  ASSERT_EQ(document["features"].size(), 4u);
  for (int f = 0; f < features.size(); ++f) {
    const json& feature = document["features"][f];
    const int node = features.skeletal_index[f];
    EXPECT_EQ(feature["index"], f);
    EXPECT_EQ(feature["kind"], features.is_junction(f) ? "junction" : "terminal");
    EXPECT_EQ(feature["node"], node);
    EXPECT_EQ(feature["radius"].get<double>(), graph.nodes[node].radius);
    for (int axis = 0; axis < 3; ++axis) {
      EXPECT_EQ(feature["position"][axis].get<double>(), graph.nodes[node].position[axis]);
    }
  }
}

}  // namespace
}  // namespace evbatch::pipeline
