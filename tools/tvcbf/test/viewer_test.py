#!/usr/bin/env python3
"""The replay page (`tvcbf view DIR`, `tvcbf run ... --viewer`) end to end:
the page written by the built tool is self-contained and embeds the run, and
headless Chromium (software WebGL) renders every frame of a planar and an arm
run without errors, plays it, and shows the robot, the obstacles and the h
plot in a screenshot.

usage: viewer_test.py path/to/tvcbf path/to/source_dir

Exit code 77 (CTest: skipped) when no Chromium is installed and everything
else passed; scripts/setup.sh installs Debian's chromium, so CI runs it all.
"""
import csv
import json
import os
import re
import shutil
import struct
import subprocess
import sys
import tempfile
import unittest
import zlib

from cli_test_support import TempDirTestCase

TOOL = None
SRC = None
CHROMIUM = None
SKIPPED_NO_BROWSER = []


def find_chromium():
    for name in ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable"):
        path = shutil.which(name)
        if path:
            return path
    return None


def tvcbf(*args):
    return subprocess.run([TOOL, *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=300)


def scenario(name):
    return os.path.join(SRC, "scenarios", name + ".yaml")


def log_rows(d):
    with open(os.path.join(d, "log.csv")) as f:
        return list(csv.DictReader(f))


def page_data(html):
    m = re.search(r'<script id="replay-data" type="application/json">(.*?)</script>', html, re.S)
    assert m, "no replay-data script in the page"
    return json.loads(m.group(1))


# ---------------------------------------------------------------- PNG (8-bit RGB / RGBA, not interlaced)
def read_png(path):
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError(path + ": not a PNG")
    pos, idat, width, height, ctype = 8, b"", 0, 0, 0
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos:pos + 4])
        kind = data[pos + 4:pos + 8]
        body = data[pos + 8:pos + 8 + length]
        pos += 12 + length
        if kind == b"IHDR":
            width, height, depth, ctype, _, _, interlace = struct.unpack(">IIBBBBB", body)
            if depth != 8 or ctype not in (2, 6) or interlace != 0:
                raise ValueError("unsupported PNG: depth %d, colour type %d, interlace %d" % (depth, ctype, interlace))
        elif kind == b"IDAT":
            idat += body
        elif kind == b"IEND":
            break
    bpp = 3 if ctype == 2 else 4
    raw = zlib.decompress(idat)
    stride = width * bpp
    rows, prev, i = [], bytearray(stride), 0
    for _ in range(height):
        ftype, line = raw[i], bytearray(raw[i + 1:i + 1 + stride])
        i += 1 + stride
        if ftype == 1:
            for x in range(bpp, stride):
                line[x] = (line[x] + line[x - bpp]) & 255
        elif ftype == 2:
            for x in range(stride):
                line[x] = (line[x] + prev[x]) & 255
        elif ftype == 3:
            for x in range(stride):
                left = line[x - bpp] if x >= bpp else 0
                line[x] = (line[x] + ((left + prev[x]) >> 1)) & 255
        elif ftype == 4:
            for x in range(stride):
                a = line[x - bpp] if x >= bpp else 0
                b = prev[x]
                c = prev[x - bpp] if x >= bpp else 0
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(line)
        prev = line
    return width, height, bpp, rows


def region_stats(png, rect):
    """Pixel counts in rect = (left, top, width, height): robot-blue, obstacle-orange,
    estimate-green, non-white, and the luminance variance."""
    width, height, bpp, rows = png
    left, top, w, h = rect
    blue = orange = green = nonwhite = n = 0
    s = s2 = 0.0
    for y in range(max(top, 0), min(top + h, height)):
        line = rows[y]
        for x in range(max(left, 0), min(left + w, width)):
            r, g, b = line[bpp * x], line[bpp * x + 1], line[bpp * x + 2]
            lum = 0.299 * r + 0.587 * g + 0.114 * b
            n += 1
            s += lum
            s2 += lum * lum
            if r < 235 or g < 235 or b < 235:
                nonwhite += 1
            if b > r + 50 and b > g + 10:
                blue += 1
            if r > b + 60 and r > g + 20:
                orange += 1
            if g > r + 40 and g > b + 15:
                green += 1
    mean = s / max(n, 1)
    return {"pixels": n, "blue": blue, "orange": orange, "green": green, "nonwhite": nonwhite,
            "variance": s2 / max(n, 1) - mean * mean}


