#pragma once
// The typed model of a run's output files (docs/outputs.md): one struct per file, or per entry of
// a file that is written entry by entry, each with the one to_json and from_json that every
// writer and reader goes through. Pure: pipeline/run_files.h reads and writes the files (with
// the pair files' checksums), the report renders from these structs.
//
//   pairs/<A>__<B>.json   PairFile
//   models.json           a list of ModelRecord
//   collection.json       CollectionFile: options, a list of CollectionEntry, pairs_changed
//   summary.json          Summary
//
// from_json throws std::runtime_error naming `source` and the missing or mistyped member.

#include <array>
#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "evbatch/core/electors_search.h"
#include "evbatch/core/skeleton_graph.h"
#include "evbatch/eval/method.h"
#include "evbatch/eval/score_pair.h"
#include "evbatch/eval/tables.h"

namespace evbatch::eval {

// "correct", "wrong" or "not_judged", as pair files and collection.json write a verdict.
[[nodiscard]] const char* verdict_name(Verdict verdict);
// The verdict verdict_name wrote; throws std::runtime_error for another name.
[[nodiscard]] Verdict verdict_from_name(const std::string& name);

// Counts and their ratios (null when a denominator is 0), as pair files and summaries hold them.
[[nodiscard]] nlohmann::json counts_to_json(const MatchCounts& counts);
// The four counts of counts_to_json (the ratios follow from them).
[[nodiscard]] MatchCounts counts_from_json(const nlohmann::json& json, const std::string& source);

// ---- pairs/<A>__<B>.json ----------------------------------------------------------------------

struct PairFeature {
  FeatureKind kind = FeatureKind::kTerminal;
  std::array<double, 3> position{};  // model coordinates
  std::array<double, 3> embedded{};  // the MDS embedding (§3)
  double radius = 0.0;
  double centricity = 0.0;
  double chirality = 0.0;  // 0 where the graph has none
  std::string label;       // landmark name, "" = unlabelled
};

struct PairSide {
  std::string id;
  std::string model_class;
  std::vector<PairFeature> features;  // by feature index
  [[nodiscard]] int junction_count() const;
  [[nodiscard]] std::vector<std::string> labels() const;
};

// One returned feature pair of a method.
struct PairMatch {
  int p = 0, q = 0;          // feature indices of A and B
  std::int64_t votes = 0;    // s_pq (0 for the assignment baseline)
  double confidence = 0.0;   // vote margin (pair_confidence in pair_stage.cpp)
  std::string label_a, label_b;
  Verdict verdict = Verdict::kNotJudged;  // kNotJudged when the pair is not scored
};

struct PairMethodResult {
  std::vector<PairMatch> pairs;
  std::optional<MatchCounts> counts;  // when the pair is scored
  struct Refinement {                 // electors voting with refine_siblings on
    int groups = 0, groups_changed = 0, pairs_changed = 0;
  };
  std::optional<Refinement> refine_siblings;
  struct MirrorFlips {  // electors voting with mirror_flips on
    int candidates = 0, flips = 0;
  };
  std::optional<MirrorFlips> mirror_flips;
};

struct PairFile {
  static constexpr const char* kFormat = "evbatch.pair";
  static constexpr int kVersion = 1;

  std::string fingerprint;  // pair_fingerprint: the inputs the file was made from
  PairSide a, b;
  bool scored = false;      // both models have ground truth
  std::int64_t electors = 0;
  std::int64_t mirror_electors = 0;
  std::int64_t tree_nodes = 0;
  bool truncated = false;
  std::string truncation_reason;
  struct Search {  // the adaptive step that answered (core/match_feature_graphs.h)
    int step = 0;
    double epsilon_c = 0.0, epsilon_rd = 0.0;
    int elector_min_level = 0;
  } search;
  std::map<Method, PairMethodResult> methods;
  std::vector<LevelStatistics> levels;          // levels with candidates or sets
  std::vector<std::vector<std::int64_t>> votes;  // votes[p][q] = s_pq (eq. 3)

