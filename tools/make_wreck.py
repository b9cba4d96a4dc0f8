#!/usr/bin/env python3
"""Writes the bundled wreck mesh (data/objects/wreck.ply): a procedurally made small cargo
ship of about 10^5 triangles, in metres, as binary little-endian PLY with z up (x forward to the
bow, y to port, z up; keel at z = 0), every part a closed surface.

Parts: a lofted hull (rounded bilge, fine bow, transom stern) closed by its deck, a
superstructure with a wheelhouse aft, a mast with a yard forward. Usage:
  tools/make_wreck.py [OUT.ply] [--stations N] [--ring N]
"""
import argparse
import math
import struct

LENGTH_M = 60.0   # overall
BEAM_M = 10.0     # at its widest
DEPTH_M = 5.0     # keel to deck


def half_width_m(u):
    """Half beam at u in [0, 1] from stern to bow: a transom aft, a fine bow."""
    aft = 0.82 + 0.18 * math.sin(math.pi * min(u / 0.3, 1.0) / 2.0)
    bow = 1.0 if u < 0.6 else math.cos((u - 0.6) / 0.4 * math.pi / 2.0) ** 0.8
    return 0.5 * BEAM_M * max(aft * bow, 0.01)


def sheer_m(u):
    """Deck height: the deck rises 1 m toward the bow."""
    return DEPTH_M + (u - 0.6) / 0.4 * 1.0 if u > 0.6 else DEPTH_M


class Mesh:
    def __init__(self):
        self.v = []
        self.f = []

    def add(self, p):
        self.v.append(p)
        return len(self.v) - 1

    def loft(self, rings, close_ends=True):
        """Closed surface through rings of equal size (each a closed polygon), with end caps."""
        n = len(rings[0])
        idx = [[self.add(p) for p in ring] for ring in rings]
        for a, b in zip(idx, idx[1:]):
            for k in range(n):
                k1 = (k + 1) % n
                self.f.append((a[k], a[k1], b[k1]))
                self.f.append((a[k], b[k1], b[k]))
        if close_ends:
            for ring, flip in ((idx[0], True), (idx[-1], False)):
                cx = sum(self.v[i][0] for i in ring) / n
                cy = sum(self.v[i][1] for i in ring) / n
                cz = sum(self.v[i][2] for i in ring) / n
                c = self.add((cx, cy, cz))
                for k in range(n):
                    k1 = (k + 1) % n
                    self.f.append((c, ring[k1], ring[k]) if flip else (c, ring[k], ring[k1]))

    def box(self, x0, x1, y0, y1, z0, z1):
        # A box as a loft of two rectangles along x.
        r0 = [(x0, y0, z0), (x0, y1, z0), (x0, y1, z1), (x0, y0, z1)]
        r1 = [(x1, y0, z0), (x1, y1, z0), (x1, y1, z1), (x1, y0, z1)]
        self.loft([r0, r1])

    def cylinder(self, x, y, z0, z1, r, sides):
        """Vertical, axis at (x, y), from z0 to z1."""
        rings = [[(x + r * math.cos(2.0 * math.pi * k / sides),
                   y + r * math.sin(2.0 * math.pi * k / sides), z) for k in range(sides)]
                 for z in (z0, z1)]
        self.loft(rings)

    def yard(self, x, z, y0, y1, r, sides):
        """Horizontal across the ship (along y) at (x, z), from y0 to y1."""
        rings = [[(x + r * math.cos(2.0 * math.pi * k / sides), y,
                   z + r * math.sin(2.0 * math.pi * k / sides)) for k in range(sides)]
                 for y in (y0, y1)]
        self.loft(rings)


def hull(m, stations, ring):
    """Sections from stern to bow: the bilge curve from one deck edge to the other, then the
    deck back across."""
    n_curve = ring * 2 // 3
    n_deck = ring - n_curve
    rings = []
    for s in range(stations):
        u = s / (stations - 1)
        x = -0.5 * LENGTH_M + u * LENGTH_M
        w = half_width_m(u)
        top = sheer_m(u)
        keel = 0.0 if u > 0.04 else 0.6 * (1.0 - u / 0.04)  # the stern's counter rises aft
        pts = []
        for k in range(n_curve):
            phi = math.pi * k / (n_curve - 1)  # 0: starboard deck edge, pi: port deck edge
            y = -w * math.cos(phi)
            z = top - (top - keel) * math.sin(phi) ** 0.35
            pts.append((x, y, z))
        for k in range(1, n_deck + 1):
            y = w - 2.0 * w * k / (n_deck + 1)
            pts.append((x, y, top))
        rings.append(pts)
    m.loft(rings)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out", nargs="?", default="data/objects/wreck.ply")
    ap.add_argument("--stations", type=int, default=400)
    ap.add_argument("--ring", type=int, default=120)
    a = ap.parse_args()
    m = Mesh()
    hull(m, a.stations, a.ring)
    # Superstructure aft, wheelhouse on it (each sunk 0.2 m into what carries it).
    m.box(-24.0, -14.0, -3.5, 3.5, DEPTH_M - 0.2, DEPTH_M + 4.0)
    m.box(-22.0, -17.0, -2.5, 2.5, DEPTH_M + 3.8, DEPTH_M + 6.5)
    # Mast forward with a yard across.
    m.cylinder(8.0, 0.0, DEPTH_M - 0.2, DEPTH_M + 12.0, 0.3, 24)
    m.yard(8.0, DEPTH_M + 10.0, -3.0, 3.0, 0.15, 16)
    with open(a.out, "wb") as out:
        out.write(("ply\nformat binary_little_endian 1.0\n"
                   "comment mbemu wreck, metres, x forward y port z up (tools/make_wreck.py)\n"
                   f"element vertex {len(m.v)}\nproperty float x\nproperty float y\n"
                   f"property float z\nelement face {len(m.f)}\n"
                   "property list uchar int vertex_indices\nend_header\n").encode())
        for p in m.v:
            out.write(struct.pack("<3f", *p))
        for f in m.f:
            out.write(struct.pack("<B3i", 3, *f))
    print(f"{a.out}: {len(m.v)} vertices, {len(m.f)} triangles")


if __name__ == "__main__":
    main()
