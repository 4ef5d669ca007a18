#!/usr/bin/python3
"""Plots an arm run of `tvcbf run` (robot.type "arm" in geometry.json): h.png, distance.png, snapshots.png.

Usage:

  scripts/plot_arm.py DIR [DIR ...]

scripts/plot_run.py calls this for every DIR whose geometry.json has robot.type == "arm".
Each DIR must hold log.csv, geometry.json and summary.json as written by
`tvcbf run FILE --out DIR`. The figures (the paper's FR3 figures) are written into DIR:

  h.png          per robot primitive: the minimum over the obstacles of h_true_r{i}_* (solid)
                 and of h_ctrl_r{i}_* (dashed, same colour); shaded where any h_true < 0
                 (fig:cbf_real_robot)
  distance.png   per obstacle: the minimum FCL distance dist_*_o{j}_* over the robot's and the
                 obstacle's primitives (fig:exp_minimum_distance); with more than 12 obstacles
                 only the 6 that come closest are coloured and named, the others drawn grey
  snapshots.png  six 3D snapshots at evenly spaced times, one of them at the closest approach:
                 robot primitives blue, obstacles orange at their true pose, their estimated
                 pose as an orange wireframe, the chain of primitive centres as a thin line,
                 the paths of the last robot primitive and of the obstacle centres up to the
                 snapshot (fig:snapshots)

Exits non-zero (after trying every DIR) if an input file is missing or malformed,
naming the file. Needs numpy and matplotlib only.
"""

import csv
import itertools
import json
import math
import os
import re
import sys

import numpy as np
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402
from matplotlib.colors import to_rgb  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection  # noqa: E402

STRING_COLUMNS = ("qp_status", "status")
TAIL_COLUMNS = ("step_us", "max_slack", "qp_status", "status")
POSE_FIELDS = ("x", "y", "z", "qw", "qx", "qy", "qz")
OBS_FIELDS = POSE_FIELDS + tuple("est_" + f for f in POSE_FIELDS) + (
    "est_vx", "est_vy", "est_vz", "meas_x", "meas_y", "meas_z")
PAIR_RE = re.compile(r"^(h_ctrl|h_true|dist)_r(\d+)_o(\d+)_p(\d+)$")

N_SNAPSHOTS = 6
OBSTACLE_REACH = 0.6  # m: obstacle positions are clipped to the robot's bbox grown by this
VIEW_PAD = 0.05  # m around the view window
H_CAP = 5.0  # h values above this are clipped in h.png (as in plot_run.py)
DIST_CAP = 2.0  # m, the same for distance.png
# Cluttered runs (e.g. scenarios/fr3_clutter.yaml, 50 obstacles): with more than LEGEND_LIMIT
# obstacles, distance.png colours and names only the LEGEND_NEAREST obstacles that come closest;
# the others are thin grey lines under one legend entry. Runs with few obstacles are unchanged.
LEGEND_LIMIT = 12
LEGEND_NEAREST = 6
OTHER_COLOR = "0.75"
ELEV, AZIM = 20.0, -60.0

ROBOT_COLOR = "tab:blue"
CHAIN_COLOR = "#0b2e59"
ROBOT_PATH_COLOR = "#8ab8e6"
OBS_COLOR = "tab:orange"
# One colour per obstacle (geometry.json's order), static obstacles grey; the robot keeps blue.
OBS_PALETTE = ["tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown", "tab:pink", "tab:olive", "tab:cyan"]
STATIC_COLOR = "0.55"
OBS_EDGE_COLOR = "#b34700"
OBS_PATH_COLOR = "#ffbf80"
UNSAFE_COLOR = "#ffcccc"
ROBOT_ALPHA, OBS_ALPHA = 0.85, 0.4

# Mesh resolution (kept low: six panels of a seven-primitive arm draw in about a second).
N_AROUND = 12
N_CAP = 4  # latitude steps per hemisphere
MAX_POLYTOPE_ROWS = 128  # rows of a polytope's A (the library allows 32); half as many "vertices"


class InputError(Exception):
    pass


# ----------------------------------------------------------------------------- loading

def load_json(path, required):
    if not os.path.isfile(path):
        raise InputError("%s: file not found" % path)
    try:
        with open(path) as f:
            data = json.load(f)
    except (OSError, ValueError) as e:
        raise InputError("%s: cannot parse JSON: %s" % (path, e))
    if not isinstance(data, dict):
        raise InputError("%s: expected a JSON object" % path)
    missing = [k for k in required if k not in data]
    if missing:
        raise InputError("%s: missing key(s) %s" % (path, ", ".join(missing)))
    return data


def is_arm_run(d):
    """True if DIR/geometry.json parses and has robot.type == "arm" (anything else: not an arm run)."""
    try:
        with open(os.path.join(d, "geometry.json")) as f:
            geo = json.load(f)
        return isinstance(geo, dict) and isinstance(geo.get("robot"), dict) and geo["robot"].get("type") == "arm"
    except (OSError, ValueError):
        return False


