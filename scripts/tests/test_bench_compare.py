#!/usr/bin/env python3
"""Tests of scripts/bench_compare.py: records are built from Google Benchmark JSON, a slowdown
injected into a record is flagged, a change within the margin is not. No timing is measured.

Run: python3 scripts/tests/test_bench_compare.py   (exit status 0 when all pass)
"""

import copy
import json
import os
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, "..", "bench_compare.py")
sys.path.insert(0, os.path.join(HERE, ".."))
import bench_compare  # noqa: E402


def benchmark_json(times_ms_by_name, electors=1000):
    """Google Benchmark-style JSON with repetitions (iteration runs plus aggregates)."""
    entries = []
    for name, times in times_ms_by_name.items():
        for i, t in enumerate(times):
            entries.append({"name": name, "run_name": name, "run_type": "iteration",
                            "repetition_index": i, "iterations": 10, "real_time": t * 1.01,
                            "cpu_time": t * 1e3, "time_unit": "us", "electors": electors})
        entries.append({"name": name + "_median", "run_name": name, "run_type": "aggregate",
                        "aggregate_name": "median", "cpu_time": 999999.0, "time_unit": "us"})
    entries.append({"name": "skipped_case", "run_name": "skipped_case", "run_type": "iteration",
                    "error_occurred": True, "error_message": "no data"})
    return {"context": {}, "benchmarks": entries}


def record_from(times_ms_by_name, extra_figures=None, electors=1000):
    figures = bench_compare.figures_from_benchmark_json(
        benchmark_json(times_ms_by_name, electors))
    figures.update(extra_figures or {})
    return bench_compare.make_record(figures, commit="abc123", machine={"nproc": 2},
                                     date="2024-01-01T00:00:00+00:00")


def slowed(record, name, factor):
    out = copy.deepcopy(record)
    fig = out["figures"][name]
    for key in ("median", "min", "max"):
        fig[key] *= factor
    return out


BASE_TIMES = {"search_vote/tree/12x12": [4.0, 4.2, 3.9, 4.1, 4.0],
              "search_vote/quadruped/22x23": [20.0, 21.0, 19.5]}
ZOO = {"zoo/threads_2/pairs_per_second": bench_compare.summarise([10.0, 11.0, 9.0], "pairs/s",
                                                                 "higher")}


class FiguresFromBenchmarkJson(unittest.TestCase):
    def test_medians_are_recomputed_from_repetitions_in_ms(self):
        figures = bench_compare.figures_from_benchmark_json(benchmark_json(BASE_TIMES))
        fig = figures["bench/search_vote/tree/12x12"]
        self.assertAlmostEqual(fig["median"], 4.0)  # not the planted aggregate 999999
        self.assertEqual(fig["repetitions"], 5)
        self.assertAlmostEqual(fig["min"], 3.9)
        self.assertAlmostEqual(fig["max"], 4.2)
        self.assertGreater(fig["stddev"], 0.0)
        self.assertEqual(fig["unit"], "ms")
        self.assertEqual(fig["better"], "lower")
        self.assertEqual(fig["counters"]["electors"], 1000)

    def test_skipped_cases_have_no_figure(self):
        figures = bench_compare.figures_from_benchmark_json(benchmark_json(BASE_TIMES))
        self.assertNotIn("bench/skipped_case", figures)
        self.assertEqual(len(figures), 2)

    def test_rejects_other_json(self):
        with self.assertRaises(bench_compare.RecordError):
            bench_compare.figures_from_benchmark_json({"not": "benchmark"})


