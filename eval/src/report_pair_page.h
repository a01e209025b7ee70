#pragma once
// One pair page of the report: the 3D view of the final answer, the 2D views with a tab per
// method, the collection stage's changes, the vote matrix and the electors per level. Internal to
// eval.

#include <string>

#include "report_common.h"

namespace evbatch::eval::report_detail {

struct PairNav {
  std::string previous, next;  // href or empty
};

// The page of `pair` between models `a` and `b`, with `collection` (the collection stage's answer
// for the pair, or null) as one more method; `final_method` opens the page.
[[nodiscard]] std::string pair_page(const PairFile& pair, const CollectionEntry* collection,
                                    const Model& a, const Model& b, const PairNav& nav,
                                    int elector_min_level, const std::string& final_method,
                                    const ReportOptions& options);

// assets/models/<id>.js for a model: its display proxy, skeleton and landmarks, shared by the 3D
// views of all its pair pages.
[[nodiscard]] std::string display_asset(const Model& m, const ReportMesh& mesh);

}  // namespace evbatch::eval::report_detail