  [[nodiscard]] const PairMethodResult* method(Method m) const;
};

// The file's JSON without its "checksum" member (the pipeline adds and checks it:
// pipeline/run_files.h).
[[nodiscard]] nlohmann::json to_json(const PairFile& file);
// Throws for another format, a missing or mistyped member or an unknown method; ignores
// "checksum".
[[nodiscard]] PairFile pair_file_from_json(const nlohmann::json& json, const std::string& source);

// ---- models.json --------------------------------------------------------------------------------

struct ModelRecord {
  std::string id;
  std::string model_class;
  std::string mesh;  // the mesh file's path
  bool ok = false;
  // When !ok: the stage that failed and why.
  std::string stage, reason;
  // When ok:
  nlohmann::json extraction;  // the extraction record (evbatch.skeleton_extraction) without timings
  std::string skeleton_cache_key;
  int raw_skeleton_nodes = 0;
  struct Simplification {  // simplify_skeleton's figures
    int junctions_before = 0, terminals_before = 0, junctions_after = 0, terminals_after = 0;
    int branches_pruned = 0, junctions_merged = 0, clusters_collapsed = 0, components_before = 0;
    int girdle_pairs_kept = 0, cycles_broken = 0;
  } simplification;
  int features = 0, junctions = 0;
  struct Mds {  // the embedding's convergence (mds_embedding.h)
    int iterations = 0;
    bool converged = false;
    double initial_stress = 0.0, final_stress = 0.0;
  } mds;
  bool ground_truth = false;
  int labelled_features = 0;        // feature nodes that carry a landmark name
  int landmarks = 0;                // landmarks in its file
  std::optional<double> coverage;   // labelled_features / landmarks (none without landmarks)
};

[[nodiscard]] nlohmann::json to_json(const ModelRecord& record);
[[nodiscard]] ModelRecord model_record_from_json(const nlohmann::json& json, const std::string& source);
// models.json: the list, and its bytes.
[[nodiscard]] std::string models_file_text(const std::vector<ModelRecord>& records);
[[nodiscard]] std::vector<ModelRecord> models_file_from_json(const nlohmann::json& json,
                                                             const std::string& source);

// ---- collection.json ----------------------------------------------------------------------------

struct CollectionMatch {
  int p = 0, q = 0;
  std::int64_t support = 0;  // paths that agree with the pair (direct_weight for the direct one)
  double confidence = 0.0;   // support over the most a pair can get
  std::string label_a, label_b;
  Verdict verdict = Verdict::kNotJudged;
};

// One pair's consistent answer.
struct CollectionEntry {
  std::string a, b;  // model ids
  bool scored = false;
  int kept = 0;            // pairs of the direct answer kept
  int composed_paths = 0;  // third-model paths consulted
  std::vector<CollectionMatch> pairs;
  std::optional<MatchCounts> counts;  // when scored
};

[[nodiscard]] nlohmann::json to_json(const CollectionEntry& entry);
[[nodiscard]] CollectionEntry collection_entry_from_json(const nlohmann::json& json,
                                                         const std::string& source);

struct CollectionFile {
  static constexpr const char* kFormat = "evbatch.collection";
  static constexpr int kVersion = 1;
  nlohmann::json options;  // the collection stage's options, as the config binding writes them
  std::vector<CollectionEntry> pairs;
  int pairs_changed = 0;  // pairs whose answer differs from electors voting's
};

// collection.json's bytes, written piece by piece so that a large collection is never held as
// one JSON tree: begin, then one entry_text per pair, then end. The result equals
// to_json(file).dump(1) + "\n".
class CollectionFileWriter {
 public:
  explicit CollectionFileWriter(const nlohmann::json& options);
  void add(const CollectionEntry& entry);
  // The whole text; the writer is spent.
  [[nodiscard]] std::string finish(int pairs_changed);

 private:
  std::string text_;
  bool first_ = true;
};

[[nodiscard]] nlohmann::json to_json(const CollectionFile& file);
[[nodiscard]] CollectionFile collection_file_from_json(const nlohmann::json& json,
                                                       const std::string& source);

// ---- summary.json -------------------------------------------------------------------------------

// Pooled counts over `pairs` model pairs.
struct PooledFigures {
  MatchCounts counts;
  long pairs = 0;
};

struct MethodSummary {
  PooledFigures pooled;
  long empty_pairs = 0;  // empty_pairs() of the method
  struct CurvePoint {
    double threshold = 0.0;
    long kept = 0;
    std::optional<double> precision, recall;
  };
  std::vector<CurvePoint> confidence_curve;  // empty: the method rates no pair
};

struct Summary {
  std::string name;    // the config's name
  Method method = Method::kElectorsVoting;  // the method behind the top-level figures
  MatchCounts counts;  // that method's counts pooled over the scored pairs
  long scored_pairs = 0;
  int pairs = 0;       // model pairs of the run
  int pairs_matched = 0;
  int pairs_resumed = 0;
  struct FailedPair {
    std::string a, b, reason;
  };
  std::vector<FailedPair> failed_pairs;
  int models = 0;
  struct FailedModel {
    std::string id, stage, reason;
  };
  std::vector<FailedModel> failed_models;
  std::map<std::string, MethodSummary> methods;  // by method name
  // By class pair (class_key), then method name.
  std::map<std::string, std::map<std::string, PooledFigures>> classes;
  std::vector<std::string> empty_pairs;  // "a__b" of the final method (empty_pairs())
  std::map<int, int> search_steps;       // pairs per answering search step
  PooledCoverage coverage;
  int extractions = 0;
  int cache_hits = 0;
  std::int64_t electors = 0;
  int truncated_pairs = 0;
  int threads = 0;
  // Wall and CPU figures (seconds, pairs per second): the one part that varies between runs.
  nlohmann::json timings_seconds = nlohmann::json::object();
  std::optional<int> collection_pairs_changed;  // when the collection stage ran
  nlohmann::json options = nlohmann::json::object();  // every stage's options, as the config binds them
};

[[nodiscard]] nlohmann::json to_json(const Summary& summary);
[[nodiscard]] Summary summary_from_json(const nlohmann::json& json, const std::string& source);
// to_json(summary).dump(2) and a newline.
[[nodiscard]] std::string summary_file_text(const Summary& summary);

}  // namespace evbatch::eval
