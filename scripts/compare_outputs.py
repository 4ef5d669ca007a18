#!/usr/bin/env python3
"""Produce every output of a `tvcbf` binary into a tree, and compare two such
trees with only the wall-clock timings masked. scripts/compare_outputs.sh is
the front end (it builds both trees and compares them); this file does the
work. Standard library only.

usage:
  compare_outputs.py generate BIN DIR [-j N]   write BIN's outputs into DIR
  compare_outputs.py compare DIR_A DIR_B        compare two trees; exit 1 if they differ

`generate` runs from the checkout root (the parent of this script's
directory), whatever the caller's working directory, and names every input
by the same relative path, so that messages which quote a path are the same
for any two binaries. DIR must be missing, empty, or a tree written by an
earlier `generate` (it is then replaced). The tree holds:

  runs/NAME/                 tvcbf run scenarios/NAME.yaml --out ... --quiet
  runs/NAME_seed7/           the same with --seed 7
  runs/NAME_mujoco/          arm scenarios (a top-level `plant:` line): --set plant=mujoco
  runs/NAME_mujoco_seed7/    the same with --seed 7
  status/*.out               exit code, stdout and stderr of every command above and below
  scaling_query.json         tvcbf scaling --input examples/scaling_query.json (stdout)
  scaling_query_interior_point.json   the same with --method interior_point
  malformed_json/NAME.out    tests/malformed/json/NAME.json as the corpus test runs it
                             (cwd tests/malformed/json, `scaling --input NAME.json [NAME.args]`)
  malformed_scenarios/NAME.out  tests/malformed/scenarios/NAME.yaml as the corpus test runs it
                             (cwd tests/malformed/scenarios, `run NAME.yaml --out TMP/out [NAME.args]`,
                             TMP/out written as <OUT>), plus whether --out was created
  batch/                     tvcbf batch scenarios/circles_noise_aware.yaml --seeds 4 --threads 2 --quiet
  batch_shard0/, batch_shard1/  the same batch as --shard 0/2 and 1/2 (--threads 1)
  batch_merged/              tvcbf batch merge batch_shard0 batch_shard1 --out batch_merged --quiet
                             (run with the tree as cwd, so merged_from holds relative names)
  view/NAME.html             tvcbf view on runs/NAME for NAME in VIEW_RUNS (--max-frames 300), run
                             on a copy of the run directory with its timings set to 0 (the page
                             embeds summary.json) and with the tree as cwd
  cli/*.out                  --help / --version / usage-error output of the subcommands
  inputs.sha256              sha256 of every input file (scenarios, models, corpus, examples),
                             so a tree reused as a baseline is refused if the inputs changed
  _generated.txt             binary path and sha256, wall time: NOT compared

`compare` masks exactly these wall-clock fields, on both sides, and compares
everything else byte for byte (numbers outside the masked fields keep their
textual form, so a formatting change is a difference):

  log.csv        the values of the `step_us` column (a value is masked only if it is a number)
  summary.json   the numbers in the top-level `step_time_us` object (its keys stay)
  runs.jsonl     the same, on every line; the lines must also be in ascending seed order
  batch.json     top-level `wall_time_s`; `quantiles.step_time_us_median` and
                 `quantiles.step_time_us_p99` (numbers only, keys stay)

A masked number (or null) is replaced by the JSON string "~timing~". A
timing field that is missing where it must be is itself a difference.
"""
import concurrent.futures
import hashlib
import json
import os
import re
import shutil
import subprocess
import sys
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
MARKER = "_generated.txt"  # written by generate, never compared
NOT_COMPARED = {MARKER}
PLACEHOLDER = '"~timing~"'
TIMEOUT_S = 600
BATCH_SCENARIO = "scenarios/circles_noise_aware.yaml"
VIEW_RUNS = ("circles_tvcbf", "fr3_two_boxes", "fr3_two_boxes_mujoco")  # runs/NAME given to tvcbf view


# ----------------------------------------------------------------------------- generate

def die(msg):
    print(msg, file=sys.stderr)
    sys.exit(2)


def write(path, data):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode("utf-8"))


def record(code, stdout, stderr, extra=""):
    """The .expected layout of tests/malformed, with both sections always present."""
    return (f"exit: {code}\n--- stdout\n".encode() + stdout + b"\n--- stderr\n" + stderr
            + (b"\n" + extra.encode() if extra else b""))


