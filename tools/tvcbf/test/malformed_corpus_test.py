#!/usr/bin/env python3
"""The malformed-input corpus (tests/malformed/, its README.md describes it):
every bad scenario file must make `tvcbf run` print exactly its expected
error and exit with its expected code, and every bad `tvcbf scaling` query
exactly its expected error (on stderr, or in the results on stdout).

Each case runs with the corpus directory as the working directory and the
bare file name as the argument (`tvcbf run dt_negative.yaml --out TMP/out`,
`tvcbf scaling --input json_empty.json`), so the messages name the file
without a machine-specific path. The temporary --out directory is written
as <OUT> in the comparison, should a message ever name it.

usage: malformed_corpus_test.py path/to/tvcbf [path/to/source_dir] [--update]

--update rewrites every .expected file from the tool's current output
instead of comparing. Read each rewritten file (git diff) before keeping
it: an expected file records what the tool must print, not what it happens
to print.
"""
import difflib
import os
import shlex
import shutil
import subprocess
import sys
import tempfile
import unittest

TOOL = None
CORPUS = None
UPDATE = False

KINDS = {"scenarios": ".yaml", "json": ".json"}
SECTIONS = ("stderr", "stdout")


def case_names(kind):
    d = os.path.join(CORPUS, kind)
    return sorted(f[:-len(KINDS[kind])] for f in os.listdir(d) if f.endswith(KINDS[kind]))


def parse_expected(path):
    """{"exit": int, "stderr": str, "stdout": str}; a stream without a section must be empty."""
    with open(path, encoding="utf-8", newline="") as f:
        lines = f.read().splitlines(keepends=True)
    if not lines or not lines[0].startswith("exit: "):
        raise ValueError(f"{path}: the first line must be 'exit: <code>'")
    exp = {"exit": int(lines[0][len("exit: "):].strip()), "stderr": "", "stdout": ""}
    current = None
    seen = set()
    for line in lines[1:]:
        marker = line.rstrip("\n")
        if marker in ("--- " + s for s in SECTIONS):
            current = marker[4:]
            if current in seen:
                raise ValueError(f"{path}: section '{marker}' appears twice")
            seen.add(current)
            continue
        if current is None:
            raise ValueError(f"{path}: text before the first '--- stderr' / '--- stdout' line: {line!r}")
        exp[current] += line
    return exp


def format_expected(code, stderr, stdout):
    text = f"exit: {code}\n"
    for name, body in (("stderr", stderr), ("stdout", stdout)):
        if body:
            if not body.endswith("\n"):
                raise ValueError(f"{name} does not end with a newline; the format cannot record that: {body!r}")
            text += f"--- {name}\n{body}"
    return text


def read_args(base):
    path = base + ".args"
    if not os.path.exists(path):
        return []
    with open(path, encoding="utf-8") as f:
        return [line.rstrip("\n") for line in f if line.rstrip("\n") != ""]


def run_case(kind, name, tmp):
    d = os.path.join(CORPUS, kind)
    args = read_args(os.path.join(d, name))
    out = os.path.join(tmp, "out")
    if kind == "scenarios":
        cmd = [TOOL, "run", name + ".yaml", "--out", out, *args]
    else:
        cmd = [TOOL, "scaling", "--input", name + ".json", *args]
    r = subprocess.run(cmd, cwd=d, stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=120)
    stderr = r.stderr.decode("utf-8", "replace").replace(out, "<OUT>")
    stdout = r.stdout.decode("utf-8", "replace").replace(out, "<OUT>")
    return cmd, r.returncode, stderr, stdout, out


def diff(expected, actual, what):
    return "".join(difflib.unified_diff(expected.splitlines(keepends=True), actual.splitlines(keepends=True),
                                        fromfile=f"expected {what}", tofile=f"actual {what}"))


class MalformedCorpus(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.addCleanup(self.tmp.cleanup)

    def test_corpus_is_complete(self):
        """Both directories hold cases, every case has an .expected file, and every
        .expected / .args file belongs to a case."""
        for kind, ext in KINDS.items():
            d = os.path.join(CORPUS, kind)
            names = set(case_names(kind))
            self.assertTrue(names, f"no {ext} cases in {d}")
            for n in sorted(names):
                self.assertTrue(os.path.isfile(os.path.join(d, n + ".expected")), f"{kind}/{n}{ext} has no .expected")
            for f in sorted(os.listdir(d)):
                stem, dot, suffix = f.rpartition(".")
                if dot and suffix in ("expected", "args"):
                    self.assertIn(stem, names, f"{kind}/{f} has no {ext} case")
                elif os.path.isfile(os.path.join(d, f)):
                    self.assertTrue(f.endswith(ext), f"{kind}/{f}: unexpected file (cases are <name>{ext})")
                if suffix == "expected":
                    parse_expected(os.path.join(d, f))  # well-formed

    def check_kind(self, kind):
        for name in case_names(kind):
            with self.subTest(case=f"{kind}/{name}"):
                base = os.path.join(CORPUS, kind, name)
                cmd, code, stderr, stdout, out = run_case(kind, name, self.tmp.name)
                out_listing = sorted(os.listdir(out)) if os.path.isdir(out) else None
                if os.path.isdir(out):
                    shutil.rmtree(out)
                elif os.path.lexists(out):
                    os.remove(out)
                if UPDATE:
                    with open(base + ".expected", "w", encoding="utf-8", newline="") as f:
                        f.write(format_expected(code, stderr, stdout))
                    continue
                if not os.path.isfile(base + ".expected"):
                    self.fail(f"{kind}/{name}: no .expected file (README.md: adding a case)")
                exp = parse_expected(base + ".expected")
                shown = "cd " + shlex.quote(os.path.join(CORPUS, kind)) + " && " + shlex.join(cmd)
                problems = []
                if code != exp["exit"]:
                    problems.append(f"exit code {code}, expected {exp['exit']}")
                for s in SECTIONS:
                    if (stderr if s == "stderr" else stdout) != exp[s]:
                        problems.append(diff(exp[s], stderr if s == "stderr" else stdout, s) or f"{s} differs")
                if kind == "scenarios" and code != 0 and out_listing is not None:
                    # docs/scenarios.md: a rejected file or override writes nothing
                    # and does not create the --out directory.
                    problems.append(f"--out directory created by a failed run, holding {out_listing}")
                if code < 0:
                    problems.append(f"killed by signal {-code}")
                if problems:
                    self.fail(f"\n{shown}\n" + "\n".join(problems))

    def test_scenarios(self):
        """`tvcbf run` on every scenarios/<name>.yaml (plus <name>.args)."""
        self.check_kind("scenarios")

    def test_scaling_queries(self):
        """`tvcbf scaling --input` on every json/<name>.json (plus <name>.args)."""
        self.check_kind("json")


if __name__ == "__main__":
    argv = sys.argv[1:]
    if "--update" in argv:
        UPDATE = True
        argv.remove("--update")
    if not argv:
        sys.exit(__doc__)
    TOOL = os.path.abspath(argv[0])
    src = os.path.abspath(argv[1]) if len(argv) > 1 and not argv[1].startswith("-") else \
        os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))
    CORPUS = os.path.join(src, "tests", "malformed")
    rest = argv[2:] if len(argv) > 1 and not argv[1].startswith("-") else argv[1:]
    unittest.main(argv=[sys.argv[0]] + rest, verbosity=2)
