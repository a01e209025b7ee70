#!/usr/bin/env python3
"""Tests of scripts/augment-zoo on a stick model written here (a body segment along x and a leg
along -y, as points on a polyline; the faces do not matter to the script): the same seed gives
the same bytes; the limb map stretches and bends the leg but leaves its root and the body where
the rigid part alone puts them; landmarks move with the mesh; bad limb options are refused.

Run: python3 scripts/tests/test_augment_zoo.py   (exit status 0 when all pass)
"""

import json
import math
import os
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
AUGMENT = os.path.join(ROOT, "scripts", "augment-zoo")

# Body: x from -1 to 1 at y = 0 (21 points); leg: y from 0 down to -1 at x = 1 (points 21-30).
BODY = [(-1.0 + 0.1 * i, 0.0, 0.0) for i in range(21)]
LEG = [(1.0, -0.1 * i, 0.0) for i in range(1, 11)]
VERTICES = BODY + LEG
TIP = len(VERTICES) - 1


def read_off_vertices(path):
    with open(path) as f:
        lines = [l.split() for l in f if l.strip()]
    n = int(lines[1][0])
    return [tuple(float(c) for c in l[:3]) for l in lines[2:2 + n]]


def distance(a, b):
    return math.sqrt(sum((a[k] - b[k]) ** 2 for k in range(3)))


class AugmentZooTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = self.tmp.name
        with open(os.path.join(self.dir, "stick.off"), "w") as f:
            f.write(f"OFF\n{len(VERTICES)} {len(VERTICES) - 2} 0\n")
            f.writelines(f"{x} {y} {z}\n" for x, y, z in VERTICES)
            f.writelines(f"3 {i} {i + 1} {i + 2}\n" for i in range(len(VERTICES) - 2))
        with open(os.path.join(self.dir, "stick.landmarks.json"), "w") as f:
            json.dump({"format": "evbatch.landmarks.v1", "model": "stick", "landmarks": [
                {"name": "foot", "kind": "terminal", "vertex": TIP},
                {"name": "hip", "kind": "junction", "point": [1.0, 0.0, 0.0]}]}, f)
        self.config = os.path.join(self.dir, "source.json")
        with open(self.config, "w") as f:
            json.dump({"name": "stick", "models": [{"id": "stick", "mesh": "stick.off",
                                                    "landmarks": "stick.landmarks.json",
                                                    "class": "toy"}]}, f)

    def tearDown(self):
        self.tmp.cleanup()

    def augment(self, out, *options):
        return subprocess.run([sys.executable, AUGMENT, "--config", self.config, "--count", "3",
                               "--seed", "7", "--noise", "0", "--out", os.path.join(self.dir, out),
                               *options], capture_output=True, text=True)

    def files(self, out):
        root = os.path.join(self.dir, out)
        contents = {}
        for folder, _, names in os.walk(root):
            for name in names:
                with open(os.path.join(folder, name), "rb") as f:
                    contents[os.path.relpath(os.path.join(folder, name), root)] = f.read()
        return contents

    def test_same_seed_same_bytes(self):
        self.assertEqual(self.augment("a").returncode, 0)
        self.assertEqual(self.augment("b").returncode, 0)
        self.assertEqual(self.files("a"), self.files("b"))
        self.assertEqual(len(self.files("a")), 7)  # 3 meshes, 3 landmark files, config.json

    def test_limbs_move_and_the_body_stays(self):
        self.assertEqual(self.augment("rigid", "--limb-scale", "0", "--limb-bend", "0").returncode, 0)
        result = self.augment("limbs", "--limb-scale", "0.3", "--limb-bend", "40")
        self.assertEqual(result.returncode, 0, result.stderr)
        changed = 0
        for i in range(3):
            name = f"stick-aug{i:03d}"
            rigid = read_off_vertices(os.path.join(self.dir, "rigid", "meshes", name + ".off"))
            limbs = read_off_vertices(os.path.join(self.dir, "limbs", "meshes", name + ".off"))
            # The rigid part is the same draw in both: the body and the leg's root (u <= 0.2) are
            # where the rigid map alone puts them.
            for k in list(range(21)) + [21, 22]:
                self.assertLess(distance(rigid[k], limbs[k]), 1e-6, (name, k))
            # The tip moved: the leg is stretched and bent; its length from the hip changes by
            # the stretch only (a rotation about a point on the leg keeps distances to it).
            if distance(rigid[TIP], limbs[TIP]) > 1e-3:
                changed += 1
            with open(os.path.join(self.dir, "limbs", "landmarks", name + ".landmarks.json")) as f:
                truth = json.load(f)
            hip = next(l for l in truth["landmarks"] if l["name"] == "hip")["point"]
            with open(os.path.join(self.dir, "rigid", "landmarks", name + ".landmarks.json")) as f:
                rigid_hip = next(l for l in json.load(f)["landmarks"] if l["name"] == "hip")["point"]
            self.assertLess(distance(hip, rigid_hip), 1e-6)  # the root does not move
            self.assertIn("limbs foot x", truth["source"])
        self.assertEqual(changed, 3)

    def test_bad_limb_options_are_refused(self):
        for option, value in (("--limb-scale", "1.5"), ("--limb-bend", "120"), ("--limb-scale", "-1")):
            result = self.augment("bad", option, value)
            self.assertNotEqual(result.returncode, 0, option)
            self.assertIn("--limb-", result.stderr)


if __name__ == "__main__":
    unittest.main()
