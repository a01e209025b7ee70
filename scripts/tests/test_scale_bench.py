#!/usr/bin/env python3
"""Tests of scripts/scale-bench with a stand-in evbatch (a script that writes a summary.json and
a pair file into --out) and a two-model source config of tetrahedra written here: the collection
is made, both runs are measured and recorded in scale.json, and a folder the script did not make
is refused; scripts/scale-plot turns two records into the table and a well-formed SVG.

Run: python3 scripts/tests/test_scale_bench.py   (exit status 0 when all pass)
"""

import json
import os
import subprocess
import sys
import tempfile
import unittest
import xml.etree.ElementTree

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
BENCH = os.path.join(ROOT, "scripts", "scale-bench")
PLOT = os.path.join(ROOT, "scripts", "scale-plot")

STAND_IN = r'''#!/usr/bin/env python3
import json, os, sys
args = sys.argv[1:]
out = args[args.index("--out") + 1]
cache = args[args.index("--cache") + 1]
config = json.load(open(args[args.index("--config") + 1]))
os.makedirs(os.path.join(out, "pairs"), exist_ok=True)
os.makedirs(cache, exist_ok=True)
cold = not os.path.exists(os.path.join(cache, "warm"))
open(os.path.join(cache, "warm"), "w").close()
with open(os.path.join(out, "pairs", "a__b.json"), "w") as f:
    f.write("x" * 1000)
summary = {"methods": {"collection_consistency": {"precision": 0.5, "recall": 0.25}},
           "timings_seconds": {"extraction": 3.0 if cold else 0.0, "matching": 1.0,
                               "collection_stage": 0.01, "pairs_stage_wall": 2.0},
           "models": len(config["models"]), "pair_pages": config["report"]["pair_pages"]}
with open(os.path.join(out, "summary.json"), "w") as f:
    json.dump(summary, f)
'''


def write_source(folder):
    """Two tetrahedron models with one vertex landmark each, and their run config."""
    os.makedirs(os.path.join(folder, "meshes"))
    os.makedirs(os.path.join(folder, "landmarks"))
    models = []
    for name in ("one", "two"):
        with open(os.path.join(folder, "meshes", name + ".off"), "w") as f:
            f.write("OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n")
        with open(os.path.join(folder, "landmarks", name + ".landmarks.json"), "w") as f:
            json.dump({"format": "evbatch.landmarks.v1", "model": name,
                       "landmarks": [{"name": "tip", "kind": "terminal", "vertex": 3}]}, f)
        models.append({"id": name, "mesh": "meshes/" + name + ".off", "class": "toy",
                       "landmarks": "landmarks/" + name + ".landmarks.json"})
    config = os.path.join(folder, "source.json")
    with open(config, "w") as f:
        json.dump({"name": "toy", "models": models, "pairs": "all"}, f)
    return config


class ScaleBenchTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = self.tmp.name
        self.evbatch = os.path.join(self.dir, "evbatch")
        with open(self.evbatch, "w") as f:
            f.write(STAND_IN)
        os.chmod(self.evbatch, 0o755)
        self.source = write_source(os.path.join(self.dir, "source"))

    def tearDown(self):
        self.tmp.cleanup()

    def bench(self, out, models=5):
        return subprocess.run([sys.executable, BENCH, "--models", str(models), "--out", out,
                               "--config", self.source, "--evbatch", self.evbatch],
                              capture_output=True, text=True)

    def test_records_both_runs(self):
        out = os.path.join(self.dir, "bench")
        result = self.bench(out)
        self.assertEqual(result.returncode, 0, result.stderr)
        with open(os.path.join(out, "scale.json")) as f:
            record = json.load(f)
        self.assertEqual(record["models"], 5)
        self.assertEqual(record["pairs"], 10)
        self.assertEqual(set(record["runs"]), {"cold", "warm"})
        cold, warm = record["runs"]["cold"], record["runs"]["warm"]
        self.assertEqual(cold["extraction_cpu_seconds"], 3.0)  # the cache was empty
        self.assertEqual(warm["extraction_cpu_seconds"], 0.0)  # and then kept
        for run in (cold, warm):
            self.assertGreater(run["wall_seconds"], 0.0)
            self.assertGreater(run["max_rss_mb"], 0.0)
            self.assertEqual(run["pair_file_bytes"], 1000)
            self.assertGreaterEqual(run["output_bytes"], 1000)
            self.assertEqual(run["pairs_per_second_pair_stage"], 5.0)  # 10 pairs in 2 s
            self.assertEqual((run["precision"], run["recall"]), (0.5, 0.25))
        with open(os.path.join(out, "cold", "summary.json")) as f:
            summary = json.load(f)
        self.assertEqual(summary["models"], 5)        # augment-zoo made 5 from 2
        self.assertEqual(summary["pair_pages"], False)  # pair pages off in the bench config
        self.assertIn("| 5 | 10 | cold |", result.stdout)
        # A second run into its own folder replaces it.
        self.assertEqual(self.bench(out, models=4).returncode, 0)

    def test_plot_and_table_of_two_records(self):
        outs = [os.path.join(self.dir, f"bench{n}") for n in (3, 5)]
        for out, n in zip(outs, (3, 5)):
            self.assertEqual(self.bench(out, models=n).returncode, 0)
        self.assertIsNone(json.load(open(os.path.join(outs[0], "scale.json")))["runs"]["cold"]
                          ["report_index_load_ms"])  # the stand-in writes no report
        plot = os.path.join(self.dir, "scale.svg")
        result = subprocess.run([sys.executable, PLOT, outs[1], outs[0], "--svg", plot],
                                capture_output=True, text=True)
        self.assertEqual(result.returncode, 0, result.stderr)
        rows = [l for l in result.stdout.splitlines() if l.startswith("| ") and "---" not in l][1:]
        # Sorted by pairs whatever the argument order, cold then warm.
        self.assertEqual([r.split(" | ")[:3] for r in rows],
                         [["| 3", "3", "cold"], ["| 3", "3", "warm"], ["| 5", "10", "cold"], ["| 5", "10", "warm"]])
        self.assertTrue(all(r.endswith("| - | 0.500 / 0.250 |") for r in rows))
        tree = xml.etree.ElementTree.parse(plot)  # well-formed SVG
        paths = tree.getroot().findall("{http://www.w3.org/2000/svg}path")
        self.assertEqual(len(paths), 6)  # one line per series
        self.assertIn("slope 1 (per pair)", open(plot).read())
        with open(plot, "rb") as f:
            first = f.read()
        subprocess.run([sys.executable, PLOT, outs[0], outs[1], "--svg", plot], check=True,
                       capture_output=True)
        with open(plot, "rb") as f:
            self.assertEqual(f.read(), first)  # the same records give the same bytes
        missing = subprocess.run([sys.executable, PLOT, os.path.join(self.dir, "nowhere")],
                                 capture_output=True, text=True)
        self.assertNotEqual(missing.returncode, 0)
        self.assertIn("nowhere/scale.json", missing.stderr)

    def test_refuses_a_folder_it_did_not_make(self):
        out = os.path.join(self.dir, "mine")
        os.makedirs(out)
        with open(os.path.join(out, "precious.txt"), "w") as f:
            f.write("keep")
        result = self.bench(out)
        self.assertNotEqual(result.returncode, 0)
        self.assertIn("not made by scale-bench", result.stderr)
        self.assertTrue(os.path.exists(os.path.join(out, "precious.txt")))

    def test_names_a_missing_evbatch(self):
        result = subprocess.run([sys.executable, BENCH, "--models", "3", "--out",
                                 os.path.join(self.dir, "x"), "--evbatch",
                                 os.path.join(self.dir, "absent")], capture_output=True, text=True)
        self.assertNotEqual(result.returncode, 0)
        self.assertIn("absent is missing", result.stderr)


if __name__ == "__main__":
    unittest.main()