def execute(cmd, cwd, timeout=TIMEOUT_S):
    try:
        r = subprocess.run(cmd, cwd=cwd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                           stderr=subprocess.PIPE, timeout=timeout)
        return r.returncode, r.stdout, r.stderr
    except subprocess.TimeoutExpired as e:
        return "timeout", e.stdout or b"", (e.stderr or b"") + f"\n[killed after {timeout} s]".encode()


def read_args(base):
    """<name>.args as malformed_corpus_test.py reads it: one argument a line, empty lines skipped."""
    if not os.path.exists(base + ".args"):
        return []
    with open(base + ".args", encoding="utf-8") as f:
        return [line.rstrip("\n") for line in f if line.rstrip("\n") != ""]


def is_arm_scenario(path):
    with open(path, encoding="utf-8") as f:
        return any(re.match(r"plant\s*:", line) for line in f)


def input_files():
    files = []
    for top in ("scenarios", "models", "tests/malformed", "examples/scaling_query.json"):
        p = os.path.join(ROOT, top)
        if os.path.isfile(p):
            files.append(top)
        for d, dirs, names in os.walk(p):
            dirs.sort()
            files += [os.path.relpath(os.path.join(d, n), ROOT) for n in sorted(names)]
    return files


def make_jobs(binary, out):
    """Two phases, each a list of (weight, label, function) run on the thread pool; a function
    runs one command (or a few dependent ones), writes its outputs and returns a warning or None.
    The second phase (tvcbf view) reads run directories written by the first."""
    jobs = []

    def job(label, fn, weight=1):
        jobs.append((weight, label, fn))

    def simple(label, cmd, cwd=ROOT, stdout_to=None, weight=1):
        def fn():
            code, so, se = execute(cmd, cwd)
            if stdout_to:
                write(os.path.join(out, stdout_to), so)
                so = b"(written to " + stdout_to.encode() + b")"
            write(os.path.join(out, "status", label + ".out"), record(code, so, se))
            return None if code == 0 else f"{label}: exit {code}: {se.decode(errors='replace').strip()}"
        job(label, fn, weight)

    # tvcbf run, every scenario
    scen = sorted(f for f in os.listdir(os.path.join(ROOT, "scenarios")) if f.endswith(".yaml"))
    for f in scen:
        name = f[:-5]
        rel = "scenarios/" + f
        weight = 10 if name.startswith("rectangle") else 2
        variants = [("", [])]
        if is_arm_scenario(os.path.join(ROOT, rel)):
            variants.append(("_mujoco", ["--set", "plant=mujoco"]))
        for suffix, extra in variants:
            for seed_suffix, seed in (("", []), ("_seed7", ["--seed", "7"])):
                label = "run_" + name + suffix + seed_suffix
                d = os.path.join(out, "runs", name + suffix + seed_suffix)
                simple(label, [binary, "run", rel, *extra, *seed, "--out", d, "--quiet"], weight=weight)

    # tvcbf scaling
    simple("scaling_query", [binary, "scaling", "--input", "examples/scaling_query.json"],
           stdout_to="scaling_query.json")
    simple("scaling_query_interior_point",
           [binary, "scaling", "--input", "examples/scaling_query.json", "--method", "interior_point"],
           stdout_to="scaling_query_interior_point.json")

    # malformed corpus, exactly as tools/tvcbf/test/malformed_corpus_test.py invokes it
    jdir = os.path.join(ROOT, "tests", "malformed", "json")
    for f in sorted(os.listdir(jdir)):
        if f.endswith(".json"):
            name = f[:-5]

            def fn(name=name):
                code, so, se = execute([binary, "scaling", "--input", name + ".json",
                                        *read_args(os.path.join(jdir, name))], jdir, timeout=120)
                write(os.path.join(out, "malformed_json", name + ".out"), record(code, so, se))
            job("malformed_json_" + name, fn)

    sdir = os.path.join(ROOT, "tests", "malformed", "scenarios")
    for f in sorted(os.listdir(sdir)):
        if f.endswith(".yaml"):
            name = f[:-5]

            def fn(name=name):
                tmp = os.path.join(out, "_tmp", name)
                os.makedirs(tmp)
                o = os.path.join(tmp, "out")
                code, so, se = execute([binary, "run", name + ".yaml", "--out", o,
                                        *read_args(os.path.join(sdir, name))], sdir, timeout=120)
                so, se = (s.replace(o.encode(), b"<OUT>") for s in (so, se))
                if os.path.isdir(o):
                    created = "--- out\ncreated, holding " + " ".join(sorted(os.listdir(o))) + "\n"
                    shutil.move(o, os.path.join(out, "malformed_scenarios", name + "_out"))
                elif os.path.lexists(o):
                    created = "--- out\ncreated as a file\n"
                else:
                    created = "--- out\nnot created\n"
                shutil.rmtree(tmp)
                write(os.path.join(out, "malformed_scenarios", name + ".out"), record(code, so, se, created))
            job("malformed_scenario_" + name, fn)

    # batch, and its shards + merge
    simple("batch", [binary, "batch", BATCH_SCENARIO, "--seeds", "4", "--threads", "2",
                     "--out", os.path.join(out, "batch"), "--quiet"], weight=3)

    def shards_and_merge():
        msgs = []
        for i in (0, 1):
            label = f"batch_shard{i}"
            code, so, se = execute([binary, "batch", BATCH_SCENARIO, "--seeds", "4", "--threads", "1",
                                    "--shard", f"{i}/2", "--out", os.path.join(out, label), "--quiet"], ROOT)
            write(os.path.join(out, "status", label + ".out"), record(code, so, se))
            if code != 0:
                msgs.append(f"{label}: exit {code}")
        code, so, se = execute([binary, "batch", "merge", "batch_shard0", "batch_shard1",
                                "--out", "batch_merged", "--quiet"], out)
        write(os.path.join(out, "status", "batch_merge.out"), record(code, so, se))
        if code != 0:
            msgs.append(f"batch merge: exit {code}: {se.decode(errors='replace').strip()}")
        return "; ".join(msgs) or None
    job("batch_shards_merge", shards_and_merge, 3)

    # the command line itself
    for label, args, expect_ok in (
            ("help", ["--help"], True), ("version", ["--version"], True),
            ("run_help", ["run", "--help"], True), ("scaling_help", ["scaling", "--help"], True),
            ("batch_help", ["batch", "--help"], True), ("batch_merge_help", ["batch", "merge", "--help"], True),
            ("view_help", ["view", "--help"], True),
            ("no_subcommand", [], False), ("unknown_subcommand", ["frobnicate"], False),
            ("run_no_out", ["run", "scenarios/circles_static.yaml"], False),
            ("batch_seeds_zero", ["batch", BATCH_SCENARIO, "--seeds", "0"], False)):
        code_label = "cli_" + label

        def fn(args=args, label=label, expect_ok=expect_ok):
            code, so, se = execute([binary, *args], ROOT, timeout=60)
            write(os.path.join(out, "cli", label + ".out"), record(code, so, se))
            return None if (code == 0) == expect_ok else f"cli {label}: unexpected exit {code}"
        job(code_label, fn)

    jobs.sort(key=lambda j: -j[0])  # long runs first

    # tvcbf view, after the runs (phase 2): on a copy of the run directory whose timings
    # are set to 0, so that the page (which embeds summary.json) depends on nothing else
    later = []
    for name in VIEW_RUNS:
        def fn(name=name):
            src = os.path.join(out, "runs", name)
            tmp = os.path.join(out, "_tmp", "view_" + name)
            os.makedirs(tmp)
            for f, mask in (("log.csv", lambda t: mask_csv(t, placeholder="0")),
                            ("geometry.json", lambda t: t),
                            ("summary.json", lambda t: mask_json(t, SUMMARY_TIMING, placeholder="0"))):
                if os.path.isfile(os.path.join(src, f)):
                    with open(os.path.join(src, f), encoding="utf-8") as fh:
                        write(os.path.join(tmp, f), mask(fh.read()))
            page = os.path.join("view", name + ".html")
            os.makedirs(os.path.join(out, "view"), exist_ok=True)
            code, so, se = execute([binary, "view", os.path.relpath(tmp, out), "--out", page,
                                    "--max-frames", "300"], out)
            shutil.rmtree(tmp)
            write(os.path.join(out, "status", "view_" + name + ".out"), record(code, so, se))
            return None if code == 0 else f"view {name}: exit {code}: {se.decode(errors='replace').strip()}"
        later.append((1, "view_" + name, fn))
    return jobs, later


