#!/usr/bin/python3
"""make_ur5e_meshes.py: writes models/ur5e/meshes/wrist3.stl, the collision
mesh of the UR5e-class arm's wrist 3 (link ur5e_link6 of models/ur5e/ur5e.urdf).

The mesh is a plausible wrist-3 housing, not Universal Robots' geometry: a
stepped solid of revolution about the link z axis (the joint 6 axis), in the
link frame (metres; the tool flange face, ur5e_tool0, is at z = 0):

  housing  cylinder, radius 0.045 m, z from -0.095 to -0.005 (0.09 m long)
  flange   disk,     radius 0.0315 m (the 63 mm tool flange), z from -0.005 to 0

Each circle has 48 segments: 48 + 96 + 96 + 96 + 48 = 384 triangles (bottom
cap fan, housing side, the annular step, flange side, flange face fan). The
surface is closed: every edge is shared by exactly two triangles, traversed in
opposite directions, and every triangle is wound counter-clockwise seen from
outside (outward normals, positive enclosed volume). The script checks this on
the file it wrote (read back) and fails otherwise.

Deterministic: no randomness and no time stamp; the same numpy gives the same
bytes. Binary STL, float32, an 80-byte header naming this script.

Usage: /usr/bin/python3 scripts/make_ur5e_meshes.py [--out DIR]   (default: models/ur5e/meshes)
       /usr/bin/python3 scripts/make_ur5e_meshes.py --check FILE.stl   (closedness check only)
Standard library and numpy only.
"""

import argparse
import os
import struct
import sys

import numpy as np

SEGMENTS = 48
HOUSING_RADIUS = 0.045
HOUSING_Z = (-0.095, -0.005)
FLANGE_RADIUS = 0.0315
FLANGE_Z = (-0.005, 0.0)
HEADER = b"tvcbf scripts/make_ur5e_meshes.py: UR5e-class wrist 3 housing + flange, link frame, m"


def stepped_cylinder(profile, segments):
    """A closed solid of revolution about z from a profile [(r, z), ...] going
    from the bottom cap's rim to the top cap's rim; returns (vertices, triangles),
    triangles as index triples wound counter-clockwise seen from outside."""
    angles = 2.0 * np.pi * np.arange(segments) / segments
    c, s = np.cos(angles), np.sin(angles)
    vertices = [np.array([0.0, 0.0, profile[0][1]])]  # 0: bottom centre
    rings = []
    for r, z in profile:
        rings.append(len(vertices))
        vertices.extend(np.column_stack([r * c, r * s, np.full(segments, z)]))
    top = len(vertices)
    vertices.append(np.array([0.0, 0.0, profile[-1][1]]))
    tris = []
    first = rings[0]
    for j in range(segments):  # bottom cap, normal -z
        k = (j + 1) % segments
        tris.append((0, first + k, first + j))
    for lo, hi in zip(rings[:-1], rings[1:]):  # sides and steps between consecutive rings
        for j in range(segments):
            k = (j + 1) % segments
            tris.append((lo + j, lo + k, hi + k))
            tris.append((lo + j, hi + k, hi + j))
    last = rings[-1]
    for j in range(segments):  # top cap, normal +z
        k = (j + 1) % segments
        tris.append((top, last + j, last + k))
    return np.array(vertices), np.array(tris, dtype=np.int64)


def write_binary_stl(path, header, vertices, tris):
    v = vertices.astype(np.float32)
    with open(path, "wb") as f:
        f.write(header[:80].ljust(80, b" "))
        f.write(struct.pack("<I", len(tris)))
        for a, b, c in tris:
            n = np.cross(v[b].astype(np.float64) - v[a], v[c].astype(np.float64) - v[a])
            n = (n / np.linalg.norm(n)).astype(np.float32)
            f.write(struct.pack("<12fH", *n, *v[a], *v[b], *v[c], 0))


