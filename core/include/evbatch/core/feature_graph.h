#pragma once
// The per-model input of the matcher: feature nodes with their descriptors (§4.2) and their
// pose-normalised positions. Built once per model; the search reads nothing else.

#include <Eigen/Core>
#include <vector>

#include "evbatch/core/mds_embedding.h"
#include "evbatch/core/skeleton_descriptors.h"
#include "evbatch/core/skeleton_graph.h"
#include "evbatch/core/terminal_chirality.h"

namespace evbatch {

// A candidate correspondence between a feature of one model and a feature of the other.
struct FeaturePair {
  int p = -1;  // feature index in the first model (P-hat)
  int q = -1;  // feature index in the second model (Q-hat)
  friend bool operator==(const FeaturePair& a, const FeaturePair& b) {
    return a.p == b.p && a.q == b.q;
  }
};

struct FeatureGraph {
  std::vector<FeatureKind> kind;     // feature index -> kind; junctions first
  int junction_count = 0;
  std::vector<int> skeletal_index;   // feature index -> skeletal node
  std::vector<double> centricity;    // normalised to [0, 1] (T1)
  Eigen::MatrixXd path_length;       // normalised skeletal geodesic between features (T2, T3)
  Eigen::MatrixXd path_radius;       // normalised average path radius (T2)
  std::vector<double> radius;        // local radius of each feature node, model units
  Eigen::Matrix3Xd position;         // original model coordinates
  Eigen::Matrix3Xd embedded;         // MDS pose-normalised coordinates (T4), size-normalised
  // terminal_chirality per feature, in [-1, 1] (0 for junctions); empty: not known, and
  // resolve_mirror_flips leaves the pair alone.
  std::vector<double> chirality;
  // Per feature: the unit direction in which a terminal's branch leaves its junction
  // (terminal_chirality's b, model coordinates); zero for junctions and where there is none.
  // Empty: not known (refine_siblings then has no leaving term).
  Eigen::Matrix3Xd leaving;

  [[nodiscard]] int size() const { return static_cast<int>(kind.size()); }
  [[nodiscard]] bool is_junction(int f) const { return f < junction_count; }
  // The feature nodes this graph was built from (for exports that take FeatureNodes).
  [[nodiscard]] FeatureNodes feature_nodes() const {
    return FeatureNodes{skeletal_index, kind, junction_count};
  }
  // Throws std::invalid_argument when sizes disagree or values are non-finite.
  void validate() const;
};

struct FeatureGraphOptions {
  SkeletonDescriptorOptions descriptors;
  MdsOptions mds;
  // Embed every skeletal node (the paper embeds the skeleton) rather than only the feature
  // nodes. Feature-only is ~20x faster and, with geodesic_weight 0.5, matched better on SMAL_r
  // (README ablation); true is the paper's choice.
  bool embed_all_skeletal_nodes = false;
  // false: skip MDS and use the original positions (centred, size-normalised) for T4 — an
  // ablation of the paper's pose normalisation.
  bool pose_normalise = true;
  // MDS target distance = w x skeletal geodesic + (1 - w) x Euclidean distance in the original
  // pose. 1 is the paper's embedding. Pure geodesics make the branches of a junction a
  // rotationally symmetric star (a tail and two hind legs end up at 120 degrees in a plane),
  // so T4 cannot tell a branch rotation; some Euclidean share keeps their 3D directions.
  // 0.5 measured best on both halves of SMAL_r and on the zoo (README ablation).
  double geodesic_weight = 0.5;
  TerminalChiralityOptions chirality;  // the terminals' handedness (resolve_mirror_flips)

  // Throws std::invalid_argument ("features: <field> ..." or the sub-struct's message) for
  // geodesic_weight outside [0, 1] or a bad mds / chirality option.
  void validate() const;
};

struct FeatureGraphResult {
  FeatureGraph graph;
  MdsResult mds;  // iterations, stress; positions cleared to save memory
  double descriptor_seconds = 0.0;
  double mds_seconds = 0.0;
};

[[nodiscard]] FeatureGraphResult build_feature_graph(const SkeletonGraph& skeleton,
                                                     const FeatureGraphOptions& options = {});

}  // namespace evbatch