def generate(binary, out, parallel):
    binary = os.path.abspath(binary)
    out = os.path.abspath(out)
    if not (os.path.isfile(binary) and os.access(binary, os.X_OK)):
        die(f"compare_outputs: {binary}: not an executable file")
    if os.path.lexists(out):
        if not os.path.isdir(out):
            die(f"compare_outputs: {out} exists and is not a directory")
        if os.listdir(out) and not os.path.isfile(os.path.join(out, MARKER)):
            die(f"compare_outputs: {out} is not empty and not a tree of this script; refusing to replace it")
        shutil.rmtree(out)
    os.makedirs(out)
    t0 = time.monotonic()

    h = hashlib.sha256()
    lines = []
    for rel in input_files():
        with open(os.path.join(ROOT, rel), "rb") as f:
            lines.append(f"{hashlib.sha256(f.read()).hexdigest()}  {rel}\n")
    write(os.path.join(out, "inputs.sha256"), "".join(lines))

    phases = make_jobs(binary, out)
    warnings = []
    for jobs in phases:
        with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, parallel)) as pool:
            futures = {pool.submit(fn): label for _, label, fn in jobs}
            for fut in concurrent.futures.as_completed(futures):
                try:
                    msg = fut.result()
                except Exception as e:  # a bug here, not in tvcbf: stop
                    die(f"compare_outputs: job {futures[fut]} failed: {e!r}")
                if msg:
                    warnings.append(msg)
    njobs = sum(len(j) for j in phases)
    if os.path.isdir(os.path.join(out, "_tmp")):
        os.rmdir(os.path.join(out, "_tmp"))
    wall = time.monotonic() - t0
    with open(binary, "rb") as f:
        bsha = hashlib.sha256(f.read()).hexdigest()
    write(os.path.join(out, MARKER),
          f"binary: {binary}\nsha256: {bsha}\nroot: {ROOT}\njobs: {njobs}\n"
          f"parallel: {parallel}\nwall_time_s: {wall:.2f}\n")
    for w in sorted(warnings):
        print(f"compare_outputs: warning: {w}", file=sys.stderr)
    print(f"generated {out}: {njobs} jobs in {wall:.2f} s (-j {parallel}) with {binary}")