def read_binary_stl(path):
    """Returns (triangle vertex coordinates (n, 3, 3) float32, stored normals (n, 3))."""
    with open(path, "rb") as f:
        data = f.read()
    if len(data) < 84:
        raise ValueError(f"{path}: too short for a binary STL")
    (n,) = struct.unpack_from("<I", data, 80)
    if len(data) != 84 + 50 * n:
        raise ValueError(f"{path}: {len(data)} bytes, a binary STL of {n} triangles has {84 + 50 * n}")
    rec = np.frombuffer(data, dtype=np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")]), count=n, offset=84)
    return rec["v"].copy(), rec["n"].copy()


def check_closed(path):
    """Closedness and orientation of an STL by vertex coordinates: every
    directed edge once and its reverse once (so every undirected edge in exactly
    two triangles, consistently oriented), stored normals agree with the
    winding, positive volume. Returns a summary dict; raises ValueError."""
    tv, normals = read_binary_stl(path)
    keys = {}
    idx = np.empty(tv.shape[:2], dtype=np.int64)
    for t in range(tv.shape[0]):
        for k in range(3):
            idx[t, k] = keys.setdefault(tv[t, k].tobytes(), len(keys))
    directed = {}
    for a, b, c in idx:
        if len({a, b, c}) < 3:
            raise ValueError(f"{path}: degenerate triangle")
        for e in ((a, b), (b, c), (c, a)):
            directed[e] = directed.get(e, 0) + 1
    bad_dup = [e for e, m in directed.items() if m != 1]
    bad_open = [e for e in directed if (e[1], e[0]) not in directed]
    if bad_dup or bad_open:
        raise ValueError(f"{path}: not closed and consistently oriented: {len(bad_dup)} directed edges used more than "
                         f"once, {len(bad_open)} edges without a reverse")
    p = tv.astype(np.float64)
    cross = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    volume = np.einsum("ij,ij->i", p[:, 0], cross).sum() / 6.0
    agree = np.einsum("ij,ij->i", cross / np.linalg.norm(cross, axis=1)[:, None], normals)
    if volume <= 0:
        raise ValueError(f"{path}: enclosed volume {volume} <= 0 (inward winding)")
    if agree.min() < 0.999:
        raise ValueError(f"{path}: a stored normal disagrees with its triangle's winding (cos {agree.min()})")
    # Euler characteristic of a closed genus-0 surface: V - E + F = 2.
    euler = len(keys) - len(directed) // 2 + tv.shape[0]
    return {"triangles": tv.shape[0], "vertices": len(keys), "edges": len(directed) // 2, "euler": euler,
            "volume": volume, "zmin": float(p[..., 2].min()), "zmax": float(p[..., 2].max()),
            "rmax": float(np.hypot(p[..., 0], p[..., 1]).max())}


def main(argv):
    repo = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=os.path.join(repo, "models", "ur5e", "meshes"), help="output folder")
    ap.add_argument("--check", metavar="STL", help="only check that STL is closed and outward oriented")
    args = ap.parse_args(argv)
    if args.check:
        files = [args.check]
    else:
        profile = [(HOUSING_RADIUS, HOUSING_Z[0]), (HOUSING_RADIUS, HOUSING_Z[1]),
                   (FLANGE_RADIUS, FLANGE_Z[0]), (FLANGE_RADIUS, FLANGE_Z[1])]
        vertices, tris = stepped_cylinder(profile, SEGMENTS)
        os.makedirs(args.out, exist_ok=True)
        files = [os.path.join(args.out, "wrist3.stl")]
        write_binary_stl(files[0], HEADER, vertices, tris)
    for f in files:
        s = check_closed(f)
        print(f"{f}: {s['triangles']} triangles, {s['vertices']} vertices, {s['edges']} edges (V - E + F = {s['euler']}), "
              f"closed and outward oriented, volume {s['volume']:.4e} m^3, z in [{s['zmin']:.4f}, {s['zmax']:.4f}], "
              f"radius <= {s['rmax']:.4f}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