def load_log(path):
    """Returns (header, numeric dict name -> float array)."""
    if not os.path.isfile(path):
        raise InputError("%s: file not found" % path)
    try:
        with open(path, newline="") as f:
            rows = [r for r in csv.reader(f) if r]
    except (OSError, csv.Error, UnicodeDecodeError) as e:
        raise InputError("%s: cannot read CSV: %s" % (path, e))
    if len(rows) < 2:
        raise InputError("%s: needs a header row and at least one data row" % path)
    header, body = [c.strip() for c in rows[0]], rows[1:]
    if len(set(header)) != len(header):
        raise InputError("%s: duplicate column names in header" % path)
    for n, row in enumerate(body, start=2):
        if len(row) != len(header):
            raise InputError("%s: line %d has %d fields, header has %d" % (path, n, len(row), len(header)))
    missing = [c for c in ("t",) + TAIL_COLUMNS if c not in header]
    if missing:
        raise InputError("%s: missing column(s) %s" % (path, ", ".join(missing)))
    num_idx = [i for i, c in enumerate(header) if c not in STRING_COLUMNS]
    cells = [[row[i] for i in num_idx] for row in body]
    try:
        values = np.array(cells, dtype=float)
    except ValueError:
        for n, row in enumerate(cells, start=2):
            for i, cell in zip(num_idx, row):
                try:
                    float(cell)
                except ValueError:
                    raise InputError("%s: line %d, column %s: not a number: %r" % (path, n, header[i], cell))
        raise InputError("%s: non-numeric data" % path)
    values[~np.isfinite(values)] = np.nan
    return header, {header[i]: values[:, k] for k, i in enumerate(num_idx)}


def number(v, path, what, positive=False):
    try:
        x = float(v)
    except (TypeError, ValueError):
        raise InputError("%s: %s must be a number" % (path, what))
    if not math.isfinite(x) or (positive and x <= 0) or x < 0:
        raise InputError("%s: %s must be %s" % (path, what, "positive" if positive else "a finite number >= 0"))
    return x


def vector(v, n, path, what):
    try:
        a = np.array(v, dtype=float)
    except (TypeError, ValueError):
        a = np.zeros(0)
    if a.shape != (n,) or not np.all(np.isfinite(a)):
        raise InputError("%s: %s must be a list of %d numbers" % (path, what, n))
    return a


def matrix_rows(v, cols, path, what):
    """A list of rows of `cols` finite numbers -> (n, cols) array."""
    try:
        a = np.array(v, dtype=float)
    except (TypeError, ValueError):
        a = np.zeros(0)
    if a.ndim != 2 or a.shape[1] != cols or not len(a) or not np.all(np.isfinite(a)):
        raise InputError("%s: %s must be a list of [%s] rows" % (path, what, ", ".join("x y z".split()[:cols])))
    return a


