#!/usr/bin/env python3
"""Contract tests for `tvcbf scaling` (docs/cli.md), run against the built tool.

Usage: scaling_cli_test.py PATH_TO_TVCBF [unittest arguments...]

Standard library only. Exits non-zero if any test fails.
"""

import json
import math
import os
import subprocess
import sys
import tempfile
import unittest

TVCBF = None  # set from argv in main

OK_KEYS = ["status", "alpha", "point", "grad_a", "grad_b", "iterations"]
SHAPE_TYPES = ["sphere", "capsule", "cylinder", "cone", "ellipsoid", "box", "polytope", "padded_polygon"]

# Accuracy checked with "tolerance": 1e-12. ScalingSettings::tolerance
# promises alpha to about that relative error and the point/gradients to
# about its square root; the bounds leave a margin over both.
ALPHA_RTOL = 1e-8
VEC_ATOL = 1e-6


def run_tvcbf(args, stdin_text=""):
    return subprocess.run([TVCBF] + list(args), input=stdin_text, capture_output=True, text=True, timeout=120)


def strict_loads(text):
    """json.loads that rejects NaN/Infinity tokens and null values anywhere."""

    def reject_constant(name):
        raise ValueError("non-finite number %s in output" % name)

    doc = json.loads(text, parse_constant=reject_constant)

    def walk(v, path):
        if v is None:
            raise ValueError("null at %s" % path)
        if isinstance(v, dict):
            for k, x in v.items():
                walk(x, path + "." + k)
        elif isinstance(v, list):
            for i, x in enumerate(v):
                walk(x, "%s[%d]" % (path, i))

    walk(doc, "")
    return doc


def sphere(radius, position, **extra):
    s = {"type": "sphere", "radius": radius, "position": list(position)}
    s.update(extra)
    return s


def unit_cube_polytope(position, half=1.0):
    return {
        "type": "polytope",
        "A": [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]],
        "b": [half] * 6,
        "position": list(position),
    }


def padded_square(position, radius=0.5):
    """The square |x|, |y| <= 1 of the body xy plane, padded by radius."""
    return {
        "type": "padded_polygon",
        "C": [[1, 0], [-1, 0], [0, 1], [0, -1]],
        "d": [1, 1, 1, 1],
        "radius": radius,
        "position": list(position),
    }


# One shape of every type at the origin, with the closed-form alpha against a
# unit sphere centred at `probe` (all on symmetry axes, where the Minkowski
# sum's radial extent is the sum of the two extents along the axis).
EVERY_TYPE = [
    # (shape, probe position of the unit sphere, expected alpha)
    ({"type": "sphere", "radius": 2.0, "position": [0, 0, 0]}, [6, 0, 0], 6 / 3),
    # capsule along body x: extent 1 + 0.5 along x
    ({"type": "capsule", "radius": 0.5, "length": 2.0, "position": [0, 0, 0]}, [5, 0, 0], 5 / 2.5),
    # capsule sideways: extent 0.5 along y
    ({"type": "capsule", "radius": 0.5, "length": 2.0, "position": [0, 0, 0]}, [0, 3, 0], 3 / 1.5),
    # cylinder along body x: extent 1 (half length) along x, 0.5 along z
    ({"type": "cylinder", "radius": 0.5, "length": 2.0, "position": [0, 0, 0]}, [5, 0, 0], 5 / 2),
    ({"type": "cylinder", "radius": 0.5, "length": 2.0, "position": [0, 0, 0]}, [0, 0, 3], 3 / 1.5),
    # cone, height 4: base disk at x = +1, apex at x = -3
    ({"type": "cone", "height": 4.0, "half_angle": 0.5, "position": [0, 0, 0]}, [5, 0, 0], 5 / 2),
    ({"type": "cone", "height": 4.0, "half_angle": 0.5, "position": [0, 0, 0]}, [-5, 0, 0], 5 / 4),
    ({"type": "ellipsoid", "semi_axes": [2.0, 1.0, 0.5], "position": [0, 0, 0]}, [6, 0, 0], 6 / 3),
    ({"type": "ellipsoid", "semi_axes": [2.0, 1.0, 0.5], "position": [0, 0, 0]}, [0, 0, 3], 3 / 1.5),
    ({"type": "box", "size": [2.0, 4.0, 6.0], "position": [0, 0, 0]}, [5, 0, 0], 5 / 2),
    ({"type": "box", "size": [2.0, 4.0, 6.0], "position": [0, 0, 0]}, [0, 8, 0], 8 / 3),
    (unit_cube_polytope([0, 0, 0]), [5, 0, 0], 5 / 2),
    # padded square, half size 1 in body x and y, radius 0.5
    (padded_square([0, 0, 0]), [5, 0, 0], 5 / 2.5),
    (padded_square([0, 0, 0]), [0, 0, 3], 3 / 1.5),
]


