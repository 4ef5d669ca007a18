#!/usr/bin/python3
"""Runs bench/scaling_bench and writes docs/benchmarks.md.

Usage (from anywhere; paths default relative to the repository root):

  scripts/benchmark_table.py                       # run build/scaling_bench
  scripts/benchmark_table.py --binary build-fcl/scaling_bench
  scripts/benchmark_table.py --json results.json   # tabulate an existing run
  scripts/benchmark_table.py --save-json out.json  # also keep the raw JSON

The benchmark is run as

  <binary> --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
           --benchmark_format=json [--benchmark_min_time=T] [--benchmark_filter=F]

and the tables report the median (over the repetitions) CPU time per call, per
ordered pair (row = shape A, column = shape B). Standard library only, except the
figure of the "Scaling with obstacles" section (matplotlib; skipped without it).

An --extra binary whose benchmarks are bench/clutter_bench.cc's (BM_PlanarClutter,
BM_ArmClutter, BM_PlanarFar, BM_ArmFar) also gets the "Scaling with obstacles" section:
the medians per N x robot x culling, the marginal cost per obstacle (least-squares
slope over N >= 20) and per far obstacle (slope over the far-obstacle benchmarks), and
the figure --clutter-figure (default docs/figures/clutter_scaling.png). --extra also
takes a saved benchmark JSON file (a path ending in .json) instead of a binary.
"""

import argparse
import datetime
import json
import os
import platform
import re
import shlex
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

TYPES = ["sphere", "capsule", "cylinder", "cone", "ellipsoid", "box", "polytope", "padded_polygon"]
FCL_TYPES = TYPES[:-1]
SMALL_SET = ["sphere", "capsule", "box"]  # the "sphere/capsule/box pairs" target
TARGET_SMALL_US = 2.0  # alpha + gradients, max over sphere/capsule/box pairs
TARGET_ALL_US = 3.0  # alpha + gradients, max over all pairs
TARGET_CLOSED_FORM_RATIO = 1.0  # closed form / FCL distance, per sphere/capsule/box pair
# Whole control ticks on the scenario files (arm_bench, planar_bench), us.
TICK_TARGETS = [
    ("BM_ArmTick/fr3_board_top", 12.0),
    ("BM_ArmTick/fr3_two_boxes", 20.0),
    ("BM_ArmTick/fr3_clutter", 200.0),
    ("BM_ControlStep/crowd_planar", 40.0),
]

VARIANTS = [
    # (key, title)
    ("ipm/alpha", "Interior point, alpha only"),
    ("ipm/grad", "Interior point, alpha + both gradients"),
    ("raycast/alpha", "Support ray cast, alpha only"),
    ("raycast/grad", "Support ray cast, alpha + both gradients"),
    ("auto/alpha", "Default settings (closed form for sphere/capsule/box pairs, else the ray cast), alpha only"),
    ("auto/grad", "Default settings (closed form for sphere/capsule/box pairs, else the ray cast), alpha + both gradients"),
    ("fcl", "FCL 0.7 `fcl::distance` (GST_INDEP, nearest points) on the same poses"),
]

NAME_RE = re.compile(r"^BM_Scaling/(ipm|raycast|auto)/(alpha|grad)/([a-z_]+)/([a-z_]+)$")
FCL_RE = re.compile(r"^BM_FclDistance/([a-z_]+)/([a-z_]+)$")

TO_US = {"ns": 1e-3, "us": 1.0, "ms": 1e3, "s": 1e6}


def parse_args():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--binary", help="scaling_bench executable (default: build/scaling_bench, else build-fcl/)")
    p.add_argument("--json", help="read this benchmark JSON instead of running the binary")
    p.add_argument("--save-json", help="write the raw benchmark JSON here")
    p.add_argument("--output", default=os.path.join(ROOT, "docs", "benchmarks.md"), help="markdown output")
    p.add_argument("--repetitions", type=int, default=5)
    p.add_argument("--min-time", default="0.1",
                   help="--benchmark_min_time per repetition, seconds ('' for the library default 0.5)")
    p.add_argument("--filter", default="", help="--benchmark_filter regex")
    p.add_argument("--extra", action="append", default=[],
                   help="another benchmark binary (e.g. build/filter_bench, build/qp_bench) whose medians are "
                        "appended as a table of their own; repeatable")
    p.add_argument("--clutter-figure", default=os.path.join(ROOT, "docs", "figures", "clutter_scaling.png"),
                   help="where the figure of the scaling-with-obstacles section goes ('' for none)")
    return p.parse_args()