def parse_shape(p, path, what):
    """A primitive of geometry.json -> dict(type, faces (local, F x N x 3, N >= 4), edges (local, E x 2 x 3),
    reach). Drawn from the shape's parameters (shape_json keys; a polytope from "A", "b" or "vertices",
    a cone from "height", "half_angle", an ellipsoid from "semi_axes" or "P"), or, when they are missing,
    as the hull of its 26 "support_points"."""
    if not isinstance(p, dict) or not isinstance(p.get("type"), str):
        raise InputError("%s: %s must be an object with a \"type\"" % (path, what))
    kind = p["type"]
    faces = edges = None
    if kind == "sphere":
        faces = sphere_faces(number(p.get("radius"), path, what + " radius", True))
    elif kind == "capsule":
        faces = capsule_faces(number(p.get("radius"), path, what + " radius", True),
                              number(p.get("length"), path, what + " length"))
    elif kind == "cylinder":
        faces = cylinder_faces(number(p.get("radius"), path, what + " radius", True),
                               number(p.get("length"), path, what + " length"))
    elif kind == "box":
        size = vector(p.get("size"), 3, path, what + " \"size\"")
        if np.any(size < 0):
            raise InputError("%s: %s \"size\" must not be negative" % (path, what))
        faces = box_faces(size)
    elif kind == "cone" and ("height" in p or "half_angle" in p):
        h = number(p.get("height"), path, what + " height", True)
        a = number(p.get("half_angle"), path, what + " half_angle", True)
        if a >= math.pi / 2:
            raise InputError("%s: %s half_angle must be in (0, pi/2)" % (path, what))
        faces = cone_faces(h, a)
    elif kind == "ellipsoid" and ("semi_axes" in p or "P" in p):
        if "semi_axes" in p:
            axes = vector(p.get("semi_axes"), 3, path, what + " \"semi_axes\"")
            if np.any(axes <= 0):
                raise InputError("%s: %s \"semi_axes\" must be positive" % (path, what))
            M = np.diag(axes)
        else:
            P = matrix_rows(p.get("P"), 3, path, what + " \"P\"")
            if P.shape != (3, 3):
                raise InputError("%s: %s \"P\" must be 3 rows" % (path, what))
            try:
                M = np.linalg.inv(np.linalg.cholesky(0.5 * (P + P.T)).T)  # x = M u, |u| <= 1: x^T P x <= 1
            except np.linalg.LinAlgError:
                raise InputError("%s: %s \"P\" must be symmetric positive definite" % (path, what))
        faces = sphere_faces(1.0) @ M.T
    elif kind == "polytope" and ("A" in p or "b" in p or "vertices" in p):
        if "A" in p or "b" in p:
            A = matrix_rows(p.get("A"), 3, path, what + " \"A\"")
            if len(A) > MAX_POLYTOPE_ROWS:
                raise InputError("%s: %s \"A\" has %d rows, more than %d" % (path, what, len(A), MAX_POLYTOPE_ROWS))
            b = vector(p.get("b"), len(A), path, what + " \"b\"")
            verts = polytope_vertices(A, b)
            if len(verts) < 4:
                raise InputError("%s: %s \"A\", \"b\" must bound a polytope with a volume" % (path, what))
            faces = hull_faces(verts, A, b)
        else:
            verts = matrix_rows(p.get("vertices"), 3, path, what + " \"vertices\"")
            if len(verts) > MAX_POLYTOPE_ROWS // 2:
                raise InputError("%s: %s has %d \"vertices\", more than %d" % (path, what, len(verts),
                                                                           MAX_POLYTOPE_ROWS // 2))
            faces = hull_faces(verts)
            if faces is None:
                raise InputError("%s: %s \"vertices\" must span a volume" % (path, what))
        edges = polyhedron_edges(faces)
    if faces is None:  # any other convex shape: the hull through its 26 support points
        pts = np.array(p.get("support_points", []), dtype=float) if isinstance(p.get("support_points"), list) \
            else np.zeros(0)
        if pts.shape != (26, 3) or not np.all(np.isfinite(pts)):
            raise InputError("%s: %s (type %r) needs \"support_points\": 26 [x, y, z] points" % (path, what, kind))
        if kind == "polytope":  # its support points are vertices: their hull, with the true edges
            faces = hull_faces(pts)
            if faces is not None:
                edges = polyhedron_edges(faces)
        if faces is None:
            faces = support_hull_faces(pts)
    if edges is None:
        edges = polyhedron_edges(faces) if kind == "box" else grid_edges(faces)
    return dict(type=kind, faces=faces, edges=edges, reach=float(np.linalg.norm(faces, axis=2).max()))


def load_run(d):
    log_path = os.path.join(d, "log.csv")
    geo_path = os.path.join(d, "geometry.json")
    sum_path = os.path.join(d, "summary.json")
    header, num = load_log(log_path)
    geo = load_json(geo_path, ("robot", "obstacles"))
    summ = load_json(sum_path, ("scenario", "controller", "collided"))

    robot = geo["robot"]
    if not isinstance(robot, dict) or not isinstance(robot.get("primitives"), list) or not robot["primitives"]:
        raise InputError("%s: \"robot\" must hold a non-empty \"primitives\" list" % geo_path)
    prims = []
    for i, p in enumerate(robot["primitives"]):
        s = parse_shape(p, geo_path, "robot primitive %d" % i)
        s["name"] = str(p.get("name") or "r%d" % i)
        prims.append(s)
    if not isinstance(geo["obstacles"], list):
        raise InputError("%s: \"obstacles\" must be a list" % geo_path)
    obstacles = []
    for j, o in enumerate(geo["obstacles"]):
        if not isinstance(o, dict) or not isinstance(o.get("primitives"), list) or not o["primitives"]:
            raise InputError("%s: obstacle %d must hold a non-empty \"primitives\" list" % (geo_path, j))
        parts = []
        for l, p in enumerate(o["primitives"]):
            what = "obstacle %d primitive %d" % (j, l)
            s = parse_shape(p, geo_path, what)
            pos = vector(p.get("position", [0, 0, 0]), 3, geo_path, what + " \"position\"")
            q = vector(p.get("quaternion", [1, 0, 0, 0]), 4, geo_path, what + " \"quaternion\"")
            R = rotation(q)
            if R is None:
                raise InputError("%s: %s \"quaternion\" must not be zero" % (geo_path, what))
            # Placement in the obstacle frame folded into the local mesh.
            s["faces"] = s["faces"] @ R.T + pos
            s["edges"] = s["edges"] @ R.T + pos
            s["reach"] = float(np.linalg.norm(s["faces"], axis=2).max())
            parts.append(s)
        obstacles.append(dict(name=str(o.get("name") or "obs%d" % j), prims=parts, static=bool(o.get("static", False))))

    n_prim = 0
    while "prim%d_x" % n_prim in header:
        n_prim += 1
    n_obs = 0
    while "obs%d_x" % n_obs in header:
        n_obs += 1
    if n_prim != len(prims):
        raise InputError("%s: %d robot primitives, but %s has pose columns for %d" % (geo_path, len(prims), log_path,
                                                                                   n_prim))
    if n_obs != len(obstacles):
        raise InputError("%s: %d obstacles, but %s has columns for %d" % (geo_path, len(obstacles), log_path, n_obs))
    need = ["prim%d_%s" % (i, f) for i in range(n_prim) for f in POSE_FIELDS]
    need += ["obs%d_%s" % (j, f) for j in range(n_obs) for f in OBS_FIELDS]
    for key, prefixes in (("pairs", ("h_true_", "dist_")), ("h_ctrl", ("h_ctrl_",))):
        names = geo.get(key, [])
        if not isinstance(names, list):
            raise InputError("%s: \"%s\" must be a list of pair names" % (geo_path, key))
        need += [pre + str(n) for n in names for pre in prefixes]
    missing = [c for c in need if c not in header]
    if missing:
        more = " (and %d more)" % (len(missing) - 8) if len(missing) > 8 else ""
        raise InputError("%s: missing column(s) %s%s" % (log_path, ", ".join(missing[:8]), more))
    pairs = []  # (column, kind, i, j, l)
    for c in header:
        m = PAIR_RE.match(c)
        if not m:
            continue
        i, j, l = int(m.group(2)), int(m.group(3)), int(m.group(4))
        if i >= len(prims) or j >= n_obs or l >= len(obstacles[j]["prims"]):
            raise InputError("%s: column %s refers to a primitive not in %s" % (log_path, c, geo_path))
        pairs.append((c, m.group(1), i, j, l))
    if not any(k == "dist" for _, k, _, _, _ in pairs) and not any(k == "h_true" for _, k, _, _, _ in pairs):
        raise InputError("%s: no h_true_r*_o*_p* or dist_r*_o*_p* column" % log_path)

    t = num["t"]
    if not np.isfinite(t).any():
        raise InputError("%s: column t has no finite value" % log_path)
    return dict(dir=d, header=header, num=num, summ=summ, prims=prims, obstacles=obstacles, pairs=pairs, t=t,
                log_path=log_path)


# ----------------------------------------------------------------------------- geometry

def rotation(q):
    """[w, x, y, z] -> 3x3 rotation matrix, None if not finite or zero."""
    q = np.asarray(q, dtype=float)
    n = np.linalg.norm(q)
    if not np.isfinite(n) or n < 1e-12:
        return None
    w, x, y, z = q / n
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def grid_quads(X):
    """(nv, nu, 3) grid -> ((nv-1)*(nu-1), 4, 3) quads."""
    return np.stack((X[:-1, :-1], X[:-1, 1:], X[1:, 1:], X[1:, :-1]), axis=2).reshape(-1, 4, 3)


def revolve(xs, rhos):
    """Surface of revolution about the body x axis through the profile (x, rho)."""
    a = np.linspace(0.0, 2 * math.pi, N_AROUND + 1)
    xs, rhos = np.asarray(xs, dtype=float)[:, None], np.asarray(rhos, dtype=float)[:, None]
    X = np.stack((np.broadcast_to(xs, (xs.shape[0], a.size)), rhos * np.cos(a), rhos * np.sin(a)), axis=2)
    return grid_quads(X)


def capsule_faces(r, length):
    a = np.linspace(-math.pi / 2, 0.0, N_CAP + 1)
    b = np.linspace(0.0, math.pi / 2, N_CAP + 1)
    xs = np.concatenate((-length / 2 + r * np.sin(a), length / 2 + r * np.sin(b)))
    rhos = np.concatenate((r * np.cos(a), r * np.cos(b)))
    return revolve(xs, rhos)


def sphere_faces(r):
    a = np.linspace(-math.pi / 2, math.pi / 2, 2 * N_CAP + 1)
    return revolve(r * np.sin(a), r * np.cos(a))


def cylinder_faces(r, length):
    return revolve([-length / 2, -length / 2, length / 2, length / 2], [0.0, r, r, 0.0])


def box_faces(size):
    h = np.asarray(size, dtype=float) / 2
    c = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float) * h
    idx = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    return c[np.array(idx)]


def cone_faces(height, half_angle):
    """Apex at x = -3h/4, base disk of radius h tan(half_angle) at x = +h/4 (the origin at the centroid)."""
    r = height * math.tan(half_angle)
    return revolve([-0.75 * height, 0.25 * height, 0.25 * height], [0.0, r, 0.0])


def polytope_vertices(A, b):
    """The vertices of {x : A x <= b}: the points where three planes with independent normals meet that
    satisfy every inequality (to a tolerance relative to the size), without duplicates (more than three
    planes may meet at a vertex). (V, 3); fewer than 4 rows if A, b bound no volume."""
    A, b = np.asarray(A, dtype=float), np.asarray(b, dtype=float)
    n = np.linalg.norm(A, axis=1)
    if np.any((n <= 1e-300) & (b < 0)):
        return np.zeros((0, 3))  # 0 <= b < 0: empty
    keep = n > 1e-300
    A, b = A[keep] / n[keep, None], b[keep] / n[keep]
    if len(A) < 4:
        return np.zeros((0, 3))
    scale = max(float(np.abs(b).max()), 1e-12)
    i, j, k = np.array([t for t in itertools.combinations(range(len(A)), 3)]).T
    M = np.stack((A[i], A[j], A[k]), axis=1)
    ok = np.abs(np.linalg.det(M)) > 1e-9
    X = np.linalg.solve(M[ok], np.stack((b[i], b[j], b[k]), axis=1)[ok][..., None])[..., 0]
    X = X[np.all(X @ A.T <= b + 1e-9 * scale, axis=1)]
    verts = []
    for x in X:
        if not any(np.linalg.norm(x - v) <= 1e-7 * scale for v in verts):
            verts.append(x)
    return np.array(verts).reshape(-1, 3)


def hull_faces(points, normals=None, offsets=None):
    """The faces of the convex hull of points (V, 3): each the corners on one face plane in order about its
    outward normal, all padded to the longest face by repeating the last corner (F, N >= 4, 3). The
    planes are normals . x <= offsets when known (a polytope's A, b), otherwise every plane through
    three of the points with all of them on one side. None if the points span no volume."""
    V = np.unique(np.round(np.asarray(points, dtype=float), 12), axis=0)
    if len(V) < 4:
        return None
    scale = max(float(np.linalg.norm(V - V.mean(axis=0), axis=1).max()), 1e-12)
    tol = 1e-7 * scale
    if normals is None:
        i, j, k = np.array([t for t in itertools.combinations(range(len(V)), 3)]).T
        n = np.cross(V[j] - V[i], V[k] - V[i])
        ln = np.linalg.norm(n, axis=1)
        ok = ln > 1e-9 * scale * scale
        n, p0 = n[ok] / ln[ok, None], V[i][ok]
        s = V @ n.T - np.einsum("ij,ij->i", n, p0)  # (V, planes)
        below, above = np.all(s <= tol, axis=0), np.all(s >= -tol, axis=0)  # all points on one side
        n, p0 = np.concatenate((n[below], -n[above])), np.concatenate((p0[below], p0[above]))
        d = np.einsum("ij,ij->i", n, p0)
    else:
        n = np.asarray(normals, dtype=float)
        ln = np.linalg.norm(n, axis=1)
        ok = ln > 1e-300
        n, d = n[ok] / ln[ok, None], np.asarray(offsets, dtype=float)[ok] / ln[ok]
    faces, seen = [], set()
    for nk, dk in zip(n, d):
        idx = np.flatnonzero(np.abs(V @ nk - dk) <= tol)
        if len(idx) < 3 or tuple(idx) in seen:
            continue  # touches the hull in an edge or a vertex only, or the same face again
        seen.add(tuple(idx))
        on = V[idx]
        c = on.mean(axis=0)
        u = on[np.argmax(np.linalg.norm(on - c, axis=1))] - c
        u /= np.linalg.norm(u)
        w = np.cross(nk, u)
        corners = convex_polygon((on - c) @ u, (on - c) @ w, tol)  # counter-clockwise about nk
        if len(corners) >= 3:
            faces.append(on[corners])
    if len(faces) < 4:
        return None
    size = max(4, max(len(f) for f in faces))
    return np.array([np.concatenate((f, np.repeat(f[-1:], size - len(f), axis=0))) for f in faces])


def convex_polygon(x, y, tol):
    """Indices of the corners of the convex hull of the points (x, y), counter-clockwise (Andrew's
    monotone chain); points inside it or on its sides (a face centre, an edge midpoint) left out."""
    order = sorted(range(len(x)), key=lambda i: (x[i], y[i]))

    def chain(idx):
        out = []
        for i in idx:
            while len(out) >= 2:
                a, b = out[-2], out[-1]
                if (x[b] - x[a]) * (y[i] - y[a]) - (y[b] - y[a]) * (x[i] - x[a]) > tol * tol:
                    break
                out.pop()
            out.append(i)
        return out

    lower, upper = chain(order), chain(order[::-1])
    return lower[:-1] + upper[:-1]


def polyhedron_edges(faces):
    """The edges of a polyhedron given by its faces (F, N, 3; repeated corners allowed): a box's 12."""
    segs = {}
    for f in faces:
        for k in range(len(f)):
            a, b = f[k - 1], f[k]
            ka, kb = tuple(np.round(a, 9)), tuple(np.round(b, 9))
            if ka != kb:
                segs[tuple(sorted((ka, kb)))] = (a, b)
    return np.array(list(segs.values()))


def grid_edges(faces):
    """Two edges of every quad (enough for a wireframe of a grid surface)."""
    return np.concatenate((faces[:, 0:2], faces[:, 1:3]), axis=0)


def support_hull_faces(pts):
    """Quads of a rough hull through the support points in the 26 directions (a, b, c) in {-1, 0, 1}^3."""
    dirs = [(a, b, c) for a in (-1, 0, 1) for b in (-1, 0, 1) for c in (-1, 0, 1) if (a, b, c) != (0, 0, 0)]
    at = dict(zip(dirs, pts))
    quads = []
    for axis in range(3):
        for sign in (-1, 1):
            u, v = [k for k in range(3) if k != axis]
            for i0 in (-1, 0):
                for j0 in (-1, 0):
                    corners = []
                    for di, dj in ((0, 0), (1, 0), (1, 1), (0, 1)):
                        d = [0, 0, 0]
                        d[axis], d[u], d[v] = sign, i0 + di, j0 + dj
                        corners.append(at[tuple(d)])
                    quads.append(corners)
    return np.array(quads, dtype=float)


def pose(num, prefix, k):
    """(position, rotation) of the pose columns prefix{x..qz} at tick k; None if not finite."""
    p = np.array([num[prefix + f][k] for f in ("x", "y", "z")])
    R = rotation([num[prefix + f][k] for f in ("qw", "qx", "qy", "qz")])
    if R is None or not np.all(np.isfinite(p)):
        return None
    return p, R


def shaded(faces, centre, rgb, alpha, light):
    """Per-face RGBA with Lambert shading; normals oriented away from the (convex) shape's centre."""
    n = np.cross(faces[:, 2] - faces[:, 0], faces[:, 3] - faces[:, 1])
    norm = np.linalg.norm(n, axis=1)
    n = n / np.where(norm > 1e-15, norm, 1.0)[:, None]
    out = np.sign(np.einsum("ij,ij->i", n, faces.mean(axis=1) - centre))
    n *= np.where(out == 0, 1.0, out)[:, None]
    inten = 0.45 + 0.55 * np.clip(n @ light, 0.0, 1.0)
    rgba = np.empty((len(faces), 4))
    rgba[:, :3] = np.clip(np.asarray(rgb)[None, :] * inten[:, None], 0, 1)
    rgba[:, 3] = alpha
    return rgba


def clip_polygon(poly, lo, hi):
    """Sutherland-Hodgman clip of a planar 3D polygon to the box [lo, hi]; None if nothing is left."""
    if np.all((poly >= lo) & (poly <= hi)):
        return poly
    pts = list(poly)
    for axis in range(3):
        for bound, keep in ((lo[axis], lambda v, b: v >= b), (hi[axis], lambda v, b: v <= b)):
            if not pts:
                return None
            res = []
            for k in range(len(pts)):
                a, b = pts[k - 1], pts[k]
                ia, ib = keep(a[axis], bound), keep(b[axis], bound)
                if ib:
                    if not ia:
                        res.append(a + (b - a) * (bound - a[axis]) / (b[axis] - a[axis]))
                    res.append(b)
                elif ia:
                    res.append(a + (b - a) * (bound - a[axis]) / (b[axis] - a[axis]))
            pts = res
    return np.array(pts) if len(pts) >= 3 else None


def clip_segments(segs, lo, hi):
    """Liang-Barsky clip of (S, 2, 3) segments to the box [lo, hi]."""
    a, d = segs[:, 0], segs[:, 1] - segs[:, 0]
    t0, t1 = np.zeros(len(segs)), np.ones(len(segs))
    ok = np.all(np.isfinite(segs), axis=(1, 2))
    with np.errstate(divide="ignore", invalid="ignore"):
        for axis in range(3):
            for p, q in ((-d[:, axis], a[:, axis] - lo[axis]), (d[:, axis], hi[axis] - a[:, axis])):
                par = p == 0
                ok &= ~(par & (q < 0))
                r = q / np.where(par, 1.0, p)
                t0 = np.where(~par & (p < 0), np.maximum(t0, r), t0)
                t1 = np.where(~par & (p > 0), np.minimum(t1, r), t1)
    ok &= t0 <= t1
    return np.stack((a + t0[:, None] * d, a + t1[:, None] * d), axis=1)[ok]


# ----------------------------------------------------------------------------- helpers

def relaxation_note(summ):
    """'relaxed N ticks, max slack X' (or 'no relaxed tick') from a run summary."""
    n = int(summ.get("status_counts", {}).get("relaxed", 0))
    if n == 0:
        return "no relaxed tick"
    return "relaxed %d tick%s, max slack %.3g" % (n, "" if n == 1 else "s", float(summ.get("max_slack", 0.0)))


def title(run):
    """The figures' title: scenario | controller | safe/collided | relaxed ticks and largest slack."""
    s = run["summ"]
    return "%s  |  %s  |  %s  |  %s" % (s.get("scenario", "?"), s.get("controller", "?"),
                                        "collided" if s.get("collided") else "safe", relaxation_note(s))


def ctrl_is_distance(run, col):
    """The MPC logs its constraint value (a signed distance, not an h) as an h_ctrl_ column."""
    return str(run["summ"].get("controller", "")).lower() == "mpc" or "signed_distance" in col


def min_over(run, kind, **fixed):
    """Per-tick minimum (nan where all are nan) over the `kind` pair columns with the given i/j."""
    cols = [c for c, k, i, j, _ in run["pairs"] if k == kind
            and fixed.get("i", i) == i and fixed.get("j", j) == j
            and not (kind == "h_ctrl" and ctrl_is_distance(run, c))]
    if not cols:
        return None
    m = np.column_stack([run["num"][c] for c in cols])
    out = np.where(np.isnan(m), np.inf, m).min(axis=1)
    out[np.isinf(out)] = np.nan
    return out


def closest(run):
    """Per-tick minimum over all dist_ columns (else h_true_ columns) and whether it is a distance."""
    for kind in ("dist", "h_true"):
        m = min_over(run, kind)
        if m is not None and np.isfinite(m).any():
            return m, kind == "dist"
    return None, False


def unsafe_mask(run):
    m = min_over(run, "h_true")
    return None if m is None else np.nan_to_num(m, nan=np.inf) < 0


def snapshot_ticks(run, count=N_SNAPSHOTS):
    """Evenly spaced ticks over the run, the interior one nearest the closest approach moved onto it."""
    n = len(run["t"])
    ticks = [int(round(v)) for v in np.linspace(0, n - 1, min(count, n))]
    d, _ = closest(run)
    if d is not None and np.isfinite(d).any():
        k_min = int(np.nanargmin(d))
        if k_min not in ticks and len(ticks) > 2:
            i = 1 + int(np.argmin([abs(k - k_min) for k in ticks[1:-1]]))
            ticks[i] = k_min
    return sorted(set(ticks))


def robot_points(run):
    """Centres of the robot primitives, (P, T, 3)."""
    n = run["num"]
    return np.stack([np.column_stack([n["prim%d_%s" % (i, f)] for f in "xyz"]) for i in range(len(run["prims"]))])


def obstacle_world_points(run, j, est=False):
    """World positions of obstacle j's mesh vertices at every tick, (T*V, 3) (nan rows where the pose is nan)."""
    n, pre = run["num"], "obs%d_%s" % (j, "est_" if est else "")
    p = np.column_stack([n[pre + f] for f in "xyz"])
    q = np.column_stack([n[pre + f] for f in ("qw", "qx", "qy", "qz")])
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    w, x, y, z = q.T
    R = np.stack([np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
                  np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
                  np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1)], 1)
    v = np.concatenate([s["faces"].reshape(-1, 3) for s in run["obstacles"][j]["prims"]])
    v = np.unique(np.round(v, 9), axis=0)
    return (np.einsum("tab,vb->tva", R, v) + p[:, None, :]).reshape(-1, 3)