class CompareRecords(unittest.TestCase):
    def setUp(self):
        self.base = record_from(BASE_TIMES, ZOO)

    def status(self, rows, name):
        return next(r for r in rows if r["name"] == name)["status"]

    def test_identical_records_have_no_regression(self):
        rows = bench_compare.compare_records(self.base, copy.deepcopy(self.base), 0.10)
        self.assertTrue(all(r["status"] == "ok" for r in rows))
        self.assertTrue(all(abs(r["ratio"] - 1.0) < 1e-12 for r in rows))

    def test_injected_slowdown_is_flagged(self):
        name = "bench/search_vote/quadruped/22x23"
        rows = bench_compare.compare_records(self.base, slowed(self.base, name, 1.5), 0.10)
        self.assertEqual(self.status(rows, name), "regression")
        self.assertAlmostEqual(next(r for r in rows if r["name"] == name)["ratio"], 1.5)
        self.assertEqual(self.status(rows, "bench/search_vote/tree/12x12"), "ok")

    def test_change_within_margin_is_not_flagged(self):
        name = "bench/search_vote/tree/12x12"
        rows = bench_compare.compare_records(self.base, slowed(self.base, name, 1.08), 0.10)
        self.assertEqual(self.status(rows, name), "ok")

    def test_margin_decides(self):
        name = "bench/search_vote/tree/12x12"
        current = slowed(self.base, name, 1.08)
        self.assertEqual(self.status(bench_compare.compare_records(self.base, current, 0.05),
                                     name), "regression")

    def test_speedup_is_an_improvement_not_a_regression(self):
        name = "bench/search_vote/tree/12x12"
        rows = bench_compare.compare_records(self.base, slowed(self.base, name, 0.5), 0.10)
        self.assertEqual(self.status(rows, name), "improvement")

    def test_higher_is_better_figures_regress_when_they_drop(self):
        name = "zoo/threads_2/pairs_per_second"
        rows = bench_compare.compare_records(self.base, slowed(self.base, name, 0.8), 0.10)
        self.assertEqual(self.status(rows, name), "regression")
        rows = bench_compare.compare_records(self.base, slowed(self.base, name, 1.5), 0.10)
        self.assertEqual(self.status(rows, name), "improvement")

    def test_new_and_missing_figures_are_reported_not_flagged(self):
        current = record_from({"search_vote/tree/12x12": [4.0]}, {})
        rows = bench_compare.compare_records(self.base, current, 0.10)
        self.assertEqual(self.status(rows, "bench/search_vote/quadruped/22x23"), "missing")
        self.assertEqual(self.status(rows, "zoo/threads_2/pairs_per_second"), "missing")
        self.assertFalse(any(r["status"] == "regression" for r in rows))

    def test_changed_work_is_noted(self):
        current = record_from(BASE_TIMES, ZOO, electors=2000)
        rows = bench_compare.compare_records(self.base, current, 0.10)
        row = next(r for r in rows if r["name"] == "bench/search_vote/tree/12x12")
        self.assertEqual(row["work_changed"], ["electors"])


class ZooFigures(unittest.TestCase):
    def test_pairs_per_second_from_wall_time(self):
        summary = {"pairs_matched": 24, "threads": 2, "timings_seconds": {"matching": 0.8}}
        runs = [{"label": "threads_2", "wall_seconds": w, "summary": summary}
                for w in (2.0, 3.0, 4.0)]
        runs.append({"label": "cold", "wall_seconds": 12.0, "summary": summary})
        figures = bench_compare.zoo_figures(runs)
        pps = figures["zoo/threads_2/pairs_per_second"]
        self.assertAlmostEqual(pps["median"], 8.0)  # 24 pairs / 3 s
        self.assertEqual(pps["better"], "higher")
        self.assertEqual(pps["repetitions"], 3)
        self.assertAlmostEqual(figures["zoo/threads_2/wall_seconds"]["median"], 3.0)
        self.assertEqual(figures["zoo/cold/wall_seconds"]["repetitions"], 1)
        self.assertAlmostEqual(figures["zoo/cold/matching_cpu_seconds"]["median"], 0.8)

    def test_summary_without_pair_count_is_an_error(self):
        with self.assertRaises(bench_compare.RecordError):
            bench_compare.zoo_figures([{"label": "cold", "wall_seconds": 1.0, "summary": {}}])


class ScaleFigures(unittest.TestCase):
    RECORD = {"models": 100, "pairs": 4950, "runs": {
        "cold": {"wall_seconds": 99.0, "cpu_seconds": 190.0, "max_rss_mb": 130.0,
                 "output_bytes": 105_000_000},
        "warm": {"wall_seconds": 9.9, "cpu_seconds": 15.0, "max_rss_mb": 120.0,
                 "output_bytes": 105_000_000}}}

    def test_figures_per_run_with_directions(self):
        figures = bench_compare.scale_figures(self.RECORD)
        self.assertAlmostEqual(figures["scale/100/warm/pairs_per_second"]["median"], 500.0)
        self.assertEqual(figures["scale/100/warm/pairs_per_second"]["better"], "higher")
        self.assertEqual(figures["scale/100/cold/peak_rss_mb"]["better"], "lower")
        self.assertAlmostEqual(figures["scale/100/cold/output_mb"]["median"], 105.0)
        self.assertEqual(figures["scale/100/cold/wall_seconds"]["counters"], {"models": 100, "pairs": 4950})
        self.assertEqual(len(figures), 10)

    def test_a_scaled_up_memory_is_a_regression(self):
        base = bench_compare.make_record(bench_compare.scale_figures(self.RECORD), "a", False)
        worse = copy.deepcopy(self.RECORD)
        worse["runs"]["warm"]["max_rss_mb"] = 200.0
        current = bench_compare.make_record(bench_compare.scale_figures(worse), "b", False)
        rows = bench_compare.compare_records(base, current, margin=0.10)
        flagged = [r["name"] for r in rows if r["status"] == "regression"]
        self.assertEqual(flagged, ["scale/100/warm/peak_rss_mb"])

    def test_rejects_other_json(self):
        with self.assertRaises(bench_compare.RecordError):
            bench_compare.scale_figures({"runs": {}})
        with self.assertRaises(bench_compare.RecordError):
            bench_compare.scale_figures({"models": 3, "pairs": 3, "runs": {"cold": {}}})


