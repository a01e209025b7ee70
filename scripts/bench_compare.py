#!/usr/bin/env python3
"""Performance records for evbatch (docs/performance.md): build one, compare two.

A record is one JSON object (format "evbatch.bench_record", version 1):

  {"format": "evbatch.bench_record", "version": 1,
   "commit": "<sha>", "dirty": false, "date": "<UTC ISO 8601>",
   "machine": {"nproc": 2, "cpu_model": "...", "memory_bytes": 0, "hostname": "..."},
   "figures": {
     "<name>": {"median": 1.23, "unit": "ms", "better": "lower" | "higher",
                "repetitions": 5, "min": 1.2, "max": 1.3, "stddev": 0.01,
                "counters": {"electors": 4711, ...}},   # optional: the work measured
     ...}}

Subcommands:
  make-record  --benchmark-json FILE [--zoo-json FILE] --commit SHA [--dirty] --out FILE
               Google Benchmark JSON (with repetitions, not aggregates only) -> figures
               "bench/<benchmark name>" (median cpu_time); the zoo JSON written by
               scripts/nightly-bench contributes its figures unchanged.
  zoo-figures  --runs FILE.jsonl --out FILE
               One line per pipeline run: {"label": "cold" | "threads_<n>", "wall_seconds",
               "summary": "<out>/summary.json"} -> figures "zoo/<label>/wall_seconds" (lower is
               better), "zoo/<label>/pairs_per_second" (pairs matched / wall, higher is
               better) and "zoo/<label>/matching_cpu_seconds" (the summary's summed per-pair
               matching time).
  compare      --baseline FILE --current FILE [--margin 0.10]
               Prints each common figure's ratio current/baseline; a figure is a regression when
               it got worse by more than the margin (lower-is-better: ratio > 1 + margin;
               higher-is-better: ratio < 1 / (1 + margin)). Exit status 1 when any figure
               regressed, 0 otherwise, 2 on unusable input.

Only the standard library is used, so any python3 >= 3.8 runs it.
"""

import argparse
import json
import math
import os
import platform
import socket
import statistics
import sys
from datetime import datetime, timezone

RECORD_FORMAT = "evbatch.bench_record"
RECORD_VERSION = 1
TIME_UNITS_TO_MS = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}
# Counters that describe the work done, not its speed: when they differ between two records the
# comparison says so (a changed tree makes the times incomparable, not necessarily regressed).
WORK_COUNTERS = ("electors", "tree_nodes", "features_p", "features_q", "skeleton_nodes",
                 "vertices", "pairs")


class RecordError(Exception):
    """An input file is not what it should be; the message names it."""


def summarise(values, unit, better, counters=None):
    """One figure from repeated measurements: median and spread."""
    if not values:
        raise ValueError("summarise: no values")
    if better not in ("lower", "higher"):
        raise ValueError("summarise: better must be 'lower' or 'higher'")
    figure = {
        "median": statistics.median(values),
        "unit": unit,
        "better": better,
        "repetitions": len(values),
        "min": min(values),
        "max": max(values),
        "stddev": statistics.stdev(values) if len(values) > 1 else 0.0,
    }
    if counters:
        figure["counters"] = counters
    return figure


def figures_from_benchmark_json(data, source="<benchmark json>"):
    """Google Benchmark JSON -> {"bench/<name>": figure} with cpu_time medians in ms."""
    if not isinstance(data, dict) or not isinstance(data.get("benchmarks"), list):
        raise RecordError(f"{source}: not Google Benchmark JSON (no 'benchmarks' list)")
    runs = {}
    for entry in data["benchmarks"]:
        if entry.get("run_type", "iteration") != "iteration":
            continue  # aggregates (mean, median, stddev, cv) are recomputed from the runs
        if entry.get("error_occurred"):
            continue  # a case that skipped itself (SkipWithError) has no time
        name = entry.get("run_name", entry.get("name"))
        unit = entry.get("time_unit", "ns")
        if unit not in TIME_UNITS_TO_MS:
            raise RecordError(f"{source}: {name}: unknown time unit {unit!r}")
        try:
            cpu_ms = float(entry["cpu_time"]) * TIME_UNITS_TO_MS[unit]
        except (KeyError, TypeError, ValueError):
            raise RecordError(f"{source}: {name}: no numeric cpu_time") from None
        run = runs.setdefault(name, {"times": [], "counters": {}})
        run["times"].append(cpu_ms)
        for counter in WORK_COUNTERS + ("peak_heap_bytes", "pairs_matched", "deepest_level",
                                        "features", "skeletonised_vertices", "wrapped"):
            if counter in entry:
                run["counters"][counter] = entry[counter]
    return {"bench/" + name: summarise(run["times"], "ms", "lower", run["counters"])
            for name, run in sorted(runs.items())}