def run_extra(binary, args):
    """Runs another benchmark binary (or reads its saved JSON output, a path ending in .json);
    returns (command, [(name, median_us, counters)])."""
    if binary.endswith(".json"):
        with open(binary) as f:
            data = json.load(f)
        cmd = data.get("tvcbf_command", "(read from %s; command not recorded)" % binary)
        return cmd, extra_rows(data)
    binary = os.path.abspath(binary)
    cmd = [binary, "--benchmark_repetitions=%d" % args.repetitions, "--benchmark_report_aggregates_only=true",
           "--benchmark_format=json"]
    if args.min_time:
        cmd.append("--benchmark_min_time=%s" % args.min_time)
    print("running: " + " ".join(shlex.quote(c) for c in cmd), file=sys.stderr)
    data = json.loads(subprocess.run(cmd, stdout=subprocess.PIPE, check=True).stdout.decode())
    return " ".join(shlex.quote(c) for c in cmd), extra_rows(data)


def extra_rows(data):
    """[(name, median_us, counters)] of a benchmark JSON (the medians if it has aggregates)."""
    rows = []
    for b in data.get("benchmarks", []):
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
            continue
        skip = {"name", "run_name", "run_type", "repetitions", "repetition_index", "threads", "iterations",
                "real_time", "cpu_time", "time_unit", "aggregate_name", "aggregate_unit", "family_index",
                "per_family_instance_index"}
        counters = {k: v for k, v in b.items() if k not in skip and isinstance(v, (int, float))}
        rows.append((b.get("run_name", b["name"]), b["cpu_time"] * TO_US[b.get("time_unit", "ns")], counters))
    return rows


# ----------------------------------------------------------------------------- scaling with obstacles

CLUTTER_RE = re.compile(r"^BM_(Planar|Arm|ArmTruth)(Clutter|Far)/(?:n|far):(\d+)/cull:([01])$")
CLUTTER_ROBOTS = (("Planar", "planar"), ("Arm", "FR3"))
# The far-obstacle table also has the FR3 without its estimator (BM_ArmTruthFar).
FAR_ROBOTS = CLUTTER_ROBOTS + (("ArmTruth", "FR3, true obstacle states (filter only)"),)
# The lead's targets (issue 14): the tick of a crowd_planar-sized room (N = 100, planar) and of an
# fr3_clutter-sized one (N = 50, FR3), culling on, and the marginal cost of a far obstacle.
CLUTTER_TARGETS = {("Planar", 100): 40.0, ("Arm", 50): 200.0}
TARGET_FAR_US = 0.1


def clutter_data(rows):
    """{(robot, kind, cull): {N: (median_us, counters)}} of the clutter_bench rows (empty if none)."""
    out = {}
    for name, us, counters in rows:
        m = CLUTTER_RE.match(name)
        if m:
            out.setdefault((m.group(1), m.group(2), m.group(4) == "1"), {})[int(m.group(3))] = (us, counters)
    return out


def slope(points):
    """Least-squares slope of [(x, y)] (None with fewer than two distinct x)."""
    if len({x for x, _ in points}) < 2:
        return None
    mx = sum(x for x, _ in points) / len(points)
    my = sum(y for _, y in points) / len(points)
    return sum((x - mx) * (y - my) for x, y in points) / sum((x - mx) ** 2 for x, _ in points)


def fmt_slope(v):
    return "n/a" if v is None else "%.3f" % v