def view_window(run):
    """(lo, hi): the robot's bbox over the run, grown to the obstacles' true poses clipped to bbox +- reach."""
    c = robot_points(run)
    reach = np.array([s["reach"] for s in run["prims"]])[:, None, None]
    lo_r, hi_r = np.nanmin((c - reach).reshape(-1, 3), axis=0), np.nanmax((c + reach).reshape(-1, 3), axis=0)
    if not (np.all(np.isfinite(lo_r)) and np.all(np.isfinite(hi_r))):
        raise InputError("%s: the robot primitive poses (prim*_x/_y/_z) have no finite value" % run["log_path"])
    lo, hi = lo_r.copy(), hi_r.copy()
    for j in range(len(run["obstacles"])):
        pts = obstacle_world_points(run, j)
        pts = pts[np.all(np.isfinite(pts), axis=1)]
        if len(pts):
            pts = np.clip(pts, lo_r - OBSTACLE_REACH, hi_r + OBSTACLE_REACH)
            lo, hi = np.minimum(lo, pts.min(axis=0)), np.maximum(hi, pts.max(axis=0))
    return lo - VIEW_PAD, hi + VIEW_PAD


# ----------------------------------------------------------------------------- figures

def obstacle_color(run, j):
    """Obstacle j's colour: its own from the palette, grey when static."""
    obs = run["obstacles"]
    if obs[j]["static"]:
        return STATIC_COLOR
    return OBS_PALETTE[sum(1 for i in range(j) if not obs[i]["static"]) % len(OBS_PALETTE)]


