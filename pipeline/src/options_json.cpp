#include "evbatch/pipeline/options_json.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

namespace evbatch::pipeline {
namespace {

using nlohmann::json;

// The JSON names of an option enum's values, in one table per enum for reading and writing.
template <class T>
struct EnumNames;
template <>
struct EnumNames<SelectionRule> {
  static constexpr std::pair<SelectionRule, const char*> kValues[] = {
      {SelectionRule::kGreedy, "greedy"}, {SelectionRule::kAssignment, "assignment"}};
};
template <>
struct EnumNames<PathRadiusScale> {
  static constexpr std::pair<PathRadiusScale, const char*> kValues[] = {
      {PathRadiusScale::kMax, "max"},
      {PathRadiusScale::kMedian, "median"},
      {PathRadiusScale::kRank, "rank"}};
};

// "expected \"a\", \"b\" or \"c\"" for an enum's names.
template <class T>
std::string expected_names() {
  std::string out = "expected ";
  const std::size_t n = std::size(EnumNames<T>::kValues);
  for (std::size_t i = 0; i < n; ++i) {
    out += (i == 0 ? "" : i + 1 == n ? " or " : ", ");
    out += std::string("\"") + EnumNames<T>::kValues[i].second + "\"";
  }
  return out;
}

// The table entry whose name is `name` (a JSON string), or nullptr.
template <class T>
const std::pair<T, const char*>* enum_entry_named(const json& name) {
  if (!name.is_string()) return nullptr;
  for (const auto& entry : EnumNames<T>::kValues) {
    if (name == entry.second) return &entry;
  }
  return nullptr;
}

template <class T>
const char* enum_name(T value) {
  for (const auto& entry : EnumNames<T>::kValues) {
    if (entry.first == value) return entry.second;
  }
  throw std::logic_error("options: an enum value without a JSON name");
}

// Field lists, one per struct; the reader and writer below are visitors over them.
template <class V>
void describe(V& v, mesh::RepairOptions& o) {
  v("fill_holes", o.fill_holes);
  v("max_hole_boundary_relative", o.max_hole_boundary_relative);
  v("max_dropped_area_share", o.max_dropped_area_share);
  v("fair_holes", o.fair_holes);
  v("alpha_relative", o.alpha_relative);
  v("min_alpha_relative", o.min_alpha_relative);
  v("alpha_hole_factor", o.alpha_hole_factor);
  v("offset_relative", o.offset_relative);
  v("unite_parts", o.unite_parts);
  v("always_wrap", o.always_wrap);
}
template <class V>
void describe(V& v, mesh::RemeshOptions& o) {
  v("target_vertices", o.target_vertices);
  v("iterations", o.iterations);
  v("relaxation_steps", o.relaxation_steps);
  v("adaptive", o.adaptive);
  v("refine_factor", o.refine_factor);
  v("thickness_range", o.thickness_range);
}
template <class V>
void describe(V& v, mesh::McfSkeletonOptions& o) {
  v("max_triangle_angle_degrees", o.max_triangle_angle_degrees);
  v("min_edge_length_relative", o.min_edge_length_relative);
  v("max_iterations", o.max_iterations);
  v("area_variation_factor", o.area_variation_factor);
  v("quality_speed_tradeoff", o.quality_speed_tradeoff);
  v("medially_centered_speed_tradeoff", o.medially_centered_speed_tradeoff);
  v("is_medially_centered", o.is_medially_centered);
}
template <class V>
void describe(V& v, mesh::DecimateOptions& o) {
  v("target_triangles", o.target_triangles);
}
template <class V>
void describe(V& v, mesh::SkeletonExtractionOptions& o) {
  v("listing", o.listing);
  v.object("repair", o.repair);
  v.object("remesh", o.remesh);
  v.object("mcf", o.mcf);
  v.object("display", o.display);
}
template <class V>
void describe(V& v, SimplifySkeletonOptions& o) {
  v("prune_ratio", o.prune_ratio);
  v("merge_ratio", o.merge_ratio);
  v("girdle_share", o.girdle_share);
  v("sibling_ratio", o.sibling_ratio);
  v("cluster_ratio", o.cluster_ratio);
  v("keep_largest_component", o.keep_largest_component);
  v("break_cycles", o.break_cycles);
  v("max_operations", o.max_operations);
}
template <class V>
void describe(V& v, SkeletonDescriptorOptions& o) {
  v("length_weighted_path_radius", o.length_weighted_path_radius);
  v("path_radius_scale", o.path_radius_scale);
}
template <class V>
void describe(V& v, MdsOptions& o) {
  v("max_iterations", o.max_iterations);
  v("relative_stress_tolerance", o.relative_stress_tolerance);
  v("normalise_size", o.normalise_size);
}
template <class V>
void describe(V& v, TerminalChiralityOptions& o) {
  v("tip_fraction", o.tip_fraction);
  v("root_fraction", o.root_fraction);
}
template <class V>
void describe(V& v, MirrorFlipOptions& o) {
  v("enabled", o.enabled);
  v("min_chirality", o.min_chirality);
  v("max_centricity_difference", o.max_centricity_difference);
  v("min_vote_ratio", o.min_vote_ratio);
}
template <class V>
void describe(V& v, FeatureGraphOptions& o) {
  v.object("descriptors", o.descriptors);
  v.object("mds", o.mds);
  v("embed_all_skeletal_nodes", o.embed_all_skeletal_nodes);
  v("pose_normalise", o.pose_normalise);
  v("geodesic_weight", o.geodesic_weight);
  v.object("chirality", o.chirality);
}
template <class V>
void describe(V& v, SkeletonStageOptions& o) {
  describe(v, o.extraction);  // its fields sit at this level: repair, remesh, mcf, display
  v.object("simplify", o.simplify);
  v.object("features", o.features);
  v("consensus_runs", o.consensus_runs);
  v("consensus_radius", o.consensus_radius);
  v("extraction_timeout_seconds", o.extraction_timeout_seconds);
  v("max_mesh_megabytes", o.max_mesh_megabytes);
  v("extraction_memory_megabytes", o.extraction_memory_megabytes);
  v("extraction_memory_cap_megabytes", o.extraction_memory_cap_megabytes);
}
template <class V>
void describe(V& v, ElectorsSearchOptions& o) {
  v("epsilon_c", o.epsilon_c);
  v("epsilon_rd", o.epsilon_rd);
  v("epsilon_path_radius", o.epsilon_path_radius);
  v("mirror_veto", o.mirror_veto);
  v("t4_pair_count", o.t4_pair_count);
  v("t2_from_level", o.t2_from_level);
  v("t4_from_level", o.t4_from_level);
  v("elector_min_level", o.elector_min_level);
  v("enable_t1", o.enable_t1);
  v("enable_t2", o.enable_t2);
  v("enable_t3", o.enable_t3);
  v("enable_t4", o.enable_t4);
  v("allow_mixed_pairs", o.allow_mixed_pairs);
  v("t4_degenerate_tolerance", o.t4_degenerate_tolerance);
  v("max_level", o.max_level);
  v("max_electors", o.max_electors);
  v("max_tree_nodes", o.max_tree_nodes);
  v("time_limit_seconds", o.time_limit_seconds);
  v("t4_all_pairs", o.t4_all_pairs);
  v("t4_lanes", o.t4_lanes);
  v("vote_level_power", o.vote_level_power);
}
template <class V>
void describe(V& v, VotingOptions& o) {
  v("selection", o.selection);
  v("topology_check", o.topology_check);
  v("min_votes", o.min_votes);
}
template <class V>
void describe(V& v, AssignmentBaselineOptions& o) {
  v("radius_weight", o.radius_weight);
  v("profile_weight", o.profile_weight);
  v("epsilon_c", o.epsilon_c);
  v("allow_mixed_pairs", o.allow_mixed_pairs);
}
template <class V>
void describe(V& v, SiblingRefinementOptions& o) {
  v("enabled", o.enabled);
  v("use_embedding", o.use_embedding);
  v("min_improvement", o.min_improvement);
  v("vote_weight", o.vote_weight);
  v("length_weight", o.length_weight);
  v("handedness_weight", o.handedness_weight);
  v("leaving_weight", o.leaving_weight);
  v("group_by_matched_junctions", o.group_by_matched_junctions);
  v("max_group_size", o.max_group_size);
}
template <class V>
void describe(V& v, AdaptiveSearchOptions& o) {
  v("enabled", o.enabled);
  v("min_electors", o.min_electors);
  v("relax_factors", o.relax_factors);
  v("level3_fallback", o.level3_fallback);
  v("relaxed_max_tree_nodes", o.relaxed_max_tree_nodes);
}
template <class V>
void describe(V& v, MatchingOptions& o) {
  v.object("search", o.search);
  v.object("adaptive", o.adaptive);
  v.object("voting", o.voting);
  v.object("refine_siblings", o.refine_siblings);
  v.object("mirror_flips", o.mirror_flips);
  v.object("assignment", o.assignment);
  v("run_best_elector", o.run_best_elector);
  v("run_assignment", o.run_assignment);
  v("symmetric", o.symmetric);
}
template <class V>
void describe(V& v, ReportStageOptions& o) {
  v("enabled", o.enabled);
  v("pair_pages", o.pair_pages);
}
template <class V>
void describe(V& v, OutputStageOptions& o) {
  v("pair_files_max_models", o.pair_files_max_models);
}
template <class V>
void describe(V& v, CollectionStageOptions& o) {
  v("enabled", o.enabled);
  v("direct_weight", o.consistency.direct_weight);
  v("min_support", o.consistency.min_support);
  v("max_third_models", o.consistency.max_third_models);
}
template <class V>
void describe(V& v, eval::LabellingOptions& o) {
  v("tau", o.tau);
}

class Reader {
 public:
  Reader(const json& object, std::string source, std::string path)
      : object_(object), source_(std::move(source)), path_(std::move(path)) {
    if (!object_.is_object()) fail(path_, "expected an object");
  }

