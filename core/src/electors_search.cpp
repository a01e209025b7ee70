#include "evbatch/core/electors_search.h"

#include <bit>
#include <chrono>
#include <cmath>
#include <limits>

#include "internal/pair_order.h"
#include "internal/rotation_kernel.h"

namespace evbatch {
namespace {

using Word = std::uint64_t;
constexpr int kWordBits = 64;

// Bit sets over pair ranks, stored as rows of `words` 64-bit words.
struct BitRows {
  int words = 0;
  std::vector<Word> bits;
  void resize(int rows, int words_per_row) {
    words = words_per_row;
    bits.assign(static_cast<std::size_t>(rows) * words, 0);
  }
  Word* row(int r) { return bits.data() + static_cast<std::size_t>(r) * words; }
  const Word* row(int r) const { return bits.data() + static_cast<std::size_t>(r) * words; }
};

inline void set_bit(Word* row, int i) { row[i / kWordBits] |= Word{1} << (i % kWordBits); }

struct NearestJunction {
  double distance = std::numeric_limits<double>::infinity();
  int set_index = -1;  // position in the current path, -1 = none yet
};

// Per-node state lives in arrays indexed by depth (the node with path_[0, depth)), so the
// whole search uses O(max_depth * (|P||Q| / 64 + |P| + |Q|)) memory however many electors it
// finds. T3's state (nearest path junctions and the bit set of pairs they allow) changes only
// when a pair with a junction is pushed, and the fixed order puts junction pairs first, so
// deep nodes share their ancestor's rows instead of copying them.
class DepthFirstSearch {
 public:
  DepthFirstSearch(const FeatureGraph& P, const FeatureGraph& Q, const ElectorsSearchOptions& o,
                   const std::vector<std::uint8_t>* correct)
      : P_(P),
        Q_(Q),
        options_(o),
        correct_(correct),
        order_(internal::make_pair_order(P, Q, o.allow_mixed_pairs)),
        t4_batch_(internal::rotation_batch_function(o.t4_lanes, o.epsilon_rd)) {
    const int ranks = order_.size();
    words_ = std::max(1, (ranks + kWordBits - 1) / kWordBits);
    max_depth_ = std::min(P.size(), Q.size());
    if (options_.max_level > 0) max_depth_ = std::min(max_depth_, options_.max_level);
    build_tables();
    requests_.resize(order_.size());
    verdicts_.resize(order_.size());
    available_.resize(max_depth_ + 1, words_);
    path_ok_.resize(max_depth_ + 1, words_);
    topology_ok_.resize(max_depth_ + 1, words_);
    node_bits_.resize(max_depth_ + 1, words_);
    topology_row_.assign(max_depth_ + 1, 0);
    near_p_.assign(static_cast<std::size_t>(max_depth_ + 1) * P.size(), {});
    near_q_.assign(static_cast<std::size_t>(max_depth_ + 1) * Q.size(), {});
    path_.resize(max_depth_);
    prefix_moments_.resize(max_depth_ + 1);
    window_head_.resize(max_depth_ + 1);
    window_head_valid_.assign(max_depth_ + 1, 0);
    correct_along_.assign(max_depth_ + 1, 0);
    chirality_along_.assign(max_depth_ + 1, 0.0);
    veto_ = options_.mirror_veto >= 0.0 && !P.chirality.empty() && !Q.chirality.empty();
    subtree_weight_.assign(max_depth_ + 1, 0);
    score_along_.assign(max_depth_ + 1, 0);
    result_.p_count = P.size();
    result_.q_count = Q.size();
    result_.votes.assign(static_cast<std::size_t>(P.size()) * Q.size(), 0);
    result_.levels.resize(max_depth_);
    for (int k = 0; k < max_depth_; ++k) result_.levels[k].level = k + 1;
  }

  // mode kVote: count votes. mode kBestElector: score electors against `votes` (a finished
  // first pass), stopping after the same number of tree nodes so both passes see one tree.
  enum class Mode { kVote, kBestElector };