def draw_snapshot(ax, run, k, lo, hi, light):
    n = run["num"]
    faces, colors, edges = [], [], []
    robot_rgb, obs_rgb = np.array(to_rgb(ROBOT_COLOR)), np.array(to_rgb(OBS_COLOR))
    obs_edge = np.array(to_rgb(OBS_EDGE_COLOR) + (0.6,))
    for j, obs in enumerate(run["obstacles"]):
        X = pose(n, "obs%d_" % j, k)
        if X is not None:
            p, R = X
            own_rgb = np.array(to_rgb(obstacle_color(run, j))) if len(run["obstacles"]) <= LEGEND_LIMIT else obs_rgb
            for s in obs["prims"]:
                f = s["faces"] @ R.T + p
                rgba = shaded(f, f.reshape(-1, 3).mean(axis=0), own_rgb, OBS_ALPHA, light)
                for poly, c in zip(f, rgba):
                    poly = clip_polygon(poly, lo, hi)
                    if poly is not None:
                        faces.append(poly), colors.append(c), edges.append(obs_edge)
    no_edge = (0, 0, 0, 0)
    centres = []
    for i, s in enumerate(run["prims"]):
        X = pose(n, "prim%d_" % i, k)
        if X is None:
            centres.append([np.nan] * 3)
            continue
        p, R = X
        centres.append(p)
        f = s["faces"] @ R.T + p
        faces.extend(f), colors.extend(shaded(f, p, robot_rgb, ROBOT_ALPHA, light)), edges.extend([no_edge] * len(f))
    # Drawn in this order (computed_zorder is off): the shapes sorted among themselves by depth,
    # then the wireframes, paths and the centre chain on top.
    if faces:
        ax.add_collection3d(Poly3DCollection(faces, facecolors=colors, edgecolors=edges, linewidths=0.4, zorder=1))
    # Estimated pose: wireframe.
    for j, obs in enumerate(run["obstacles"]):
        X = pose(n, "obs%d_est_" % j, k)
        if X is None:
            continue
        p, R = X
        segs = clip_segments(np.concatenate([s["edges"] for s in obs["prims"]]) @ R.T + p, lo, hi)
        if len(segs):
            ax.add_collection3d(Line3DCollection(segs, colors=OBS_COLOR, linewidths=0.9, zorder=2))
    # Paths up to tick k: obstacle centres (true; points outside the window left out) and the last
    # robot primitive.
    for j in range(len(run["obstacles"])):
        path = np.column_stack([n["obs%d_%s" % (j, f)][:k + 1] for f in "xyz"])
        path[~np.all((path >= lo) & (path <= hi), axis=1)] = np.nan
        ax.plot(path[:, 0], path[:, 1], path[:, 2], color=OBS_PATH_COLOR, lw=1.2, ls="--", zorder=2)
    tip = len(run["prims"]) - 1
    path = np.column_stack([n["prim%d_%s" % (tip, f)][:k + 1] for f in "xyz"])
    ax.plot(path[:, 0], path[:, 1], path[:, 2], color=ROBOT_PATH_COLOR, lw=1.0, zorder=2)
    c = np.array(centres, dtype=float)
    ax.plot(c[:, 0], c[:, 1], c[:, 2], color=CHAIN_COLOR, lw=0.9, marker=".", ms=3, zorder=3)


