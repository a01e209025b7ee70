#!/usr/bin/env python3
"""Tests of evbatch_mesh_variant and scripts/robustness (docs/robustness.md) on an
icosphere written here: every variant runs, is deterministic (same bytes twice, other bytes for
another seed), has the promised vertex counts, boundaries and components, and carries its
landmarks; scripts/robustness is run with a stand-in evbatch that writes summary.json.

Run: python3 scripts/tests/test_robustness.py   (exit status 0 when all pass)
The tool is EVBATCH_MESH_VARIANT, or build/core/mesh/evbatch_mesh_variant, or
build-test/core/mesh/evbatch_mesh_variant; the tests skip with a message when none exists.
"""

import collections
import json
import math
import os
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
DRIVER = os.path.join(ROOT, "scripts", "robustness")
VARIANTS = ["subdivided", "decimated", "holes", "anisotropic", "split_part", "noise",
            "rotated_scaled"]


def find_tool():
    candidates = [os.environ.get("EVBATCH_MESH_VARIANT", "")]
    candidates += [os.path.join(ROOT, d, "core", "mesh", "evbatch_mesh_variant")
                   for d in ("build", "build-test")]
    for path in candidates:
        if path and os.path.isfile(path) and os.access(path, os.X_OK):
            return path
    return None


TOOL = find_tool()
SKIP_REASON = ("evbatch_mesh_variant not built (set EVBATCH_MESH_VARIANT or run "
               "bash scripts/build.sh)")


