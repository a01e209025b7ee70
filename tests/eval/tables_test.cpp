#include "evbatch/eval/tables.h"

#include <gtest/gtest.h>

#include <clocale>
#include <limits>
#include <stdexcept>

#include "evbatch/eval/text_format.h"

namespace evbatch::eval {
namespace {

const std::vector<std::string> kMethods = {"electors_voting", "best_elector"};
const std::vector<std::string> kModels = {"horse-1", "cow3", "cat_2"};  // unsorted on purpose

// Hand-made scores: (horse-1, cat_2) with two methods, (cat_2, cow3) with one; (cow3, horse-1)
// was not scored.
std::vector<ScoredPair> make_pairs() {
  ScoredPair horse_cat;
  horse_cat.a = "horse-1";
  horse_cat.b = "cat_2";
  horse_cat.class_a = "horse";
  horse_cat.class_b = "feline";
  horse_cat.by_method["electors_voting"] = MatchCounts{2, 5, 6, 2};
  horse_cat.by_method["best_elector"] = MatchCounts{1, 2, 2, 4};
  ScoredPair cat_cow;
  cat_cow.a = "cat_2";
  cat_cow.b = "cow3";
  cat_cow.class_a = "feline";
  cat_cow.class_b = "cow";
  cat_cow.by_method["electors_voting"] = MatchCounts{0, 0, 1, 3};
  return {horse_cat, cat_cow};
}

TEST(TextFormatTest, FixedThreeDecimals) {
  EXPECT_EQ(format_fixed(1.0), "1.000");
  EXPECT_EQ(format_fixed(2.0 / 3.0), "0.667");
  EXPECT_EQ(format_fixed(2.0 / 7.0), "0.286");
  EXPECT_EQ(format_fixed(0.0), "0.000");
  EXPECT_EQ(format_fixed(-0.0001), "0.000");
  EXPECT_EQ(format_fixed(12.5, 1), "12.5");
  EXPECT_EQ(format_ratio(std::nullopt), "-");
  EXPECT_EQ(format_ratio(std::nullopt, ""), "");
  EXPECT_EQ(format_ratio(0.25), "0.250");
}

TEST(TextFormatTest, IgnoresProcessLocale) {
  const char* previous = std::setlocale(LC_NUMERIC, nullptr);
  const std::string saved = previous ? previous : "C";
  if (std::setlocale(LC_NUMERIC, "de_DE.UTF-8") == nullptr &&
      std::setlocale(LC_NUMERIC, "fr_FR.UTF-8") == nullptr) {
    GTEST_SKIP() << "no locale with a decimal comma installed";
  }
  const std::string text = format_fixed(0.5);
  std::setlocale(LC_NUMERIC, saved.c_str());
  EXPECT_EQ(text, "0.500");
}

TEST(TextFormatTest, CsvAndMarkdownEscaping) {
  EXPECT_EQ(csv_field("horse-1_b"), "horse-1_b");
  EXPECT_EQ(csv_field("a,b"), "\"a,b\"");
  EXPECT_EQ(csv_field("say \"hi\""), "\"say \"\"hi\"\"\"");
  EXPECT_EQ(csv_field("two\nlines"), "\"two\nlines\"");
  EXPECT_EQ(markdown_cell("cow|horse"), "cow\\|horse");
}

// Text a spreadsheet would evaluate as a formula (OWASP CSV injection: a leading = + - @ tab or
// CR) is quoted with a leading ', so it shows as text.
TEST(TextFormatTest, CsvNeutralisesFormulaText) {
  EXPECT_EQ(csv_field("=HYPERLINK(\"http://x.test/?\"&A1,\"click\")"),
            "\"'=HYPERLINK(\"\"http://x.test/?\"\"&A1,\"\"click\"\")\"");
  EXPECT_EQ(csv_field("+1"), "\"'+1\"");
  EXPECT_EQ(csv_field("@SUM(A1)"), "\"'@SUM(A1)\"");
  EXPECT_EQ(csv_field("-cmd"), "\"'-cmd\"");
  EXPECT_EQ(csv_field("-2+3+cmd|' /C calc'!A0"), "\"'-2+3+cmd|' /C calc'!A0\"");
  EXPECT_EQ(csv_field("\tx"), "\"'\tx\"");
  EXPECT_EQ(csv_field("\rx"), "\"'\rx\"");
  EXPECT_EQ(csv_field("-"), "\"'-\"");
  EXPECT_EQ(csv_field("-1e3"), "\"'-1e3\"");  // the tables never write an exponent
  EXPECT_EQ(csv_field("-1."), "\"'-1.\"");
  EXPECT_EQ(csv_field("-.5"), "\"'-.5\"");
  // Only the first character counts.
  EXPECT_EQ(csv_field("a=b"), "a=b");
  EXPECT_EQ(csv_field("cow|=x"), "cow|=x");
}

// Numbers as the tables write them (std::to_string, format_fixed) stay as they are.
TEST(TextFormatTest, CsvLeavesNumbersAlone) {
  EXPECT_EQ(csv_field("-0.5"), "-0.5");
  EXPECT_EQ(csv_field(format_fixed(-0.5)), "-0.500");
  EXPECT_EQ(csv_field(format_fixed(-12.25, 2)), "-12.25");
  EXPECT_EQ(csv_field(std::to_string(-7)), "-7");
  EXPECT_EQ(csv_field(format_fixed(-std::numeric_limits<double>::infinity())), "-inf");
  EXPECT_EQ(csv_field("0.500"), "0.500");
  EXPECT_EQ(csv_field("42"), "42");
  EXPECT_EQ(csv_field(""), "");
}

TEST(TablesTest, PairMatrixMarkdown) {
  EXPECT_EQ(pair_matrix_markdown(make_pairs(), kModels, "electors_voting"),
            "| model | cat_2 | cow3 | horse-1 |\n"
            "| --- | --- | --- | --- |\n"
            "| cat_2 |  | -/0.000 | 0.400/1.000 |\n"
            "| cow3 | -/0.000 |  |  |\n"
            "| horse-1 | 0.400/1.000 |  |  |\n");
  EXPECT_EQ(pair_matrix_markdown(make_pairs(), kModels, "best_elector"),
            "| model | cat_2 | cow3 | horse-1 |\n"
            "| --- | --- | --- | --- |\n"
            "| cat_2 |  |  | 0.500/0.250 |\n"
            "| cow3 |  |  |  |\n"
            "| horse-1 | 0.500/0.250 |  |  |\n");
}

TEST(TablesTest, PairMatrixKeepsBothDirectionsWhenBothScored) {
  ScoredPair forward;
  forward.a = "p";
  forward.b = "q";
  forward.by_method["m"] = MatchCounts{1, 1, 1, 1};
  ScoredPair backward = forward;
  std::swap(backward.a, backward.b);
  backward.by_method["m"] = MatchCounts{1, 2, 2, 4};
  EXPECT_EQ(pair_matrix_markdown({forward, backward}, {"q", "p"}, "m"),
            "| model | p | q |\n"
            "| --- | --- | --- |\n"
            "| p |  | 1.000/1.000 |\n"
            "| q | 0.500/0.250 |  |\n");
}

TEST(TablesTest, PairMatrixCsv) {
  EXPECT_EQ(pair_matrix_csv(make_pairs(), kModels, kMethods),
            "a,b,method,correct,judged,returned,ground_truth,precision,recall,strict_precision\n"
            "cat_2,cow3,electors_voting,0,0,1,3,,0.000,0.000\n"
            "horse-1,cat_2,electors_voting,2,5,6,2,0.400,1.000,0.333\n"
            "horse-1,cat_2,best_elector,1,2,2,4,0.500,0.250,0.500\n");
  EXPECT_EQ(pair_matrix_csv(make_pairs(), kModels, "best_elector"),
            "a,b,method,correct,judged,returned,ground_truth,precision,recall,strict_precision\n"
            "horse-1,cat_2,best_elector,1,2,2,4,0.500,0.250,0.500\n");
}

TEST(TablesTest, CsvQuotesModelIdsWithCommas) {
  ScoredPair pair;
  pair.a = "odd,id";
  pair.b = "x\"y";
  pair.by_method["m"] = MatchCounts{0, 0, 0, 0};
  EXPECT_EQ(pair_matrix_csv({pair}, {"odd,id", "x\"y"}, "m"),
            "a,b,method,correct,judged,returned,ground_truth,precision,recall,strict_precision\n"
            "\"odd,id\",\"x\"\"y\",m,0,0,0,0,,,\n");
}

TEST(TablesTest, PairMatrixRejectsUnknownIdsAndRepeatedPairs) {
  EXPECT_THROW((void)pair_matrix_markdown(make_pairs(), {"cat_2", "cow3"}, "electors_voting"),
               std::invalid_argument);
  std::vector<ScoredPair> twice = make_pairs();
  twice.push_back(twice.front());
  EXPECT_THROW((void)pair_matrix_csv(twice, kModels, "electors_voting"), std::invalid_argument);
}

TEST(TablesTest, ClassTableMarkdownAndCsv) {
  EXPECT_EQ(class_table_markdown(make_pairs(), kMethods),
            "| classes | method | pairs | correct | judged | returned | ground truth | precision | "
            "recall | strict precision |\n"
            "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n"
            "| cow\\|feline | electors_voting | 1 | 0 | 0 | 1 | 3 | - | 0.000 | 0.000 |\n"
            "| cow\\|feline | best_elector | 0 | 0 | 0 | 0 | 0 | - | - | - |\n"
            "| feline\\|horse | electors_voting | 1 | 2 | 5 | 6 | 2 | 0.400 | 1.000 | 0.333 |\n"
            "| feline\\|horse | best_elector | 1 | 1 | 2 | 2 | 4 | 0.500 | 0.250 | 0.500 |\n"
            "| all | electors_voting | 2 | 2 | 5 | 7 | 5 | 0.400 | 0.400 | 0.286 |\n"
            "| all | best_elector | 1 | 1 | 2 | 2 | 4 | 0.500 | 0.250 | 0.500 |\n");
  EXPECT_EQ(class_table_csv(make_pairs(), {"electors_voting"}),
            "classes,method,pairs,correct,judged,returned,ground_truth,precision,recall,"
            "strict_precision\n"
            "cow|feline,electors_voting,1,0,0,1,3,,0.000,0.000\n"
            "feline|horse,electors_voting,1,2,5,6,2,0.400,1.000,0.333\n"
            "all,electors_voting,2,2,5,7,5,0.400,0.400,0.286\n");
}

TEST(TablesTest, MethodTable) {
  EXPECT_EQ(method_table_markdown(make_pairs(), kMethods),
            "| method | pairs | correct | judged | returned | ground truth | precision | recall | "
            "strict precision |\n"
            "| --- | --- | --- | --- | --- | --- | --- | --- | --- |\n"
            "| electors_voting | 2 | 2 | 5 | 7 | 5 | 0.400 | 0.400 | 0.286 |\n"
            "| best_elector | 1 | 1 | 2 | 2 | 4 | 0.500 | 0.250 | 0.500 |\n");
  EXPECT_EQ(method_table_csv(make_pairs(), {"assignment"}),
            "method,pairs,correct,judged,returned,ground_truth,precision,recall,strict_precision\n"
            "assignment,0,0,0,0,0,,,\n");
  EXPECT_THROW((void)method_table_markdown(make_pairs(), {"m", "m"}), std::invalid_argument);
}

// The level table's four figures; the other counts stay 0.
LevelStatistics level_stats(int level, long tree_nodes, long pairs_in_sets, long correct_pairs) {
  LevelStatistics s;
  s.level = level;
  s.tree_nodes = tree_nodes;
  s.pairs_in_sets = pairs_in_sets;
  s.correct_pairs = correct_pairs;
  return s;
}

TEST(TablesTest, LevelTableSortsLevels) {
  const std::vector<LevelStatistics> levels = {level_stats(5, 100, 40, 30),
                                               level_stats(4, 10, 30, 7), level_stats(6, 0, 0, 0)};
  EXPECT_EQ(level_table_markdown(levels),
            "| level | tree nodes | pairs in sets | correct pairs in sets | correct share |\n"
            "| --- | --- | --- | --- | --- |\n"
            "| 4 | 10 | 30 | 7 | 0.233 |\n"
            "| 5 | 100 | 40 | 30 | 0.750 |\n"
            "| 6 | 0 | 0 | 0 | - |\n");
  EXPECT_EQ(level_table_csv(levels),
            "level,tree_nodes,pairs_in_sets,correct_pairs_in_sets,correct_share\n"
            "4,10,30,7,0.233\n"
            "5,100,40,30,0.750\n"
            "6,0,0,0,\n");
  EXPECT_THROW((void)level_table_csv({level_stats(4, 1, 1, 1), level_stats(4, 2, 2, 2)}), std::invalid_argument);
}

// Class names and methods are free text from the config: formula-like ones are neutralised in
// every CSV table, numbers next to them are not.
TEST(TablesTest, CsvNeutralisesFormulaClassNamesAndMethods) {
  const std::vector<ModelCoverage> models = {{"m1", "=HYPERLINK(\"http://x.test\",\"y\")", 4, 2},
                                             {"m2", "+1", 4, 4},
                                             {"m3", "@SUM(A1)", 4, 1},
                                             {"m4", "-cmd", 4, 0},
                                             {"m5", "horse", 4, 3}};
  EXPECT_EQ(coverage_table_csv(models),
            "model,class,landmarks,labelled,coverage\n"
            "m1,\"'=HYPERLINK(\"\"http://x.test\"\",\"\"y\"\")\",4,2,0.500\n"
            "m2,\"'+1\",4,4,1.000\n"
            "m3,\"'@SUM(A1)\",4,1,0.250\n"
            "m4,\"'-cmd\",4,0,0.000\n"
            "m5,horse,4,3,0.750\n"
            "all (5 models),,20,10,0.500\n"
            "labelled per model,,,,2.000\n");

  ScoredPair pair;
  pair.a = "a";
  pair.b = "b";
  pair.class_a = "@SUM(A1)";
  pair.class_b = "-cmd";
  pair.by_method["=cmd"] = MatchCounts{1, 2, 2, 4};
  pair.by_method["electors_voting"] = MatchCounts{1, 2, 2, 4};
  EXPECT_EQ(class_table_csv({pair}, {"=cmd", "electors_voting"}),
            "classes,method,pairs,correct,judged,returned,ground_truth,precision,recall,"
            "strict_precision\n"
            "\"'-cmd|@SUM(A1)\",\"'=cmd\",1,1,2,2,4,0.500,0.250,0.500\n"
            "\"'-cmd|@SUM(A1)\",electors_voting,1,1,2,2,4,0.500,0.250,0.500\n"
            "all,\"'=cmd\",1,1,2,2,4,0.500,0.250,0.500\n"
            "all,electors_voting,1,1,2,2,4,0.500,0.250,0.500\n");
  EXPECT_EQ(method_table_csv({pair}, {"=cmd"}),
            "method,pairs,correct,judged,returned,ground_truth,precision,recall,strict_precision\n"
            "\"'=cmd\",1,1,2,2,4,0.500,0.250,0.500\n");
}

TEST(TablesTest, CsvKeepsNegativeNumbers) {
  EXPECT_EQ(level_table_csv({level_stats(-1, 2, 4, 1)}),
            "level,tree_nodes,pairs_in_sets,correct_pairs_in_sets,correct_share\n"
            "-1,2,4,1,0.250\n");
  ScoredPair pair;
  pair.a = "a";
  pair.b = "b";
  pair.by_method["m"] = MatchCounts{1, 1, 1, 2};
  pair.rated["m"] = {{0.9, Verdict::kCorrect}};
  EXPECT_EQ(confidence_table_csv({pair}, {"m"}, {-0.5, 0.95}),
            "confidence >=,m kept,m precision,m recall\n"
            "-0.50,1,1.000,0.500\n"
            "0.95,0,,0.000\n");
}

TEST(TablesTest, PoolCounts) {
  const PooledCounts pooled = pool_counts(make_pairs(), "electors_voting");
  EXPECT_EQ(pooled.pairs, 2);
  EXPECT_EQ(pooled.counts, (MatchCounts{2, 5, 7, 5}));
}

}  // namespace
}  // namespace evbatch::eval

