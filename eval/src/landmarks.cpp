#include "evbatch/eval/landmarks.h"

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "evbatch/eval/json_parse.h"

namespace evbatch::eval {
namespace {

using nlohmann::json;

std::string in_quotes(const std::string& text) { return "\"" + text + "\""; }

// JSON type names as a reader of the file would call them.
std::string type_name(const json& value) {
  if (value.is_number_integer()) return "integer";
  if (value.is_number_float()) return "number";
  return value.type_name();
}

class Validator {
 public:
  explicit Validator(const std::string& source) : source_(source) {}

  [[noreturn]] void fail(const std::string& json_path, const std::string& problem) const {
    throw GroundTruthError(source_, json_path, problem);
  }

  void reject_unknown_keys(const json& object, const std::string& path_prefix,
                           const std::set<std::string>& allowed) const {
    for (const auto& item : object.items()) {  // std::map order: deterministic first report
      if (allowed.count(item.key()) == 0) fail(path_prefix + item.key(), "unknown key");
    }
  }

  std::string required_string(const json& object, const std::string& key,
                              const std::string& object_path, const std::string& key_path) const {
    const auto it = object.find(key);
    if (it == object.end()) fail(object_path, "missing key " + in_quotes(key));
    if (!it->is_string()) fail(key_path, "must be a string, found " + type_name(*it));
    return it->get<std::string>();
  }

  std::string optional_string(const json& object, const std::string& key) const {
    const auto it = object.find(key);
    if (it == object.end()) return {};
    if (!it->is_string()) fail(key, "must be a string, found " + type_name(*it));
    return it->get<std::string>();
  }

  Eigen::Vector3d point(const json& value, const std::string& path) const {
    if (!value.is_array() || value.size() != 3) {
      fail(path, "must be an array of 3 numbers [x, y, z]");
    }
    Eigen::Vector3d point;
    for (int axis = 0; axis < 3; ++axis) {
      const json& coordinate = value[static_cast<std::size_t>(axis)];
      const std::string coordinate_path = path + "[" + std::to_string(axis) + "]";
      if (!coordinate.is_number()) {
        fail(coordinate_path, "must be a number, found " + type_name(coordinate));
      }
      point[axis] = coordinate.get<double>();
      if (!std::isfinite(point[axis])) fail(coordinate_path, "must be a finite number");
    }
    return point;
  }

  int vertex(const json& value, const std::string& path) const {
    if (!value.is_number_integer()) {
      fail(path, "must be an integer vertex index, found " + type_name(value));
    }
    if (value.is_number_unsigned()) {
      const auto index = value.get<std::uint64_t>();
      if (index > static_cast<std::uint64_t>(std::numeric_limits<int>::max())) {
        fail(path, "vertex index " + std::to_string(index) + " is too large");
      }
      return static_cast<int>(index);
    }
    const auto index = value.get<std::int64_t>();
    if (index < 0) fail(path, "vertex index must be >= 0, found " + std::to_string(index));
    if (index > std::numeric_limits<int>::max()) {
      fail(path, "vertex index " + std::to_string(index) + " is too large");
    }
    return static_cast<int>(index);
  }

  Landmark landmark(const json& entry, const std::string& path) const {
    if (!entry.is_object()) fail(path, "must be an object, found " + type_name(entry));
    reject_unknown_keys(entry, path + ".", {"name", "kind", "point", "vertex"});
    Landmark landmark;
    landmark.name = required_string(entry, "name", path, path + ".name");
    if (landmark.name.empty()) fail(path + ".name", "must not be empty");
    const std::string kind = required_string(entry, "kind", path, path + ".kind");
    if (kind == "terminal") {
      landmark.kind = FeatureKind::kTerminal;
    } else if (kind == "junction") {
      landmark.kind = FeatureKind::kJunction;
    } else {
      fail(path + ".kind", "must be \"terminal\" or \"junction\", found " + in_quotes(kind));
    }
    const auto point_it = entry.find("point");
    const auto vertex_it = entry.find("vertex");
    const bool has_point = point_it != entry.end();
    const bool has_vertex = vertex_it != entry.end();
    if (has_point && has_vertex) {
      fail(path, "has both \"point\" and \"vertex\" (exactly one is allowed)");
    }
    if (!has_point && !has_vertex) fail(path, "needs exactly one of \"point\" or \"vertex\"");
    if (has_point) landmark.point = point(*point_it, path + ".point");
    if (has_vertex) landmark.vertex = vertex(*vertex_it, path + ".vertex");
    return landmark;
  }