# ---------------------------------------------------------------- Chromium
def load_in_chromium(page, query, workdir, screenshot=None, budget_ms=5000):
    """Loads file://page?query headlessly; returns (#status attributes, stderr)."""
    profile = tempfile.mkdtemp(prefix="chromium-profile-", dir=workdir)
    cmd = [CHROMIUM, "--headless=new", "--disable-gpu", "--no-sandbox", "--use-gl=swiftshader",
           "--enable-unsafe-swiftshader", "--enable-logging=stderr", "--v=0", "--no-first-run",
           "--no-default-browser-check", "--disable-extensions", "--mute-audio", "--force-device-scale-factor=1",
           "--user-data-dir=" + profile, "--window-size=1200,900", "--virtual-time-budget=%d" % budget_ms]
    if screenshot:
        cmd.append("--screenshot=" + screenshot)
    cmd += ["--dump-dom", "file://" + os.path.abspath(page) + (("?" + query) if query else "")]
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=240,
                       stdin=subprocess.DEVNULL)
    m = re.search(r'<div id="status"([^>]*)>([^<]*)</div>', r.stdout)
    if not m:
        raise AssertionError("no #status in the dumped DOM (exit %d); stderr:\n%s" % (r.returncode, r.stderr[-3000:]))
    attrs = dict(re.findall(r'([\w-]+)="([^"]*)"', m.group(1)))
    attrs["text"] = m.group(2)
    return attrs, r.stderr


def page_problems(stderr):
    """Console errors and WebGL errors Chromium logged."""
    bad = []
    for line in stderr.splitlines():
        if ":CONSOLE" in line and re.search(r"Uncaught|Error|error|THREE\.", line):
            bad.append(line)
        elif re.search(r"\[\.WebGL-[^\]]*\]\s*(GL_INVALID|RENDER WARNING|WebGL: INVALID)", line):
            bad.append(line)
    return bad


