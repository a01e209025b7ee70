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
  quality-figures --summary SET=FILE [--summary SET=FILE ...] [--robustness FILE] --out FILE
               Result quality of evbatch runs: per set and method "quality/<set>/<method>/
               precision" and ".../recall", "quality/<set>/coverage" (landmark coverage), and
               the cold run's extraction time per model "extraction/<set>/<model>/seconds"
               (summary.json timings_seconds.extraction_per_model); with a robustness.json (from
               scripts/robustness), "quality/robustness/<variant>/precision|recall|coverage".
               Quality figures compare by absolute difference ("compare": "absolute").
  scale-figures --scale FILE --out FILE
               A scale.json of scripts/scale-bench -> "scale/<models>/<cold|warm>/" figures
               wall_seconds, cpu_seconds, peak_rss_mb, output_mb (lower is better) and
               pairs_per_second (pairs / wall, higher is better).
  compare      --baseline FILE --current FILE [--margin 0.10] [--quality-margin 0.01]
               Prints each common figure's ratio current/baseline; a figure is a regression when
               it got worse by more than the margin (lower-is-better: ratio > 1 + margin;
               higher-is-better: ratio < 1 / (1 + margin)); a quality figure ("compare":
               "absolute") when it dropped by more than the quality margin (precision 0.91 ->
               0.89 with the default 0.01). Exit status 1 when any figure regressed, 0
               otherwise, 2 on unusable input.
  history      --dir DIR
               Every record in DIR (*.json) in date order -> DIR/index.html: one SVG plot per
               figure (median against commit and date), grouped by the figure's first name
               part; self-contained, no scripts, no network.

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


def quality_figure(value, unit="ratio", better="higher"):
    """A figure measured once whose comparison is by absolute difference."""
    figure = summarise([float(value)], unit, better)
    figure["compare"] = "absolute"
    return figure


def quality_figures(summaries, robustness=None):
    """summaries: {set: summary.json contents}; robustness: robustness.json contents."""
    figures = {}
    for name, summary in sorted(summaries.items()):
        methods = summary.get("methods")
        if not isinstance(methods, dict) or not methods:
            raise RecordError(f"summary of {name!r}: no 'methods' figures")
        for method, counts in sorted(methods.items()):
            for key in ("precision", "recall"):
                value = counts.get(key)
                if isinstance(value, (int, float)):
                    figures[f"quality/{name}/{method}/{key}"] = quality_figure(value)
        share = (summary.get("coverage") or {}).get("share")
        if isinstance(share, (int, float)):
            figures[f"quality/{name}/coverage"] = quality_figure(share)
        per_model = (summary.get("timings_seconds") or {}).get("extraction_per_model") or {}
        for model, seconds in sorted(per_model.items()):
            if isinstance(seconds, (int, float)) and seconds > 0:
                figures[f"extraction/{name}/{model}/seconds"] = summarise([float(seconds)], "s",
                                                                          "lower")
    if robustness is not None:
        variants = robustness.get("variants") if isinstance(robustness, dict) else None
        if not isinstance(variants, dict) or "clean" not in robustness:
            raise RecordError("robustness.json: expected 'clean' and 'variants'")
        for variant, entry in sorted([("clean", robustness["clean"])] + list(variants.items())):
            for key in ("precision", "recall", "coverage"):
                value = entry.get(key)
                if isinstance(value, (int, float)):
                    figures[f"quality/robustness/{variant}/{key}"] = quality_figure(value)
    return figures


def compare_records(baseline, current, margin, quality_margin=0.01):
    """Returns a list of rows, one per figure in either record:
    {"name", "status": "ok" | "regression" | "improvement" | "new" | "missing",
     "baseline", "current", "ratio", "unit", "work_changed": [counter, ...]}."""
    if not margin >= 0 or not quality_margin >= 0:
        raise ValueError("margins must be >= 0")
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
        if cur.get("compare") == "absolute":
            # Quality: how much worse, in the figure's own units.
            drop = (b - c) if better == "higher" else (c - b)
            row["ratio"] = (c / b) if b != 0.0 else None
            row["difference"] = c - b
            row["status"] = ("regression" if drop > quality_margin else
                             "improvement" if drop < -quality_margin else "ok")
            rows.append(row)
            continue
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