namespace evbatch::eval {
namespace {

TEST(TablesTest, CoveragePoolsModelsWithLandmarks) {
  const std::vector<ModelCoverage> models = {
      {"b", "cow", 11, 10}, {"a", "horse", 11, 11}, {"c", "cow", 0, 0}};  // c: no landmarks
  const PooledCoverage pooled = pool_coverage(models);
  EXPECT_EQ(pooled.models, 2);
  EXPECT_EQ(pooled.landmarks, 22);
  EXPECT_EQ(pooled.labelled, 21);
  EXPECT_DOUBLE_EQ(*pooled.share(), 21.0 / 22.0);
  EXPECT_DOUBLE_EQ(*pooled.labelled_per_model(), 10.5);
  EXPECT_FALSE(pool_coverage({}).share().has_value());
  EXPECT_EQ(coverage_table_markdown(models),
            "| model | class | landmarks | labelled | coverage |\n"
            "| --- | --- | --- | --- | --- |\n"
            "| a | horse | 11 | 11 | 1.000 |\n"
            "| b | cow | 11 | 10 | 0.909 |\n"
            "| all (2 models) |  | 22 | 21 | 0.955 |\n"
            "| labelled per model |  |  |  | 10.500 |\n");
}

TEST(TablesTest, SearchStepsAndEmptyPairs) {
  EXPECT_EQ(search_step_table_csv({{0, 3}, {2, 1}}),
            "search step,pairs,share\n0,3,0.750\n2,1,0.250\n");
  std::vector<ScoredPair> pairs = make_pairs();
  // cat_2__cow3 returned 1 pair: not empty. Make one empty with 4 shared landmarks, one with 3.
  ScoredPair empty4;
  empty4.a = "x";
  empty4.b = "y";
  empty4.by_method["electors_voting"] = MatchCounts{0, 0, 0, 4};
  ScoredPair empty3 = empty4;
  empty3.b = "z";
  empty3.by_method["electors_voting"] = MatchCounts{0, 0, 0, 3};
  pairs.push_back(empty4);
  pairs.push_back(empty3);
  EXPECT_EQ(empty_pairs(pairs, "electors_voting"), std::vector<std::string>{"x__y"});
  EXPECT_TRUE(empty_pairs(pairs, "best_elector").empty());
}

TEST(TablesTest, ConfidenceCurveKeepsPairsAtOrAboveTheThreshold) {
  ScoredPair pair;
  pair.a = "a";
  pair.b = "b";
  pair.by_method["electors_voting"] = MatchCounts{2, 3, 4, 5};
  pair.rated["electors_voting"] = {{0.9, Verdict::kCorrect},
                                   {0.5, Verdict::kWrong},
                                   {0.3, Verdict::kCorrect},
                                   {0.1, Verdict::kNotJudged}};
  const std::vector<ConfidencePoint> curve =
      confidence_curve({pair}, "electors_voting", {0.0, 0.3, 0.6});
  ASSERT_EQ(curve.size(), 3u);
  EXPECT_EQ(curve[0].kept, 4);
  EXPECT_DOUBLE_EQ(*curve[0].precision(), 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(*curve[0].recall(), 2.0 / 5.0);
  EXPECT_EQ(curve[1].kept, 3);  // >= 0.3 keeps the 0.3 pair
  EXPECT_DOUBLE_EQ(*curve[1].precision(), 2.0 / 3.0);
  EXPECT_EQ(curve[2].kept, 1);
  EXPECT_DOUBLE_EQ(*curve[2].precision(), 1.0);
  EXPECT_DOUBLE_EQ(*curve[2].recall(), 1.0 / 5.0);
  EXPECT_TRUE(confidence_curve({pair}, "best_elector", {0.0}).empty());
  EXPECT_EQ(confidence_table_markdown({pair}, {"electors_voting", "best_elector"}, {0.0, 0.6}),
            "| confidence >= | electors_voting kept | electors_voting precision | "
            "electors_voting recall |\n"
            "| --- | --- | --- | --- |\n"
            "| 0.00 | 4 | 0.667 | 0.400 |\n"
            "| 0.60 | 1 | 1.000 | 0.200 |\n");
}

}  // namespace
}  // namespace evbatch::eval