  ElectorsSearchResult run() {
    const auto start = std::chrono::steady_clock::now();
    start_ = start;
    traverse(Mode::kVote);
    if (options_.find_best_elector) {
      first_pass_tree_nodes_ = result_.tree_nodes;
      const ElectorsSearchResult first = result_;
      traverse(Mode::kBestElector);
      best_ = result_.best_elector;
      const std::int64_t best_score = result_.best_elector_score;
      result_ = first;
      result_.best_elector = best_;
      result_.best_elector_score = best_score;
    }
    result_.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return result_;
  }

 private:
  void build_tables() {
    const int ranks = order_.size();
    t1_.resize(1, words_);
    shares_no_node_.resize(ranks, words_);
    t2_.resize(ranks, words_);
    for (int r = 0; r < ranks; ++r) {
      const FeaturePair a = order_.pair[r];
      if (!options_.enable_t1 || passes_centricity_test(P_, Q_, a, options_.epsilon_c)) {
        set_bit(t1_.row(0), r);
      }
      Word* free_row = shares_no_node_.row(r);
      Word* t2_row = t2_.row(r);
      for (int s = 0; s < ranks; ++s) {
        const FeaturePair b = order_.pair[s];
        if (a.p == b.p || a.q == b.q) continue;
        set_bit(free_row, s);
        if (!options_.enable_t2 ||
            passes_path_test(P_, Q_, b, a, options_.epsilon_c, options_.epsilon_path_radius)) {
          set_bit(t2_row, s);
        }
      }
    }
  }

  void traverse(Mode mode) {
    mode_ = mode;
    stop_ = false;
    result_.electors = 0;
    result_.tree_nodes = 0;
    result_.truncated = false;
    result_.truncation_reason.clear();
    result_.best_elector.clear();
    result_.best_elector_score = -1;
    if (mode == Mode::kVote) {
      std::fill(result_.votes.begin(), result_.votes.end(), 0);
      for (auto& level : result_.levels) level = LevelStatistics{level.level};
    }
    std::fill(subtree_weight_.begin(), subtree_weight_.end(), 0);
    moments_valid_ = 0;
    std::fill(window_head_valid_.begin(), window_head_valid_.end(), 0);
    // Root state: every pair the kinds allow is available, no path constraint yet.
    Word* root_available = available_.row(0);
    std::fill(root_available, root_available + words_, 0);
    for (int r = 0; r < order_.size(); ++r) set_bit(root_available, r);
    std::fill(path_ok_.row(0), path_ok_.row(0) + words_, ~Word{0});
    std::fill(topology_ok_.row(0), topology_ok_.row(0) + words_, ~Word{0});
    topology_row_[0] = 0;
    std::fill(near_p_.begin(), near_p_.begin() + P_.size(), NearestJunction{});
    std::fill(near_q_.begin(), near_q_.begin() + Q_.size(), NearestJunction{});
    int depth = 0;
    for (const FeaturePair& required : options_.required_pairs) {
      if (depth >= max_depth_) break;
      push(depth, required, order_.rank[required.p * order_.q_count + required.q],
           /*restart_ranks=*/true);
      ++depth;
      record_accepted(depth);
      if (stop_) break;
    }
    if (!stop_) {
      const int first_rank_end = depth == 0 ? order_.junction_pairs : order_.size();
      expand(depth, /*first_rank=*/0, first_rank_end);
    }
    for (int level = depth; level >= 1; --level) flush_votes(level);
  }