class TestCase(unittest.TestCase):
    def scaling(self, doc, args=(), expect_rc=0):
        """Runs `tvcbf scaling` on doc (a dict, or raw text); returns the parsed output."""
        text = doc if isinstance(doc, str) else json.dumps(doc)
        proc = run_tvcbf(["scaling"] + list(args), text)
        self.assertEqual(proc.returncode, expect_rc, "stdout: %r\nstderr: %r" % (proc.stdout, proc.stderr))
        if expect_rc != 0:
            return proc
        return strict_loads(proc.stdout)

    def results(self, pairs, args=(), tolerance=1e-12):
        doc = {"pairs": pairs}
        if tolerance is not None:
            doc["tolerance"] = tolerance
        out = self.scaling(doc, args)
        self.assertEqual(list(out.keys()), ["results"])
        self.assertEqual(len(out["results"]), len(pairs))
        return out["results"]

    def assertOkShape(self, r):
        """The exact shape of an "ok" result: names, order, types, lengths."""
        self.assertEqual(r.get("status"), "ok", r)
        self.assertEqual(list(r.keys()), OK_KEYS)
        self.assertIsInstance(r["alpha"], float)
        for key, n in (("point", 3), ("grad_a", 6), ("grad_b", 6)):
            self.assertIsInstance(r[key], list)
            self.assertEqual(len(r[key]), n, key)
            for x in r[key]:
                self.assertIsInstance(x, (int, float))
                self.assertNotIsInstance(x, bool)
                self.assertTrue(math.isfinite(x))
        self.assertIsInstance(r["iterations"], int)
        self.assertGreaterEqual(r["iterations"], 0)

    def assertErrorResult(self, r):
        self.assertEqual(r.get("status"), "error", r)
        self.assertEqual(list(r.keys())[:2], ["status", "message"])
        self.assertIsInstance(r["message"], str)
        self.assertTrue(r["message"])

    def assertNotInputError(self, r):
        """The pair was parsed: either solved, or a solver failure (never an input error)."""
        if r.get("status") == "ok":
            self.assertOkShape(r)
        else:
            self.assertErrorResult(r)
            self.assertIn("solver_status", r, "input rejected: %s" % r.get("message"))

    def assertVecClose(self, got, want, atol=VEC_ATOL, msg=None):
        self.assertEqual(len(got), len(want))
        for i, (g, w) in enumerate(zip(got, want)):
            self.assertLessEqual(abs(g - w), atol, "%s[%d]: got %r, want %r (%s)" % (msg or "", i, got, want, msg))

    def assertAlpha(self, r, want, msg=None):
        self.assertOkShape(r)
        self.assertLessEqual(abs(r["alpha"] - want), ALPHA_RTOL * max(1.0, abs(want)),
                             "alpha %r, want %r (%s)" % (r["alpha"], want, msg))


# --------------------------------------------------------------------- tool