def zoo_figures(runs):
    """runs: [{"label", "wall_seconds", "summary": {summary.json contents}}] -> figures."""
    by_label = {}
    for run in runs:
        label = run["label"]
        wall = float(run["wall_seconds"])
        summary = run["summary"]
        if not wall > 0:
            raise RecordError(f"zoo run {label!r}: wall_seconds must be > 0")
        pairs = summary.get("pairs_matched", summary.get("pairs"))
        if not isinstance(pairs, int):
            raise RecordError(f"zoo run {label!r}: summary has no pairs_matched count")
        entry = by_label.setdefault(label, {"wall": [], "pps": [], "match": [], "pairs": pairs,
                                            "threads": summary.get("threads")})
        entry["wall"].append(wall)
        entry["pps"].append(pairs / wall)
        matching = summary.get("timings_seconds", {}).get("matching")
        if isinstance(matching, (int, float)):
            entry["match"].append(float(matching))
    figures = {}
    for label, entry in sorted(by_label.items()):
        counters = {"pairs": entry["pairs"], "threads": entry["threads"]}
        figures[f"zoo/{label}/wall_seconds"] = summarise(entry["wall"], "s", "lower", counters)
        figures[f"zoo/{label}/pairs_per_second"] = summarise(entry["pps"], "pairs/s", "higher",
                                                             counters)
        if entry["match"]:
            figures[f"zoo/{label}/matching_cpu_seconds"] = summarise(entry["match"], "s",
                                                                     "lower", counters)
    return figures


def machine_description():
    memory = 0
    try:
        memory = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        pass
    cpu_model = platform.processor() or ""
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as cpuinfo:
            for line in cpuinfo:
                if line.startswith("model name"):
                    cpu_model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return {"nproc": os.cpu_count() or 0, "cpu_model": cpu_model, "memory_bytes": memory,
            "hostname": socket.gethostname(), "system": platform.platform()}


def make_record(figures, commit, dirty=False, machine=None, date=None):
    return {
        "format": RECORD_FORMAT,
        "version": RECORD_VERSION,
        "commit": commit,
        "dirty": bool(dirty),
        "date": date or datetime.now(timezone.utc).replace(microsecond=0).isoformat(),
        "machine": machine if machine is not None else machine_description(),
        "figures": figures,
    }


def validate_record(record, source="<record>"):
    if not isinstance(record, dict) or record.get("format") != RECORD_FORMAT:
        raise RecordError(f"{source}: not an {RECORD_FORMAT} record")
    if record.get("version") != RECORD_VERSION:
        raise RecordError(f"{source}: record version {record.get('version')!r}, "
                          f"expected {RECORD_VERSION}")
    figures = record.get("figures")
    if not isinstance(figures, dict):
        raise RecordError(f"{source}: no 'figures' object")
    for name, figure in figures.items():
        median = figure.get("median") if isinstance(figure, dict) else None
        if not isinstance(median, (int, float)) or not math.isfinite(median) or median < 0:
            raise RecordError(f"{source}: figure {name!r}: median must be a finite number >= 0")
        if figure.get("better") not in ("lower", "higher"):
            raise RecordError(f"{source}: figure {name!r}: 'better' must be 'lower' or 'higher'")
    return record


def compare_records(baseline, current, margin):
    """Returns a list of rows, one per figure in either record:
    {"name", "status": "ok" | "regression" | "improvement" | "new" | "missing",
     "baseline", "current", "ratio", "unit", "work_changed": [counter, ...]}."""
    if not margin >= 0:
        raise ValueError("margin must be >= 0")
    rows = []
    base_figures = baseline["figures"]
    cur_figures = current["figures"]
    for name in sorted(set(base_figures) | set(cur_figures)):
        base = base_figures.get(name)
        cur = cur_figures.get(name)
        row = {"name": name, "baseline": base and base["median"], "current": cur and cur["median"],
               "ratio": None, "unit": (cur or base).get("unit", ""), "work_changed": []}
        if base is None or cur is None:
            row["status"] = "new" if base is None else "missing"
            rows.append(row)
            continue
        better = cur["better"]
        b, c = float(base["median"]), float(cur["median"])
        if b == 0.0:
            ratio = 1.0 if c == 0.0 else math.inf
        else:
            ratio = c / b
        row["ratio"] = ratio
        # How much worse: > 1 is worse whichever direction is better.
        if better == "lower":
            worse = ratio
        else:
            worse = math.inf if ratio == 0.0 else 1.0 / ratio
        if worse > 1.0 + margin:
            row["status"] = "regression"
        elif worse < 1.0 / (1.0 + margin):
            row["status"] = "improvement"
        else:
            row["status"] = "ok"
        base_counters = base.get("counters", {})
        cur_counters = cur.get("counters", {})
        row["work_changed"] = [k for k in WORK_COUNTERS
                               if k in base_counters and k in cur_counters
                               and base_counters[k] != cur_counters[k]]
        rows.append(row)
    return rows