class ViewerTest(TempDirTestCase):

    def run_with_viewer(self, name, *extra):
        d = self.out(name)
        r = tvcbf("run", scenario(name), "--out", d, "--quiet", "--viewer", *extra)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(r.stdout, "")  # --viewer prints nothing of its own
        page = os.path.join(d, "replay.html")
        self.assertTrue(os.path.isfile(page))
        return d, page

    def check_self_contained(self, html):
        scripts = re.findall(r"<script([^>]*)>", html)
        self.assertEqual(len(scripts), 2, scripts)
        for attrs in scripts:
            self.assertNotIn("src", attrs)
            self.assertNotIn("module", attrs)
        self.assertNotRegex(html, r"<link\b")
        self.assertNotRegex(html, r"""\b(?:src|href)\s*=\s*["']?(?:https?:)?//""")
        self.assertNotRegex(html, r"@TVCBF_[A-Z_]+@")  # every placeholder filled

    def check_in_browser(self, page, frames, want_estimate=True):
        """Renders every frame, checks the screenshot and plays; returns the #status of the render."""
        if not CHROMIUM:
            SKIPPED_NO_BROWSER.append(page)
            self.skipTest("chromium not installed")
        shot = page + ".png"
        status, stderr = load_in_chromium(page, "selftest", self.tmp.name, screenshot=shot)
        shot_status = status
        self.assertEqual(status.get("data-state"), "ok", status)
        self.assertEqual(int(status["data-frames"]), frames)
        self.assertGreaterEqual(int(status["data-rendered"]), frames)
        self.assertIn("rendered %d frames" % frames, status["text"])
        self.assertEqual(status.get("data-errors"), "0", status)
        self.assertEqual(status.get("data-warnings"), "0", status)
        self.assertEqual(page_problems(stderr), [])
        # The screenshot: the 3D view shows the robot (blue), the true obstacles
        # (orange) and the estimates (green wireframe); the plot has curves.
        self.assertTrue(os.path.isfile(shot), stderr[-2000:])
        png = read_png(shot)
        view = [int(v) for v in status["data-view-rect"].split(",")]
        plot = [int(v) for v in status["data-plot-rect"].split(",")]
        v = region_stats(png, view)
        self.assertGreater(v["pixels"], 100000, (view, png[:2]))
        self.assertGreater(v["variance"], 20, v)
        self.assertGreater(v["blue"], 40, v)
        self.assertGreater(v["orange"], 200, v)
        if want_estimate:
            self.assertGreater(v["green"], 20, v)
        p = region_stats(png, plot)
        self.assertGreater(p["pixels"], 20000, (plot, png[:2]))
        self.assertGreater(p["nonwhite"], 1000, p)
        # Playing: the replay advances in the virtual time (how far depends on
        # how Chromium paces animation frames under a virtual time budget).
        # Under a loaded machine Chromium may deliver no animation frame within
        # a short virtual budget (seen in CI with two test processes), so a
        # replay that did not move is retried with longer budgets; one that
        # never moves fails.
        for budget_ms in (5000, 15000, 40000):
            status, stderr = load_in_chromium(page, "play&speed=10", self.tmp.name, budget_ms=budget_ms)
            self.assertEqual(status.get("data-state"), "ok", status)
            if int(status["data-frame"]) > 0:
                break
        self.assertGreater(int(status["data-frame"]), 0, status)
        self.assertGreaterEqual(int(status["data-rendered"]), 2, status)
        self.assertEqual(status.get("data-errors"), "0", status)
        self.assertEqual(page_problems(stderr), [])
        return shot_status

    def test_planar_run_viewer(self):
        d, page = self.run_with_viewer("circles_tvcbf")
        with open(page) as f:
            html = f.read()
        self.check_self_contained(html)
        data = page_data(html)
        rows = log_rows(d)
        self.assertEqual(data["format"], 1)
        self.assertEqual(data["ticks"], len(rows))
        self.assertEqual(data["frames"], len(rows))  # 501 ticks: no downsampling
        cols = data["columns"]
        for c in ("t", "robot_x", "robot_y", "robot_z", "obs0_x", "obs0_qw", "obs0_est_x", "obs0_est_qz",
                  "h_true_r0_o0_p0", "h_ctrl_r0_o0_p0", "min_dist", "status"):
            self.assertIn(c, cols)
            self.assertEqual(len(cols[c]), data["frames"], c)
        self.assertNotIn("obs0_meas_x", cols)
        for k in (0, 250, len(rows) - 1):
            self.assertAlmostEqual(cols["t"][k], float(rows[k]["t"]), places=9)
            self.assertAlmostEqual(cols["robot_x"][k], float(rows[k]["robot_x"]), places=4)
            self.assertAlmostEqual(cols["min_dist"][k], float(rows[k]["dist_r0_o0_p0"]), places=4)
        with open(os.path.join(d, "geometry.json")) as f:
            self.assertEqual(data["geometry"], json.load(f))
        with open(os.path.join(d, "summary.json")) as f:
            self.assertEqual(data["summary"], json.load(f))
        self.assertEqual(data["geometry"]["robot"]["type"], "planar")
        self.assertLess(os.path.getsize(page), 3 << 20)
        self.check_in_browser(page, data["frames"])

    def test_arm_run_viewer(self):
        d, page = self.run_with_viewer("fr3_two_boxes", "--set", "duration=1.0")
        with open(page) as f:
            html = f.read()
        self.check_self_contained(html)
        data = page_data(html)
        rows = log_rows(d)
        self.assertEqual(data["frames"], len(rows))
        g = data["geometry"]
        self.assertEqual(g["robot"]["type"], "arm")
        prims = g["robot"]["primitives"]
        self.assertEqual({p["type"] for p in prims}, {"capsule", "sphere"})
        cols = data["columns"]
        for i in range(len(prims)):
            for s in ("x", "y", "z", "qw", "qx", "qy", "qz"):
                self.assertIn("prim%d_%s" % (i, s), cols)
        for j in range(len(g["obstacles"])):
            self.assertIn("obs%d_est_qw" % j, cols)
        self.assertEqual(len([c for c in cols if c.startswith("h_true_")]), len(g["pairs"]))
        self.assertEqual(len([c for c in cols if c.startswith("h_ctrl_")]), len(g["h_ctrl"]))
        self.assertNotIn("q0", cols)
        self.assertLess(os.path.getsize(page), 3 << 20)
        self.check_in_browser(page, data["frames"])

    def check_shapes_drawn(self, status, geometry):
        """#status data-shapes: one "type:source" per primitive, the robot's then the obstacles'. Every
        primitive is drawn from its parameters ("params"; a polytope: "halfspaces:V" from its A and b,
        V vertices, or "vertices:V"); only one without them from its support points. Returns the
        entries."""
        prims = geometry["robot"]["primitives"] + [p for o in geometry["obstacles"] for p in o["primitives"]]
        drawn = status.get("data-shapes", "").split(",")
        self.assertEqual(len(drawn), len(prims), status)
        for p, d in zip(prims, drawn):
            kind, source = d.split(":", 1)
            self.assertEqual(kind, p["type"], drawn)
            if p["type"] == "polytope":
                want = "halfspaces" if "A" in p else "vertices" if "vertices" in p else "support_points"
                self.assertEqual(source.split(":")[0], want, (p.keys(), d))
            elif p["type"] in ("cone", "ellipsoid") and not set(p) & {"height", "semi_axes", "P"}:
                self.assertEqual(source, "support_points", d)
            else:
                self.assertEqual(source, "params", d)
        return drawn

    def test_arm_polytope_viewer(self):
        # The UR5e's wrist 3 is the convex hull of its mesh: a polytope.
        d, page = self.run_with_viewer("ur5e_board_top", "--set", "duration=1.0")
        with open(page) as f:
            html = f.read()
        self.check_self_contained(html)
        data = page_data(html)
        self.assertEqual(data["frames"], len(log_rows(d)))
        g = data["geometry"]
        self.assertEqual(g["robot"]["type"], "arm")
        polytopes = [p for p in g["robot"]["primitives"] if p["type"] == "polytope"]
        self.assertEqual([p["link"] for p in polytopes], ["ur5e_link6"], g["robot"]["primitives"])
        self.assertEqual(len(polytopes[0]["support_points"]), 26)
        status = self.check_in_browser(page, data["frames"])
        drawn = self.check_shapes_drawn(status, g)
        self.assertEqual(sum(s.startswith("polytope:") for s in drawn), 1, drawn)

        # Every shape type the replay draws from its parameters, as obstacle primitives (the log's
        # poses are per obstacle, so the board can carry more): a cube with its corners cut (14
        # half-spaces, 24 vertices), a square pyramid (four planes meet at the apex: 5 vertices),
        # a tetrahedron from vertices, a cone and two ellipsoids (semi-axes; P, rotated). None has
        # support points: each must be drawn from its parameters.
        cube = [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]]
        corners = [[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]
        pyramid = [[0, 0, -1]] + [[sx * 2, sy * 2, 1] for sx, sy in ((1, 0), (-1, 0), (0, 1), (0, -1))]
        yaw = [0.9553, 0, 0, 0.2955]  # about 34 degrees about z
        extra = [
            dict(type="polytope", A=cube + corners, b=[0.08] * 6 + [0.2] * 8, position=[-0.3, 0.15, 0.12],
                 quaternion=yaw),
            dict(type="polytope", A=pyramid, b=[0.05] + [0.1] * 4, position=[-0.1, -0.15, 0.07]),
            dict(type="polytope", vertices=[[0, 0, 0.1], [0.1, 0, -0.05], [-0.05, 0.09, -0.05],
                                            [-0.05, -0.09, -0.05]], position=[-0.3, -0.15, 0.07]),
            dict(type="cone", height=0.2, half_angle=0.4, position=[0.0, 0.15, 0.12]),
            dict(type="ellipsoid", semi_axes=[0.1, 0.06, 0.04], position=[0.3, 0.15, 0.05]),
            dict(type="ellipsoid", P=[[1 / 0.12 ** 2, 0, 0], [0, 1 / 0.05 ** 2, 0], [0, 0, 1 / 0.03 ** 2]],
                 position=[0.3, -0.15, 0.04], quaternion=yaw),
        ]
        shapes = self.out("shapes")
        os.makedirs(shapes)
        for name in ("log.csv", "summary.json"):
            shutil.copy(os.path.join(d, name), shapes)
        g["obstacles"][0]["primitives"] += extra
        with open(os.path.join(shapes, "geometry.json"), "w") as f:
            json.dump(g, f)
        r = tvcbf("view", shapes, "--quiet")
        self.assertEqual((r.returncode, r.stdout), (0, ""), r.stderr)
        status = self.check_in_browser(os.path.join(shapes, "replay.html"), data["frames"])
        drawn = self.check_shapes_drawn(status, g)
        self.assertEqual(drawn[-len(extra):], ["polytope:halfspaces:24", "polytope:halfspaces:5", "polytope:vertices:4",
                                               "cone:params", "ellipsoid:params", "ellipsoid:params"])

    def test_view_command_downsamples(self):
        d = self.out("rect")
        r = tvcbf("run", scenario("rectangle_tvcbf"), "--out", d, "--quiet")
        self.assertEqual(r.returncode, 0, r.stderr)
        rows = log_rows(d)
        self.assertGreater(len(rows), 2000)
        # Default: at most 2000 frames, first and last tick kept.
        r = tvcbf("view", d)
        self.assertEqual(r.returncode, 0, r.stderr)
        page = os.path.join(d, "replay.html")
        self.assertIn(page, r.stdout)
        self.assertIn("2000 frames of %d ticks" % len(rows), r.stdout)
        with open(page) as f:
            data = page_data(f.read())
        t = data["columns"]["t"]
        self.assertEqual((data["frames"], data["ticks"], len(t)), (2000, len(rows), 2000))
        self.assertAlmostEqual(t[0], float(rows[0]["t"]), places=9)
        self.assertAlmostEqual(t[-1], float(rows[-1]["t"]), places=9)
        self.assertTrue(all(a < b for a, b in zip(t, t[1:])))
        self.assertLess(os.path.getsize(page), 3 << 20)
        # --out and --max-frames.
        other = self.out("small.html")
        r = tvcbf("view", d, "--out", other, "--max-frames", "50", "--quiet")
        self.assertEqual((r.returncode, r.stdout), (0, ""), r.stderr)
        with open(other) as f:
            data = page_data(f.read())
        self.assertEqual(data["frames"], 50)
        self.assertAlmostEqual(data["columns"]["t"][-1], float(rows[-1]["t"]), places=9)
        self.check_in_browser(other, 50, want_estimate=True)

    def test_view_errors(self):
        r = tvcbf("view", self.out("missing"))
        self.assertEqual(r.returncode, 2)
        self.assertIn("tvcbf view: ", r.stderr)
        self.assertIn("not a directory", r.stderr)
        empty = self.out("empty")
        os.makedirs(empty)
        r = tvcbf("view", empty)
        self.assertEqual(r.returncode, 2)
        self.assertIn("no log.csv", r.stderr)
        r = tvcbf("view", empty, "--max-frames", "1")
        self.assertEqual(r.returncode, 2)
        r = tvcbf("view")
        self.assertEqual(r.returncode, 2)
        # A page that cannot be written: exit 1.
        d = self.out("c")
        self.assertEqual(tvcbf("run", scenario("circles_tvcbf"), "--out", d, "--quiet").returncode, 0)
        r = tvcbf("view", d, "--out", os.path.join(d, "no", "such", "dir", "x.html"))
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn("cannot write", r.stderr)
        # A malformed log: exit 2 with the line number.
        with open(os.path.join(d, "log.csv"), "a") as f:
            f.write("1,2,3\n")
        r = tvcbf("view", d)
        self.assertEqual(r.returncode, 2)
        self.assertRegex(r.stderr, r"log\.csv: line \d+ has 3 fields")


def main():
    global TOOL, SRC, CHROMIUM
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    TOOL, SRC = sys.argv[1], sys.argv[2]
    del sys.argv[1:]
    with tempfile.TemporaryDirectory() as d:
        probe = tvcbf("view", d)
    if "without the replay viewer" in probe.stderr:
        print("SKIPPED: this tvcbf was built with -DTVCBF_VIEWER=OFF")
        sys.exit(77)
    CHROMIUM = os.environ.get("TVCBF_CHROMIUM") or find_chromium()
    print("chromium:", CHROMIUM or "not found (browser checks skipped)")
    result = unittest.main(exit=False, verbosity=2).result
    if not result.wasSuccessful():
        sys.exit(1)
    if SKIPPED_NO_BROWSER:
        print("SKIPPED: no chromium: the pages were written and checked, not rendered")
        sys.exit(77)


if __name__ == "__main__":
    main()