def format_rows(rows, margin, quality_margin=0.01):
    lines = []
    width = max([len(r["name"]) for r in rows] + [6])
    lines.append(f"{'figure':<{width}}  {'baseline':>12}  {'current':>12}  {'ratio':>7}  status")
    for r in rows:
        def number(value):
            return "-" if value is None else f"{value:.4g}"
        ratio = "-" if r["ratio"] is None else f"{r['ratio']:.3f}"
        if "difference" in r:
            ratio = f"{r['difference']:+.3f}"
        status = r["status"].upper() if r["status"] == "regression" else r["status"]
        if r["work_changed"]:
            status += " (work changed: " + ", ".join(r["work_changed"]) + ")"
        lines.append(f"{r['name']:<{width}}  {number(r['baseline']):>12}  "
                     f"{number(r['current']):>12}  {ratio:>7}  {status} {r['unit']}")
    regressions = [r for r in rows if r["status"] == "regression"]
    compared = sum(1 for r in rows if r["ratio"] is not None or "difference" in r)
    lines.append(f"{len(regressions)} regression(s) beyond {100 * margin:.0f}% "
                 f"(quality: {quality_margin:.3f} absolute) of {compared} compared figure(s)")
    return "\n".join(lines)


def escape(text):
    return (str(text).replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
            .replace('"', "&quot;"))


def scale_figures(record, source="<scale json>"):
    """scripts/scale-bench's scale.json -> figures "scale/<models>/<run>/<what>"."""
    try:
        models, pairs, runs = int(record["models"]), int(record["pairs"]), record["runs"]
    except (KeyError, TypeError, ValueError):
        raise RecordError(f"{source}: not a scale-bench record (models, pairs, runs)") from None
    figures = {}
    for run, r in sorted(runs.items()):
        try:
            wall = float(r["wall_seconds"])
            values = {"wall_seconds": (wall, "s", "lower"),
                      "cpu_seconds": (float(r["cpu_seconds"]), "s", "lower"),
                      "peak_rss_mb": (float(r["max_rss_mb"]), "MB", "lower"),
                      "output_mb": (float(r["output_bytes"]) / 1e6, "MB", "lower"),
                      "pairs_per_second": (pairs / wall, "pairs/s", "higher")}
        except (KeyError, TypeError, ValueError, ZeroDivisionError):
            raise RecordError(f"{source}: run {run!r} lacks a measured figure") from None
        for what, (value, unit, better) in values.items():
            figures[f"scale/{models}/{run}/{what}"] = summarise([value], unit, better,
                                                                {"models": models, "pairs": pairs})
    return figures


def figure_svg(name, points):
    """points: [(label, value)] in record order -> one SVG line plot."""
    width, height, left, right, top, bottom = 540, 190, 60, 36, 22, 46
    values = [v for _, v in points]
    low, high = min(values), max(values)
    if high - low < 1e-12:
        low, high = low - (abs(low) * 0.05 + 1e-3), high + (abs(high) * 0.05 + 1e-3)
    pad = 0.08 * (high - low)
    low, high = low - pad, high + pad
    n = len(points)
    def x(i):
        return left + (0.5 if n == 1 else i / (n - 1)) * (width - left - right)
    def y(v):
        return top + (high - v) / (high - low) * (height - top - bottom)
    out = [f'<svg width="{width}" height="{height}" role="img" aria-label="{escape(name)}">',
           f'<text x="{left}" y="14" font-size="12">{escape(name)}</text>',
           f'<rect x="{left}" y="{top}" width="{width - left - right}" '
           f'height="{height - top - bottom}" fill="none" stroke="#999"/>']
    for v in (low + pad, (low + high) / 2, high - pad):
        out.append(f'<text x="{left - 4}" y="{y(v) + 4:.1f}" font-size="10" '
                   f'text-anchor="end">{v:.4g}</text>')
    out.append('<polyline fill="none" stroke="#1f77b4" stroke-width="1.5" points="' +
               " ".join(f"{x(i):.1f},{y(v):.1f}" for i, (_, v) in enumerate(points)) + '"/>')
    for i, (label, v) in enumerate(points):
        out.append(f'<circle cx="{x(i):.1f}" cy="{y(v):.1f}" r="3" fill="#1f77b4">'
                   f'<title>{escape(label)}: {v:.6g}</title></circle>')
        commit, date = label.split(" ", 1)
        out.append(f'<text x="{x(i):.1f}" y="{height - bottom + 14}" font-size="9" '
                   f'text-anchor="middle">{escape(commit)}</text>')
        out.append(f'<text x="{x(i):.1f}" y="{height - bottom + 26}" font-size="9" '
                   f'text-anchor="middle">{escape(date)}</text>')
    out.append("</svg>")
    return "".join(out)