# ----------------------------------------------------------------------------- JSON with spans

class JsonError(ValueError):
    pass


_NUM = re.compile(r"-?(?:0|[1-9][0-9]*)(?:\.[0-9]+)?(?:[eE][+-]?[0-9]+)?")
_WS = " \t\r\n"


class Node:
    __slots__ = ("kind", "start", "end", "items")

    def __init__(self, kind, start, end, items=None):
        self.kind, self.start, self.end, self.items = kind, start, end, items


def parse_json(text):
    """A strict JSON parser that keeps each value's [start, end) span in the text.
    objects: items = [(key, Node)], arrays: items = [Node]."""
    n = len(text)

    def ws(i):
        while i < n and text[i] in _WS:
            i += 1
        return i

    def string(i):
        j = i + 1
        while True:
            if j >= n:
                raise JsonError(f"unterminated string at {i}")
            c = text[j]
            if c == '"':
                break
            if c == "\\":
                j += 2
                continue
            if ord(c) < 0x20:
                raise JsonError(f"control character in string at {j}")
            j += 1
        return json.loads(text[i:j + 1]), j + 1

    def value(i, depth):
        if depth > 200:
            raise JsonError("nesting too deep")
        i = ws(i)
        if i >= n:
            raise JsonError("unexpected end")
        c = text[i]
        if c == "{":
            items = []
            j = ws(i + 1)
            if j < n and text[j] == "}":
                return Node("object", i, j + 1, items), j + 1
            while True:
                j = ws(j)
                if j >= n or text[j] != '"':
                    raise JsonError(f"expected a key at {j}")
                key, j = string(j)
                j = ws(j)
                if j >= n or text[j] != ":":
                    raise JsonError(f"expected ':' at {j}")
                v, j = value(j + 1, depth + 1)
                items.append((key, v))
                j = ws(j)
                if j < n and text[j] == ",":
                    j += 1
                    continue
                if j < n and text[j] == "}":
                    return Node("object", i, j + 1, items), j + 1
                raise JsonError(f"expected ',' or '}}' at {j}")
        if c == "[":
            items = []
            j = ws(i + 1)
            if j < n and text[j] == "]":
                return Node("array", i, j + 1, items), j + 1
            while True:
                v, j = value(j, depth + 1)
                items.append(v)
                j = ws(j)
                if j < n and text[j] == ",":
                    j += 1
                    continue
                if j < n and text[j] == "]":
                    return Node("array", i, j + 1, items), j + 1
                raise JsonError(f"expected ',' or ']' at {j}")
        if c == '"':
            _, j = string(i)
            return Node("string", i, j), j
        for lit in ("true", "false", "null"):
            if text.startswith(lit, i):
                return Node("null" if lit == "null" else "bool", i, i + len(lit)), i + len(lit)
        m = _NUM.match(text, i)
        if m:
            return Node("number", i, m.end()), m.end()
        raise JsonError(f"unexpected character {c!r} at {i}")

    root, i = value(0, 0)
    if ws(i) != n:
        raise JsonError(f"trailing text at {ws(i)}")
    return root