def plot_snapshots(run, path):
    t = run["t"]
    ticks = snapshot_ticks(run)
    lo, hi = view_window(run)
    d, is_dist = closest(run)
    k_min = int(np.nanargmin(d)) if d is not None else None
    el, az = math.radians(ELEV), math.radians(AZIM)
    view = np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])
    light = view + np.array([0.0, 0.0, 0.8])
    light /= np.linalg.norm(light)
    ncols = min(3, len(ticks))
    nrows = int(math.ceil(len(ticks) / ncols))
    fig = plt.figure(figsize=(4.4 * ncols, 4.1 * nrows + 0.6))
    fig.subplots_adjust(left=0.0, right=1.0, bottom=0.0, top=1 - 0.75 / (4.1 * nrows + 0.6), wspace=0.0,
                        hspace=0.02)
    for idx, k in enumerate(ticks):
        ax = fig.add_subplot(nrows, ncols, idx + 1, projection="3d")
        ax.computed_zorder = False
        draw_snapshot(ax, run, k, lo, hi, light)
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.set_zlim(lo[2], hi[2])
        ax.set_box_aspect(hi - lo)
        ax.view_init(elev=ELEV, azim=AZIM)
        ax.tick_params(labelsize=6, pad=0)
        for a in (ax.xaxis, ax.yaxis, ax.zaxis):
            a.set_major_locator(matplotlib.ticker.MultipleLocator(0.2 if max(hi - lo) < 2.0 else 0.5))
            a.labelpad = -6
        ax.set_xlabel("x [m]", fontsize=7)
        ax.set_ylabel("y [m]", fontsize=7)
        ax.set_zlabel("z [m]", fontsize=7)
        label = "t = %.2f s" % t[k]
        if k == k_min:
            label += "\nclosest: %s = %.3f%s" % ("distance" if is_dist else "h_true", d[k], " m" if is_dist else "")
        ax.text2D(0.03, 0.95, label, transform=ax.transAxes, fontsize=9, va="top",
                  bbox=dict(boxstyle="round,pad=0.2", fc="white", ec="none", alpha=0.8))
    handles = [Patch(fc=ROBOT_COLOR, alpha=ROBOT_ALPHA, label="robot primitives"),
               Line2D([], [], color=CHAIN_COLOR, lw=0.9, marker=".", ms=3, label="primitive centres"),
               Line2D([], [], color=ROBOT_PATH_COLOR, lw=1.0, label="%s path" % run["prims"][-1]["name"]),
               Patch(fc=OBS_COLOR, alpha=OBS_ALPHA, ec=OBS_EDGE_COLOR, label="obstacle (true pose)"),
               Patch(fc="none", ec=OBS_COLOR, label="obstacle (estimate)"),
               Line2D([], [], color=OBS_PATH_COLOR, ls="--", lw=1.2, label="obstacle path")]
    fh = fig.get_figheight()
    fig.legend(handles=handles, loc="upper center", ncol=len(handles), fontsize=8, frameon=False,
               bbox_to_anchor=(0.5, 1 - 0.32 / fh))
    fig.suptitle(title(run), fontsize=11, y=1 - 0.06 / fh, va="top")
    fig.savefig(path, dpi=110)
    plt.close(fig)


