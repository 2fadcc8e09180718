#!/usr/bin/env python3
"""Side-by-side table of steadyfeed and Orocos KDL (issue 8) from steadyfeed_bench.

Runs the benchmark binary with repetitions (or reads a JSON file it wrote) and prints:
  * per item costs: median ns per item (tick, vertex, row) and items per second, with the ratio
    KDL time / our time for the same case;
  * G-code parsing in MB/s and CSV rows per second, when those benchmarks are present;
  * the geometry at equal corner tolerance (peak curvature, peak joint acceleration);
  * whether the issue's targets are met.
Medians are of the per-repetition items_per_second, which Google Benchmark computes from CPU
time. Standard library only.

  tests/benchmarks/compare.py --binary build/bench-kdl/tests/benchmarks/steadyfeed_bench
  tests/benchmarks/compare.py --json results.json
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile

# Targets of issue 8.
TICK_RATIO_MIN = 3.0  # exact tick vs KDL Pos+Vel+Acc, every case
TICK_RATIO_SPIRAL_MIN = 10.0  # the same on the spiral
DELTA_TICK_MAX_NS = 50.0  # exact tick + delta joint state
BUILD_MIN_PER_S = 1e6  # our path construction, vertices per second

CASES = ["four", "circle", "spiral", "random100k"]


def run_binary(binary, repetitions, benchmark_filter, interleave, min_time):
    with tempfile.NamedTemporaryFile(suffix=".json", delete=False) as out:
        path = out.name
    cmd = [binary, "--benchmark_out=" + path, "--benchmark_out_format=json",
           "--benchmark_repetitions=%d" % repetitions,
           "--benchmark_report_aggregates_only=true"]
    if min_time:
        cmd.append("--benchmark_min_time=%g" % min_time)
    if interleave:
        cmd.append("--benchmark_enable_random_interleaving=true")
    if benchmark_filter:
        cmd.append("--benchmark_filter=" + benchmark_filter)
    print("running: " + " ".join(cmd), file=sys.stderr, flush=True)
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    with open(path) as f:
        data = json.load(f)
    os.unlink(path)
    return data


def medians(data):
    """Median aggregate of every benchmark, by name without the /iterations:N suffix."""
    rows = {}
    order = []
    singles = {}
    for b in data["benchmarks"]:
        name = b.get("run_name", b["name"])
        name = name.split("/iterations:")[0]
        if b.get("run_type") == "aggregate":
            if b.get("aggregate_name") != "median":
                continue
        else:
            # A run without repetitions: keep it unless a median arrives.
            singles.setdefault(name, b)
            if name not in order:
                order.append(name)
            continue
        if b.get("error_occurred"):
            continue
        rows[name] = b
        if name not in order:
            order.append(name)
    for name, b in singles.items():
        if name not in rows and not b.get("error_occurred"):
            rows[name] = b
    return sorted((n for n in order if n in rows), key=sort_key), rows


IMPLS = ["exact", "taylor", "delta", "ours", "kdl"]


def sort_key(name):
    """Ticks, then construction, each by case and then ours before KDL; the rest as they came."""
    parts = name.split("/")
    if len(parts) == 3 and parts[0] in ("BM_tick", "BM_build") and parts[2] in CASES:
        impl = IMPLS.index(parts[1]) if parts[1] in IMPLS else len(IMPLS)
        return (0 if parts[0] == "BM_tick" else 1, CASES.index(parts[2]), impl, "")
    return (2, 0, 0, "")


def fmt_rate(x):
    for unit, scale in (("G", 1e9), ("M", 1e6), ("k", 1e3)):
        if x >= scale:
            return "%.2f%s/s" % (x / scale, unit)
    return "%.1f/s" % x


def counterpart(name):
    """The KDL benchmark of the same case, or None."""
    parts = name.split("/")
    if len(parts) != 3 or parts[1] == "kdl":
        return None
    if parts[0] == "BM_tick":
        return "BM_tick/kdl/" + parts[2]
    if parts[0] == "BM_build" and parts[1] == "ours":
        return "BM_build/kdl/" + parts[2]
    return None


def table(headers, body, align):
    widths = [max(len(h), *(len(r[i]) for r in body)) if body else len(h)
              for i, h in enumerate(headers)]
    def line(cells):
        out = []
        for c, w, a in zip(cells, widths, align):
            out.append(c.rjust(w) if a == "r" else c.ljust(w))
        return "| " + " | ".join(out) + " |"
    lines = [line(headers),
             "|" + "|".join(("-" * (w + 1) + ":") if a == "r" else ("-" * (w + 2))
                            for w, a in zip(widths, align)) + "|"]
    lines += [line(r) for r in body]
    return "\n".join(lines)


def ns_per_item(b):
    ips = b.get("items_per_second")
    return 1e9 / ips if ips else None


def report(data):
    order, rows = medians(data)
    ctx = data.get("context", {})
    print("Benchmark context: %s CPUs at %s MHz, Google Benchmark library built as %s, "
          "load average %s" % (
        ctx.get("num_cpus", "?"), ctx.get("mhz_per_cpu", "?"),
        ctx.get("library_build_type", "?"),
        ", ".join("%.2f" % x for x in ctx.get("load_avg", []))))
    print()

    # Per-item costs: ticks, vertices and whatever else reports items.
    body = []
    for name in order:
        if not (name.startswith("BM_tick/") or name.startswith("BM_build/")):
            continue
        b = rows[name]
        ns = ns_per_item(b)
        if ns is None:
            continue
        other = counterpart(name)
        ratio = ""
        if other and other in rows and ns_per_item(rows[other]):
            ratio = "%.2fx" % (ns_per_item(rows[other]) / ns)
        unit = "tick" if name.startswith("BM_tick/") else "vertex"
        body.append([name, "%.1f" % ns, unit, fmt_rate(b["items_per_second"]), ratio])
    print("Per item (median of repetitions, CPU time):")
    print(table(["benchmark", "ns/item", "item", "items/s", "KDL time / ours"], body,
                "lrlrr"))
    print()

    # Front end and output throughput, when present.
    body = []
    for name in order:
        b = rows[name]
        if name.startswith("BM_gcode_parse") and b.get("bytes_per_second"):
            body.append([name, "%.1f MB/s" % (b["bytes_per_second"] / 1e6)])
        elif name.startswith("BM_csv_rows") and b.get("items_per_second"):
            body.append([name, fmt_rate(b["items_per_second"]).replace("/s", " rows/s")])
    if body:
        print("Front end and output (median):")
        print(table(["benchmark", "throughput"], body, "lr"))
        print()

    # Geometry at equal corner tolerance.
    body = []
    for case in ("circle", "four"):
        kdl = rows.get("BM_geometry/kdl/" + case)
        for shape in ("parabola", "circular", "rational", "kdl"):
            b = rows.get("BM_geometry/%s/%s" % (shape, case))
            if b is None:
                continue
            ratio = ""
            if kdl and kdl.get("peak_joint_acc"):
                ratio = "%.2f" % (b["peak_joint_acc"] / kdl["peak_joint_acc"])
            label = "KDL arc r=%.4g mm" % b["radius_mm"] if shape == "kdl" else (
                "rational w=2" if shape == "rational" else shape)
            body.append([case, label, "%.4g" % b["tolerance_mm"], "%.4g" % b["deviation_mm"],
                         "%.4g" % b["blend_delta_mm"], "%.4g" % b["peak_curvature"],
                         "%.4g" % b["peak_joint_acc"], ratio])
    if body:
        print("Geometry at equal corner tolerance, 20 mm/s on the default linear delta "
              "(z + 50 mm):")
        print(table(["case", "blend", "tolerance mm", "deviation mm", "delta mm",
                     "peak curvature 1/mm", "peak joint acc mm/s^2", "qdd / KDL"], body,
                    "llrrrrrr"))
        print()

    # Targets.
    print("Targets:")
    verdicts = []
    for case in CASES[:3]:
        ours, kdl = rows.get("BM_tick/exact/" + case), rows.get("BM_tick/kdl/" + case)
        if ours and kdl:
            ratio = ns_per_item(kdl) / ns_per_item(ours)
            need = TICK_RATIO_SPIRAL_MIN if case == "spiral" else TICK_RATIO_MIN
            verdicts.append(("exact tick vs KDL on %s >= %.0fx" % (case, need), ratio >= need,
                             "%.2fx" % ratio))
    for case in CASES[:3]:
        b = rows.get("BM_tick/delta/" + case)
        if b:
            ns = ns_per_item(b)
            verdicts.append(("exact tick + delta on %s <= %.0f ns" % (case, DELTA_TICK_MAX_NS),
                             ns <= DELTA_TICK_MAX_NS, "%.1f ns" % ns))
    for case in CASES:
        b = rows.get("BM_build/ours/" + case)
        if b:
            verdicts.append(("construction on %s >= 1M vertices/s" % case,
                             b["items_per_second"] >= BUILD_MIN_PER_S,
                             fmt_rate(b["items_per_second"])))
    for what, ok, value in verdicts:
        print("  [%s] %s: %s" % ("met" if ok else "NOT met", what, value))


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--binary", help="steadyfeed_bench to run")
    ap.add_argument("--json", help="read this Google Benchmark JSON instead of running")
    ap.add_argument("--save", help="also write the JSON here")
    ap.add_argument("--repetitions", type=int, default=5)
    ap.add_argument("--filter", default="BM_tick|BM_build|BM_geometry|BM_gcode_parse|BM_csv_rows")
    ap.add_argument("--min-time", type=float, help="--benchmark_min_time in seconds")
    ap.add_argument("--interleave", action="store_true",
                    help="--benchmark_enable_random_interleaving=true")
    args = ap.parse_args()
    if args.json:
        with open(args.json) as f:
            data = json.load(f)
    elif args.binary:
        data = run_binary(args.binary, args.repetitions, args.filter, args.interleave,
                          args.min_time)
    else:
        ap.error("give --binary or --json")
    if args.save:
        with open(args.save, "w") as f:
            json.dump(data, f, indent=1)
    report(data)


if __name__ == "__main__":
    main()