class CommandLine(unittest.TestCase):
    """The exit status is what scripts/nightly-bench and CI act on."""

    def run_compare(self, baseline, current, *extra):
        with tempfile.TemporaryDirectory() as tmp:
            paths = []
            for i, record in enumerate((baseline, current)):
                path = os.path.join(tmp, f"r{i}.json")
                with open(path, "w", encoding="utf-8") as f:
                    json.dump(record, f)
                paths.append(path)
            return subprocess.run([sys.executable, SCRIPT, "compare", "--baseline", paths[0],
                                   "--current", paths[1], *extra],
                                  capture_output=True, text=True, check=False)

    def test_exit_status_one_on_regression(self):
        base = record_from(BASE_TIMES, ZOO)
        done = self.run_compare(base, slowed(base, "bench/search_vote/tree/12x12", 1.2))
        self.assertEqual(done.returncode, 1, done.stdout + done.stderr)
        self.assertIn("REGRESSION", done.stdout)

    def test_exit_status_zero_within_margin(self):
        base = record_from(BASE_TIMES, ZOO)
        done = self.run_compare(base, slowed(base, "bench/search_vote/tree/12x12", 1.2),
                                "--margin", "0.25")
        self.assertEqual(done.returncode, 0, done.stdout + done.stderr)

    def test_exit_status_two_on_bad_input(self):
        done = self.run_compare({"format": "something else"}, record_from(BASE_TIMES))
        self.assertEqual(done.returncode, 2)
        self.assertIn("r0.json", done.stderr)

    def test_make_record_round_trip(self):
        with tempfile.TemporaryDirectory() as tmp:
            bench_path = os.path.join(tmp, "bench.json")
            zoo_path = os.path.join(tmp, "zoo.json")
            out_path = os.path.join(tmp, "record.json")
            with open(bench_path, "w", encoding="utf-8") as f:
                json.dump(benchmark_json(BASE_TIMES), f)
            with open(zoo_path, "w", encoding="utf-8") as f:
                json.dump(ZOO, f)
            done = subprocess.run([sys.executable, SCRIPT, "make-record", "--benchmark-json",
                                   bench_path, "--zoo-json", zoo_path, "--commit", "deadbeef",
                                   "--out", out_path], capture_output=True, text=True,
                                  check=False)
            self.assertEqual(done.returncode, 0, done.stderr)
            with open(out_path, encoding="utf-8") as f:
                record = json.load(f)
            bench_compare.validate_record(record)
            self.assertEqual(record["commit"], "deadbeef")
            self.assertIn("nproc", record["machine"])
            self.assertEqual(set(record["figures"]),
                             {"bench/search_vote/tree/12x12", "bench/search_vote/quadruped/22x23",
                              "zoo/threads_2/pairs_per_second"})



def summary_with(precision, recall=0.9, coverage=0.97):
    """A summary.json's quality-relevant part."""
    return {"methods": {"collection_consistency": {"precision": precision, "recall": recall},
                        "electors_voting": {"precision": precision - 0.05, "recall": recall - 0.05}},
            "coverage": {"share": coverage},
            "timings_seconds": {"extraction_per_model": {"cow": 0.8, "dog": 1.2}}}