def clutter_section(data, figure):
    """Markdown lines of the "Scaling with obstacles" section; writes the figure if asked."""
    out = ["## Scaling with obstacles\n"]
    out.append("`bench/clutter_bench.cc`: the whole control tick (as in planar_bench / arm_bench: the planar "
               "controller's Step; the FR3's pose-EKF updates, kinematics, Jacobians and filter) in a cluttered "
               "room of N moving obstacles (a reproducible random mix of spheres, capsules and boxes, some "
               "rotating; a few near the robot, most far: planar 20 m x 20 m, FR3 4.5 m x 5 m x 2 m), with "
               "the exact culling of far pairs on and off (`SafetyFilterConfig::cull_far_pairs`), replaying one "
               "recorded closed-loop run per N. Median CPU time per tick, microseconds.\n")
    ns = sorted({n for (r, k, c), v in data.items() if k == "Clutter" for n in v})
    cols = [(r, label, c) for r, label in CLUTTER_ROBOTS for c in (True, False)]
    out.append("| N | " + " | ".join("%s, cull %s" % (label, "on" if c else "off") for _, label, c in cols)
               + " | FR3 pairs culled per tick |")
    out.append("|---:|" + "---:|" * len(cols) + "---:|")
    for n in ns:
        cells = []
        for r, _, c in cols:
            v = data.get((r, "Clutter", c), {}).get(n)
            cells.append(fmt(v[0]) if v else "n/a")
        arm = data.get(("Arm", "Clutter", True), {}).get(n)
        culled = "%.0f of %.0f" % (arm[1].get("culled_per_tick", 0), arm[1].get("pairs", 0)) if arm else "n/a"
        out.append("| %d | %s | %s |" % (n, " | ".join(cells), culled))
    out.append("")
    out.append("Marginal cost (us per obstacle; least-squares slopes): per obstacle of the room over N >= 20, and "
               "per far obstacle (`BM_*Far`: the 10-obstacle room plus 0 to 200 obstacles that stay far, planar "
               "12-25 m from the path, FR3 2.5-4 m from the arm; target <= %g us with culling on).\n"
               % TARGET_FAR_US)
    out.append("| robot | culling | per obstacle (room, N >= 20) | per far obstacle |")
    out.append("|---|---|---:|---:|")
    for r, label in FAR_ROBOTS:
        for c in (True, False):
            room = data.get((r, "Clutter", c), {})
            far = data.get((r, "Far", c), {})
            s_room = slope([(n, v[0]) for n, v in room.items() if n >= 20])
            s_far = slope([(n, v[0]) for n, v in far.items()])
            verdict = ""
            if c and s_far is not None:
                verdict = " **%s**" % ("met" if s_far <= TARGET_FAR_US else "missed")
            out.append("| %s | %s | %s | %s%s |" % (label, "on" if c else "off", fmt_slope(s_room), fmt_slope(s_far),
                                                     verdict))
    out.append("")
    for (r, n), target in CLUTTER_TARGETS.items():
        v = data.get((r, "Clutter", True), {}).get(n)
        label = dict(CLUTTER_ROBOTS)[r]
        if v:
            out.append("- %s, N = %d, culling on: %s us (target <= %g us, the %s scenario's size): **%s**"
                       % (label, n, fmt(v[0]), target, "crowd_planar" if r == "Planar" else "fr3_clutter",
                          "met" if v[0] <= target else "missed"))
    out.append("")
    if figure:
        path = clutter_figure(data, figure)
        if path:
            out.append("![tick time against N](%s)\n" % os.path.relpath(path, os.path.join(ROOT, "docs")))
    return out


def clutter_figure(data, path):
    """Tick time against N (log-log), one line per robot x culling; returns the path or None."""
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib not available: no %s" % path, file=sys.stderr)
        return None
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11, 4.2))
    colors = {"Planar": "tab:blue", "Arm": "tab:orange", "ArmTruth": "tab:green"}
    for r, label in FAR_ROBOTS:
        for c in (True, False):
            for kind, a in (("Clutter", ax), ("Far", ax2)):
                pts = sorted((n, v[0]) for n, v in data.get((r, kind, c), {}).items())
                if pts:
                    a.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", ms=4, color=colors[r],
                           ls="-" if c else "--", label="%s, cull %s" % (label, "on" if c else "off"))
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("obstacles N (room: a few near, most far)")
    ax.set_title("tick time vs obstacles")
    ax2.set_xlabel("far obstacles added to the 10-obstacle room")
    ax2.set_title("marginal cost of far obstacles")
    for a in (ax, ax2):
        a.set_ylabel("median tick [us]")
        a.grid(True, which="both", color="0.9")
        a.legend(fontsize=8)
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    print("wrote " + path, file=sys.stderr)
    return path


def default_binary():
    for d in ("build", "build-fcl"):
        path = os.path.join(ROOT, d, "scaling_bench")
        if os.access(path, os.X_OK):
            return path
    sys.exit("no scaling_bench binary found; build it or pass --binary")