class ToolTest(TestCase):
    def test_version(self):
        proc = run_tvcbf(["--version"])
        self.assertEqual(proc.returncode, 0, proc.stderr)
        self.assertEqual(proc.stdout.strip(), "0.1.0")

    def test_help(self):
        proc = run_tvcbf(["--help"])
        self.assertEqual(proc.returncode, 0, proc.stderr)
        self.assertIn("scaling", proc.stdout)

    def test_scaling_help(self):
        proc = run_tvcbf(["scaling", "--help"])
        self.assertEqual(proc.returncode, 0, proc.stderr)
        for word in ("--input", "--method", "interior_point", "support_raycast"):
            self.assertIn(word, proc.stdout)

    def test_unknown_subcommand(self):
        proc = run_tvcbf(["frobnicate"])
        self.assertNotEqual(proc.returncode, 0)
        self.assertIn("frobnicate", proc.stderr)
        self.assertIn("subcommand", proc.stderr)
        self.assertEqual(proc.stdout, "")

    def test_no_subcommand(self):
        proc = run_tvcbf([])
        self.assertNotEqual(proc.returncode, 0)
        self.assertTrue(proc.stderr)

    def test_unknown_option(self):
        proc = run_tvcbf(["scaling", "--frobnicate"], '{"pairs": []}')
        self.assertEqual(proc.returncode, 2)
        self.assertIn("--frobnicate", proc.stderr)

    def test_bad_method(self):
        proc = run_tvcbf(["scaling", "--method", "newton"], '{"pairs": []}')
        self.assertEqual(proc.returncode, 2)
        self.assertIn("--method", proc.stderr)
        self.assertEqual(proc.stdout, "")

    def test_methods_accepted(self):
        for method in ("interior_point", "support_raycast"):
            out = self.scaling({"pairs": []}, ["--method", method])
            self.assertEqual(out, {"results": []})


# ------------------------------------------------------------ output contract