class QualityTest(unittest.TestCase):
    def quality_record(self, precision, commit="abc123", date="2024-01-01T00:00:00+00:00"):
        robustness = {"clean": {"precision": precision, "recall": 0.9, "coverage": 0.97},
                      "variants": {"holes": {"precision": precision - 0.01, "recall": 0.89,
                                             "coverage": 0.96}}}
        figures = bench_compare.quality_figures({"smal_r": summary_with(precision),
                                                 "zoo": summary_with(0.42, 0.44, 0.89)},
                                                robustness)
        figures.update(record_from(BASE_TIMES)["figures"])
        return bench_compare.make_record(figures, commit=commit, machine={"nproc": 2}, date=date)

    def test_quality_figures_per_set_method_and_model(self):
        figures = self.quality_record(0.91)["figures"]
        self.assertEqual(figures["quality/smal_r/collection_consistency/precision"]["median"], 0.91)
        self.assertEqual(figures["quality/smal_r/collection_consistency/precision"]["compare"],
                         "absolute")
        self.assertEqual(figures["quality/zoo/coverage"]["median"], 0.89)
        self.assertEqual(figures["quality/robustness/holes/precision"]["median"], 0.90)
        self.assertEqual(figures["extraction/smal_r/dog/seconds"]["better"], "lower")

    def test_injected_quality_drop_of_two_points_is_flagged(self):
        base = self.quality_record(0.91)
        current = self.quality_record(0.89)  # 0.02 lower: beyond the default 0.01
        rows = {r["name"]: r for r in bench_compare.compare_records(base, current, 0.10)}
        self.assertEqual(rows["quality/smal_r/collection_consistency/precision"]["status"],
                         "regression")
        self.assertEqual(rows["quality/robustness/holes/precision"]["status"], "regression")
        self.assertEqual(rows["quality/zoo/collection_consistency/precision"]["status"], "ok")
        # The relative speed margin would not see it: 0.89 / 0.91 is within 10%.
        self.assertLess(0.91 / 0.89, 1.10)

    def test_quality_change_within_the_margin_is_not_flagged(self):
        rows = bench_compare.compare_records(self.quality_record(0.91),
                                             self.quality_record(0.905), 0.10)
        self.assertFalse([r for r in rows if r["status"] == "regression"])
        rows = bench_compare.compare_records(self.quality_record(0.91),
                                             self.quality_record(0.93), 0.10)
        statuses = {r["name"]: r["status"] for r in rows}
        self.assertEqual(statuses["quality/smal_r/collection_consistency/precision"], "improvement")

    def test_compare_exits_one_on_the_quality_drop(self):
        with tempfile.TemporaryDirectory() as tmp:
            paths = []
            for i, record in enumerate([self.quality_record(0.91), self.quality_record(0.89)]):
                paths.append(os.path.join(tmp, f"r{i}.json"))
                with open(paths[-1], "w", encoding="utf-8") as f:
                    json.dump(record, f)
            done = subprocess.run([sys.executable, SCRIPT, "compare", "--baseline", paths[0],
                                   "--current", paths[1]], capture_output=True, text=True,
                                  check=False)
            self.assertEqual(done.returncode, 1, done.stdout + done.stderr)
            self.assertIn("quality/smal_r/collection_consistency/precision", done.stdout)
            self.assertIn("-0.020", done.stdout)

    def test_history_page_from_two_records(self):
        with tempfile.TemporaryDirectory() as tmp:
            for i, (precision, commit, date) in enumerate(
                    [(0.91, "1111111aaaa", "2026-12-01T03:00:00+00:00"),
                     (0.89, "2222222bbbb", "2026-12-02T03:00:00+00:00")]):
                with open(os.path.join(tmp, f"record-{i}.json"), "w", encoding="utf-8") as f:
                    json.dump(self.quality_record(precision, commit, date), f)
            done = subprocess.run([sys.executable, SCRIPT, "history", "--dir", tmp],
                                  capture_output=True, text=True, check=False)
            self.assertEqual(done.returncode, 0, done.stderr)
            with open(os.path.join(tmp, "index.html"), encoding="utf-8") as f:
                page = f.read()
            figures = self.quality_record(0.91)["figures"]
            self.assertEqual(page.count("<svg"), len(figures))
            self.assertIn("quality/smal_r/collection_consistency/precision", page)
            self.assertIn("1111111a", page)
            self.assertIn("2026-12-02", page)
            self.assertNotIn("<script", page)
            self.assertNotIn("http", page)

    def test_history_of_an_empty_folder_is_an_error(self):
        with tempfile.TemporaryDirectory() as tmp:
            done = subprocess.run([sys.executable, SCRIPT, "history", "--dir", tmp],
                                  capture_output=True, text=True, check=False)
            self.assertEqual(done.returncode, 2)
            self.assertIn("no records", done.stderr)

if __name__ == "__main__":
    unittest.main()
