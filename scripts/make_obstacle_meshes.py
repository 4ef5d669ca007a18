#!/usr/bin/env python3
"""Writes the obstacle meshes of models/obstacles/ (deterministic; run with
/usr/bin/python3 from the repository root):

  bracket.stl  an L-shaped bracket (non-convex, closed, outward-oriented),
               legs 0.40 m x 0.30 m, 0.08 m thick, 0.30 m deep, in metres.
               Its convex hull (what the controller uses) fills the inner
               corner, so a run reports how conservative the hull was
               (summary max_hull_gap).
"""
import os
import struct

HERE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "models", "obstacles")


def extrude(polygon, depth):
    """A closed prism over a simple polygon (counter-clockwise, x-y), z in [-depth/2, depth/2]."""
    n = len(polygon)
    lo = [(x, y, -depth / 2) for x, y in polygon]
    hi = [(x, y, depth / 2) for x, y in polygon]
    verts = lo + hi
    tris = []
    # Caps: ear clipping of the (possibly non-convex) polygon.
    idx = list(range(n))

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    def inside(p, a, b, c):
        return cross(a, b, p) > 0 and cross(b, c, p) > 0 and cross(c, a, p) > 0

    caps = []
    while len(idx) > 3:
        for k in range(len(idx)):
            i0, i1, i2 = idx[k - 1], idx[k], idx[(k + 1) % len(idx)]
            a, b, c = polygon[i0], polygon[i1], polygon[i2]
            if cross(a, b, c) <= 0:
                continue
            if any(inside(polygon[j], a, b, c) for j in idx if j not in (i0, i1, i2)):
                continue
            caps.append((i0, i1, i2))
            idx.pop(k)
            break
    caps.append(tuple(idx))
    for a, b, c in caps:
        tris.append((n + a, n + b, n + c))  # top, normal +z
        tris.append((c, b, a))              # bottom, normal -z
    for i in range(n):
        j = (i + 1) % n
        tris.append((i, j, n + j))
        tris.append((i, n + j, n + i))
    return verts, tris


def write_stl(path, verts, tris):
    with open(path, "wb") as f:
        f.write(b"tvcbf scripts/make_obstacle_meshes.py".ljust(80, b"\0"))
        f.write(struct.pack("<I", len(tris)))
        for a, b, c in tris:
            p, q, r = verts[a], verts[b], verts[c]
            u = [q[k] - p[k] for k in range(3)]
            v = [r[k] - p[k] for k in range(3)]
            n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
            norm = sum(x * x for x in n) ** 0.5
            f.write(struct.pack("<3f", *[x / norm for x in n]))
            for w in (p, q, r):
                f.write(struct.pack("<3f", *w))
            f.write(b"\0\0")


def main():
    os.makedirs(HERE, exist_ok=True)
    t = 0.08
    bracket = [(0, 0), (0.40, 0), (0.40, t), (t, t), (t, 0.30), (0, 0.30)]
    # Centred near the origin of the mesh frame.
    bracket = [(x - 0.12, y - 0.09) for x, y in bracket]
    verts, tris = extrude(bracket, 0.30)
    write_stl(os.path.join(HERE, "bracket.stl"), verts, tris)
    print("bracket.stl: %d vertices, %d triangles" % (len(verts), len(tris)))


if __name__ == "__main__":
    main()