def icosphere(levels):
    """Unit icosphere: 10 * 4^levels + 2 vertices, outward-oriented triangles."""
    t = (1.0 + math.sqrt(5.0)) / 2.0
    vertices = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t),
                (0, -1, -t), (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    vertices = [tuple(c / math.sqrt(sum(x * x for x in v)) for c in v) for v in vertices]
    faces = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
             (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8),
             (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    for _ in range(levels):
        midpoint = {}

        def middle(a, b):
            key = (min(a, b), max(a, b))
            if key not in midpoint:
                m = [(vertices[a][k] + vertices[b][k]) / 2 for k in range(3)]
                n = math.sqrt(sum(c * c for c in m))
                vertices.append(tuple(c / n for c in m))
                midpoint[key] = len(vertices) - 1
            return midpoint[key]

        refined = []
        for a, b, c in faces:
            ab, bc, ca = middle(a, b), middle(b, c), middle(c, a)
            refined += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        faces = refined
    return vertices, faces


def write_off(path, vertices, faces):
    with open(path, "w", encoding="ascii") as f:
        f.write(f"OFF\n{len(vertices)} {len(faces)} 0\n")
        f.writelines(f"{x:.9g} {y:.9g} {z:.9g}\n" for x, y, z in vertices)
        f.writelines(f"3 {a} {b} {c}\n" for a, b, c in faces)


def read_off(path):
    with open(path, encoding="ascii") as f:
        tokens = f.read().split()
    assert tokens[0] == "OFF", path
    nv, nf = int(tokens[1]), int(tokens[2])
    at = 4
    vertices = [tuple(float(t) for t in tokens[at + 3 * i:at + 3 * i + 3]) for i in range(nv)]
    at += 3 * nv
    faces = []
    for _ in range(nf):
        k = int(tokens[at])
        faces.append(tuple(int(t) for t in tokens[at + 1:at + 1 + k]))
        at += 1 + k
    assert at == len(tokens), f"{path}: trailing data"
    return vertices, faces


def topology(vertices, faces):
    """components (faces sharing a vertex), boundary edges, boundary loops, non-manifold edges."""
    edges = collections.Counter()
    for f in faces:
        for i in range(len(f)):
            a, b = f[i], f[(i + 1) % len(f)]
            edges[(min(a, b), max(a, b))] += 1
    parent = list(range(len(vertices)))

    def find(x):
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    for f in faces:
        for v in f[1:]:
            parent[find(v)] = find(f[0])
    components = len({find(v) for f in faces for v in f})
    boundary = [e for e, n in edges.items() if n == 1]
    loop_parent = {}

    def find_loop(x):
        while loop_parent.setdefault(x, x) != x:
            x = loop_parent[x]
        return x

    for a, b in boundary:
        loop_parent[find_loop(a)] = find_loop(b)
    loops = len({find_loop(v) for e in boundary for v in e})
    return {"components": components, "boundary_edges": len(boundary), "boundary_loops": loops,
            "non_manifold_edges": sum(1 for n in edges.values() if n > 2)}


def diagonal(points):
    return math.dist([min(p[k] for p in points) for k in range(3)],
                     [max(p[k] for p in points) for k in range(3)])


def median_aspect(vertices, faces):
    """Median over triangles of longest edge / height onto it (equilateral: 1.155)."""
    ratios = []
    for f in faces:
        a, b, c = (vertices[i] for i in f)
        lengths = sorted([math.dist(a, b), math.dist(b, c), math.dist(c, a)])
        s = sum(lengths) / 2
        area = math.sqrt(max(s * (s - lengths[0]) * (s - lengths[1]) * (s - lengths[2]), 0.0))
        ratios.append(lengths[2] ** 2 / (2 * area) if area > 0 else float("inf"))
    ratios.sort()
    return ratios[len(ratios) // 2]


@unittest.skipIf(TOOL is None, SKIP_REASON)
class MeshVariantTool(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.temp = tempfile.TemporaryDirectory()
        cls.dir = cls.temp.name
        cls.vertices, cls.faces = icosphere(4)  # 2562 vertices, 5120 faces
        cls.mesh = os.path.join(cls.dir, "ball.off")
        write_off(cls.mesh, cls.vertices, cls.faces)
        cls.mesh_vertices, _ = read_off(cls.mesh)  # as the tool reads them (%.9g)
        # A "head" on top: head_junction inside near the north pole, front_junction below it.
        cls.landmarks = os.path.join(cls.dir, "ball.landmarks.json")
        with open(cls.landmarks, "w", encoding="utf-8") as f:
            json.dump({"format": "evbatch.landmarks.v1", "model": "ball", "mesh": "ball.off",
                       "source": "test",
                       "landmarks": [
                           {"name": "nose", "kind": "terminal", "vertex": 5},
                           {"name": "head_junction", "kind": "junction", "point": [0, 0, 0.6]},
                           {"name": "front_junction", "kind": "junction",
                            "point": [0, 0, -0.4]},
                           {"name": "tail_tip", "kind": "terminal", "point": [0.3, -0.9, 0.1]}]},
                      f, indent=1)

    @classmethod
    def tearDownClass(cls):
        cls.temp.cleanup()

    def run_tool(self, variant, seed=7, folder="a", mesh=None, landmarks=True):
        out_dir = os.path.join(self.dir, folder, variant)
        os.makedirs(out_dir, exist_ok=True)
        out = os.path.join(out_dir, "ball.off")
        command = [TOOL, "--variant", variant, "--seed", str(seed), "--in", mesh or self.mesh,
                   "--out", out]
        landmarks_out = os.path.join(out_dir, "ball.landmarks.json")
        if landmarks:
            command += ["--landmarks", self.landmarks, "--landmarks-out", landmarks_out]
        result = subprocess.run(command, capture_output=True, text=True)
        self.assertEqual(result.returncode, 0, result.stderr)
        return out, landmarks_out

    def test_every_variant_is_deterministic_and_keeps_landmarks(self):
        for variant in VARIANTS:
            with self.subTest(variant=variant):
                out_a, marks_a = self.run_tool(variant, folder="a")
                out_b, marks_b = self.run_tool(variant, folder="b")
                with open(out_a, "rb") as a, open(out_b, "rb") as b:
                    self.assertEqual(a.read(), b.read(), "same seed, different mesh bytes")
                with open(marks_a, "rb") as a, open(marks_b, "rb") as b:
                    self.assertEqual(a.read(), b.read(), "same seed, different landmark bytes")
                vertices, faces = read_off(out_a)
                self.assertGreater(len(faces), 0)
                self.assertEqual(topology(vertices, faces)["non_manifold_edges"], 0)
                with open(marks_a, encoding="utf-8") as f:
                    marks = json.load(f)
                self.assertEqual(marks["format"], "evbatch.landmarks.v1")
                self.assertEqual(marks["model"], "ball")
                self.assertEqual(marks["source"], "test")
                self.assertEqual(marks["mesh"], "ball.off")
                self.assertEqual([m["name"] for m in marks["landmarks"]],
                                 ["nose", "head_junction", "front_junction", "tail_tip"])
                self.assertTrue(all("point" in m and "vertex" not in m
                                    for m in marks["landmarks"]))
                if variant != "rotated_scaled":  # positions stay
                    for got, want in zip([m["point"] for m in marks["landmarks"]],
                                         [self.mesh_vertices[5], [0, 0, 0.6], [0, 0, -0.4],
                                          [0.3, -0.9, 0.1]]):
                        self.assertLess(math.dist(got, want), 1e-8)

    def test_seeded_variants_change_with_the_seed(self):
        for variant in ("holes", "anisotropic", "noise", "rotated_scaled"):
            with self.subTest(variant=variant):
                out_a, _ = self.run_tool(variant, seed=1, folder="s1")
                out_b, _ = self.run_tool(variant, seed=2, folder="s2")
                with open(out_a, "rb") as a, open(out_b, "rb") as b:
                    self.assertNotEqual(a.read(), b.read())

    def test_subdivided_has_four_times_the_vertices(self):
        vertices, faces = read_off(self.run_tool("subdivided")[0])
        self.assertEqual(len(vertices), 4 * len(self.vertices) - 6)  # V + E on a closed sphere
        self.assertEqual(len(faces), 4 * len(self.faces))
        self.assertEqual(topology(vertices, faces)["boundary_edges"], 0)

    def test_decimated_has_half_the_vertices_at_most_1500(self):
        vertices, faces = read_off(self.run_tool("decimated")[0])
        target = min(1500, len(self.vertices) / 2)
        self.assertLess(abs(len(vertices) - target), 0.05 * target)
        t = topology(vertices, faces)
        self.assertEqual((t["components"], t["boundary_edges"]), (1, 0))
        self.assertLess(max(abs(math.dist(v, (0, 0, 0)) - 1.0) for v in vertices), 0.05)

    def test_holes_are_5_to_20_boundary_loops_on_one_component(self):
        vertices, faces = read_off(self.run_tool("holes")[0])
        t = topology(vertices, faces)
        self.assertEqual(t["components"], 1)
        self.assertGreaterEqual(t["boundary_loops"], 5)
        self.assertLessEqual(t["boundary_loops"], 20)
        self.assertLess(len(faces), len(self.faces))
        self.assertGreater(len(faces), 0.9 * len(self.faces))

    def test_anisotropic_has_long_thin_triangles(self):
        vertices, faces = read_off(self.run_tool("anisotropic")[0])
        t = topology(vertices, faces)
        self.assertEqual((t["components"], t["boundary_edges"]), (1, 0))
        self.assertGreater(len(vertices), 0.75 * len(self.vertices))
        self.assertLess(len(vertices), 1.33 * len(self.vertices))
        self.assertGreater(median_aspect(vertices, faces),
                           1.8 * median_aspect(self.vertices, self.faces))
        self.assertLess(max(abs(math.dist(v, (0, 0, 0)) - 1.0) for v in vertices), 0.02)

    def test_split_part_gives_two_overlapping_open_components(self):
        vertices, faces = read_off(self.run_tool("split_part")[0])
        t = topology(vertices, faces)
        self.assertEqual(t["components"], 2)
        self.assertGreaterEqual(t["boundary_loops"], 2)
        self.assertGreater(len(faces), len(self.faces))  # the overlap band is in both
        # Head: the cap within r = 0.7 x |head_junction - front_junction| = 0.7 of (0, 0, 0.6).
        head = [v for f in faces[:50] for v in f]
        self.assertTrue(all(math.dist(vertices[v], (0, 0, 0.6)) <= 0.7 + 1e-6 for v in head))
        north = min(range(len(vertices)), key=lambda i: math.dist(vertices[i], (0, 0, 1)))
        self.assertLess(math.dist(vertices[north], (0, 0, 1)), 1e-6)

    def test_noise_moves_every_vertex_by_at_most_0_2_percent_of_the_diagonal(self):
        vertices, faces = read_off(self.run_tool("noise")[0])
        self.assertEqual(faces, [tuple(f) for f in self.faces])
        moves = [math.dist(a, b) for a, b in zip(vertices, self.mesh_vertices)]
        limit = 0.002 * diagonal(self.mesh_vertices)
        self.assertLessEqual(max(moves), limit * (1 + 1e-6))
        self.assertGreater(sum(moves) / len(moves), 0.3 * limit)

    def test_rotated_scaled_maps_mesh_and_landmarks_alike(self):
        out, marks_path = self.run_tool("rotated_scaled")
        vertices, faces = read_off(out)
        self.assertEqual(faces, [tuple(f) for f in self.faces])
        scale = math.dist(vertices[0], vertices[1]) / math.dist(self.mesh_vertices[0],
                                                                 self.mesh_vertices[1])
        self.assertGreaterEqual(scale, 0.1 - 1e-9)
        self.assertLessEqual(scale, 10 + 1e-9)
        for i, j in ((2, 900), (17, 2561), (100, 1500)):
            self.assertAlmostEqual(math.dist(vertices[i], vertices[j]),
                                   scale * math.dist(self.mesh_vertices[i], self.mesh_vertices[j]),
                                   delta=1e-6 * scale)
        with open(marks_path, encoding="utf-8") as f:
            points = [m["point"] for m in json.load(f)["landmarks"]]
        original = [self.mesh_vertices[5], [0, 0, 0.6], [0, 0, -0.4], [0.3, -0.9, 0.1]]
        # The vertex landmark lands on its vertex; distances scale; the origin stays put.
        self.assertLess(math.dist(points[0], vertices[5]), 1e-6 * scale)
        for a in range(4):
            self.assertAlmostEqual(math.dist(points[a], (0, 0, 0)),
                                   scale * math.dist(original[a], (0, 0, 0)), delta=1e-6 * scale)
            for b in range(a + 1, 4):
                self.assertAlmostEqual(math.dist(points[a], points[b]),
                                       scale * math.dist(original[a], original[b]),
                                       delta=1e-6 * scale)
        # A rotation, not a reflection: the sign of a triple product is kept.
        def triple(p, q, r, s):
            u, v, w = ([q[k] - p[k] for k in range(3)], [r[k] - p[k] for k in range(3)],
                       [s[k] - p[k] for k in range(3)])
            return (u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0])
                    + u[2] * (v[0] * w[1] - v[1] * w[0]))
        self.assertGreater(triple(*points) * triple(*original), 0)

    def test_errors_name_the_file_and_exit_2(self):
        open_mesh, _ = self.run_tool("holes", folder="open")
        bad_marks = os.path.join(self.dir, "bad.landmarks.json")
        with open(bad_marks, "w", encoding="utf-8") as f:
            json.dump({"format": "evbatch.landmarks.v1", "model": "ball",
                       "landmarks": [{"name": "x", "kind": "terminal", "vertex": 99999}]}, f)
        missing = os.path.join(self.dir, "missing.off")
        out = os.path.join(self.dir, "err.off")
        cases = [
            (["--variant", "melted", "--seed", "1", "--in", self.mesh, "--out", out], "melted"),
            (["--variant", "noise", "--seed", "1", "--in", missing, "--out", out], missing),
            (["--variant", "holes", "--seed", "1", "--in", open_mesh, "--out", out],
             "needs a closed mesh"),
            (["--variant", "split_part", "--seed", "1", "--in", open_mesh, "--out", out],
             open_mesh),
            (["--variant", "noise", "--seed", "1", "--in", self.mesh, "--out", out,
              "--landmarks", bad_marks, "--landmarks-out", out + ".json"], "landmarks[0].vertex"),
            (["--variant", "noise", "--seed", "-1", "--in", self.mesh, "--out", out], "--seed"),
            (["--variant", "noise", "--in", self.mesh, "--out", out], "--seed"),
        ]
        for arguments, expected in cases:
            with self.subTest(arguments=arguments):
                result = subprocess.run([TOOL] + arguments, capture_output=True, text=True)
                self.assertEqual(result.returncode, 2, result.stderr)
                self.assertIn(expected, result.stderr)
                self.assertFalse(os.path.exists(out))


FAKE_EVBATCH = r'''#!/usr/bin/env python3
# Stand-in for evbatch: writes a summary.json whose figures depend on the config's name.
import json, os, sys, zlib
args = sys.argv[1:]
config_path = args[args.index("--config") + 1]
with open(config_path) as f:
    config = json.load(f)
base = os.path.dirname(os.path.abspath(config_path))
out = args[args.index("--out") + 1] if "--out" in args else os.path.join(base, config["output_dir"])
for m in config["models"]:
    assert os.path.isfile(os.path.join(base, m["mesh"])), m["mesh"]
os.makedirs(out, exist_ok=True)
k = zlib.crc32(config["name"].encode()) % 7 if config["name"] != "ball-set" else 0
summary = {"precision": 0.9 - 0.01 * k, "recall": 0.85 - 0.005 * k, "failed_models": [],
           "empty_pairs": 0}
if os.environ.get("FAKE_NO_COVERAGE") != "1":
    summary["coverage"] = {"landmarks": 8, "labelled": 8 - k % 2, "share": (8 - k % 2) / 8,
                           "labelled_per_model": (8 - k % 2) / 2}
if os.environ.get("FAKE_PAIRS") == "1":
    # Per-pair results as a run with the collection stage writes them: model m's pairs score
    # correct = 10 - k - (position of m in id order) of 10 judged, 12 landmarks.
    ids = sorted(m["id"] for m in config["models"])
    summary["method"] = "collection_consistency"
    summary["methods"] = {}
    with open(os.path.join(out, "models.json"), "w") as f:
        json.dump([{"id": i, "class": "ball", "landmarks": 2,
                    "labelled_features": 2 - (n + k) % 2}
                   for n, i in enumerate(ids)], f)
    pairs = [{"a": a, "b": b, "scored": True,
              "counts": {"correct": 10 - k - ids.index(a), "judged": 10, "ground_truth": 12,
                         "returned": 11}}
             for x, a in enumerate(ids) for b in ids[x + 1:]]
    with open(os.path.join(out, "collection.json"), "w") as f:
        json.dump({"pairs": pairs}, f)
with open(os.path.join(out, "summary.json"), "w") as f:
    json.dump(summary, f)
'''


@unittest.skipIf(TOOL is None, SKIP_REASON)
class RobustnessDriver(unittest.TestCase):
    def setUp(self):
        self.temp = tempfile.TemporaryDirectory()
        self.dir = self.temp.name
        vertices, faces = icosphere(3)
        os.makedirs(os.path.join(self.dir, "set"))
        marks = {"format": "evbatch.landmarks.v1", "model": "", "landmarks": [
            {"name": "head_junction", "kind": "junction", "point": [0, 0, 0.6]},
            {"name": "front_junction", "kind": "junction", "point": [0, 0, -0.4]}]}
        models = []
        for i, name in enumerate(("a", "b")):
            write_off(os.path.join(self.dir, "set", name + ".off"),
                      [(x * (1 + i), y, z) for x, y, z in vertices], faces)
            marks["model"] = name
            with open(os.path.join(self.dir, "set", name + ".landmarks.json"), "w") as f:
                json.dump(marks, f)
            models.append({"id": name, "mesh": f"set/{name}.off",
                           "landmarks": f"set/{name}.landmarks.json", "class": "ball"})
        self.config = os.path.join(self.dir, "config.json")
        with open(self.config, "w") as f:
            json.dump({"name": "ball-set", "models": models, "pairs": "all",
                       "output_dir": "out", "cache_dir": "cache", "eval": {"tau": 0.1}}, f)
        self.fake = os.path.join(self.dir, "fake-evbatch")
        with open(self.fake, "w") as f:
            f.write(FAKE_EVBATCH)
        os.chmod(self.fake, 0o755)

    def tearDown(self):
        self.temp.cleanup()

    def run_driver(self, out, *extra, env=None):
        command = [sys.executable, DRIVER, "--config", self.config, "--out", out,
                   "--evbatch", self.fake, "--tool", TOOL, "--threads", "2",
                   "--variants", "noise,rotated_scaled,holes", *extra]
        return subprocess.run(command, capture_output=True, text=True,
                              env={**os.environ, **(env or {})})

    def test_writes_deterministic_report_and_variant_sets(self):
        outs = [os.path.join(self.dir, "r1"), os.path.join(self.dir, "r2")]
        for out in outs:
            result = self.run_driver(out, "--seed", "5")
            self.assertEqual(result.returncode, 0, result.stderr)
        for name in ("robustness.json", "robustness.md", "variants/holes/meshes/a.off",
                     "variants/rotated_scaled/landmarks/b.landmarks.json"):
            with open(os.path.join(outs[0], name), "rb") as a, \
                    open(os.path.join(outs[1], name), "rb") as b:
                self.assertEqual(a.read(), b.read(), name)
        with open(os.path.join(outs[0], "robustness.json")) as f:
            report = json.load(f)
        self.assertEqual(list(report), ["clean", "variants", "variants_mean", "goal", "seed"])
        for key in ("precision", "recall", "coverage", "labelled_per_model"):
            self.assertAlmostEqual(report["variants_mean"][key],
                                   sum(r[key] for r in report["variants"].values()) / 3,
                                   places=12, msg=key)
        self.assertEqual(report["seed"], 5)
        self.assertEqual(report["clean"], {"precision": 0.9, "recall": 0.85, "coverage": 1.0,
                                           "labelled_per_model": 4.0})
        self.assertEqual(list(report["variants"]), ["noise", "rotated_scaled", "holes"])
        for row in report["variants"].values():
            self.assertEqual(list(row), ["precision", "recall", "coverage", "labelled_per_model",
                                         "d_precision", "d_recall", "d_labelled_per_model",
                                         "failed_models", "pass"])
            self.assertAlmostEqual(row["d_precision"], row["precision"] - 0.9, places=8)
            self.assertEqual(row["pass"], abs(row["d_precision"]) <= 0.03
                             and abs(row["d_recall"]) <= 0.03
                             and abs(row["d_labelled_per_model"]) <= 0.2)
        with open(os.path.join(outs[0], "variants", "holes", "config.json")) as f:
            config = json.load(f)
        self.assertEqual(config["output_dir"], "out")
        self.assertEqual(config["cache_dir"], os.path.join("..", "..", "cache"))
        self.assertEqual(config["eval"], {"tau": 0.1})
        self.assertEqual(config["models"][0], {"id": "a", "mesh": "meshes/a.off",
                                               "landmarks": "landmarks/a.landmarks.json",
                                               "class": "ball"})
        with open(os.path.join(outs[0], "robustness.md")) as f:
            table = f.read()
        self.assertIn("| clean | 0.900 | 0.850 | 1.000 | 4.00 |", table)
        self.assertIn("| mean of the variants | ", table)
        # A second run reuses the variant meshes.
        result = self.run_driver(outs[0], "--seed", "5")
        self.assertIn("(2 reused)", result.stderr)
        result = self.run_driver(outs[0], "--seed", "6")
        self.assertIn("(0 reused)", result.stderr)

    def test_set_options_reach_every_run_clean_included(self):
        out = os.path.join(self.dir, "r")
        options = {"skeleton": {"consensus_runs": 3}, "eval": {"tau": 0.2}}
        result = self.run_driver(out, "--set", json.dumps(options))
        self.assertEqual(result.returncode, 0, result.stderr)
        with open(os.path.join(out, "clean", "config.json")) as f:
            clean = json.load(f)
        self.assertEqual(clean["skeleton"], {"consensus_runs": 3})
        self.assertEqual(clean["eval"], {"tau": 0.2})  # merged member by member
        self.assertEqual(clean["models"][0]["mesh"], os.path.join(self.dir, "set", "a.off"))
        with open(os.path.join(out, "variants", "noise", "config.json")) as f:
            variant = json.load(f)
        self.assertEqual(variant["skeleton"], {"consensus_runs": 3})
        with open(os.path.join(out, "robustness.json")) as f:
            report = json.load(f)
        self.assertEqual(report["set"], options)
        with open(os.path.join(out, "robustness.md")) as f:
            self.assertIn('set {"eval": {"tau": 0.2}, "skeleton": {"consensus_runs": 3}}', f.read())
        for bad in ("[1]", "{nope"):
            with self.subTest(set=bad):
                result = self.run_driver(os.path.join(self.dir, "bad"), "--set", bad)
                self.assertEqual(result.returncode, 2)
                self.assertIn("--set", result.stderr)

    def test_halves_are_reported_when_the_runs_keep_per_pair_results(self):
        # Four models: half A = a, c (even positions in id order), half B = b, d.
        with open(self.config) as f:
            config = json.load(f)
        vertices, faces = icosphere(2)
        for name in ("c", "d"):
            write_off(os.path.join(self.dir, "set", name + ".off"), vertices, faces)
            config["models"].append({"id": name, "mesh": f"set/{name}.off", "class": "ball"})
        with open(self.config, "w") as f:
            json.dump(config, f)
        out = os.path.join(self.dir, "r")
        result = self.run_driver(out, env={"FAKE_PAIRS": "1"})
        self.assertEqual(result.returncode, 0, result.stderr)
        with open(os.path.join(out, "robustness.json")) as f:
            report = json.load(f)
        self.assertEqual(list(report),
                         ["clean", "variants", "variants_mean", "goal", "seed", "halves"])
        # The clean set (k = 0): half A is the pair (a, c), correct 10 of 10; half B (b, d), 9.
        # Labelled features per model (the stand-in's models.json): a 2, b 1, c 2, d 1.
        clean = report["halves"]["clean"]
        self.assertEqual(clean["A"], {"pairs": 1, "precision": 1.0, "recall": 10 / 12,
                                      "labelled_per_model": 2.0})
        self.assertEqual(clean["B"], {"pairs": 1, "precision": 0.9, "recall": 9 / 12,
                                      "labelled_per_model": 1.0})
        self.assertEqual(list(report["halves"]["variants"]), ["noise", "rotated_scaled", "holes"])
        for variant, row in report["halves"]["variants"].items():
            for name in ("A", "B"):
                h = row[name]
                self.assertAlmostEqual(h["d_precision"], h["precision"] - clean[name]["precision"],
                                       places=8, msg=variant)
                self.assertEqual(h["pass"], abs(h["d_precision"]) <= 0.03
                                 and abs(h["d_recall"]) <= 0.03
                                 and abs(h["d_labelled_per_model"]) <= 0.2, variant)
        with open(os.path.join(out, "robustness.md")) as f:
            table = f.read()
        self.assertIn("| clean | 1.000 | 0.833 |  |  |  |  | 0.900 | 0.750 |", table)
        passed = {n: sum(r[n]["pass"] for r in report["halves"]["variants"].values())
                  for n in ("A", "B")}
        self.assertIn(f"Within the goal: half A {passed['A']} of 3, half B {passed['B']} of 3",
                      table)
        # Without per-pair results (the other tests' stand-in) there is no "halves" entry.
        result = self.run_driver(os.path.join(self.dir, "plain"))
        self.assertEqual(result.returncode, 0, result.stderr)
        with open(os.path.join(self.dir, "plain", "robustness.json")) as f:
            self.assertNotIn("halves", json.load(f))

    def test_draws_rerun_the_clean_set_at_the_next_listings(self):
        out = os.path.join(self.dir, "r")
        options = {"skeleton": {"listing": 4}}
        result = self.run_driver(out, "--draws", "2", "--set", json.dumps(options))
        self.assertEqual(result.returncode, 0, result.stderr)
        for listing in (5, 6):
            with open(os.path.join(out, "draws", f"listing-{listing}", "config.json")) as f:
                config = json.load(f)
            self.assertEqual(config["skeleton"], {"listing": listing})
            self.assertEqual(config["name"], f"ball-set-listing-{listing}")
            self.assertEqual(config["models"][0]["mesh"], os.path.join(self.dir, "set", "a.off"))
            self.assertTrue(os.path.isfile(
                os.path.join(out, "draws", f"listing-{listing}", "out", "summary.json")))
        with open(os.path.join(out, "robustness.json")) as f:
            report = json.load(f)
        draws = report["draws"]
        self.assertEqual(draws["listings"], [5, 6])
        self.assertEqual(list(draws["runs"]), ["5", "6"])
        for row in draws["runs"].values():
            # The stand-in's figures depend on the config's name: the clean run's are 0.9 / 0.85.
            self.assertAlmostEqual(row["d_precision"], row["precision"] - 0.9, places=8)
            self.assertEqual(row["pass"], abs(row["d_precision"]) <= 0.03
                             and abs(row["d_recall"]) <= 0.03
                             and abs(row["d_labelled_per_model"]) <= 0.2)
        for key in ("precision", "recall", "labelled_per_model"):
            self.assertEqual(draws["max_abs_d"][key],
                             max(abs(r[f"d_{key}"]) for r in draws["runs"].values()), key)
        self.assertNotEqual(draws["max_abs_d"]["precision"], 0)
        with open(os.path.join(out, "robustness.md")) as f:
            table = f.read()
        self.assertIn("| listing | precision | recall |", table)
        self.assertIn("| 5 | ", table)
        self.assertIn(f"Largest |d| of a redraw: dP {draws['max_abs_d']['precision']:.3f}", table)
        # With consensus runs the redraws step by their number: listings 4-6 are the clean run's.
        out = os.path.join(self.dir, "c")
        options = {"skeleton": {"listing": 4, "consensus_runs": 3}}
        result = self.run_driver(out, "--draws", "2", "--set", json.dumps(options))
        self.assertEqual(result.returncode, 0, result.stderr)
        with open(os.path.join(out, "robustness.json")) as f:
            self.assertEqual(json.load(f)["draws"]["listings"], [7, 10])
        # Without --draws there is no "draws" entry; out-of-range counts are refused.
        result = self.run_driver(os.path.join(self.dir, "plain"))
        self.assertEqual(result.returncode, 0, result.stderr)
        with open(os.path.join(self.dir, "plain", "robustness.json")) as f:
            self.assertNotIn("draws", json.load(f))
        for bad in ("-1", "10"):
            result = self.run_driver(os.path.join(self.dir, "bad"), "--draws", bad)
            self.assertEqual(result.returncode, 2)
            self.assertIn("--draws", result.stderr)
        # Listings evbatch would refuse, and bad skeleton options, are refused before any run.
        for options, message in (({"skeleton": {"listing": 999999}}, "above evbatch's 1000000"),
                                 ({"skeleton": {"consensus_runs": 0}}, "skeleton.consensus_runs"),
                                 ({"skeleton": {"listing": "1"}}, "skeleton.listing")):
            with self.subTest(options=options):
                out = os.path.join(self.dir, "refused")
                result = self.run_driver(out, "--draws", "2", "--set", json.dumps(options))
                self.assertEqual(result.returncode, 2, result.stderr)
                self.assertIn(message, result.stderr)
                self.assertFalse(os.path.exists(os.path.join(out, "clean")))

    def test_missing_coverage_fails_clearly(self):
        result = self.run_driver(os.path.join(self.dir, "r"), env={"FAKE_NO_COVERAGE": "1"})
        self.assertEqual(result.returncode, 1)
        self.assertIn("\"coverage\"", result.stderr)

    def test_bad_arguments_exit_2(self):
        out = os.path.join(self.dir, "r")
        self.assertEqual(self.run_driver(out, "--variants", "melted").returncode, 2)
        result = subprocess.run([sys.executable, DRIVER, "--config", self.config, "--out", out,
                                 "--evbatch", os.path.join(self.dir, "nope"), "--tool", TOOL],
                                capture_output=True, text=True)
        self.assertEqual(result.returncode, 2)
        self.assertIn("scripts/build.sh", result.stderr)


if __name__ == "__main__":
    unittest.main()