  // Places `pair` at path position `depth` and derives the child's state at depth + 1.
  // restart_ranks: a required pair, after which the search starts again at rank 0, so its T3
  // row must cover every rank, not only those after its own.
  void push(int depth, FeaturePair pair, int rank, bool restart_ranks = false) {
    path_[depth] = pair;
    const Word* parent_available = available_.row(depth);
    const Word* parent_ok = path_ok_.row(depth);
    Word* child_available = available_.row(depth + 1);
    Word* child_ok = path_ok_.row(depth + 1);
    if (rank >= 0) {
      const Word* free_row = shares_no_node_.row(rank);
      const Word* t2_row = t2_.row(rank);
      for (int w = 0; w < words_; ++w) {
        child_available[w] = parent_available[w] & free_row[w];
        child_ok[w] = parent_ok[w] & t2_row[w];
      }
    } else {  // a required pair of kinds the order excludes: filter by hand
      for (int w = 0; w < words_; ++w) {
        child_available[w] = parent_available[w];
        child_ok[w] = parent_ok[w];
      }
      for (int s = 0; s < order_.size(); ++s) {
        const FeaturePair b = order_.pair[s];
        const Word bit = Word{1} << (s % kWordBits);
        if (b.p == pair.p || b.q == pair.q) child_available[s / kWordBits] &= ~bit;
        if (options_.enable_t2 &&
            !passes_path_test(P_, Q_, b, pair, options_.epsilon_c, options_.epsilon_path_radius)) {
          child_ok[s / kWordBits] &= ~bit;
        }
      }
    }
    update_topology(depth, pair, restart_ranks ? -1 : rank);
    moments_valid_ = std::min(moments_valid_, depth);  // path_[depth] changed
    // The T4 windows whose first d - 1 pairs include path_[depth]: those of depths depth + 2 ..
    // depth + d.
    const int last_stale = std::min(max_depth_, depth + options_.t4_pair_count);
    for (int k = depth + 2; k <= last_stale; ++k) window_head_valid_[k] = 0;
    const bool correct =
        correct_ != nullptr && (*correct_)[static_cast<std::size_t>(pair.p) * Q_.size() + pair.q];
    correct_along_[depth + 1] = correct_along_[depth] + (correct ? 1 : 0);
    if (veto_) chirality_along_[depth + 1] = chirality_along_[depth] + chirality_product(P_, Q_, pair);
    if (mode_ == Mode::kBestElector) {
      score_along_[depth + 1] =
          score_along_[depth] +
          result_.votes[static_cast<std::size_t>(pair.p) * Q_.size() + pair.q];
    }
  }

  // T3 state of the child at depth + 1: nearest path junction of every node (by skeletal
  // geodesic, ties to the earlier pair) and the bit set of pairs whose nearest junctions, where
  // both exist, form one path pair. A pair without junctions leaves both unchanged.
  void update_topology(int depth, FeaturePair pair, int rank) {
    const bool p_junction = P_.is_junction(pair.p);
    const bool q_junction = Q_.is_junction(pair.q);
    if (!p_junction && !q_junction) {
      topology_row_[depth + 1] = topology_row_[depth];
      return;
    }
    const int parent_row = topology_row_[depth];
    const int child_row = depth + 1;
    topology_row_[depth + 1] = child_row;
    const NearestJunction* parent_p = &near_p_[static_cast<std::size_t>(parent_row) * P_.size()];
    NearestJunction* child_p = &near_p_[static_cast<std::size_t>(child_row) * P_.size()];
    const NearestJunction* parent_q = &near_q_[static_cast<std::size_t>(parent_row) * Q_.size()];
    NearestJunction* child_q = &near_q_[static_cast<std::size_t>(child_row) * Q_.size()];
    std::copy(parent_p, parent_p + P_.size(), child_p);
    std::copy(parent_q, parent_q + Q_.size(), child_q);
    if (p_junction) {
      for (int v = 0; v < P_.size(); ++v) {
        const double d = P_.path_length(v, pair.p);
        if (d < child_p[v].distance) child_p[v] = {d, depth};
      }
    }
    if (q_junction) {
      for (int v = 0; v < Q_.size(); ++v) {
        const double d = Q_.path_length(v, pair.q);
        if (d < child_q[v].distance) child_q[v] = {d, depth};
      }
    }
    Word* ok = topology_ok_.row(child_row);
    std::fill(ok, ok + words_, ~Word{0});
    if (!options_.enable_t3) return;
    // Only ranks after `rank` can still be added below this node (rank -1: all of them).
    for (int s = std::max(0, rank + 1); s < order_.size(); ++s) {
      const FeaturePair b = order_.pair[s];
      const int i = child_p[b.p].set_index;
      const int j = child_q[b.q].set_index;
      if (i >= 0 && j >= 0 && i != j) ok[s / kWordBits] &= ~(Word{1} << (s % kWordBits));
    }
  }

