#include "evbatch/core/electors_search.h"

#include <bit>
#include <chrono>
#include <cmath>
#include <limits>

#include "internal/pair_order.h"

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

// Number of set bits of a AND b (AND c when given) at positions >= from.
inline std::int64_t count_from(const Word* a, const Word* b, const Word* c, int from, int words) {
  std::int64_t count = 0;
  int w = from / kWordBits;
  if (w >= words) return 0;
  Word first_mask = ~Word{0} << (from % kWordBits);
  for (; w < words; ++w) {
    Word x = a[w] & first_mask;
    if (b != nullptr) x &= b[w];
    if (c != nullptr) x &= c[w];
    count += std::popcount(x);
    first_mask = ~Word{0};
  }
  return count;
}

struct NearestJunction {
  double distance = std::numeric_limits<double>::infinity();
  int set_index = -1;  // position in the current path, -1 = none yet
};

class DepthFirstSearch {
 public:
  DepthFirstSearch(const FeatureGraph& P, const FeatureGraph& Q, const ElectorsSearchOptions& o,
                   const std::vector<std::uint8_t>* correct)
      : P_(P), Q_(Q), options_(o), correct_(correct),
        order_(internal::make_pair_order(P, Q, o.allow_mixed_pairs)) {
    const int ranks = order_.size();
    words_ = std::max(1, (ranks + kWordBits - 1) / kWordBits);
    max_depth_ = std::min(P.size(), Q.size());
    if (options_.max_level > 0) max_depth_ = std::min(max_depth_, options_.max_level);
    build_tables();
    available_.resize(max_depth_ + 1, words_);
    path_ok_.resize(max_depth_ + 1, words_);
    near_p_.assign(static_cast<std::size_t>(max_depth_ + 1) * P.size(), {});
    near_q_.assign(static_cast<std::size_t>(max_depth_ + 1) * Q.size(), {});
    path_.resize(max_depth_);
    prefix_moments_.resize(max_depth_ + 1);
    correct_along_.assign(max_depth_ + 1, 0);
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
        if (!options_.enable_t2 || passes_path_test(P_, Q_, b, a, options_.epsilon_c, options_.epsilon_path_radius)) {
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
    // Root state: every pair the kinds allow is available, no path constraint yet.
    Word* root_available = available_.row(0);
    std::fill(root_available, root_available + words_, 0);
    for (int r = 0; r < order_.size(); ++r) set_bit(root_available, r);
    std::fill(path_ok_.row(0), path_ok_.row(0) + words_, ~Word{0});
    int depth = 0;
    for (const FeaturePair& required : options_.required_pairs) {
      if (depth >= max_depth_) break;
      push(depth, required, order_.rank[required.p * order_.q_count + required.q]);
      ++depth;
      record_accepted(depth);
      if (stop_) return;
    }
    const int first_rank_end = depth == 0 ? order_.junction_pairs : order_.size();
    expand(depth, /*first_rank=*/0, first_rank_end);
  }

  // Places `pair` at path position `depth` and derives the child's state at depth + 1.
  void push(int depth, FeaturePair pair, int rank) {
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
        if (options_.enable_t2 && !passes_path_test(P_, Q_, b, pair, options_.epsilon_c, options_.epsilon_path_radius)) {
          child_ok[s / kWordBits] &= ~bit;
        }
      }
    }
    // Nearest junction of every node among the path's nodes (T3), updated incrementally.
    const NearestJunction* parent_p = &near_p_[static_cast<std::size_t>(depth) * P_.size()];
    NearestJunction* child_p = &near_p_[static_cast<std::size_t>(depth + 1) * P_.size()];
    const NearestJunction* parent_q = &near_q_[static_cast<std::size_t>(depth) * Q_.size()];
    NearestJunction* child_q = &near_q_[static_cast<std::size_t>(depth + 1) * Q_.size()];
    std::copy(parent_p, parent_p + P_.size(), child_p);
    std::copy(parent_q, parent_q + Q_.size(), child_q);
    if (P_.is_junction(pair.p)) {
      for (int v = 0; v < P_.size(); ++v) {
        const double d = P_.path_length(v, pair.p);
        if (d < child_p[v].distance) child_p[v] = {d, depth};
      }
    }
    if (Q_.is_junction(pair.q)) {
      for (int v = 0; v < Q_.size(); ++v) {
        const double d = Q_.path_length(v, pair.q);
        if (d < child_q[v].distance) child_q[v] = {d, depth};
      }
    }
    prefix_moments_[depth + 1] = prefix_moments_[depth];
    prefix_moments_[depth + 1].add(P_.embedded.col(pair.p), Q_.embedded.col(pair.q));
    const bool correct =
        correct_ != nullptr && (*correct_)[static_cast<std::size_t>(pair.p) * Q_.size() + pair.q];
    correct_along_[depth + 1] = correct_along_[depth] + (correct ? 1 : 0);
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
      ++result_.electors;
      if (mode_ == Mode::kVote) {
        const std::int64_t weight = vote_weight(level);
        for (int i = 0; i < level; ++i) {
          result_.votes[static_cast<std::size_t>(path_[i].p) * Q_.size() + path_[i].q] += weight;
        }
      } else {
        std::int64_t score = 0;
        for (int i = 0; i < level; ++i) {
          score += result_.votes[static_cast<std::size_t>(path_[i].p) * Q_.size() + path_[i].q];
        }
        if (score > result_.best_elector_score) {  // strict: the first such elector wins ties
          result_.best_elector_score = score;
          result_.best_elector.assign(path_.begin(), path_.begin() + level);
        }
      }
    }
    check_caps();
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
    if (depth >= max_depth_) return;
    const int level = depth + 1;  // the level the children are at
    const Word* available = available_.row(depth);
    const Word* t1 = t1_.row(0);
    const bool use_t2 = level >= options_.t2_from_level;
    const Word* path_ok = use_t2 ? path_ok_.row(depth) : nullptr;
    const bool use_t3 = options_.enable_t3;
    const bool use_t4 = options_.enable_t4 && level >= options_.t4_from_level;
    if (mode_ == Mode::kVote) {
      LevelStatistics& stats = result_.levels[level - 1];
      const std::int64_t all = count_from(available, nullptr, nullptr, first_rank, words_) -
                               count_from(available, nullptr, nullptr, rank_end, words_);
      const std::int64_t after_t1 = count_from(available, t1, nullptr, first_rank, words_) -
                                    count_from(available, t1, nullptr, rank_end, words_);
      const std::int64_t after_t2 =
          use_t2 ? count_from(available, t1, path_ok, first_rank, words_) -
                       count_from(available, t1, path_ok, rank_end, words_)
                 : after_t1;
      stats.candidates += all;
      stats.rejected_t1 += all - after_t1;
      stats.rejected_t2 += after_t1 - after_t2;
    }
    const NearestJunction* near_p = &near_p_[static_cast<std::size_t>(depth) * P_.size()];
    const NearestJunction* near_q = &near_q_[static_cast<std::size_t>(depth) * Q_.size()];
    // T4's moments depend on the path only: all its pairs (kept as prefix sums, added in path
    // order like the reference), or the last d, summed here.
    RotationMoments last_pairs;
    if (use_t4 && !options_.t4_all_pairs) {
      for (int i = depth - options_.t4_pair_count; i < depth; ++i) {
        last_pairs.add(P_.embedded.col(path_[i].p), Q_.embedded.col(path_[i].q));
      }
    }
    const RotationMoments& moments = options_.t4_all_pairs ? prefix_moments_[depth] : last_pairs;
    const int end_word = (rank_end + kWordBits - 1) / kWordBits;
    for (int w = first_rank / kWordBits; w < end_word; ++w) {
      Word bits = available[w] & t1[w];
      if (path_ok != nullptr) bits &= path_ok[w];
      if (w == first_rank / kWordBits) bits &= ~Word{0} << (first_rank % kWordBits);
      while (bits != 0) {
        const int rank = w * kWordBits + std::countr_zero(bits);
        bits &= bits - 1;
        if (rank >= rank_end) return;
        const FeaturePair candidate = order_.pair[rank];
        if (use_t3) {
          const int i = near_p[candidate.p].set_index;
          const int j = near_q[candidate.q].set_index;
          if (i >= 0 && j >= 0 && i != j) {
            if (mode_ == Mode::kVote) ++result_.levels[level - 1].rejected_t3;
            continue;
          }
        }
        if (use_t4) {
          const RotationTest t4 = test_rotation_distortion(
              moments, P_.embedded.col(candidate.p), Q_.embedded.col(candidate.q),
              options_.epsilon_rd, options_.t4_degenerate_tolerance);
          if (t4.verdict != RotationVerdict::kPass) {
            if (mode_ == Mode::kVote) {
              ++result_.levels[level - 1].rejected_t4;
              if (t4.verdict == RotationVerdict::kDegenerate) ++result_.levels[level - 1].t4_degenerate;
            }
            continue;
          }
        }
        push(depth, candidate, rank);
        record_accepted(level);
        if (stop_) return;
        expand(depth + 1, rank + 1, order_.size());
        if (stop_) return;
      }
    }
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
  std::vector<NearestJunction> near_p_, near_q_;
  std::vector<FeaturePair> path_;
  std::vector<RotationMoments> prefix_moments_;  // [k]: moments of path_[0, k)
  std::vector<int> correct_along_;
  ElectorsSearchResult result_;
  std::vector<FeaturePair> best_;
  Mode mode_ = Mode::kVote;
  bool stop_ = false;
  std::int64_t first_pass_tree_nodes_ = 0;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace

ElectorsSearchResult search_electors(const FeatureGraph& P, const FeatureGraph& Q,
                                     const ElectorsSearchOptions& options,
                                     const std::vector<std::uint8_t>* correct_pairs) {
  internal::validate_search_inputs(P, Q, options, correct_pairs);
  DepthFirstSearch search(P, Q, options, correct_pairs);
  return search.run();
}

}  // namespace evbatch
