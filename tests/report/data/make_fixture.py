#!/usr/bin/env python3
"""Builds tests/report/data/run/ from a real zoo run (build/pipeline/evbatch --config configs/zoo.json
--out DIR): four models, three pair files, their skeletons without node_vertices and with rounded
coordinates, to keep the fixture small. No meshes are copied. Usage: make_fixture.py DIR"""
import json, os, shutil, sys

MODELS = ["bear", "bull", "cow", "diplodocus"]
PAIRS = ["bear__cow", "bull__cow", "bull__diplodocus"]

def rounded(value):
    if isinstance(value, float):
        return round(value, 5)
    if isinstance(value, list):
        return [rounded(v) for v in value]
    if isinstance(value, dict):
        return {k: rounded(v) for k, v in value.items()}
    return value

run = sys.argv[1]
out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "run")
shutil.rmtree(out, ignore_errors=True)
os.makedirs(os.path.join(out, "pairs"))
os.makedirs(os.path.join(out, "skeletons"))
shutil.copy(os.path.join(run, "summary.json"), out)
models = [m for m in json.load(open(os.path.join(run, "models.json"))) if m["id"] in MODELS]
for m in models:
    m["mesh"] = os.path.basename(m["mesh"])  # no absolute paths of the machine that made it
json.dump(models, open(os.path.join(out, "models.json"), "w"), indent=1)
for p in PAIRS:
    json.dump(rounded(json.load(open(os.path.join(run, "pairs", p + ".json")))),
              open(os.path.join(out, "pairs", p + ".json"), "w"), indent=1)
for m in MODELS:
    skeleton = json.load(open(os.path.join(run, "skeletons", m + ".json")))
    skeleton["skeleton"]["node_vertices"] = []
    json.dump(rounded(skeleton), open(os.path.join(out, "skeletons", m + ".json"), "w"))