  // Bookkeeping for an accepted set of `level` pairs (path_[0, level)).
  void record_accepted(int level) {
    ++result_.tree_nodes;
    if (mode_ == Mode::kVote) {
      LevelStatistics& stats = result_.levels[level - 1];
      ++stats.tree_nodes;
      if (correct_ != nullptr) {
        stats.pairs_in_sets += level;
        stats.correct_pairs += correct_along_[level];
      }
    }
    if (level >= options_.elector_min_level) {
      if (veto_ && chirality_along_[level] < -options_.mirror_veto) {
        ++result_.mirror_electors;
        check_caps();
        return;
      }
      ++result_.electors;
      if (mode_ == Mode::kVote) {
        // Each pair on the path gets this vote; flush_votes hands subtree sums up the path,
        // O(1) per tree node instead of O(level) per elector.
        subtree_weight_[level] += vote_weight(level);
      } else if (score_along_[level] > result_.best_elector_score) {  // first wins ties
        result_.best_elector_score = score_along_[level];
        result_.best_elector.assign(path_.begin(), path_.begin() + level);
      }
    }
    check_caps();
  }

  // The node at `level` is finished: every elector in its subtree contains path_[level - 1].
  void flush_votes(int level) {
    if (mode_ != Mode::kVote) return;
    const std::int64_t weight = subtree_weight_[level];
    if (weight == 0) return;
    const FeaturePair pair = path_[level - 1];
    result_.votes[static_cast<std::size_t>(pair.p) * Q_.size() + pair.q] += weight;
    subtree_weight_[level - 1] += weight;
    subtree_weight_[level] = 0;
  }

  void check_caps() {
    if (mode_ == Mode::kBestElector) {
      if (result_.tree_nodes >= first_pass_tree_nodes_) stop_ = true;
      return;
    }
    if (options_.max_electors > 0 && result_.electors >= options_.max_electors) {
      truncate("max_electors (" + std::to_string(options_.max_electors) + ")");
    } else if (options_.max_tree_nodes > 0 && result_.tree_nodes >= options_.max_tree_nodes) {
      truncate("max_tree_nodes (" + std::to_string(options_.max_tree_nodes) + ")");
    } else if (options_.time_limit_seconds > 0.0 && (result_.tree_nodes & 1023) == 0 &&
               std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count() >
                   options_.time_limit_seconds) {
      truncate("time_limit_seconds (" + std::to_string(options_.time_limit_seconds) + ")");
    }
  }

  void truncate(std::string reason) {
    stop_ = true;
    result_.truncated = true;
    result_.truncation_reason = std::move(reason);
  }

  // Expands the node whose path is path_[0, depth): tries every candidate rank in
  // [first_rank, rank_end) that the state allows, in rank order.
  void expand(int depth, int first_rank, int rank_end) {
    if (depth >= max_depth_ || first_rank >= rank_end) return;
    const int level = depth + 1;  // the level the children are at
    const Word* available = available_.row(depth);
    const Word* t1 = t1_.row(0);
    const bool use_t2 = level >= options_.t2_from_level;
    const Word* path_ok = path_ok_.row(depth);
    const Word* topology_ok = topology_ok_.row(topology_row_[depth]);
    const bool use_t4 = options_.enable_t4 && level >= options_.t4_from_level;
    const bool vote_mode = mode_ == Mode::kVote;
    LevelStatistics& stats = result_.levels[level - 1];
    const int first_word = first_rank / kWordBits;
    const int end_word = (rank_end + kWordBits - 1) / kWordBits;
    // 1. The candidates that pass T1-T3 (bit-set ANDs), with Table 1's counts.
    Word* candidates = node_bits_.row(depth);
    bool any = false;
    for (int w = first_word; w < end_word; ++w) {
      Word bits = available[w] & range_mask(w, first_rank, rank_end);
      if (vote_mode) {
        const std::int64_t all = std::popcount(bits);
        bits &= t1[w];
        const std::int64_t after_t1 = std::popcount(bits);
        if (use_t2) bits &= path_ok[w];
        const std::int64_t after_t2 = std::popcount(bits);
        bits &= topology_ok[w];
        const std::int64_t after_t3 = std::popcount(bits);
        stats.candidates += all;
        stats.rejected_by(PruningTest::kT1) += all - after_t1;
        stats.rejected_by(PruningTest::kT2) += after_t1 - after_t2;
        stats.rejected_by(PruningTest::kT3) += after_t2 - after_t3;
      } else {
        bits &= t1[w] & topology_ok[w];
        if (use_t2) bits &= path_ok[w];
      }
      candidates[w] = bits;
      any = any || bits != 0;
    }
    if (!any) return;
    // 2. T4 on all of them in one batch (the moments depend on the path only).
    if (use_t4) {
      keep_t4_passes(t4_moments(depth), candidates, first_word, end_word,
                     vote_mode ? &stats : nullptr);
    }
    // 3. The children, in rank order.
    for (int w = first_word; w < end_word; ++w) {
      Word bits = candidates[w];
      while (bits != 0) {
        const int rank = w * kWordBits + std::countr_zero(bits);
        bits &= bits - 1;
        const FeaturePair candidate = order_.pair[rank];
        push(depth, candidate, rank);
        record_accepted(level);
        if (!stop_) expand(depth + 1, rank + 1, order_.size());
        flush_votes(level);
        if (stop_) return;
      }
    }
  }

