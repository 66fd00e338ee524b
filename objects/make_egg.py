#!/usr/bin/env python3
"""Write objects/egg.stl: a hen's-egg shape for `scenarios/egg.toml` (binary STL, mm).

    python3 objects/make_egg.py            # writes objects/egg.stl next to this script
    python3 objects/make_egg.py OUT.stl

The egg is a body of revolution about its local z axis, the blunt end toward -z:

    z(t) = -A cos t,   r(t) = B sin t (1 + E cos t),   t in [0, pi]

with A = 30 mm (60 mm long, as the paper's ellipsoid), B = 23.5 mm and E = 0.12 (so the
widest section, 47.3 mm across, sits 3.5 mm below the middle, toward the blunt end).
The profile is convex for E < 1/6, so the mesh is its own convex hull. The surface is cut
into RINGS bands along t (equal steps in t, 3 deg) and SEGMENTS slices around z (one
vertex meridian on each side of the fingers' plane y = 0, at +x and -x); the two poles are
single vertices. Triangles wind counter-clockwise seen from outside. Only the standard
library is used, and the output is the same byte for byte on every run.
"""

import math
import struct
import sys
from pathlib import Path

A_MM = 30.0
B_MM = 23.5
E = 0.12
RINGS = 60
SEGMENTS = 36


def profile(t):
    """(r, z) of the profile at parameter t, mm."""
    return B_MM * math.sin(t) * (1.0 + E * math.cos(t)), -A_MM * math.cos(t)


def egg_triangles():
    """Triangles of the egg as three (x, y, z) corners each, mm."""
    south = (0.0, 0.0, -A_MM)
    north = (0.0, 0.0, A_MM)
    rings = []
    for i in range(1, RINGS):
        r, z = profile(math.pi * i / RINGS)
        ring = []
        for j in range(SEGMENTS):
            phi = 2.0 * math.pi * j / SEGMENTS
            ring.append((r * math.cos(phi), r * math.sin(phi), z))
        rings.append(ring)
    tris = []
    n = SEGMENTS
    # Around the south pole (outward normal -z): counter-clockwise seen from below.
    first = rings[0]
    for j in range(n):
        tris.append((south, first[(j + 1) % n], first[j]))
    for lo, hi in zip(rings, rings[1:]):
        for j in range(n):
            k = (j + 1) % n
            tris.append((lo[j], lo[k], hi[k]))
            tris.append((lo[j], hi[k], hi[j]))
    last = rings[-1]
    for j in range(n):
        tris.append((north, last[j], last[(j + 1) % n]))
    return tris


def normal(a, b, c):
    u = [b[i] - a[i] for i in range(3)]
    v = [c[i] - a[i] for i in range(3)]
    n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
    length = math.sqrt(sum(x * x for x in n)) or 1.0
    return [x / length for x in n]


def binary_stl(tris):
    header = b"sdh2-testbed objects/make_egg.py: egg, mm".ljust(80, b" ")
    out = bytearray(header)
    out += struct.pack("<I", len(tris))
    for a, b, c in tris:
        out += struct.pack("<3f", *normal(a, b, c))
        for p in (a, b, c):
            out += struct.pack("<3f", *p)
        out += struct.pack("<H", 0)
    return bytes(out)


def main():
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).with_name("egg.stl")
    tris = egg_triangles()
    out.write_bytes(binary_stl(tris))
    print(f"{out}: {len(tris)} triangles")


if __name__ == "__main__":
    main()