def zoom_near_zero(ax, values, cap, unit):
    """Shows the interesting band near zero: large far-away values are clipped at `cap`."""
    vals = [v[np.isfinite(v)] for v in values if v is not None]
    vals = [v for v in vals if v.size]
    if not vals:
        return
    lo, hi = min(v.min() for v in vals), max(v.max() for v in vals)
    if hi > cap:
        bottom = min(lo, 0.0)
        ax.set_ylim(bottom - 0.05 * (cap - bottom), cap)
        ax.text(0.99, 0.97, "clipped at %g%s (max %.3g)" % (cap, unit, hi), transform=ax.transAxes, ha="right",
                va="top", fontsize=7, color="0.4")


def shade(ax, t, mask, label=None):
    if mask is not None and mask.any():
        ax.fill_between(t, 0, 1, where=mask, color=UNSAFE_COLOR, transform=ax.get_xaxis_transform(),
                        step="mid", lw=0, label=label)


def mark_min(ax, t, v, color):
    if v is not None and np.isfinite(v).any():
        k = int(np.nanargmin(v))
        ax.plot(t[k], v[k], "v", color=color, ms=5, mec="k", mew=0.5)
        return k
    return None


def legend_right(ax):
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)


def plot_h(run, path):
    t = run["t"]
    fig, ax = plt.subplots(figsize=(10, 4.2))
    colors = plt.cm.tab10.colors
    shown = []
    for i, s in enumerate(run["prims"]):
        col = colors[i % len(colors)]
        true, ctrl = min_over(run, "h_true", i=i), min_over(run, "h_ctrl", i=i)
        if true is None and ctrl is None:
            continue
        label = s["name"]
        if true is not None and np.isfinite(true).any():
            k = mark_min(ax, t, true, col)
            label += "  (min %.3f at %.2f s)" % (true[k], t[k])
        if true is not None:
            ax.plot(t, true, color=col, lw=1.3, label=label)
            label = None
        if ctrl is not None:
            ax.plot(t, ctrl, color=col, lw=1.0, ls="--", label=label)
        shown += [true, ctrl]
    ax.axhline(0.0, color="k", ls="--", lw=1.0)
    shade(ax, t, unsafe_mask(run), "any h_true < 0")
    zoom_near_zero(ax, shown, H_CAP, "")
    ax.plot([], [], color="0.3", lw=1.3, label="solid: h_true (true pose)")
    ax.plot([], [], color="0.3", lw=1.0, ls="--", label="dashed: h_ctrl (controller)")
    legend_right(ax)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("h (min over obstacles)")
    ax.grid(True, color="0.9")
    ax.set_title(title(run))
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def plot_distance(run, path):
    t = run["t"]
    fig, ax = plt.subplots(figsize=(10, 3.8))
    colors = plt.cm.Dark2.colors
    shown = []
    labelled = None  # every obstacle
    if len(run["obstacles"]) > LEGEND_LIMIT:
        mins = {}
        for j in range(len(run["obstacles"])):
            d = min_over(run, "dist", j=j)
            if d is not None:
                mins[j] = np.nanmin(d) if np.isfinite(d).any() else np.inf
        labelled = sorted(mins, key=lambda j: mins[j])[:LEGEND_NEAREST]
        others = [j for j in mins if j not in labelled]
        for n, j in enumerate(others):
            d = min_over(run, "dist", j=j)
            ax.plot(t, d, color=OTHER_COLOR, lw=0.6, zorder=1,
                    label="%d farther obstacles" % len(others) if n == 0 else None)
            shown.append(d)
    for j, obs in enumerate(run["obstacles"]):
        if labelled is not None and j not in labelled:
            continue
        d = min_over(run, "dist", j=j)
        if d is None:
            continue
        col = obstacle_color(run, j) if labelled is None else colors[labelled.index(j) % len(colors)]
        label = obs["name"] + (" (static)" if obs["static"] else "")
        k = mark_min(ax, t, d, col)
        if k is not None:
            label += "  (min %.3f m at %.2f s)" % (d[k], t[k])
        ax.plot(t, d, color=col, lw=1.3, label=label)
        shown.append(d)
    ax.axhline(0.0, color="k", ls="--", lw=1.0)
    shade(ax, t, unsafe_mask(run), "any h_true < 0")
    zoom_near_zero(ax, shown, DIST_CAP, " m")
    if shown:
        legend_right(ax)
    else:
        ax.text(0.5, 0.5, "no dist_* columns in log.csv", transform=ax.transAxes, ha="center", va="center")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("min distance [m]")
    ax.grid(True, color="0.9")
    ax.set_title(title(run))
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def plot_dir(d):
    """Writes DIR/h.png, DIR/distance.png and DIR/snapshots.png; raises InputError on bad input."""
    if not os.path.isdir(d):
        raise InputError("%s: not a directory" % d)
    run = load_run(d)
    with np.errstate(all="ignore"):
        plot_h(run, os.path.join(d, "h.png"))
        plot_distance(run, os.path.join(d, "distance.png"))
        plot_snapshots(run, os.path.join(d, "snapshots.png"))


def main(argv):
    if not argv or argv[0] in ("-h", "--help"):
        print(__doc__.strip(), file=sys.stdout if argv else sys.stderr)
        return 0 if argv else 2
    failed = 0
    for d in argv:
        try:
            plot_dir(d)
            print("wrote %s/{snapshots,h,distance}.png" % d)
        except InputError as e:
            print("plot_arm.py: error: %s" % e, file=sys.stderr)
            failed += 1
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