  // T4's moments for the node at `depth`: all its pairs, or the last d (path_[depth - d, depth)).
  // Siblings share the window's first d - 1 pairs, so their moments are kept per depth and only
  // the last pair is added per node (same additions in the same order: identical moments).
  const RotationMoments& t4_moments(int depth) {
    if (options_.t4_all_pairs) return prefix_moments(depth);
    if (!window_head_valid_[depth]) {
      RotationMoments& head = window_head_[depth];
      head = RotationMoments{};
      for (int i = depth - options_.t4_pair_count; i < depth - 1; ++i) {
        head.add(P_.embedded.col(path_[i].p), Q_.embedded.col(path_[i].q));
      }
      window_head_valid_[depth] = 1;
    }
    last_pairs_ = window_head_[depth];
    last_pairs_.add(P_.embedded.col(path_[depth - 1].p), Q_.embedded.col(path_[depth - 1].q));
    return last_pairs_;
  }

  // Clears the bits of `candidates` (words [first_word, end_word)) that fail T4, tested in one
  // batch (several per vector, bit-identical to one at a time); counts rejections in `stats`.
  void keep_t4_passes(const RotationMoments& moments, Word* candidates, int first_word,
                      int end_word, LevelStatistics* stats) {
    RotationRequest* request = requests_.data();  // |P||Q| slots, allocated once
    int count = 0;
    for (int w = first_word; w < end_word; ++w) {
      for (Word b = candidates[w]; b != 0; b &= b - 1) {
        const FeaturePair a = order_.pair[w * kWordBits + std::countr_zero(b)];
        request[count++] = {&moments, P_.embedded.col(a.p).data(), Q_.embedded.col(a.q).data()};
      }
    }
    RotationVerdict* verdict = verdicts_.data();
    t4_batch_(request, count, options_.epsilon_rd, options_.t4_degenerate_tolerance, verdict);
    // The verdicts come in the order the bits were read.
    for (int w = first_word; w < end_word; ++w) {
      Word kept = candidates[w];
      for (Word b = candidates[w]; b != 0; b &= b - 1, ++verdict) {
        if (*verdict == RotationVerdict::kPass) continue;
        kept &= ~(b & -b);
        if (stats != nullptr) {
          ++stats->rejected_by(PruningTest::kT4);
          if (*verdict == RotationVerdict::kDegenerate) ++stats->t4_degenerate;
        }
      }
      candidates[w] = kept;
    }
  }

  // Moments of path_[0, depth), extended from the deepest valid prefix: only nodes with a
  // candidate at T4 pay for them (half the nodes of a large search are leaves).
  const RotationMoments& prefix_moments(int depth) {
    for (; moments_valid_ < depth; ++moments_valid_) {
      const FeaturePair pair = path_[moments_valid_];
      prefix_moments_[moments_valid_ + 1] = prefix_moments_[moments_valid_];
      prefix_moments_[moments_valid_ + 1].add(P_.embedded.col(pair.p), Q_.embedded.col(pair.q));
    }
    return prefix_moments_[depth];
  }

  // Bits of word w at ranks in [first, end).
  static Word range_mask(int w, int first, int end) {
    const int lo = w * kWordBits;
    Word mask = ~Word{0};
    if (first > lo) mask &= ~Word{0} << (first - lo);
    if (end < lo + kWordBits) mask &= (Word{1} << (end - lo)) - 1;
    return mask;
  }