 private:
  const std::string& source_;
};

}  // namespace

GroundTruthError::GroundTruthError(const std::string& source, const std::string& json_path,
                                   const std::string& problem)
    : std::runtime_error(json_error_message(source, json_path, problem)),
      source_(source),
      json_path_(json_path),
      problem_(problem) {}

LandmarkSet parse_landmarks(const json& doc, const std::string& source) {
  const Validator check(source);
  if (!doc.is_object()) check.fail("(document)", "must be a JSON object, found " + type_name(doc));

  // The format is checked first so that a file of another kind gets that one clear message.
  const auto format_it = doc.find("format");
  if (format_it == doc.end()) {
    check.fail("(document)",
               "missing key \"format\" (expected " + in_quotes(kLandmarksFormat) + ")");
  }
  if (!format_it->is_string() || format_it->get<std::string>() != kLandmarksFormat) {
    check.fail("format", "must be " + in_quotes(kLandmarksFormat) + ", found " + format_it->dump());
  }
  check.reject_unknown_keys(doc, "", {"format", "model", "mesh", "source", "landmarks"});

  LandmarkSet set;
  set.model = check.required_string(doc, "model", "(document)", "model");
  if (set.model.empty()) check.fail("model", "must not be empty");
  set.mesh = check.optional_string(doc, "mesh");
  check.optional_string(doc, "source");  // provenance note: validated, not kept

  const auto landmarks_it = doc.find("landmarks");
  if (landmarks_it == doc.end()) check.fail("(document)", "missing key \"landmarks\"");
  if (!landmarks_it->is_array()) {
    check.fail("landmarks", "must be an array, found " + type_name(*landmarks_it));
  }
  std::map<std::string, std::size_t> first_index_of_name;
  for (std::size_t i = 0; i < landmarks_it->size(); ++i) {
    const std::string path = "landmarks[" + std::to_string(i) + "]";
    Landmark landmark = check.landmark((*landmarks_it)[i], path);
    const auto [it, inserted] = first_index_of_name.emplace(landmark.name, i);
    if (!inserted) {
      check.fail(path + ".name", "duplicate name " + in_quotes(landmark.name) +
                                     " (first at landmarks[" + std::to_string(it->second) + "])");
    }
    set.landmarks.push_back(std::move(landmark));
  }
  return set;
}

LandmarkSet read_landmarks_file(const std::string& path) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) {
    throw GroundTruthError(path, "", "cannot read: is a directory");
  }
  std::ifstream stream(path, std::ios::binary);
  if (!stream) {
    throw GroundTruthError(path, "", std::string("cannot open file: ") + std::strerror(errno));
  }
  std::ostringstream content;
  content << stream.rdbuf();
  if (stream.bad()) throw GroundTruthError(path, "", "read error");

  json doc;
  try {
    doc = parse_json_strict(content.str(), path);
  } catch (const JsonParseError& e) {
    // Malformed: "invalid JSON: parse error at line L, column C: ..." (nlohmann's text) or, for a
    // number too large for a double (1e999), "invalid JSON: number overflow parsing '1e999'". A
    // key given twice in one object: "invalid JSON: duplicate key \"name\" at /landmarks/2/name".
    std::string problem = "invalid JSON: " + e.message();
    if (!e.path().empty()) problem += " at " + e.path();
    throw GroundTruthError(path, "", problem);
  }
  return parse_landmarks(doc, path);
}

std::vector<Eigen::Vector3d> resolve_landmark_points(
    const LandmarkSet& landmarks, const std::vector<Eigen::Vector3d>& mesh_vertices,
    const std::string& source) {
  std::vector<Eigen::Vector3d> points;
  points.reserve(landmarks.landmarks.size());
  for (std::size_t i = 0; i < landmarks.landmarks.size(); ++i) {
    const Landmark& landmark = landmarks.landmarks[i];
    const std::string path = "landmarks[" + std::to_string(i) + "]";
    const std::string label = " (" + in_quotes(landmark.name) + ")";
    if (landmark.point.has_value() == landmark.vertex.has_value()) {
      throw GroundTruthError(source, path,
                             "landmark" + label + " needs exactly one of point or vertex");
    }
    if (landmark.point) {
      points.push_back(*landmark.point);
      continue;
    }
    const int vertex = *landmark.vertex;
    if (vertex < 0 || static_cast<std::size_t>(vertex) >= mesh_vertices.size()) {
      throw GroundTruthError(source, path + ".vertex",
                             "landmark" + label + ": vertex index " + std::to_string(vertex) +
                                 " out of range (mesh has " + std::to_string(mesh_vertices.size()) +
                                 " vertices)");
    }
    points.push_back(mesh_vertices[static_cast<std::size_t>(vertex)]);
  }
  return points;
}

double bounding_box_diagonal(const std::vector<Eigen::Vector3d>& points) {
  if (points.empty()) return 0.0;
  Eigen::Vector3d low = points.front();
  Eigen::Vector3d high = points.front();
  for (const Eigen::Vector3d& p : points) {
    low = low.cwiseMin(p);
    high = high.cwiseMax(p);
  }
  return (high - low).norm();
}

}  // namespace evbatch::eval