  template <class T>
  void operator()(const char* name, T& value) {
    const auto it = object_.find(name);
    seen_.insert(name);
    if (it == object_.end()) return;
    const std::string path = path_ + "/" + name;
    if constexpr (std::is_enum_v<T>) {
      const auto* entry = enum_entry_named<T>(*it);
      if (entry == nullptr) fail(path, expected_names<T>());
      value = entry->first;
    } else if constexpr (std::is_same_v<T, bool>) {
      if (!it->is_boolean()) fail(path, "expected true or false");
      value = it->get<bool>();
    } else if constexpr (std::is_integral_v<T>) {
      if (!it->is_number_integer()) fail(path, "expected an integer");
      // A value the field's type cannot hold is an error, not a wrapped number.
      const bool fits = it->is_number_unsigned()
                            ? it->get<std::uint64_t>() <= static_cast<std::uint64_t>(std::numeric_limits<T>::max())
                            : it->get<std::int64_t>() >= static_cast<std::int64_t>(std::numeric_limits<T>::min()) &&
                                  (std::is_unsigned_v<T> ||
                                   it->get<std::int64_t>() <= static_cast<std::int64_t>(std::numeric_limits<T>::max()));
      if (!fits) {
        fail(path, "expected an integer from " + std::to_string(std::numeric_limits<T>::min()) + " to " +
                       std::to_string(std::numeric_limits<T>::max()));
      }
      value = it->get<T>();
    } else if constexpr (std::is_floating_point_v<T>) {
      if (!it->is_number()) fail(path, "expected a number");
      value = it->get<T>();
      if (!std::isfinite(value)) fail(path, "expected a finite number");
    } else if constexpr (std::is_same_v<T, std::vector<double>>) {
      if (!it->is_array()) fail(path, "expected an array of numbers");
      std::vector<double> numbers;
      for (const json& item : *it) {
        if (!item.is_number() || !std::isfinite(item.get<double>())) {
          fail(path, "expected an array of finite numbers");
        }
        numbers.push_back(item.get<double>());
      }
      value = std::move(numbers);
    } else {
      static_assert(std::is_same_v<T, std::string>);
      if (!it->is_string()) fail(path, "expected a string");
      value = it->get<std::string>();
    }
  }