  std::int64_t vote_weight(int level) const {
    std::int64_t weight = 1;
    for (int i = 0; i < options_.vote_level_power; ++i) weight *= level;
    return weight;
  }

  const FeatureGraph& P_;
  const FeatureGraph& Q_;
  const ElectorsSearchOptions& options_;
  const std::vector<std::uint8_t>* correct_;
  internal::PairOrder order_;
  int words_ = 1;
  int max_depth_ = 0;
  BitRows t1_, shares_no_node_, t2_;
  BitRows available_, path_ok_;
  BitRows topology_ok_;            // T3 rows, written only by junction pushes
  BitRows node_bits_;              // [depth]: the node's candidates, then those passing T4
  std::vector<int> topology_row_;  // [depth]: the row of topology_ok_/near_* in force
  std::vector<NearestJunction> near_p_, near_q_;
  std::vector<FeaturePair> path_;
  std::vector<RotationMoments> prefix_moments_;  // [k]: moments of path_[0, k), k <= moments_valid_
  int moments_valid_ = 0;
  RotationMoments
      last_pairs_;  // T4's last d pairs of the node being expanded (used before recursing)
  std::vector<RotationMoments> window_head_;  // [depth]: moments of path_[depth - d, depth - 1)
  std::vector<char> window_head_valid_;       // [depth]: window_head_[depth] is up to date
  std::vector<int> correct_along_;
  std::vector<double> chirality_along_;  // [depth]: sum chi_p chi_q over path_[0, depth)
  bool veto_ = false;
  std::vector<std::int64_t> subtree_weight_;  // [level]: votes of electors below, not yet flushed
  std::vector<std::int64_t> score_along_;     // [level]: best-elector pass, summed votes on path
  ElectorsSearchResult result_;
  std::vector<FeaturePair> best_;
  Mode mode_ = Mode::kVote;
  bool stop_ = false;
  std::int64_t first_pass_tree_nodes_ = 0;
  std::chrono::steady_clock::time_point start_;
  internal::RotationBatchFunction t4_batch_;  // T4 at the width options_.t4_lanes asks for
  std::vector<RotationRequest> requests_;     // T4 batch being assembled: one slot per rank
  std::vector<RotationVerdict> verdicts_;
};

}  // namespace

void ElectorsSearchOptions::validate() const {
  const ElectorsSearchOptions& options = *this;
  if (options.t4_pair_count < 3) throw std::invalid_argument("t4_pair_count (d) must be >= 3");
  if (options.t4_from_level < options.t4_pair_count + 1) {
    throw std::invalid_argument("t4_from_level must be >= t4_pair_count + 1");
  }
  if (options.t2_from_level < 2) throw std::invalid_argument("t2_from_level must be >= 2");
  if (!internal::is_rotation_lane_count(options.t4_lanes)) {
    throw std::invalid_argument("t4_lanes must be 0, 1, 2, 4 or 8");
  }
  if (options.vote_level_power < 0 || options.vote_level_power > 4) {
    throw std::invalid_argument("vote_level_power must be in [0, 4]");
  }
  if (options.elector_min_level < 1) throw std::invalid_argument("elector_min_level must be >= 1");
  if (!(options.epsilon_c >= 0.0) || !(options.epsilon_rd >= 0.0)) {
    throw std::invalid_argument("epsilon_c and epsilon_rd must be non-negative");
  }
  if (!std::isfinite(options.mirror_veto)) throw std::invalid_argument("mirror_veto must be finite");
}

LevelStatistics& LevelStatistics::operator+=(const LevelStatistics& other) {
  candidates += other.candidates;
  for (int t = 0; t < kPruningTestCount; ++t) rejected[t] += other.rejected[t];
  t4_degenerate += other.t4_degenerate;
  tree_nodes += other.tree_nodes;
  pairs_in_sets += other.pairs_in_sets;
  correct_pairs += other.correct_pairs;
  return *this;
}

ElectorsSearchResult search_electors(const FeatureGraph& P, const FeatureGraph& Q,
                                     const ElectorsSearchOptions& options,
                                     const std::vector<std::uint8_t>* correct_pairs) {
  internal::validate_search_inputs(P, Q, options, correct_pairs);
  DepthFirstSearch search(P, Q, options, correct_pairs);
  return search.run();
}

}  // namespace evbatch