def get(node, path):
    for key in path:
        if node.kind != "object":
            return None
        matches = [v for k, v in node.items if k == key]
        if len(matches) != 1:
            return None
        node = matches[0]
    return node


def leaves(node):
    if node.kind in ("object", "array"):
        for it in node.items:
            yield from leaves(it[1] if node.kind == "object" else it)
    else:
        yield node


def mask_json(text, paths, placeholder=PLACEHOLDER):
    """Replace the number/null leaves under each path by placeholder. Raises JsonError
    if the text is not JSON or a path is missing."""
    root = parse_json(text)
    spans = []
    for path in paths:
        node = get(root, path)
        if node is None:
            raise JsonError("timing field " + ".".join(path) + " not found")
        spans += [(lf.start, lf.end) for lf in leaves(node) if lf.kind in ("number", "null")]
    out, last = [], 0
    for s, e in sorted(spans):
        out.append(text[last:s])
        out.append(placeholder)
        last = e
    out.append(text[last:])
    return "".join(out)


def json_path_at(text, offset):
    """The dotted path of the innermost value whose span holds offset (for messages)."""
    try:
        node = parse_json(text)
    except JsonError:
        return None
    path = []
    while node.kind in ("object", "array"):
        kids = node.items if node.kind == "object" else list(enumerate(node.items))
        for k, v in kids:
            if v.start <= offset < v.end:
                path.append(f"[{k}]" if isinstance(k, int) else ("." if path else "") + k)
                node = v
                break
        else:
            break
    return "".join(path) or "(top level)"


# ----------------------------------------------------------------------------- masking rules

_CSV_NUM = re.compile(r"-?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?|-?inf|nan")
SUMMARY_TIMING = [("step_time_us",)]
BATCH_TIMING = [("wall_time_s",), ("quantiles", "step_time_us_median"), ("quantiles", "step_time_us_p99")]


def mask_csv(text, column="step_us", placeholder="~timing~"):
    lines = text.split("\n")
    header = lines[0].split(",")
    if header.count(column) != 1:
        raise JsonError(f"the header has {header.count(column)} columns named {column} (expected 1)")
    c = header.index(column)
    for i in range(1, len(lines)):
        fields = lines[i].split(",")
        if len(fields) == len(header) and _CSV_NUM.fullmatch(fields[c]):
            fields[c] = placeholder
            lines[i] = ",".join(fields)
    return "\n".join(lines)


def mask_jsonl(text):
    lines = text.split("\n")
    seeds = []
    for i, line in enumerate(lines):
        if line == "" and i == len(lines) - 1:
            continue
        try:
            lines[i] = mask_json(line, SUMMARY_TIMING)
            seed = get(parse_json(line), ("seed",))
            seeds.append(int(line[seed.start:seed.end]) if seed is not None and seed.kind == "number" else None)
        except JsonError as e:
            raise JsonError(f"line {i + 1}: {e}")
    if None in seeds or any(y <= x for x, y in zip(seeds, seeds[1:])):
        raise JsonError(f"the lines are not in strictly ascending seed order: seeds {seeds}")
    return "\n".join(lines)


def masker(rel):
    base = os.path.basename(rel)
    if base == "log.csv":
        return "csv", mask_csv
    if base == "summary.json":
        return "json", lambda t: mask_json(t, SUMMARY_TIMING)
    if base == "runs.jsonl":
        return "jsonl", mask_jsonl
    if base == "batch.json":
        return "json", lambda t: mask_json(t, BATCH_TIMING)
    return None, None


# ----------------------------------------------------------------------------- compare

def short(s, n=100):
    s = repr(s)
    return s if len(s) <= n else s[:n - 3] + "..."