class ContractTest(TestCase):
    def test_empty_pairs(self):
        proc = run_tvcbf(["scaling"], '{"pairs": []}')
        self.assertEqual(proc.returncode, 0, proc.stderr)
        self.assertEqual(strict_loads(proc.stdout), {"results": []})
        self.assertEqual(proc.stderr, "")

    def test_coincident_origins_result_shape_and_precision(self):
        # Coincident origins: alpha* = 0 exactly, point = the common origin,
        # zero gradients. Positions with 17 significant digits must come back
        # bit-for-bit (full-precision output).
        positions = [[0.1, 0.2, 1 / 3], [-1e-300, 12345.678901234567, 2 ** -40], [7.0, -0.0, 1e300]]
        pairs = [{"a": sphere(1.0, p), "b": sphere(0.5, p, quaternion=[0.5, 0.5, 0.5, 0.5])} for p in positions]
        results = self.results(pairs)
        for r, p in zip(results, positions):
            self.assertOkShape(r)
            self.assertEqual(r["alpha"], 0.0)
            self.assertEqual(r["point"], p)
            self.assertEqual(r["grad_a"], [0.0] * 6)
            self.assertEqual(r["grad_b"], [0.0] * 6)

    def test_raw_output_keys_in_contract_order(self):
        p = [1.0, 2.0, 3.0]
        proc = run_tvcbf(["scaling"], json.dumps({"pairs": [{"a": sphere(1, p), "b": sphere(1, p)}]}))
        self.assertEqual(proc.returncode, 0, proc.stderr)
        text = proc.stdout
        positions = [text.index('"%s"' % k) for k in ["results"] + OK_KEYS]
        self.assertEqual(positions, sorted(positions), text)
        self.assertNotIn("NaN", text)
        self.assertNotIn("Infinity", text)

    def check_sphere_pair(self, ra, pa, rb, pb, result):
        d = [pb[i] - pa[i] for i in range(3)]
        dist = math.sqrt(sum(x * x for x in d))
        u = [x / dist for x in d]
        alpha = dist / (ra + rb)
        n = [x / (ra + rb) for x in u]
        point = [pa[i] + alpha * ra * u[i] for i in range(3)]
        self.assertAlpha(result, alpha)
        self.assertLessEqual(abs(result["alpha"] - alpha), ALPHA_RTOL * alpha)
        self.assertVecClose(result["point"], point, atol=VEC_ATOL * max(1.0, dist), msg="point")
        self.assertVecClose(result["grad_b"], n + [0.0, 0.0, 0.0], msg="grad_b")
        self.assertVecClose(result["grad_a"], [-x for x in n] + [0.0, 0.0, 0.0], msg="grad_a")

    SPHERE_CASES = [
        # (Ra, position A, Rb, position B)
        (1.0, [0, 0, 0], 1.0, [3, 0, 0]),
        (0.5, [1, 2, 3], 1.5, [1, 2, 3.5]),  # overlapping: alpha < 1
        (0.3, [-1, 0.5, 2], 0.7, [2, -3, 4]),
        (2.0, [100, -200, 50], 0.25, [101, -199, 49]),
    ]

    def sphere_pairs(self):
        pairs = []
        for ra, pa, rb, pb in self.SPHERE_CASES:
            # Orientation is irrelevant for spheres; give B a rotated pose.
            pairs.append({"a": sphere(ra, pa), "b": sphere(rb, pb, quaternion=[0.9, 0.1, -0.3, 0.2])})
        return pairs

    def test_sphere_sphere_closed_form(self):
        results = self.results(self.sphere_pairs())
        for (ra, pa, rb, pb), r in zip(self.SPHERE_CASES, results):
            with self.subTest(ra=ra, pa=pa, rb=rb, pb=pb):
                self.check_sphere_pair(ra, pa, rb, pb, r)

    def test_sphere_sphere_closed_form_support_raycast(self):
        results = self.results(self.sphere_pairs(), ["--method", "support_raycast"])
        for (ra, pa, rb, pb), r in zip(self.SPHERE_CASES, results):
            with self.subTest(ra=ra, pa=pa, rb=rb, pb=pb):
                self.check_sphere_pair(ra, pa, rb, pb, r)

    def test_swapping_pair_swaps_gradients(self):
        a, b = sphere(1.0, [0, 0, 0]), sphere(2.0, [0, 4, 0])
        r_ab, r_ba = self.results([{"a": a, "b": b}, {"a": b, "b": a}])
        self.assertAlpha(r_ab, 4 / 3)
        self.assertAlpha(r_ba, 4 / 3)
        self.assertVecClose(r_ab["grad_a"], r_ba["grad_b"])
        self.assertVecClose(r_ab["grad_b"], r_ba["grad_a"])

    def test_tolerance_optional(self):
        out = self.scaling({"pairs": [{"a": sphere(1, [0, 0, 0]), "b": sphere(1, [3, 0, 0])}]})
        r = out["results"][0]
        self.assertOkShape(r)
        self.assertLessEqual(abs(r["alpha"] - 1.5), 1e-6)

    def test_results_in_input_order(self):
        # Coincident pairs do not depend on the solver: the point identifies the pair.
        pairs = [{"a": sphere(1, [i, 0, 0]), "b": sphere(1, [i, 0, 0])} for i in range(5)]
        pairs.insert(2, {"a": sphere(-1, [0, 0, 0]), "b": sphere(1, [0, 0, 0])})
        results = self.results(pairs)
        self.assertErrorResult(results[2])
        self.assertTrue(results[2]["message"].startswith("pairs[2].a.radius"), results[2])
        for r, i in zip(results[:2] + results[3:], range(5)):
            self.assertOkShape(r)
            self.assertEqual(r["point"], [float(i), 0.0, 0.0])


# -------------------------------------------------------------------- shapes