def history_html(records):
    """records: validated records -> the trend page (a string)."""
    records = sorted(records, key=lambda r: (r.get("date", ""), r.get("commit", "")))
    labels = [f"{str(r.get('commit', '?'))[:8]} {str(r.get('date', '?'))[:10]}" for r in records]
    names = sorted({name for r in records for name in r["figures"]})
    groups = {}
    for name in names:
        groups.setdefault(name.split("/", 1)[0], []).append(name)
    parts = ["<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\">",
             "<title>evbatch nightly trends</title><style>body{font-family:\"DejaVu Sans\","
             "Helvetica,Arial,sans-serif;margin:1.5em}svg{margin:4px;background:#fff}"
             "svg text{font-family:\"DejaVu Sans\",Helvetica,Arial,sans-serif}</style></head><body>",
             f"<h1>evbatch nightly trends</h1><p>{len(records)} records, {len(names)} figures: "
             "speed (medians; lower or higher is better as each figure says) and quality "
             "(precision, recall, coverage) against commit and date.</p>"]
    for group, members in sorted(groups.items()):
        parts.append(f"<h2>{escape(group)}</h2><div>")
        for name in members:
            points = [(labels[i], float(r["figures"][name]["median"]))
                      for i, r in enumerate(records) if name in r["figures"]]
            unit = next(r["figures"][name].get("unit", "") for r in records if name in r["figures"])
            better = next(r["figures"][name]["better"] for r in records if name in r["figures"])
            parts.append(figure_svg(f"{name} ({unit}, {better} is better)", points))
        parts.append("</div>")
    parts.append("</body></html>\n")
    return "".join(parts)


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
    cmp_.add_argument("--quality-margin", type=float, default=0.01,
                      help="allowed absolute drop of a quality figure (default 0.01)")
    qual = sub.add_parser("quality-figures", help="result quality of evbatch runs")
    qual.add_argument("--summary", action="append", default=[], metavar="SET=FILE")
    qual.add_argument("--robustness")
    qual.add_argument("--out", required=True)
    scale = sub.add_parser("scale-figures", help="figures of a scripts/scale-bench run")
    scale.add_argument("--scale", required=True)
    scale.add_argument("--out", required=True)
    hist = sub.add_parser("history", help="render every record of a folder as a trend page")
    hist.add_argument("--dir", required=True)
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
        if args.command == "quality-figures":
            summaries = {}
            for item in args.summary:
                name, sep, path = item.partition("=")
                if not sep or not name or not path:
                    raise RecordError(f"--summary {item!r}: expected SET=FILE")
                summaries[name] = load_json(path)
            robustness = load_json(args.robustness) if args.robustness else None
            figures = quality_figures(summaries, robustness)
            with open(args.out, "w", encoding="utf-8") as f:
                json.dump(figures, f, indent=1, sort_keys=True)
            print(f"bench_compare: {len(figures)} quality figures from {len(summaries)} runs")
            return 0
        if args.command == "scale-figures":
            figures = scale_figures(load_json(args.scale), args.scale)
            with open(args.out, "w", encoding="utf-8") as f:
                json.dump(figures, f, indent=1, sort_keys=True)
            print(f"bench_compare: {len(figures)} scale figures")
            return 0
        if args.command == "history":
            paths = sorted(os.path.join(args.dir, n) for n in os.listdir(args.dir)
                           if n.endswith(".json")) if os.path.isdir(args.dir) else None
            if paths is None:
                raise RecordError(f"{args.dir}: not a folder")
            records = [validate_record(load_json(p), p) for p in paths]
            if not records:
                raise RecordError(f"{args.dir}: no records (*.json)")
            out = os.path.join(args.dir, "index.html")
            tmp = out + ".tmp"
            with open(tmp, "w", encoding="utf-8") as f:
                f.write(history_html(records))
            os.replace(tmp, out)
            print(f"bench_compare: {out}: {len(records)} records")
            return 0
        if args.margin < 0 or args.quality_margin < 0:
            raise RecordError("--margin and --quality-margin must be >= 0")
        baseline = validate_record(load_json(args.baseline), args.baseline)
        current = validate_record(load_json(args.current), args.current)
        rows = compare_records(baseline, current, args.margin, args.quality_margin)
        print(f"baseline {baseline.get('commit', '?')} ({baseline.get('date', '?')}, "
              f"{baseline.get('machine', {}).get('cpu_model', '?')}) vs current "
              f"{current.get('commit', '?')} ({current.get('date', '?')}, "
              f"{current.get('machine', {}).get('cpu_model', '?')})")
        print(format_rows(rows, args.margin, args.quality_margin))
        return 1 if any(r["status"] == "regression" for r in rows) else 0
    except RecordError as e:
        print(f"bench_compare: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