def first_difference(kind, a, b):
    """A one-line description of the first difference of two (masked) texts."""
    la, lb = a.split("\n"), b.split("\n")
    for i in range(max(len(la), len(lb))):
        x = la[i] if i < len(la) else None
        y = lb[i] if i < len(lb) else None
        if x == y:
            continue
        where = f"line {i + 1}"
        if x is None or y is None:
            return f"{where}: only in {'B' if x is None else 'A'}: {short(y if x is None else x)}"
        if kind == "csv" and i > 0:
            header = la[0].split(",")
            fx, fy = x.split(","), y.split(",")
            for k in range(max(len(fx), len(fy))):
                vx = fx[k] if k < len(fx) else "<none>"
                vy = fy[k] if k < len(fy) else "<none>"
                if vx != vy:
                    col = header[k] if k < len(header) else f"#{k + 1}"
                    return f"{where}, column {col}: A {vx} vs B {vy}"
        off = next((k for k in range(min(len(x), len(y))) if x[k] != y[k]), min(len(x), len(y)))
        if kind in ("json", "jsonl"):
            line_text = x if kind == "jsonl" else a
            line_off = off if kind == "jsonl" else sum(len(l) + 1 for l in la[:i]) + off
            path = json_path_at(line_text, line_off)
            if path:
                where += f", field {path}"
        lo = max(0, off - 30)
        return f"{where}: A {short(x[lo:off + 50])} vs B {short(y[lo:off + 50])}"
    return "texts differ"  # not reached


def compare_file(path_a, path_b, rel):
    """None if equal (after masking), else a description."""
    with open(path_a, "rb") as f:
        ra = f.read()
    with open(path_b, "rb") as f:
        rb = f.read()
    kind, fn = masker(rel)
    if kind is None:
        if ra == rb:
            return None
        try:
            return first_difference("json" if rel.endswith(".json") else None, ra.decode("utf-8"), rb.decode("utf-8"))
        except UnicodeDecodeError:
            off = next((k for k in range(min(len(ra), len(rb))) if ra[k] != rb[k]), min(len(ra), len(rb)))
            return f"binary files differ at byte {off} (sizes {len(ra)} vs {len(rb)})"
    try:
        ta, tb = ra.decode("utf-8"), rb.decode("utf-8")
    except UnicodeDecodeError:
        return None if ra == rb else "not UTF-8 and not equal"
    errors = []
    for side, t in (("A", ta), ("B", tb)):
        try:
            masked = fn(t)
        except JsonError as e:
            errors.append(f"cannot mask the timings of {side}: {e}")
            masked = None
        if side == "A":
            ma = masked
        else:
            mb = masked
    if errors:
        return "; ".join(errors)
    if ma == mb:
        return None
    return first_difference(kind, ma, mb)


def tree(d):
    files, dirs = set(), set()
    for cur, subdirs, names in os.walk(d):
        rel = os.path.relpath(cur, d)
        for s in subdirs:
            dirs.add(os.path.normpath(os.path.join(rel, s)))
        for nm in names:
            r = os.path.normpath(os.path.join(rel, nm))
            if r not in NOT_COMPARED:
                files.add(r)
    return files, dirs


def compare(dir_a, dir_b):
    for d in (dir_a, dir_b):
        if not os.path.isdir(d):
            die(f"compare_outputs: {d}: not a directory")
    fa, da = tree(dir_a)
    fb, db = tree(dir_b)
    bad = 0
    for r in sorted(fa - fb):
        print(f"ONLY IN A  {r}")
    for r in sorted(fb - fa):
        print(f"ONLY IN B  {r}")
    for r in sorted((da - db) - {os.path.dirname(x) for x in fa}):
        print(f"ONLY IN A  {r}/ (directory)")
    for r in sorted((db - da) - {os.path.dirname(x) for x in fb}):
        print(f"ONLY IN B  {r}/ (directory)")
    set_differs = fa != fb or da != db
    common = sorted(fa & fb)
    for r in common:
        msg = compare_file(os.path.join(dir_a, r), os.path.join(dir_b, r), r)
        if msg:
            bad += 1
            print(f"DIFFERS    {r}: {msg}")
    extra = ""
    if set_differs:
        extra = f"; file sets differ ({len(fa - fb)} only in A, {len(fb - fa)} only in B)"
    print(f"compared {len(common)} files, {bad} differ{extra}")
    return 1 if bad or set_differs else 0


def main(argv):
    if len(argv) >= 3 and argv[0] == "generate":
        rest = argv[1:]
        parallel = 2
        if "-j" in rest:
            k = rest.index("-j")
            if k + 1 >= len(rest) or not rest[k + 1].isdigit() or int(rest[k + 1]) < 1:
                die("compare_outputs: -j must be a positive integer")
            parallel = int(rest[k + 1])
            del rest[k:k + 2]
        if len(rest) != 2:
            die(__doc__)
        generate(rest[0], rest[1], parallel)
        return 0
    if len(argv) == 3 and argv[0] == "compare":
        return compare(argv[1], argv[2])
    die(__doc__)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