def format_rows(rows, margin):
    lines = []
    width = max([len(r["name"]) for r in rows] + [6])
    lines.append(f"{'figure':<{width}}  {'baseline':>12}  {'current':>12}  {'ratio':>7}  status")
    for r in rows:
        def number(value):
            return "-" if value is None else f"{value:.4g}"
        ratio = "-" if r["ratio"] is None else f"{r['ratio']:.3f}"
        status = r["status"].upper() if r["status"] == "regression" else r["status"]
        if r["work_changed"]:
            status += " (work changed: " + ", ".join(r["work_changed"]) + ")"
        lines.append(f"{r['name']:<{width}}  {number(r['baseline']):>12}  "
                     f"{number(r['current']):>12}  {ratio:>7}  {status} {r['unit']}")
    regressions = [r for r in rows if r["status"] == "regression"]
    lines.append(f"{len(regressions)} regression(s) beyond {100 * margin:.0f}% "
                 f"of {sum(1 for r in rows if r['ratio'] is not None)} compared figure(s)")
    return "\n".join(lines)


def load_json(path):
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except OSError as e:
        raise RecordError(f"{path}: cannot read: {e.strerror}") from None
    except json.JSONDecodeError as e:
        raise RecordError(f"{path}: invalid JSON: {e}") from None


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    mk = sub.add_parser("make-record", help="assemble a record")
    mk.add_argument("--benchmark-json", required=True)
    mk.add_argument("--zoo-json", help="figures measured by scripts/nightly-bench")
    mk.add_argument("--commit", required=True)
    mk.add_argument("--dirty", action="store_true")
    mk.add_argument("--out", required=True)
    zoo = sub.add_parser("zoo-figures", help="figures from timed pipeline runs")
    zoo.add_argument("--runs", required=True)
    zoo.add_argument("--out", required=True)
    cmp_ = sub.add_parser("compare", help="compare a record with a baseline")
    cmp_.add_argument("--baseline", required=True)
    cmp_.add_argument("--current", required=True)
    cmp_.add_argument("--margin", type=float, default=0.10,
                      help="allowed relative slowdown before a figure is flagged (default 0.10)")
    args = parser.parse_args(argv)
    try:
        if args.command == "make-record":
            figures = figures_from_benchmark_json(load_json(args.benchmark_json),
                                                  args.benchmark_json)
            if args.zoo_json:
                zoo = load_json(args.zoo_json)
                if not isinstance(zoo, dict):
                    raise RecordError(f"{args.zoo_json}: expected an object of figures")
                figures.update(zoo)
            record = validate_record(make_record(figures, args.commit, args.dirty), args.out)
            with open(args.out, "w", encoding="utf-8") as f:
                json.dump(record, f, indent=1, sort_keys=True)
                f.write("\n")
            print(f"bench_compare: wrote {len(figures)} figures to {args.out}")
            return 0
        if args.command == "zoo-figures":
            runs = []
            try:
                with open(args.runs, encoding="utf-8") as f:
                    lines = [line for line in f if line.strip()]
            except OSError as e:
                raise RecordError(f"{args.runs}: cannot read: {e.strerror}") from None
            for number, line in enumerate(lines, 1):
                try:
                    run = json.loads(line)
                except json.JSONDecodeError as e:
                    raise RecordError(f"{args.runs}:{number}: invalid JSON: {e}") from None
                run["summary"] = load_json(run["summary"])
                runs.append(run)
            figures = zoo_figures(runs)
            with open(args.out, "w", encoding="utf-8") as f:
                json.dump(figures, f, indent=1, sort_keys=True)
            print(f"bench_compare: {len(figures)} zoo figures from {len(runs)} runs")
            return 0
        if args.margin < 0:
            raise RecordError("--margin must be >= 0")
        baseline = validate_record(load_json(args.baseline), args.baseline)
        current = validate_record(load_json(args.current), args.current)
        rows = compare_records(baseline, current, args.margin)
        print(f"baseline {baseline.get('commit', '?')} ({baseline.get('date', '?')}, "
              f"{baseline.get('machine', {}).get('cpu_model', '?')}) vs current "
              f"{current.get('commit', '?')} ({current.get('date', '?')}, "
              f"{current.get('machine', {}).get('cpu_model', '?')})")
        print(format_rows(rows, args.margin))
        return 1 if any(r["status"] == "regression" for r in rows) else 0
    except RecordError as e:
        print(f"bench_compare: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