  template <class T>
  void object(const char* name, T& value) {
    seen_.insert(name);
    const auto it = object_.find(name);
    if (it == object_.end()) return;
    Reader nested(*it, source_, path_ + "/" + name);
    describe(nested, value);
    nested.finish();
  }

  void finish() const {
    for (const auto& [key, unused] : object_.items()) {
      if (seen_.count(key) == 0) fail(path_ + "/" + key, "unknown key");
    }
  }

 private:
  [[noreturn]] void fail(const std::string& path, const std::string& problem) const {
    throw ConfigError(source_, path, problem);
  }
  const json& object_;
  std::string source_;
  std::string path_;
  std::set<std::string> seen_;
};

class Writer {
 public:
  template <class T>
  void operator()(const char* name, T& value) {
    if constexpr (std::is_enum_v<T>) {
      out[name] = enum_name(value);
    } else {
      out[name] = value;
    }
  }
  template <class T>
  void object(const char* name, T& value) {
    Writer nested;
    describe(nested, value);
    out[name] = std::move(nested.out);
  }
  json out = json::object();
};

template <class T>
void read_any(const json& j, const std::string& source, const std::string& path, T& options) {
  Reader reader(j, source, path);
  describe(reader, options);
  reader.finish();
}

template <class T>
json write_any(const T& options) {
  T copy = options;
  Writer writer;
  describe(writer, copy);
  return writer.out;
}

}  // namespace

void read_options(const json& j, const std::string& source, const std::string& path,
                  SkeletonStageOptions& options) {
  read_any(j, source, path, options);
}
void read_options(const json& j, const std::string& source, const std::string& path,
                  MatchingOptions& options) {
  read_any(j, source, path, options);
  // required_pairs are per model pair, not per run: not a config field (see `evbatch match`).
}
void read_options(const json& j, const std::string& source, const std::string& path,
                  eval::LabellingOptions& options) {
  read_any(j, source, path, options);
}

void read_options(const json& j, const std::string& source, const std::string& path,
                  mesh::SkeletonExtractionOptions& options) {
  read_any(j, source, path, options);
}

void read_options(const json& j, const std::string& source, const std::string& path,
                  ReportStageOptions& options) {
  read_any(j, source, path, options);
}

void read_options(const json& j, const std::string& source, const std::string& path,
                  OutputStageOptions& options) {
  read_any(j, source, path, options);
}

void OutputStageOptions::validate() const {
  if (pair_files_max_models < 0) throw std::invalid_argument("outputs: pair_files_max_models must be >= 0");
}

void read_options(const json& j, const std::string& source, const std::string& path,
                  CollectionStageOptions& options) {
  read_any(j, source, path, options);
}

json options_to_json(const SkeletonStageOptions& options) { return write_any(options); }
json options_to_json(const ReportStageOptions& options) { return write_any(options); }
json options_to_json(const OutputStageOptions& options) { return write_any(options); }
json options_to_json(const CollectionStageOptions& options) { return write_any(options); }
json options_to_json(const mesh::SkeletonExtractionOptions& options) { return write_any(options); }
json options_to_json(const MatchingOptions& options) { return write_any(options); }
json options_to_json(const eval::LabellingOptions& options) { return write_any(options); }

void SkeletonStageOptions::validate() const {
  auto positive = [](double value, const char* name) {
    if (!(value > 0.0) || !std::isfinite(value)) {
      throw std::invalid_argument(std::string(name) + " must be a positive number");
    }
  };
  if (extraction.listing < 0 || extraction.listing > 1000000) {
    throw std::invalid_argument("listing must be 0..1000000");
  }
  if (consensus_runs < 1 || consensus_runs > 9) {
    throw std::invalid_argument("consensus_runs must be 1..9");
  }
  positive(consensus_radius, "consensus_radius");
  positive(extraction_timeout_seconds, "extraction_timeout_seconds");
  positive(max_mesh_megabytes, "max_mesh_megabytes");
  positive(extraction_memory_cap_megabytes, "extraction_memory_cap_megabytes");
  if (!(extraction_memory_megabytes >= 0.0) || !std::isfinite(extraction_memory_megabytes)) {
    throw std::invalid_argument("extraction_memory_megabytes must be >= 0 (0: automatic)");
  }
}

unsigned long long SkeletonStageOptions::extraction_memory_bytes(unsigned long long mesh_bytes) const {
  constexpr double kMiB = 1024.0 * 1024.0;
  const double megabytes =
      extraction_memory_megabytes > 0.0
          ? extraction_memory_megabytes
          : std::min(extraction_memory_cap_megabytes, 2048.0 + 256.0 * (mesh_bytes / kMiB));
  return static_cast<unsigned long long>(megabytes * kMiB);
}

}  // namespace evbatch::pipeline