class ShapeTest(TestCase):
    def every_type_pairs(self):
        return [{"a": shape, "b": sphere(1.0, probe)} for shape, probe, _ in EVERY_TYPE]

    def test_every_type_parses(self):
        self.assertEqual(sorted({s["type"] for s, _, _ in EVERY_TYPE}), sorted(SHAPE_TYPES))
        for r, (shape, _, _) in zip(self.results(self.every_type_pairs()), EVERY_TYPE):
            with self.subTest(type=shape["type"]):
                self.assertNotInputError(r)

    def test_every_type_parses_as_b(self):
        pairs = [{"a": sphere(1.0, probe), "b": shape} for shape, probe, _ in EVERY_TYPE]
        for r, (shape, _, _) in zip(self.results(pairs), EVERY_TYPE):
            with self.subTest(type=shape["type"]):
                self.assertNotInputError(r)

    def test_every_type_closed_form(self):
        for r, (shape, probe, alpha) in zip(self.results(self.every_type_pairs()), EVERY_TYPE):
            with self.subTest(type=shape["type"], probe=probe):
                self.assertAlpha(r, alpha, shape["type"])
                # d alpha / d r_B is along the axis towards the probe, magnitude alpha/|d|.
                dist = math.sqrt(sum(x * x for x in probe))
                n = [alpha / dist * x / dist for x in probe]
                self.assertVecClose(r["grad_b"][:3], n, msg="grad_b position part")
                self.assertVecClose(r["grad_a"][:3], [-x for x in n], msg="grad_a position part")

    def rotated_box(self, quaternion=None):
        box = {"type": "box", "size": [2.0, 4.0, 6.0], "position": [0, 0, 0]}
        if quaternion is not None:
            box["quaternion"] = quaternion
        return box

    def test_quaternion_is_w_x_y_z(self):
        # 90 degrees about z maps body x (half size 1) onto world y.
        c = math.sqrt(0.5)
        probe = sphere(1.0, [0, 5, 0])
        r_rot, r_id = self.results([
            {"a": self.rotated_box([c, 0, 0, c]), "b": probe},
            {"a": self.rotated_box([1, 0, 0, 0]), "b": probe},
        ])
        self.assertAlpha(r_rot, 5 / 2)
        self.assertAlpha(r_id, 5 / 3)

    def test_quaternion_defaults_to_identity(self):
        probe = sphere(1.0, [1, 5, 2])
        r_default, r_id = self.results([
            {"a": self.rotated_box(), "b": probe},
            {"a": self.rotated_box([1, 0, 0, 0]), "b": probe},
        ])
        self.assertOkShape(r_default)
        self.assertEqual(r_default, r_id)

    def test_quaternion_normalised(self):
        probe = sphere(1.0, [1.5, 4.0, -2.0])
        cases = [
            ([3.0, 0, 0, 0], [1.0, 0, 0, 0]),
            ([1.0, 0, 0, 1.0], [math.sqrt(0.5), 0, 0, math.sqrt(0.5)]),
            ([0.2, -0.4, 0.6, 0.8], [x / math.sqrt(1.2) for x in [0.2, -0.4, 0.6, 0.8]]),
            ([1e-3, 2e-3, 0, -1e-3], [x / math.sqrt(6e-6) for x in [1e-3, 2e-3, 0, -1e-3]]),
        ]
        pairs = []
        for raw, unit in cases:
            pairs.append({"a": self.rotated_box(raw), "b": probe})
            pairs.append({"a": self.rotated_box(unit), "b": probe})
            # also on b
            pairs.append({"a": probe, "b": self.rotated_box(raw)})
            pairs.append({"a": probe, "b": self.rotated_box(unit)})
        results = self.results(pairs)
        for k, (raw, _) in enumerate(cases):
            for j in (0, 2):
                r_raw, r_unit = results[4 * k + j], results[4 * k + j + 1]
                with self.subTest(quaternion=raw, on="ab"[j // 2]):
                    self.assertOkShape(r_raw)
                    self.assertOkShape(r_unit)
                    self.assertLessEqual(abs(r_raw["alpha"] - r_unit["alpha"]), 1e-12 * r_unit["alpha"])
                    for key in ("point", "grad_a", "grad_b"):
                        self.assertVecClose(r_raw[key], r_unit[key], atol=1e-10, msg=key)


# -------------------------------------------------------------------- errors


def good_pair():
    return {"a": sphere(1.0, [0, 0, 0]), "b": sphere(1.0, [3, 0, 0])}


def with_a(**fields):
    """good_pair() with fields of "a" replaced (value None deletes the field)."""
    pair = good_pair()
    for k, v in fields.items():
        if v is None:
            pair["a"].pop(k, None)
        else:
            pair["a"][k] = v
    return pair


def replace_a(shape):
    pair = good_pair()
    pair["a"] = shape
    return pair


POLY_A = [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]]
SQUARE_C = [[1, 0], [-1, 0], [0, 1], [0, -1]]

# (description, bad pair placed at index 1, expected message: exact string, or
# a prefix ending in "..." )
BAD_PAIRS = [
    ("negative radius", with_a(radius=-1), "pairs[1].a.radius must be finite and > 0, got -1"),
    ("zero radius", with_a(radius=0), "pairs[1].a.radius must be finite and > 0, got 0"),
    ("missing radius", with_a(radius=None), 'pairs[1].a.radius is required for type "sphere"'),
    ("string radius", with_a(radius="1"), 'pairs[1].a.radius must be a number, got "1"'),
    ("boolean radius", with_a(radius=True), "pairs[1].a.radius must be a number, got true"),
    ("unknown type", with_a(type="torus"), "pairs[1].a.type must be one of ..."),
    ("missing type", with_a(type=None), "pairs[1].a.type is required"),
    ("type not a string", with_a(type=3), "pairs[1].a.type must be one of ..."),
    ("unknown key", with_a(colour="red"), 'pairs[1].a has unknown key "colour" ...'),
    ("key of another type", with_a(length=2.0), 'pairs[1].a has unknown key "length" ...'),
    ("missing position", with_a(position=None), "pairs[1].a.position is required"),
    ("short position", with_a(position=[1, 2]), "pairs[1].a.position must have 3 entries, got 2"),
    ("long position", with_a(position=[1, 2, 3, 4]), "pairs[1].a.position must have 3 entries, got 4"),
    ("position not an array", with_a(position=5), "pairs[1].a.position must be an array of 3 numbers, got 5"),
    ("position entry", with_a(position=[0, 0, "x"]), 'pairs[1].a.position[2] must be a number, got "x"'),
    ("position null entry", with_a(position=[0, None, 0]), "pairs[1].a.position[1] must be a number, got null"),
    ("short quaternion", with_a(quaternion=[1, 0, 0]), "pairs[1].a.quaternion must have 4 entries, got 3"),
    ("zero quaternion", with_a(quaternion=[0, 0, 0, 0]),
     "pairs[1].a.quaternion must be finite and non-zero, got [0,0,0,0]"),
    ("quaternion entry", with_a(quaternion=[1, 0, 0, "0"]), 'pairs[1].a.quaternion[3] must be a number, got "0"'),
    ("shape not an object", replace_a([1, 2, 3]), "pairs[1].a must be an object, got [1,2,3]"),
    ("box size length", replace_a({"type": "box", "size": [1, 2], "position": [0, 0, 0]}),
     "pairs[1].a.size must have 3 entries, got 2"),
    ("box size entry", replace_a({"type": "box", "size": [1, 0, 2], "position": [0, 0, 0]}),
     "pairs[1].a.size[1] must be finite and > 0, got 0"),
    ("ellipsoid semi axis", replace_a({"type": "ellipsoid", "semi_axes": [1, 1, -2], "position": [0, 0, 0]}),
     "pairs[1].a.semi_axes[2] must be finite and > 0, got -2"),
    ("capsule missing length", replace_a({"type": "capsule", "radius": 1, "position": [0, 0, 0]}),
     'pairs[1].a.length is required for type "capsule"'),
    ("cylinder bad length", replace_a({"type": "cylinder", "radius": 1, "length": -3, "position": [0, 0, 0]}),
     "pairs[1].a.length must be finite and > 0, got -3"),
    ("cone half angle", replace_a({"type": "cone", "height": 1, "half_angle": 2, "position": [0, 0, 0]}),
     "pairs[1].a.half_angle must be in (0, pi/2) rad, got 2"),
    ("polytope row length", replace_a({"type": "polytope", "A": [[1, 0, 0], [1, 0]], "b": [1, 1],
                                       "position": [0, 0, 0]}),
     "pairs[1].a.A[1] must have 3 entries, got 2"),
    ("polytope A not rows", replace_a({"type": "polytope", "A": 3, "b": [1], "position": [0, 0, 0]}),
     "pairs[1].a.A must be an array of rows ..."),
    ("polytope b length", replace_a({"type": "polytope", "A": POLY_A, "b": [1] * 5, "position": [0, 0, 0]}),
     "pairs[1].a.b must have one entry per row of A (6), got 5"),
    ("polytope b entry", replace_a({"type": "polytope", "A": POLY_A, "b": [1, 1, 1, -1, 1, 1],
                                    "position": [0, 0, 0]}),
     "pairs[1].a.b[3] must be finite and > 0 ..."),
    ("polytope unbounded", replace_a({"type": "polytope", "A": POLY_A[:5], "b": [1] * 5, "position": [0, 0, 0]}),
     "pairs[1].a.A must describe a bounded set ..."),
    ("padded polygon row length", replace_a({"type": "padded_polygon", "C": [[1, 0, 0]] + SQUARE_C[1:],
                                             "d": [1] * 4, "radius": 0.1, "position": [0, 0, 0]}),
     "pairs[1].a.C[0] must have 2 entries, got 3"),
    ("padded polygon d entry", replace_a({"type": "padded_polygon", "C": SQUARE_C, "d": [-1, 1, 1, 1],
                                          "radius": 0.1, "position": [0, 0, 0]}),
     "pairs[1].a.d[0] must be finite and > 0 ..."),
    ("padded polygon radius", replace_a({"type": "padded_polygon", "C": SQUARE_C, "d": [1] * 4,
                                         "radius": 0, "position": [0, 0, 0]}),
     "pairs[1].a.radius must be finite and > 0, got 0"),
    ("error in b", {"a": sphere(1, [0, 0, 0]), "b": sphere(-2, [3, 0, 0])},
     "pairs[1].b.radius must be finite and > 0, got -2"),
    ("pair not an object", [good_pair()], "pairs[1] must be an object, got ..."),
    ("pair missing b", {"a": sphere(1, [0, 0, 0])}, "pairs[1].b is required"),
    ("pair unknown key", dict(good_pair(), c=1), 'pairs[1] has unknown key "c" ...'),
]


class PairErrorTest(TestCase):
    def run_bad(self, bad):
        results = self.results([good_pair(), bad, good_pair()])
        return results

    def test_bad_pair_messages(self):
        for description, bad, want in BAD_PAIRS:
            with self.subTest(description):
                results = self.run_bad(bad)
                r = results[1]
                self.assertErrorResult(r)
                self.assertNotIn("solver_status", r)
                if want.endswith("..."):
                    self.assertTrue(r["message"].startswith(want[:-3].rstrip()), r["message"])
                else:
                    self.assertEqual(r["message"], want)
                # The other pairs were still parsed and run.
                self.assertNotInputError(results[0])
                self.assertNotInputError(results[2])

    def test_bad_pair_other_pairs_ok(self):
        for description, bad, _ in BAD_PAIRS[:3] + BAD_PAIRS[-3:]:
            with self.subTest(description):
                results = self.run_bad(bad)
                self.assertErrorResult(results[1])
                for r in (results[0], results[2]):
                    self.assertAlpha(r, 1.5)

    def test_unknown_type_message_lists_types(self):
        r = self.run_bad(with_a(type="torus"))[1]
        self.assertIn('"torus"', r["message"])
        for t in SHAPE_TYPES:
            self.assertIn('"%s"' % t, r["message"])

    def test_unknown_key_message_lists_allowed(self):
        r = self.run_bad(with_a(radus=1.0, radius=None))[1]
        self.assertIn('"radus"', r["message"])
        self.assertIn('"radius"', r["message"])


class TopLevelErrorTest(TestCase):
    def assertUsageError(self, text, *words):
        proc = self.scaling(text, expect_rc=2)
        self.assertEqual(proc.stdout, "")
        self.assertTrue(proc.stderr.strip(), "no message on stderr")
        for w in words:
            self.assertIn(w, proc.stderr)

    def test_invalid_json(self):
        self.assertUsageError("{not json", "JSON")
        self.assertUsageError('{"pairs": [}', "JSON")
        self.assertUsageError('{"pairs": []} trailing', "JSON")
        self.assertUsageError("", "JSON")

    def test_number_overflow(self):
        self.assertUsageError('{"pairs": [], "tolerance": 1e999}')

    def test_not_an_object(self):
        self.assertUsageError("[]", "object")
        self.assertUsageError("3", "object")

    def test_missing_pairs(self):
        self.assertUsageError("{}", "pairs")
        self.assertUsageError('{"tolerance": 1e-9}', "pairs")

    def test_pairs_not_array(self):
        self.assertUsageError('{"pairs": {}}', "pairs")
        self.assertUsageError('{"pairs": null}', "pairs")

    def test_bad_tolerance(self):
        for tol in ("-1", "0", '"1e-9"', "null", "true", "[1e-9]"):
            with self.subTest(tolerance=tol):
                self.assertUsageError('{"pairs": [], "tolerance": %s}' % tol, "tolerance")

    def test_unknown_top_level_key(self):
        self.assertUsageError('{"pairs": [], "tolerence": 1e-9}', "tolerence")


class InputFileTest(TestCase):
    def test_input_file(self):
        doc = {"tolerance": 1e-12, "pairs": [good_pair(), {"a": sphere(1, [1, 1, 1]), "b": sphere(2, [1, 1, 1])},
                                             with_a(radius=-1)]}
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "in.json")
            with open(path, "w") as f:
                json.dump(doc, f)
            from_stdin = run_tvcbf(["scaling"], json.dumps(doc))
            for args in (["--input", path], ["-i", path], ["--input=" + path]):
                with self.subTest(args=args):
                    # stdin is ignored with --input
                    from_file = run_tvcbf(["scaling"] + args, "garbage")
                    self.assertEqual(from_file.returncode, 0, from_file.stderr)
                    self.assertEqual(from_file.stdout, from_stdin.stdout)
                    results = strict_loads(from_file.stdout)["results"]
                    self.assertEqual(len(results), 3)
                    self.assertNotInputError(results[0])
                    self.assertOkShape(results[1])
                    self.assertErrorResult(results[2])

    def test_input_dash_is_stdin(self):
        proc = run_tvcbf(["scaling", "--input", "-"], '{"pairs": []}')
        self.assertEqual(proc.returncode, 0, proc.stderr)
        self.assertEqual(strict_loads(proc.stdout), {"results": []})

    def test_missing_input_file(self):
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "does-not-exist.json")
            proc = run_tvcbf(["scaling", "--input", path], '{"pairs": []}')
            self.assertEqual(proc.returncode, 2)
            self.assertIn(path, proc.stderr)
            self.assertEqual(proc.stdout, "")

    def test_input_is_directory(self):
        with tempfile.TemporaryDirectory() as tmp:
            proc = run_tvcbf(["scaling", "--input", tmp], '{"pairs": []}')
            self.assertEqual(proc.returncode, 2)
            self.assertIn(tmp, proc.stderr)


def main():
    global TVCBF
    if len(sys.argv) < 2:
        print("usage: %s PATH_TO_TVCBF [unittest args...]" % sys.argv[0], file=sys.stderr)
        return 2
    TVCBF = os.path.abspath(sys.argv[1])
    if not os.access(TVCBF, os.X_OK):
        print("not an executable: %s" % TVCBF, file=sys.stderr)
        return 2
    program = unittest.main(argv=[sys.argv[0]] + sys.argv[2:], exit=False, verbosity=2)
    return 0 if program.result.wasSuccessful() else 1


if __name__ == "__main__":
    sys.exit(main())