def run_benchmark(args):
    binary = os.path.abspath(args.binary or default_binary())
    cmd = [binary, "--benchmark_repetitions=%d" % args.repetitions, "--benchmark_report_aggregates_only=true",
           "--benchmark_format=json"]
    if args.min_time:
        cmd.append("--benchmark_min_time=%s" % args.min_time)
    if args.filter:
        cmd.append("--benchmark_filter=%s" % args.filter)
    print("running: " + " ".join(shlex.quote(c) for c in cmd), file=sys.stderr)
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, check=True)
    data = json.loads(proc.stdout.decode())
    data["tvcbf_command"] = " ".join(shlex.quote(c) for c in cmd)
    data["tvcbf_binary"] = binary
    return data


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            models = [line.split(":", 1)[1].strip() for line in f if line.startswith("model name")]
        if models:
            return "%s (%d logical CPUs)" % (models[0], len(models))
    except OSError:
        pass
    return platform.processor() or "unknown"


def build_info(binary):
    """Build type, flags and compiler from the CMakeCache.txt next to the binary."""
    if not binary:
        return {}
    cache = os.path.join(os.path.dirname(binary), "CMakeCache.txt")
    info = {}
    try:
        with open(cache) as f:
            for line in f:
                m = re.match(r"^(CMAKE_BUILD_TYPE|TVCBF_NATIVE|TVCBF_SANITIZE|CMAKE_CXX_COMPILER):[A-Z]+=(.*)$",
                             line.strip())
                if m:
                    info[m.group(1)] = m.group(2)
    except OSError:
        return info
    comp = info.get("CMAKE_CXX_COMPILER")
    if comp:
        try:
            out = subprocess.run([comp, "--version"], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
            info["compiler"] = out.stdout.decode().splitlines()[0]
        except (OSError, IndexError):
            pass
    return info


def collect(data):
    """{variant: {(A, B): median_us}}, {variant: {(A, B): failures}}, {variant: {(A, B): mean iterations}}."""
    med = {key: {} for key, _ in VARIANTS}
    fails = {key: {} for key, _ in VARIANTS}
    iters = {key: {} for key, _ in VARIANTS}
    benchmarks = data.get("benchmarks", [])
    aggregated = any(b.get("run_type") == "aggregate" for b in benchmarks)
    for b in benchmarks:
        if aggregated and (b.get("run_type") != "aggregate" or b.get("aggregate_name") != "median"):
            continue
        name = b.get("run_name", b["name"])
        t = b["cpu_time"] * TO_US[b.get("time_unit", "ns")]
        m = NAME_RE.match(name)
        if m:
            key = "%s/%s" % (m.group(1), m.group(2))
            pair = (m.group(3), m.group(4))
        else:
            m = FCL_RE.match(name)
            if not m:
                continue
            key, pair = "fcl", (m.group(1), m.group(2))
        med[key][pair] = t
        if b.get("failures"):
            fails[key][pair] = b["failures"]
        if "iterations_per_call" in b:
            iters[key][pair] = b["iterations_per_call"]
    return med, fails, iters


def repetitions(data, default):
    for b in data.get("benchmarks", []):
        if "repetitions" in b:
            return b["repetitions"]
    return default


def fmt(us):
    if us is None:
        return "n/a"
    return "%.2f" % us if us < 10 else "%.1f" % us


def table(values, types, fmt=fmt):
    lines = ["| A \\ B | " + " | ".join(t.replace("_", " ") for t in types) + " |",
             "|---|" + "---:|" * len(types)]
    for a in types:
        cells = [fmt(values.get((a, b))) for b in types]
        lines.append("| **%s** | " % a.replace("_", " ") + " | ".join(cells) + " |")
    return "\n".join(lines)


def maximum(values, types):
    """(max time, "A/B" of the max, plus " of k/n pairs" if some pairs are missing)."""
    pairs = [(values[(a, b)], a, b) for a in types for b in types if (a, b) in values]
    if not pairs:
        return None, None
    t, a, b = max(pairs)
    where = "%s/%s" % (a, b)
    if len(pairs) < len(types) ** 2:
        where += "; only %d of %d pairs measured" % (len(pairs), len(types) ** 2)
    return t, where


def mean(values):
    return sum(values.values()) / len(values) if values else None


def main():
    args = parse_args()
    if args.json:
        with open(args.json) as f:
            data = json.load(f)
        command = data.get("tvcbf_command", "(read from %s; command not recorded)" % args.json)
    else:
        data = run_benchmark(args)
        command = data["tvcbf_command"]
    if args.save_json:
        with open(args.save_json, "w") as f:
            json.dump(data, f, indent=1)
    med, fails, iters = collect(data)
    ctx = data.get("context", {})
    binary = data.get("tvcbf_binary") or (os.path.abspath(args.binary) if args.binary else None)
    build = build_info(binary)
    now = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")

    out = []
    out.append("# Benchmarks: minimum scaling factor alpha* and its gradients\n")
    out.append("Generated by `scripts/benchmark_table.py` from `bench/scaling_bench.cc`. Times are the **median "
               "over %s repetitions of the CPU time per call, in microseconds**. Each benchmark cycles through 16 "
               "fixed configurations of its ordered pair (8 separated, alpha* in [1.1, 2.5]; 8 overlapping, "
               "alpha* in [0.3, 0.9]); rows are shape A, columns shape B. `ipm` and `raycast` run alone (no "
               "fallback). FCL's distance is measured on the unscaled shapes at the same poses; for the "
               "overlapping half it returns as soon as its GJK detects the intersection (no penetration "
               "depth), so it is not the same computation, only a familiar yardstick.\n"
               % repetitions(data, args.repetitions))
    out.append("## Machine and command\n")
    out.append("- Date: %s (benchmark run: %s)" % (now, ctx.get("date", "?")))
    out.append("- CPU: %s; benchmark library reports %s CPUs at %s MHz, CPU scaling %s, load average %s"
               % (cpu_model(), ctx.get("num_cpus", "?"), ctx.get("mhz_per_cpu", "?"),
                  "enabled" if ctx.get("cpu_scaling_enabled") else "disabled",
                  ", ".join("%.2f" % x for x in ctx.get("load_avg", [])) or "?"))
    out.append("- OS: %s" % platform.platform())
    if build:
        out.append("- Build: CMAKE_BUILD_TYPE=%s, TVCBF_NATIVE=%s, TVCBF_SANITIZE=%s; %s"
                   % (build.get("CMAKE_BUILD_TYPE", "?"), build.get("TVCBF_NATIVE", "?"),
                      build.get("TVCBF_SANITIZE", "?"), build.get("compiler", build.get("CMAKE_CXX_COMPILER", "?"))))
    if ctx.get("library_build_type") == "debug":
        out.append("- Note: the Google Benchmark library (Debian package) reports itself as a debug build; this "
                   "affects only the harness, not the measured code.")
    out.append("- Command:\n\n```\n%s\n```\n" % command)

    out.append("## Summary (alpha + both gradients)\n")
    out.append("| method | max over sphere/capsule/box pairs (target <= %.0f us) | max over all pairs (target <= "
               "%.0f us) | mean over all pairs |" % (TARGET_SMALL_US, TARGET_ALL_US))
    out.append("|---|---|---|---:|")
    for key, label in (("ipm/grad", "interior point"), ("raycast/grad", "support ray cast"),
                       ("auto/grad", "default (closed form where it applies)")):
        vals = med[key]
        ts, ps = maximum(vals, SMALL_SET)
        ta, pa = maximum(vals, TYPES)
        if ts is None:
            out.append("| %s | n/a | n/a | n/a |" % label)
            continue
        out.append("| %s | %s (%s) %s | %s (%s) %s | %s |"
                   % (label, fmt(ts), ps, "**met**" if ts <= TARGET_SMALL_US else "**missed**",
                      fmt(ta), pa, "**met**" if ta <= TARGET_ALL_US else "**missed**", fmt(mean(vals))))
    out.append("")
    out.append("| variant | max over sphere/capsule/box pairs | max over all pairs | mean over all pairs |")
    out.append("|---|---:|---:|---:|")
    for key, title in VARIANTS:
        vals = med[key]
        types = FCL_TYPES if key == "fcl" else TYPES
        ts, ps = maximum(vals, SMALL_SET)
        ta, pa = maximum(vals, types)
        if ts is None and ta is None:
            continue
        out.append("| %s | %s (%s) | %s (%s) | %s |" % (key, fmt(ts), ps, fmt(ta), pa, fmt(mean(vals))))
    ray, fcl = med["raycast/grad"], med["fcl"]
    ratios = sorted(ray[p] / fcl[p] for p in fcl if p in ray and fcl[p] > 0)
    if ratios:
        out.append("\nRay cast with gradients vs FCL distance, per FCL-representable pair: median ratio %.2f "
                   "(range %.2f to %.2f).\n" % (ratios[len(ratios) // 2], ratios[0], ratios[-1]))
    auto = med.get("auto/grad", {})
    if auto and fcl:
        out.append("## Closed-form pairs against FCL\n")
        out.append("alpha* with both gradients under the default settings (`ScalingSettings::closed_form`: sphere, "
                   "capsule and box pairs in closed form, `src/tvcbf/collision/closed_form.cc`) against the general "
                   "ray cast (`closed_form = false`) and FCL's distance on the same poses. Target: ratio to FCL "
                   "<= %.1f for every pair, both orders.\n" % TARGET_CLOSED_FORM_RATIO)
        out.append("| pair | closed form (us) | ray cast (us) | FCL distance (us) | closed form / FCL | target |")
        out.append("|---|---:|---:|---:|---:|---|")
        for a in SMALL_SET:
            for b in SMALL_SET:
                p = (a, b)
                if p in auto and p in fcl and fcl[p] > 0:
                    ratio = auto[p] / fcl[p]
                    f3 = lambda v: "n/a" if v is None else "%.3f" % v
                    out.append("| %s/%s | %s | %s | %s | %.2f | %s |"
                               % (a, b, f3(auto[p]), f3(ray.get(p)), f3(fcl[p]), ratio,
                                  "met" if ratio <= TARGET_CLOSED_FORM_RATIO else "**missed**"))
        out.append("")
    bad = [(k, p, n) for k in fails for p, n in fails[k].items()]
    if bad:
        out.append("Benchmarks whose solver did not report `solved` on some calls (mean count per repetition): "
                   + ", ".join("%s %s/%s: %g" % (k, p[0], p[1], n) for k, p, n in sorted(bad)) + "\n")
    else:
        out.append("Every timed call returned `solved`.\n")

    for key, title in VARIANTS:
        if not med[key]:
            continue
        out.append("## %s\n" % title)
        out.append(table(med[key], FCL_TYPES if key == "fcl" else TYPES))
        out.append("")

    for key in ("ipm/grad", "raycast/grad", "auto/grad"):
        if iters.get(key):
            out.append("## Mean iterations per call, %s\n" % key)
            out.append(table(iters[key], TYPES, fmt=lambda v: "n/a" if v is None else "%.1f" % v))
            out.append("")

    all_rows = {}
    for extra in args.extra:
        cmd, rows = run_extra(extra, args)
        all_rows.update({name: us for name, us, _ in rows})
        out.append("## %s\n" % os.path.basename(extra))
        out.append("Median over %d repetitions of the CPU time per call, microseconds. Command:\n\n```\n%s\n```\n"
                   % (args.repetitions, cmd))
        out.append("| benchmark | median (us) | counters |")
        out.append("|---|---:|---|")
        for name, us, counters in rows:
            out.append("| %s | %s | %s |" % (name, fmt(us), ", ".join("%s = %.3g" % kv for kv in sorted(counters.items()))))
        out.append("")
        # Baseline ratios measured in the same run: X_mpc against X_tvcbf.
        clutter = clutter_data(rows)
        if clutter:
            out.extend(clutter_section(clutter, args.clutter_figure))
        by_name = {name: us for name, us, _ in rows}
        for name, us in by_name.items():
            if name.endswith("_mpc"):
                ours = name[: -len("_mpc")] + "_tvcbf"
                if ours in by_name and by_name[ours] > 0:
                    out.append("Ratio, same run: %s / %s = **%.1fx**\n" % (name, ours, us / by_name[ours]))

    # The whole-tick targets measured on the scenario files themselves (same run).
    ticks = [(name, us, target) for name, target in TICK_TARGETS for n2, us in all_rows.items() if n2 == name]
    if ticks:
        out.append("## Control-tick targets (scenario files, same run)\n")
        out.append("| benchmark | median (us) | target (us) | |")
        out.append("|---|---:|---:|---|")
        for name, us, target in ticks:
            out.append("| %s | %s | <= %g | %s |" % (name, fmt(us), target, "met" if us <= target else "**missed**"))
        out.append("")

    os.makedirs(os.path.dirname(os.path.abspath(args.output)), exist_ok=True)
    with open(args.output, "w") as f:
        f.write("\n".join(out))
    print("wrote " + args.output, file=sys.stderr)


if __name__ == "__main__":
    main()
