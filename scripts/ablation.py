#!/usr/bin/env python3
"""Reruns evbatch on a config with option variants and tabulates pooled precision/recall.

  scripts/ablation.py --config configs/smal_r.json --variants scripts/ablation_variants.json \
      [--evbatch build/pipeline/evbatch] [--out out/ablation] [--markdown docs/ablation.md]

Each variant is {"name": ..., "description": ..., "set": {"matching": {...}, "skeleton": {...}}}:
its "set" is merged into the config. Reported per variant: pooled figures over all pairs, per
family (pairs within one class), and over two disjoint halves of the models (even / odd index in
id order) so that a change tuned on one half can be confirmed on the other. Standard library only.
"""
import argparse
import copy
import json
import os
import subprocess
import sys


def merge(base, extra):
    for key, value in extra.items():
        if isinstance(value, dict) and isinstance(base.get(key), dict):
            merge(base[key], value)
        else:
            base[key] = value
    return base


def ratio(a, b):
    return a / b if b else float("nan")


def pooled(pairs):
    c = j = g = r = 0
    for p in pairs:
        k = p["counts"]
        c += k["correct"]; j += k["judged"]; g += k["ground_truth"]; r += k["returned"]
    return {"pairs": len(pairs), "precision": ratio(c, j), "recall": ratio(c, g),
            "strict_precision": ratio(c, r), "correct": c, "judged": j, "ground_truth": g}


def analyse(out_dir, method="electors_voting"):
    summary = json.load(open(os.path.join(out_dir, "summary.json")))
    models = json.load(open(os.path.join(out_dir, "models.json")))
    ids = sorted(m["id"] for m in models)
    half = {i: n % 2 for n, i in enumerate(ids)}
    klass = {m["id"]: m["class"] for m in models}
    rows = []
    method = summary.get("method", method)  # the method behind the run's top-level figures
    if method == "collection_consistency":
        for d in json.load(open(os.path.join(out_dir, "collection.json")))["pairs"]:
            if d["scored"]:
                rows.append({"a": d["a"], "b": d["b"], "counts": d["counts"]})
    else:
        pair_dir = os.path.join(out_dir, "pairs")
        for name in sorted(os.listdir(pair_dir)):
            d = json.load(open(os.path.join(pair_dir, name)))
            m = d["methods"].get(method)
            if not d["scored"] or m is None:
                continue
            rows.append({"a": d["a"]["id"], "b": d["b"]["id"], "counts": m["counts"]})
    result = {"all": pooled(rows), "method": method,
              "summary": {k: summary[k] for k in ("precision", "recall")}}
    for h in (0, 1):
        result["half%d" % h] = pooled([p for p in rows if half[p["a"]] == h and half[p["b"]] == h])
    families = sorted(set(klass.values()))
    result["families"] = {f: pooled([p for p in rows if klass[p["a"]] == f and klass[p["b"]] == f])
                          for f in families}
    result["methods"] = {k: {"precision": v["precision"], "recall": v["recall"]}
                         for k, v in summary["methods"].items()}
    return result


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--config", required=True)
    ap.add_argument("--variants", required=True)
    ap.add_argument("--evbatch", default="build/pipeline/evbatch")
    ap.add_argument("--out", default="out/ablation")
    ap.add_argument("--markdown", default="")
    ap.add_argument("--only", default="", help="comma-separated variant names")
    ap.add_argument("--threads", default="2")
    args = ap.parse_args()

    config_dir = os.path.dirname(os.path.abspath(args.config))
    base = json.load(open(args.config))
    for m in base["models"]:
        for key in ("mesh", "landmarks", "glob"):
            if key in m:
                m[key] = os.path.normpath(os.path.join(config_dir, m[key]))
    base["cache_dir"] = os.path.normpath(os.path.join(config_dir, base.get("cache_dir", "../cache")))
    variants = json.load(open(args.variants))
    if args.only:
        wanted = set(args.only.split(","))
        variants = [v for v in variants if v["name"] in wanted]
    os.makedirs(args.out, exist_ok=True)
    results = []
    for v in variants:
        config = merge(copy.deepcopy(base), copy.deepcopy(v.get("set", {})))
        out_dir = os.path.abspath(os.path.join(args.out, v["name"]))
        config["output_dir"] = out_dir
        path = os.path.join(args.out, v["name"] + ".config.json")
        json.dump(config, open(path, "w"), indent=1)
        print("variant %s ..." % v["name"], file=sys.stderr, flush=True)
        subprocess.run([args.evbatch, "--config", path, "--quiet", "--threads", args.threads], check=True)
        r = analyse(out_dir)
        r["name"], r["description"] = v["name"], v.get("description", "")
        results.append(r)
        a = r["all"]
        print("  %-28s P %.3f R %.3f | half0 P %.3f R %.3f | half1 P %.3f R %.3f" % (
            v["name"], a["precision"], a["recall"], r["half0"]["precision"], r["half0"]["recall"],
            r["half1"]["precision"], r["half1"]["recall"]), file=sys.stderr, flush=True)
    lines = ["# Ablation: %s" % base.get("name", args.config), "",
             "Made by `scripts/ablation.py --config %s --variants %s`. Pooled precision/recall "
             "over all scored pairs of the run's final answer (the collection stage's when it is on, "
             "else electors voting's; the next column is electors voting's own, pair by pair); half A / half B: pairs within the models at "
             "even / odd positions in id order (two disjoint halves, neither used for tuning "
             "alone); then the baselines on the same run, and per family (pairs within one class; "
             "pair counts in brackets)." % (args.config, args.variants), "",
             "| variant | change | precision | recall | electors voting P/R | half A P/R | half B P/R | best elector P/R | assignment P/R |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    f3 = lambda x: "%.3f" % x
    for r in results:
        m = r["methods"]
        pr = lambda k: "%s/%s" % (f3(m[k]["precision"] or 0), f3(m[k]["recall"] or 0)) if k in m else "-"
        lines.append("| %s | %s | %s | %s | %s | %s/%s | %s/%s | %s | %s |" % (
            r["name"], r["description"], f3(r["all"]["precision"]), f3(r["all"]["recall"]),
            pr("electors_voting"),
            f3(r["half0"]["precision"]), f3(r["half0"]["recall"]), f3(r["half1"]["precision"]),
            f3(r["half1"]["recall"]), pr("best_elector"), pr("assignment")))
    families = sorted(results[0]["families"]) if results else []
    lines += ["", "| variant | " + " | ".join(families) + " |", "| --- |" + " --- |" * len(families)]
    for r in results:
        lines.append("| %s | %s |" % (r["name"], " | ".join(
            "%s/%s (%d)" % (f3(r["families"][f]["precision"]), f3(r["families"][f]["recall"]),
                            r["families"][f]["pairs"]) for f in families)))
    text = "\n".join(lines) + "\n"
    print(text)
    if args.markdown:
        open(args.markdown, "w").write(text)
    json.dump(results, open(os.path.join(args.out, "results.json"), "w"), indent=1)


if __name__ == "__main__":
    main()
