#!/usr/bin/env python3
"""Generate every bundled scene under scenes/ (pbrt-v3 syntax, procedural geometry only).

    python3 scripts/gen_scenes.py            # writes scenes/ next to this script's parent
    python3 scripts/gen_scenes.py --out DIR  # writes somewhere else (e.g. to diff a re-run)

Python 3.11 standard library only. Deterministic: every random choice comes from a
random.Random with a fixed seed, floats are printed with a fixed format and gzip streams
carry no time stamp, so two runs write byte-identical files. The outputs are committed,
so a fresh clone has the scenes without running this.

Conventions (see ../shared/refs/README.md, "pbrt-v3 behaviours a reimplementer must know"):
  * y is up; cameras use LookAt, which is left-handed (world +x is on the image's right
    when looking down +z).
  * A triangle (p0, p1, p2) faces normalize(cross(p0 - p2, p1 - p2)); one-sided area
    lights emit on that side. Every emitter here is built with an explicit facing
    direction (`Quad(... facing=...)`) and closed meshes are wound outwards, which the
    dielectrics need (glass decides entering/exiting from the normal).
  * A "light" below means one light directive (LightSource, or AreaLightSource + the one
    Shape it applies to) - the unit the LSC scales. pbrt-v3 itself would make one
    DiffuseAreaLight per triangle of a trianglemesh emitter.
"""
from __future__ import annotations

import argparse
import gzip
import math
import os
import random
import sys
from array import array

# ----------------------------------------------------------------------------- vectors

def add(a, b): return (a[0] + b[0], a[1] + b[1], a[2] + b[2])
def sub(a, b): return (a[0] - b[0], a[1] - b[1], a[2] - b[2])
def mul(a, s): return (a[0] * s, a[1] * s, a[2] * s)
def dot(a, b): return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
def cross(a, b): return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])
def length(a): return math.sqrt(dot(a, a))


def normalize(a):
    n = length(a)
    return (a[0] / n, a[1] / n, a[2] / n)


def frame_facing(n, up=(0.0, 1.0, 0.0)):
    """Two unit tangents (u, v) spanning the plane with normal n."""
    n = normalize(n)
    if abs(dot(n, up)) > 0.99:
        up = (0.0, 0.0, 1.0)
    u = normalize(cross(up, n))
    v = cross(n, u)
    return u, v

# ----------------------------------------------------------------------------- text

def fmt(x: float) -> str:
    s = '%.6g' % x
    return '0' if s in ('-0', '0') else s


def fl(values) -> str:
    return ' '.join(fmt(v) for v in values)


def rgb(name: str, c) -> str:
    return '"rgb %s" [ %s ]' % (name, fl(c))


def flt(name: str, v) -> str:
    return '"float %s" [ %s ]' % (name, fmt(v))

# ----------------------------------------------------------------------------- meshes

class Mesh:
    """Indexed triangle mesh with flat float coordinates; faces wound as pbrt reads them."""

    def __init__(self):
        self.P: list[float] = []
        self.idx: list[int] = []

    @property
    def nverts(self): return len(self.P) // 3

    @property
    def ntris(self): return len(self.idx) // 3

    def vertex(self, p) -> int:
        self.P.extend(p)
        return self.nverts - 1

    def tri(self, a, b, c):
        self.idx.extend((a, b, c))

    def append(self, other: 'Mesh'):
        base = self.nverts
        self.P.extend(other.P)
        self.idx.extend(i + base for i in other.idx)

    def point(self, i):
        return (self.P[3 * i], self.P[3 * i + 1], self.P[3 * i + 2])

    def face_normal(self, f):
        p0, p1, p2 = (self.point(self.idx[3 * f + k]) for k in range(3))
        return cross(sub(p0, p2), sub(p1, p2))

    def flip(self, first_face=0):
        for f in range(first_face, self.ntris):
            self.idx[3 * f + 1], self.idx[3 * f + 2] = self.idx[3 * f + 2], self.idx[3 * f + 1]

    def signed_volume(self):
        P, I = self.P, self.idx
        v = 0.0
        for f in range(0, len(I), 3):
            a, b, c = 3 * I[f], 3 * I[f + 1], 3 * I[f + 2]
            ax, ay, az = P[a], P[a + 1], P[a + 2]
            bx, by, bz = P[b], P[b + 1], P[b + 2]
            cx, cy, cz = P[c], P[c + 1], P[c + 2]
            v += ax * (by * cz - bz * cy) - ay * (bx * cz - bz * cx) + az * (bx * cy - by * cx)
        return v / 6.0

    def orient_outwards(self):
        """Closed mesh: make every normal point out (positive signed volume)."""
        if self.signed_volume() < 0:
            self.flip()

    def bounds(self):
        xs, ys, zs = self.P[0::3], self.P[1::3], self.P[2::3]
        return (min(xs), min(ys), min(zs)), (max(xs), max(ys), max(zs))

    def transform(self, fn):
        P = self.P
        for i in range(0, len(P), 3):
            P[i], P[i + 1], P[i + 2] = fn(P[i], P[i + 1], P[i + 2])

    def quantize(self, step: float):
        """Snap coordinates to a grid so the low mantissa bits are zero and gzip has
        something to work with (step far below a pixel's footprint)."""
        inv = 1.0 / step
        self.P = [round(x * inv) * step for x in self.P]

    def inline(self) -> str:
        return '"integer indices" [ %s ]\n      "point P" [ %s ]' % (
            ' '.join(str(i) for i in self.idx), fl(self.P))


def grid_faces(mesh: Mesh, base: int, nu: int, nv: int, wrap_u: bool, wrap_v: bool):
    """Two triangles per cell of an nu x nv vertex grid stored row-major (u outer)."""
    cu = nu if wrap_u else nu - 1
    cv = nv if wrap_v else nv - 1
    for i in range(cu):
        i1 = (i + 1) % nu
        for j in range(cv):
            j1 = (j + 1) % nv
            a = base + i * nv + j
            b = base + i1 * nv + j
            c = base + i1 * nv + j1
            d = base + i * nv + j1
            mesh.idx.extend((a, b, c, a, c, d))


def lathe(profile, segments: int, closed_poles=True) -> Mesh:
    """Revolve a (radius, y) profile around the y axis. Profile points with radius 0 at the
    ends become single pole vertices. Wound so the normals face away from the axis for a
    profile running from bottom to top (checked by orient_outwards for closed shapes)."""
    m = Mesh()
    prof = list(profile)
    start_pole = closed_poles and prof[0][0] == 0.0
    end_pole = closed_poles and prof[-1][0] == 0.0
    rings = prof[1 if start_pole else 0: len(prof) - 1 if end_pole else len(prof)]
    for r, y in rings:
        for j in range(segments):
            t = 2 * math.pi * j / segments
            m.vertex((r * math.cos(t), y, r * math.sin(t)))
    grid_faces(m, 0, len(rings), segments, False, True)
    if start_pole:
        p = m.vertex((0.0, prof[0][1], 0.0))
        for j in range(segments):
            m.tri(p, j, (j + 1) % segments)
    if end_pole:
        p = m.vertex((0.0, prof[-1][1], 0.0))
        base = (len(rings) - 1) * segments
        for j in range(segments):
            m.tri(p, base + (j + 1) % segments, base + j)
    return m


def box(lo, hi) -> Mesh:
    """Axis-aligned box, outward normals."""
    m = Mesh()
    for z in (lo[2], hi[2]):
        for y in (lo[1], hi[1]):
            for x in (lo[0], hi[0]):
                m.vertex((x, y, z))
    # vertex index = x + 2y + 4z
    quads = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    for a, b, c, d in quads:
        m.tri(a, b, c)
        m.tri(a, c, d)
    m.orient_outwards()
    return m


def quad_mesh(corners, facing) -> Mesh:
    """Planar quad p0..p3 (in order around the edge) facing `facing`."""
    m = Mesh()
    for p in corners:
        m.vertex(p)
    m.idx = [0, 1, 2, 0, 2, 3]
    if dot(m.face_normal(0), facing) < 0:
        m.idx = [0, 2, 1, 0, 3, 2]
    return m


def rect(center, normal, half_u, half_v, up=(0.0, 1.0, 0.0)) -> Mesh:
    u, v = frame_facing(normal, up)
    cs = [add(add(center, mul(u, su * half_u)), mul(v, sv * half_v))
          for su, sv in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
    return quad_mesh(cs, normal)


def ply_bytes(m: Mesh) -> bytes:
    nv, nf = m.nverts, m.ntris
    header = ('ply\nformat binary_little_endian 1.0\n'
              'comment generated by scripts/gen_scenes.py (procedural)\n'
              'element vertex %d\nproperty float x\nproperty float y\nproperty float z\n'
              'element face %d\nproperty list uchar int vertex_indices\nend_header\n'
              % (nv, nf)).encode('ascii')
    va = array('f', m.P)
    ia = array('i', m.idx)
    if sys.byteorder != 'little':
        va.byteswap()
        ia.byteswap()
    ib = ia.tobytes()
    faces = bytearray(13 * nf)
    faces[0::13] = b'\x03' * nf
    for k in range(12):
        faces[1 + k::13] = ib[k::12]
    return header + va.tobytes() + bytes(faces)

# ----------------------------------------------------------------------------- scene text

class SceneText:
    """Accumulates pbrt statements and counts light directives."""

    def __init__(self):
        self.lines: list[str] = []
        self.lights = 0
        self.triangles = 0      # trianglemesh + plymesh triangles (analytic shapes not counted)

    def add(self, *lines: str):
        self.lines.extend(lines)

    def comment(self, text: str):
        self.lines.append('# ' + text)

    def text(self) -> str:
        return '\n'.join(self.lines) + '\n'

    # --- shapes
    def material(self, decl: str):
        self.add('Material ' + decl)

    def mesh(self, m: Mesh, material: str | None = None):
        self.triangles += m.ntris
        if material:
            self.add('AttributeBegin', '  Material ' + material)
            self.add('  Shape "trianglemesh" ' + m.inline(), 'AttributeEnd')
        else:
            self.add('Shape "trianglemesh" ' + m.inline())

    def ply(self, path: str, material: str | None = None, ntris: int = 0):
        self.triangles += ntris
        if material:
            self.add('AttributeBegin', '  Material ' + material,
                     '  Shape "plymesh" "string filename" [ "%s" ]' % path, 'AttributeEnd')
        else:
            self.add('Shape "plymesh" "string filename" [ "%s" ]' % path)

    def sphere(self, center, radius, material: str):
        self.add('AttributeBegin', '  Material ' + material,
                 '  Translate %s' % fl(center), '  Shape "sphere" %s' % flt('radius', radius),
                 'AttributeEnd')

    # --- lights (each call is one light directive)
    def _area_params(self, L, scale, twosided, group):
        s = 'AreaLightSource "diffuse" ' + rgb('L', L)
        if scale is not None:
            s += ' ' + rgb('scale', (scale, scale, scale))
        if twosided:
            s += ' "bool twosided" "true"'
        if group:
            s += ' "string lightgroup" "%s"' % group
        return s

    def area_mesh(self, m: Mesh, L, label: str, scale=None, twosided=False, group=None):
        self.lights += 1
        self.triangles += m.ntris
        self.add('AttributeBegin', '  # light: ' + label,
                 '  ' + self._area_params(L, scale, twosided, group),
                 '  Material "matte" "rgb Kd" [ 0 0 0 ]',
                 '  Shape "trianglemesh" ' + m.inline(), 'AttributeEnd')

    def area_rect(self, center, normal, half_u, half_v, L, label, **kw):
        self.area_mesh(rect(center, normal, half_u, half_v), L, label, **kw)

    def area_sphere(self, center, radius, L, label: str, scale=None, group=None):
        self.lights += 1
        self.add('AttributeBegin', '  # light: ' + label,
                 '  ' + self._area_params(L, scale, False, group),
                 '  Material "matte" "rgb Kd" [ 0 0 0 ]',
                 '  Translate %s' % fl(center), '  Shape "sphere" %s' % flt('radius', radius),
                 'AttributeEnd')

    def point(self, pos, I, label: str):
        self.lights += 1
        self.add('# light: ' + label,
                 'LightSource "point" "point from" [ %s ] %s' % (fl(pos), rgb('I', I)))

    def spot(self, pos, to, I, cone: float, delta: float, label: str):
        self.lights += 1
        self.add('# light: ' + label,
                 'LightSource "spot" "point from" [ %s ] "point to" [ %s ] %s %s %s'
                 % (fl(pos), fl(to), rgb('I', I), flt('coneangle', cone), flt('conedeltaangle', delta)))

    def distant(self, frm, to, L, label: str):
        self.lights += 1
        self.add('# light: ' + label,
                 'LightSource "distant" "point from" [ %s ] "point to" [ %s ] %s'
                 % (fl(frm), fl(to), rgb('L', L)))


def header(name: str, eye, look, fov, res=(400, 300), spp=32, maxdepth=6, sampler='halton',
           filename=True) -> list[str]:
    film = 'Film "image" "integer xresolution" [ %d ] "integer yresolution" [ %d ]' % res
    if filename:
        film += ' "string filename" [ "%s.exr" ]' % name
    return [
        'LookAt %s   %s   0 1 0' % (fl(eye), fl(look)),
        'Camera "perspective" %s' % flt('fov', fov),
        film,
        'Sampler "%s" "integer pixelsamples" [ %d ]' % (sampler, spp),
        'Integrator "path" "integer maxdepth" [ %d ]' % maxdepth,
    ]

# ----------------------------------------------------------------------------- materials

GOLD = '"metal" "rgb eta" [ 0.143 0.374 1.442 ] "rgb k" [ 3.983 2.385 1.603 ] "float roughness" [ %s ]'
SILVER = '"metal" "rgb eta" [ 0.155 0.117 0.138 ] "rgb k" [ 4.83 3.12 2.15 ] "float roughness" [ %s ]'
COPPER = '"metal" "rgb eta" [ 0.2 0.924 1.102 ] "rgb k" [ 3.912 2.452 2.142 ] "float roughness" [ %s ]'
ALUMINIUM = '"metal" "rgb eta" [ 1.657 0.88 0.521 ] "rgb k" [ 9.224 6.27 4.837 ] "float roughness" [ %s ]'


def matte(c): return '"matte" ' + rgb('Kd', c)


def plastic(kd, ks, rough):
    return '"plastic" %s %s %s' % (rgb('Kd', kd), rgb('Ks', ks), flt('roughness', rough))


def glass(index=1.5): return '"glass" ' + flt('index', index)


MIRROR = '"mirror" "rgb Kr" [ 0.9 0.9 0.9 ]'

# ----------------------------------------------------------------------------- procedural models

class SineNoise:
    """Cheap smooth pseudo-noise: a seeded sum of plane waves with decreasing amplitude."""

    def __init__(self, seed: int, terms: int = 8, base_freq: float = 1.0, gain: float = 0.6):
        rnd = random.Random(seed)
        self.waves = []
        amp, freq = 1.0, base_freq
        for _ in range(terms):
            d = normalize((rnd.gauss(0, 1), rnd.gauss(0, 1), rnd.gauss(0, 1)))
            self.waves.append((d[0] * freq, d[1] * freq, d[2] * freq, rnd.uniform(0, 2 * math.pi), amp))
            amp *= gain
            freq *= 1.7
        self.norm = 1.0 / sum(w[4] for w in self.waves)

    def __call__(self, x, y, z):
        s = 0.0
        for kx, ky, kz, ph, a in self.waves:
            s += a * math.sin(kx * x + ky * y + kz * z + ph)
        return s * self.norm


def knot_dragon(nu=1000, nv=256) -> Mesh:
    """Stand-in for the Stanford dragon: a scaly, spiky tube along a (2,3) torus knot,
    2*nu*nv triangles on a regular (u around the knot, v around the tube) grid, closed."""
    def spine(t):
        r = 2.0 + math.cos(3 * t)
        return (r * math.cos(2 * t), r * math.sin(2 * t), -math.sin(3 * t))

    noise = SineNoise(seed=7, terms=7, base_freq=1.3)
    h = 1e-4
    m = Mesh()
    P = m.P
    cos_v = [math.cos(2 * math.pi * j / nv) for j in range(nv)]
    sin_v = [math.sin(2 * math.pi * j / nv) for j in range(nv)]
    for i in range(nu):
        t = 2 * math.pi * i / nu
        c = spine(t)
        d1 = mul(sub(spine(t + h), spine(t - h)), 0.5 / h)
        d2 = mul(add(sub(spine(t + h), mul(c, 2)), spine(t - h)), 1 / (h * h))
        T = normalize(d1)
        N = normalize(sub(d2, mul(T, dot(d2, T))))     # Frenet frame: periodic, no seam
        B = cross(T, N)
        radius = 0.46 * (1.0 + 0.2 * math.sin(5 * t) + 0.06 * math.sin(17 * t))
        ridge = 0.5 + 0.5 * math.sin(80 * t)              # spikes along the ridge
        for j in range(nv):
            cv, sv = cos_v[j], sin_v[j]
            dx = N[0] * cv + B[0] * sv
            dy = N[1] * cv + B[1] * sv
            dz = N[2] * cv + B[2] * sv
            theta = 2 * math.pi * j / nv
            # scales: a diamond lattice of small bumps, plus a crest of spikes on the outer side
            scales = 0.04 * abs(math.sin(60 * t + 3 * theta) * math.sin(60 * t - 3 * theta)) ** 0.5
            crest = 0.2 * max(0.0, -cv) ** 14 * ridge ** 2
            px, py, pz = c[0] + dx * radius, c[1] + dy * radius, c[2] + dz * radius
            r = radius * (1.0 + 0.12 * noise(px, py, pz)) + scales + crest
            P.extend((c[0] + dx * r, c[1] + dy * r, c[2] + dz * r))
    grid_faces(m, 0, nu, nv, True, True)
    m.orient_outwards()
    return m


def fish_model(nu=512, nv=100) -> Mesh:
    """A laterally flattened fish along +x (nose at x=0, length 1) with a forked tail fin and a
    dorsal crest, scales as a small displacement; poles closed by fans. ~2*nu*nv triangles."""
    noise = SineNoise(seed=11, terms=5, base_freq=6.0)
    m = Mesh()
    P = m.P

    def profile(u):
        # (half height, half width) of the cross-section at u in (0, 1)
        if u < 0.78:
            s = u / 0.78
            hgt = 0.13 * math.sin(math.pi * min(1.0, s ** 0.65 * 0.92 + 0.04)) + 0.014
            wid = 0.6 * hgt * (1.0 - 0.35 * s)
        else:
            f = (u - 0.78) / 0.22
            ped = 0.13 * math.sin(math.pi * 0.96) + 0.014
            hgt = ped + 0.19 * f ** 1.2
            wid = (0.6 * ped * 0.65) * (1 - f) + 0.005
        return hgt, wid

    for i in range(1, nu + 1):
        u = i / (nu + 1)
        x = u
        hgt, wid = profile(u)
        dorsal = 0.07 * math.exp(-((u - 0.42) / 0.12) ** 2)
        for j in range(nv):
            phi = 2 * math.pi * j / nv
            sp, cp = math.sin(phi), math.cos(phi)
            y = hgt * sp + dorsal * max(0.0, sp) ** 16
            z = wid * cp
            if u > 0.78:                           # forked tail: pull the middle of the fin back
                f = (u - 0.78) / 0.22
                x_notch = 0.12 * f ** 2 * (1.0 - abs(sp)) ** 2
                xx = x - x_notch
            else:
                xx = x
            scale = 0.0025 * math.sin(140 * u + 9 * phi) * math.sin(140 * u - 9 * phi)
            n = 0.004 * noise(xx, y, z)
            k = 1.0 + (scale + n) / max(hgt, 0.05) * (1.0 if u < 0.8 else 0.2)
            P.extend((xx, y * k, z * k + 0.03 * math.sin(math.pi * u)))  # slight sideways bend
    grid_faces(m, 0, nu, nv, False, True)
    nose = m.vertex((-0.004, 0.0, 0.0))
    tail = m.vertex((1.0 - 0.12, 0.0, 0.0))
    last = (nu - 1) * nv
    for j in range(nv):
        m.tri(nose, j, (j + 1) % nv)
        m.tri(tail, last + (j + 1) % nv, last + j)
    m.orient_outwards()
    return m


def stone_wall(x0, x1, y0, y1, z, nx=280, ny=100, facing=-1.0) -> Mesh:
    """Wall of stones in the plane z (facing -z or +z): bricks with mortar grooves and
    rough faces, displaced towards the viewer, on a regular grid."""
    noise = SineNoise(seed=23, terms=6, base_freq=3.0)
    m = Mesh()
    bh, bw = 0.45, 0.9
    for i in range(nx):
        x = x0 + (x1 - x0) * i / (nx - 1)
        for j in range(ny):
            y = y0 + (y1 - y0) * j / (ny - 1)
            row = math.floor(y / bh)
            xs = x / bw + 0.5 * (row % 2)
            fx = xs - math.floor(xs)
            fy = y / bh - row
            edge = min(fx, 1 - fx, fy * 2, (1 - fy) * 2)         # distance to mortar
            bump = min(1.0, edge / 0.08)
            d = 0.06 * bump + 0.025 * noise(x, y, float(row)) * bump
            m.P.extend((x, y, z + facing * d))
    grid_faces(m, 0, nx, ny, False, False)
    if dot(m.face_normal(0), (0, 0, facing)) < 0:
        m.flip()
    return m


def water_crown(R=7.0, nr=190, nt=288, depth=1.2):
    """Closed slab of water: a polar height field with a crown splash around the origin
    (steep ring with 14 spikes, a cavity where the cherry dives in, decaying ripples), a flat
    bottom at y=-depth and a cylindrical side wall. Wound outwards (glass needs it).
    Returns (mesh, spike tip positions)."""
    noise = SineNoise(seed=31, terms=5, base_freq=2.0)
    r0, w, spikes = 0.62, 0.07, 14

    def height(r, t):
        crown = 0.42 * math.exp(-((r - r0) / w) ** 2) * (0.62 + 0.38 * math.cos(spikes * t) ** 8)
        cavity = -0.22 * math.exp(-(r / 0.42) ** 2)
        ripple = 0.035 * math.sin(9.0 * (r - r0)) * math.exp(-0.5 * max(0.0, r - r0)) * min(1.0, max(0.0, (r - r0) / 0.3))
        x, z = r * math.cos(t), r * math.sin(t)
        return crown + cavity + ripple + 0.006 * noise(x, 0.0, z)

    m = Mesh()
    radii = [R * (i / nr) ** 1.8 for i in range(1, nr + 1)]
    for r in radii:
        for j in range(nt):
            t = 2 * math.pi * j / nt
            m.vertex((r * math.cos(t), height(r, t), r * math.sin(t)))
    grid_faces(m, 0, nr, nt, False, True)
    c = m.vertex((0.0, height(0.0, 0.0), 0.0))
    for j in range(nt):
        m.tri(c, j, (j + 1) % nt)
    # side wall and bottom
    rim = (nr - 1) * nt
    bot = m.nverts
    for j in range(nt):
        t = 2 * math.pi * j / nt
        m.vertex((R * math.cos(t), -depth, R * math.sin(t)))
    for j in range(nt):
        j1 = (j + 1) % nt
        m.idx.extend((rim + j, bot + j, bot + j1, rim + j, bot + j1, rim + j1))
    bc = m.vertex((0.0, -depth, 0.0))
    for j in range(nt):
        m.tri(bc, bot + (j + 1) % nt, bot + j)
    # make the winding consistent with the top's first fan (all pieces were built alike);
    # then the whole closed mesh outwards
    m.orient_outwards()
    tips = []
    for k in range(spikes):
        t = 2 * math.pi * k / spikes
        tips.append((r0 * math.cos(t), height(r0, t), r0 * math.sin(t)))
    return m, tips


def check_closed_consistent(m: Mesh) -> bool:
    """Every edge used exactly twice, in opposite directions (closed, consistently wound)."""
    seen = {}
    I = m.idx
    for f in range(0, len(I), 3):
        for a, b in ((I[f], I[f + 1]), (I[f + 1], I[f + 2]), (I[f + 2], I[f])):
            if a == b:
                continue
            seen[(a, b)] = seen.get((a, b), 0) + 1
    return all(n == 1 and seen.get((b, a)) == 1 for (a, b), n in seen.items())

# ----------------------------------------------------------------------------- output

class Output:
    def __init__(self, root: str):
        self.root = root
        self.written: list[str] = []

    def path(self, *parts):
        p = os.path.join(self.root, *parts)
        os.makedirs(os.path.dirname(p), exist_ok=True)
        return p

    def text(self, rel: str, s: str):
        with open(self.path(rel), 'w', encoding='utf-8', newline='\n') as f:
            f.write(s)
        self.written.append(rel)

    def ply(self, rel: str, m: Mesh, compress: bool):
        data = ply_bytes(m)
        if compress:
            data = gzip.compress(data, compresslevel=9, mtime=0)
        with open(self.path(rel), 'wb') as f:
            f.write(data)
        self.written.append(rel)
        if len(data) >= 5 * 1024 * 1024:
            raise SystemExit('%s is %d bytes: every committed file must stay under 5 MiB' % (rel, len(data)))


def scene_file(name: str, hdr: list[str], body: SceneText, note: str) -> str:
    top = ['# %s - %s' % (name, note),
           '# Generated by scripts/gen_scenes.py; edit the generator, not this file.']
    return '\n'.join(top + hdr + ['', 'WorldBegin', '']) + '\n' + body.text() + '\nWorldEnd\n'


def floor_and_wall(s: SceneText, floor_mat: str, wall_mat: str | None, x=(-10, 10), z=(-12, 3.0),
                   wall_h=8.0):
    s.comment('floor (y = 0, facing up)')
    s.mesh(quad_mesh([(x[0], 0, z[0]), (x[1], 0, z[0]), (x[1], 0, z[1]), (x[0], 0, z[1])], (0, 1, 0)), floor_mat)
    if wall_mat:
        s.comment('back wall (z = %s, facing the camera)' % fmt(z[1]))
        s.mesh(quad_mesh([(x[0], 0, z[1]), (x[1], 0, z[1]), (x[1], wall_h, z[1]), (x[0], wall_h, z[1])], (0, 0, -1)),
               wall_mat)

# ----------------------------------------------------------------------------- luxballs33

def scene_luxballs33(out: Output):
    name = 'luxballs33'
    s = SceneText()
    floor_and_wall(s, matte((0.5, 0.5, 0.5)), matte((0.62, 0.6, 0.58)), z=(-12, 2.6))
    s.comment('three spheres: glass, metal, glossy plastic')
    s.sphere((-1.45, 0.6, 0.6), 0.6, glass(1.5))
    s.sphere((0.0, 0.6, 0.6), 0.6, ALUMINIUM % '0.01')
    s.sphere((1.45, 0.6, 0.6), 0.6, plastic((0.55, 0.07, 0.05), (0.45, 0.45, 0.45), 0.015))
    s.add('')
    s.comment('11 arrangements x (one big quad light + two halves of it, coincident, same L)')
    target = (0.0, 0.6, 0.6)
    tints = [(1.0, 0.92, 0.8), (0.85, 0.92, 1.0), (1.0, 1.0, 1.0)]
    for k in range(11):
        phi = math.radians(-100 + 20 * k)
        c = (4.0 * math.sin(phi), 4.1 + 0.35 * (k % 3), target[2] - 4.0 * math.cos(phi))
        n = normalize(sub(target, c))
        u, v = frame_facing(n)
        hu, hv = 0.6, 0.3
        Lk = mul(tints[k % 3], 4.0 + 0.9 * ((k * 7) % 11))
        corner = lambda a, b: add(add(c, mul(u, a * hu)), mul(v, b * hv))
        big = quad_mesh([corner(-1, -1), corner(1, -1), corner(1, 1), corner(-1, 1)], n)
        left = quad_mesh([corner(-1, -1), corner(0, -1), corner(0, 1), corner(-1, 1)], n)
        right = quad_mesh([corner(0, -1), corner(1, -1), corner(1, 1), corner(0, 1)], n)
        s.area_mesh(big, Lk, 'arrangement %d big (1.2 x 0.6)' % k)
        s.area_mesh(left, Lk, 'arrangement %d small left half (0.6 x 0.6), coincident with the big one' % k)
        s.area_mesh(right, Lk, 'arrangement %d small right half (0.6 x 0.6), coincident with the big one' % k)
    assert s.lights == 33
    hdr = header(name, (0, 1.5, -6.0), (0, 0.75, 0.8), 38, spp=32, maxdepth=8)
    out.text('%s/%s.pbrt' % (name, name), scene_file(name, hdr, s, 'three spheres lit by 11 x 3 coincident area lights'))
    out.text('%s/README.md' % name, README_LUXBALLS)
    return dict(name=name, lights=33, triangles=s.triangles, note='glass / metal / plastic spheres; 11 big + 22 half lights')


README_LUXBALLS = """# luxballs33

Three spheres (glass, polished aluminium, glossy red plastic) on a grey floor in front of a wall, lit by
**33 area lights**: 11 arrangements placed on an arc above the scene, each one big quad light
(1.2 x 0.6) and two small quads (0.6 x 0.6, its left and right halves) lying exactly on top of it,
all three with the same radiance L (so each small one has half the area and half the power of the big one).

**Known answer: 11 lights.** The two halves of an arrangement emit exactly what the big one emits, so
the arrangement gives 2x the big light's image. Keeping the 11 big lights with `"rgb scale" [2 2 2]` and
removing the 22 small ones reproduces the image (equally: keep both halves at scale 2 and drop the big
one, 22 lights; no solution with fewer than 11 exists since the arrangements light the scene from
different directions).

Caveat (pbrt semantics): the equivalence is exact for light that is reached by light sampling. A ray
that *hits* the coincident emitters (seen in the metal and glass spheres, or a BSDF-sampled ray)
returns the emission of one surface only, so specular reflections of the lights show L, not 2L, in the
full render, while the 11-lights answer shows 2L or 0 there depending on which coincident surface the
ray tracer reports. Expect a small residual in those highlights; the diffuse and glossy lighting matches.

Generated by `scripts/gen_scenes.py`. Render: `lsc-pbrt luxballs33.pbrt` (400x300, halton 32 spp, path, maxdepth 8).
"""

# ----------------------------------------------------------------------------- dragon50

DRAGON_PLY = 'geometry/knot_dragon.ply.gz'
DRAGON_SCALE = 0.4      # the mesh is in its own units (knot radius ~3.6); ~2.9 units tall in the scenes
DRAGON_MATERIAL = matte((0.09, 0.42, 0.1))


def dragon_mesh(out: Output):
    m = knot_dragon()
    m.quantize(1.0 / 4096)
    assert check_closed_consistent(m)
    lo, hi = m.bounds()
    out.ply('dragon50/' + DRAGON_PLY, m, compress=True)
    # stand it on the floor (y = 0)
    placement = ['Translate 0 %s 0.3' % fmt(-lo[1] * DRAGON_SCALE), 'Rotate 25 0 1 0', 'Scale %s %s %s' % ((fmt(DRAGON_SCALE),) * 3)]
    return m.ntris, placement


def place_dragon(s: SceneText, ply_path: str, ntris: int, placement):
    s.triangles += ntris
    s.add('AttributeBegin', '  Material ' + DRAGON_MATERIAL)
    s.add(*('  ' + t for t in placement))
    s.add('  Shape "plymesh" "string filename" [ "%s" ]' % ply_path, 'AttributeEnd')


def scene_dragon50(out: Output):
    name = 'dragon50'
    ntris, placement = dragon_mesh(out)
    s = SceneText()
    floor_and_wall(s, matte((0.45, 0.45, 0.45)), None, x=(-12, 12), z=(-14, 12))
    s.comment('procedural dragon stand-in (%d triangles)' % ntris)
    place_dragon(s, DRAGON_PLY, ntris, placement)
    s.add('')
    s.comment('25 light positions, each holding two identical coincident lights')
    k = 0
    for iz, z in enumerate((-1.1, 0.1, 1.3)):
        for ix in range(6):
            x = -2.5 + ix
            L = (18.0, 18.0, 17.0) if (ix + iz) % 2 == 0 else (16.0, 16.5, 18.0)
            m = rect((x, 4.4, z), (0, -1, 0), 0.25, 0.25)
            for copy in 'ab':
                s.area_mesh(m, L, 'overhead %d,%d copy %s (0.5 x 0.5, facing down)' % (ix, iz, copy))
            k += 1
    for i in range(7):
        x = -3.0 + i
        c = (x, 2.2, -8.6)
        n = normalize(sub((0.25 * x, 1.0, 0.3), c))
        m = rect(c, n, 0.2, 0.2)
        for copy in 'ab':
            s.area_mesh(m, (50.0, 48.0, 45.0), 'front %d copy %s (0.4 x 0.4, behind the camera, facing the model)' % (i, copy))
        k += 1
    assert k == 25 and s.lights == 50
    hdr = header(name, (0, 1.9, -5.6), (0, 1.3, 0.3), 36, spp=32, maxdepth=5)
    out.text('%s/%s.pbrt' % (name, name), scene_file(name, hdr, s, 'diffuse green model lit by 25 pairs of identical lights'))
    out.text('%s/README.md' % name, README_DRAGON50 % ntris)
    return dict(name=name, lights=50, triangles=s.triangles, placement=placement, note='diffuse knot-dragon on grey floor; 25 doubled lights')


README_DRAGON50 = """# dragon50

A detailed diffuse green model - a procedural stand-in for the Stanford dragon: a scaly tube with a
crest of spikes along a (2,3) torus knot, %d triangles on a regular grid (`geometry/knot_dragon.ply.gz`,
binary PLY, gzip) - standing on a matte grey floor, lit by **50 area lights**: 25 positions (a 6 x 3
array of 0.5 x 0.5 quads above the model and a row of 7 quads in front of it, behind the camera), each
position holding two identical, coincident lights.

**Known answer: 25 lights**, one of each pair with `"rgb scale" [2 2 2]`. No light is directly visible
to the camera and everything is diffuse, so the pair's double contribution is almost all reached by
light sampling (the small BSDF-sampled share that hits an emitter goes to whichever of the two coincident
surfaces the ray tracer reports).

Generated by `scripts/gen_scenes.py`. Render: `lsc-pbrt dragon50.pbrt` (400x300, halton 32 spp, path, maxdepth 5).
"""

# ----------------------------------------------------------------------------- fish100

def scene_fish100(out: Output):
    name = 'fish100'
    rnd = random.Random(100)
    fish = fish_model()
    fish.quantize(1.0 / 16384)
    assert check_closed_consistent(fish)
    out.ply('%s/geometry/fish.ply.gz' % name, fish, compress=True)
    wall = stone_wall(-7.5, 7.5, 0.0, 5.5, 2.6, facing=-1.0)
    wall.quantize(1.0 / 4096)
    out.ply('%s/geometry/stone_wall.ply.gz' % name, wall, compress=True)
    s = SceneText()
    s.comment('sea floor, dark sand')
    s.mesh(quad_mesh([(-12, 0, -12), (12, 0, -12), (12, 0, 10), (-12, 0, 10)], (0, 1, 0)), matte((0.16, 0.17, 0.2)))
    s.comment('big stone wall behind the fish (%d triangles), closed at the back so it is opaque' % wall.ntris)
    s.ply('geometry/stone_wall.ply.gz', matte((0.32, 0.3, 0.28)), wall.ntris)
    s.mesh(quad_mesh([(-7.5, 0, 2.62), (7.5, 0, 2.62), (7.5, 5.5, 2.62), (-7.5, 5.5, 2.62)], (0, 0, 1)),
           matte((0.32, 0.3, 0.28)))
    s.comment('the fish (%d triangles): nose at local x = 0, length 1; eyes are two spheres' % fish.ntris)
    s.triangles += fish.ntris
    s.add('AttributeBegin', '  Translate 1.15 1.0 0.2', '  Rotate 200 0 1 0', '  Scale 2.3 2.3 2.3',
          '  Material ' + plastic((0.6, 0.32, 0.1), (0.3, 0.3, 0.3), 0.03),
          '  Shape "plymesh" "string filename" [ "geometry/fish.ply.gz" ]')
    for zs in (1, -1):
        s.add('  AttributeBegin', '    Material ' + plastic((0.01, 0.01, 0.01), (0.6, 0.6, 0.6), 0.005),
              '    Translate 0.085 0.035 %s' % fmt(0.008 + zs * 0.056), '    Shape "sphere" "float radius" [ 0.014 ]',
              '  AttributeEnd')
    s.add('AttributeEnd', '')
    center = (0.0, 1.0, 0.3)
    eye = (0.3, 1.3, -3.4)
    look = (0.0, 1.0, 0.3)
    s.comment('78 bluish area lights at pseudo-random places (seed 100), aimed roughly at the fish')
    n_area = 0
    while n_area < 78:
        r = rnd.uniform(2.0, 4.6)
        th = rnd.uniform(0, 2 * math.pi)
        ph = rnd.uniform(0.15, 1.35)
        c = (center[0] + r * math.cos(ph) * math.cos(th), center[1] + r * math.sin(ph), center[2] + r * math.cos(ph) * math.sin(th))
        if c[2] > 2.3 or c[1] < 0.3:
            continue
        d = sub(c, eye)
        fwd = normalize(sub(look, eye))
        in_view = dot(normalize(d), fwd) > math.cos(math.radians(36))
        is_sphere = rnd.random() < 0.25
        if in_view and (not is_sphere or c[2] < 1.2):
            continue           # keep the view clear: only small glowing spheres behind the fish
        aim = add(center, (rnd.uniform(-1.2, 1.2), rnd.uniform(-0.6, 0.6), rnd.uniform(-1.2, 1.2)))
        n = normalize(sub(aim, c))
        hu, hv = rnd.uniform(0.06, 0.28), rnd.uniform(0.06, 0.28)
        col = (rnd.uniform(0.12, 0.4), rnd.uniform(0.35, 0.75), 1.0)
        L = mul(col, rnd.uniform(2.0, 17.0))
        if is_sphere:
            s.area_sphere(c, 0.5 * (hu + hv) * 0.6, mul(L, 0.8), 'area %d (sphere)' % n_area)
        else:
            s.area_rect(c, n, hu, hv, L, 'area %d (%.2f x %.2f quad)' % (n_area, 2 * hu, 2 * hv))
        n_area += 1
    s.add('')
    s.comment('22 warm point lights hidden behind the stone wall: they light its back and the floor behind it')
    for i in range(22):
        p = (rnd.uniform(-5.5, 5.5), rnd.uniform(0.4, 4.2), rnd.uniform(3.2, 6.5))
        s.point(p, mul((1.0, 0.7, 0.4), rnd.uniform(1.0, 4.0)), 'hidden %d (behind the wall)' % i)
    assert s.lights == 100
    hdr = header(name, eye, look, 42, spp=32, maxdepth=5)
    out.text('%s/%s.pbrt' % (name, name), scene_file(name, hdr, s, 'a fish in dark blue water, 78 area + 22 hidden point lights'))
    tris = fish.ntris + wall.ntris
    out.text('%s/README.md' % name, README_FISH100 % (fish.ntris, wall.ntris))
    return dict(name=name, lights=100, triangles=s.triangles, note='orange fish, stone wall, dark blue lighting')


README_FISH100 = """# fish100

A detailed model - a procedural fish, %d triangles (`geometry/fish.ply.gz`), glossy orange plastic with
two glossy black eyes - in a dark blueish scene with **100 lights**: 78 bluish area lights (quads and
small spheres) at pseudo-random places around it (seed 100), aimed roughly at it with random size, colour
and power, plus 22 warm point lights hidden behind a big stone wall (%d triangles,
`geometry/stone_wall.ply.gz`) that contribute almost nothing (they only reach the visible scene by
bounces around the wall's edges).

Known answer: none exactly; the 22 hidden point lights are removable, and many of the dim or badly aimed
area lights are too (the thesis's GA kept 58 of 100 after 1000 generations).

Generated by `scripts/gen_scenes.py`. Render: `lsc-pbrt fish100.pbrt` (400x300, halton 32 spp, path, maxdepth 5).
"""

# ----------------------------------------------------------------------------- render-time study scenes

def extra_lights(s: SceneText, seed: int, center, floor_y: float, high_y: float, spread: float):
    """17 lights that contribute (almost) nothing, but cost light samples:
      5 very dim point lights far away,
      4 spot lights above everything, pointing up into the void,
      4 one-sided area lights above everything, facing up (their black backs are far out of view),
      4 strong point lights under the (opaque) floor."""
    rnd = random.Random(seed)
    s.comment('---- 17 unnecessary lights (the _extra variant) ----')
    for i in range(5):
        th, ph = rnd.uniform(0, 2 * math.pi), rnd.uniform(0.2, 1.2)
        d = rnd.uniform(60, 90)
        p = (center[0] + d * math.cos(ph) * math.cos(th), floor_y + d * math.sin(ph), center[2] + d * math.cos(ph) * math.sin(th))
        s.point(p, (0.03, 0.03, 0.03), 'extra %d: dim point light far away' % i)
    for i in range(4):
        p = (center[0] + rnd.uniform(-spread, spread), high_y, center[2] + rnd.uniform(-spread, spread))
        s.spot(p, add(p, (rnd.uniform(-1, 1), 10.0, rnd.uniform(-1, 1))), (60.0, 55.0, 50.0), 20.0, 5.0,
               'extra %d: spot light pointing up, away from the scene' % (5 + i))
    for i in range(4):
        c = (center[0] + rnd.uniform(-spread, spread), high_y + 0.5, center[2] + rnd.uniform(-spread, spread))
        s.area_rect(c, (0, 1, 0), 0.3, 0.3, (6.0, 6.0, 6.0), 'extra %d: area light facing up, away from the scene' % (9 + i))
    for i in range(4):
        p = (center[0] + rnd.uniform(-0.5, 0.5) * spread, floor_y - 0.6, center[2] + rnd.uniform(-0.5, 0.5) * spread)
        s.point(p, (25.0, 25.0, 25.0), 'extra %d: point light under the floor' % (13 + i))
    assert s.lights == 17


def write_study_scene(out: Output, name: str, hdr: list[str], world: SceneText, lights: SceneText,
                      extra_kw: dict, note: str, readme: str, triangles: int):
    world_file = '%s_world.pbrt' % name
    out.text('%s/%s' % (name, world_file),
             '# %s - shared geometry and materials of %s.pbrt and %s_extra.pbrt\n'
             '# Generated by scripts/gen_scenes.py; edit the generator, not this file.\n\n' % (name, name, name)
             + world.text())
    top = ['# %s - %s' % (name, note),
           '# %s.pbrt has the %d useful lights; %s_extra.pbrt is byte-identical plus 17 unnecessary lights.'
           % (name, lights.lights, name),
           '# Generated by scripts/gen_scenes.py; edit the generator, not this file.']
    base = '\n'.join(top + hdr + ['', 'WorldBegin', 'Include "%s"' % world_file, '']) + '\n' + lights.text()
    extra = SceneText()
    extra_lights(extra, **extra_kw)
    out.text('%s/%s.pbrt' % (name, name), base + '\nWorldEnd\n')
    out.text('%s/%s_extra.pbrt' % (name, name), base + '\n' + extra.text() + '\nWorldEnd\n')
    out.text('%s/README.md' % name, readme)
    return dict(name=name, lights=lights.lights, triangles=world.triangles + lights.triangles, note=note, extra=17)


STUDY_README = """# %s

%s

- `%s.pbrt`: the **%d useful lights**.
- `%s_extra.pbrt`: the same file plus **17 unnecessary lights** that contribute (almost) nothing:
  5 dim point lights 60-90 units away, 4 spot lights above the scene pointing up into the void, 4
  one-sided area lights above it facing up, 4 strong point lights under the opaque floor.
  Known answer for the LSC on the _extra variant: remove those 17 (keep %d).
- `%s_world.pbrt`: the geometry and materials both include (the two variants differ only in lights).

Generated by `scripts/gen_scenes.py`. Render settings: %s.
"""


def study_readme(name, what, n, settings):
    return STUDY_README % (name, what, name, n, name, n, name, settings)


def scene_balls(out: Output):
    name = 'balls'
    w = SceneText()
    floor_and_wall(w, matte((0.55, 0.55, 0.55)), matte((0.5, 0.52, 0.55)), x=(-12, 12), z=(-12, 3.2), wall_h=9)
    mats = [matte((0.6, 0.1, 0.08)), plastic((0.1, 0.3, 0.6), (0.4, 0.4, 0.4), 0.02), GOLD % '0.05', glass(1.5),
            matte((0.7, 0.7, 0.68)),
            SILVER % '0', plastic((0.1, 0.45, 0.12), (0.3, 0.3, 0.3), 0.1), MIRROR, COPPER % '0.15',
            plastic((0.6, 0.5, 0.05), (0.5, 0.5, 0.5), 0.005),
            glass(1.33), ALUMINIUM % '0.3', matte((0.1, 0.2, 0.55)),
            '"uber" "rgb Kd" [ 0.35 0.05 0.4 ] "rgb Ks" [ 0.3 0.3 0.3 ] "rgb Kr" [ 0.1 0.1 0.1 ] "float roughness" [ 0.05 ]',
            plastic((0.8, 0.8, 0.8), (0.2, 0.2, 0.2), 0.3)]
    w.comment('15 balls of different materials in a 5 x 3 grid')
    for k, mat in enumerate(mats):
        row, col = divmod(k, 5)
        w.sphere((-2.2 + 1.1 * col, 0.42, -0.4 + 1.05 * row), 0.42, mat)
    L = SceneText()
    L.comment('10 small coloured sphere lights on a ring above the balls')
    for i in range(10):
        t = 2 * math.pi * (i + 0.5) / 10
        c = (3.3 * math.cos(t), 3.0, 0.6 + 2.3 * math.sin(t))
        hue = [(1.0, 0.6, 0.3), (0.4, 0.7, 1.0), (1.0, 1.0, 0.9), (0.6, 1.0, 0.5), (1.0, 0.5, 0.7)][i % 5]
        L.area_sphere(c, 0.12, mul(hue, 40.0), 'ring sphere %d' % i)
    L.comment('10 quad lights on a wider ring, facing the balls')
    for i in range(10):
        t = math.pi * (0.95 + 1.1 * i / 9)        # from the left, round the front, to the right
        c = (5.5 * math.cos(t), 3.9 + 0.3 * (i % 3), 0.6 + 5.0 * math.sin(t))   # high: out of view
        n = normalize(sub((0, 0.4, 0.6), c))
        L.area_rect(c, n, 0.35, 0.25, (9.0, 8.6, 8.0), 'ring quad %d' % i)
    L.comment('6 spot lights from above, one per pair of balls')
    for i in range(6):
        p = (-2.5 + i, 6.0, -1.5 + 0.5 * (i % 3))
        L.spot(p, (-2.2 + 0.88 * i, 0.0, 0.6), (35.0, 33.0, 30.0), 25.0, 8.0, 'spot %d' % i)
    L.comment('4 point lights, low and to the sides')
    for i, p in enumerate([(-4.0, 1.2, -1.5), (4.0, 1.2, -1.5), (-3.5, 1.0, 2.5), (3.5, 1.0, 2.5)]):
        L.point(p, (3.0, 3.0, 3.2), 'point %d' % i)
    assert L.lights == 30
    hdr = header(name, (0, 2.6, -7.0), (0, 0.45, 0.8), 40, spp=32, maxdepth=8, filename=False)
    return write_study_scene(out, name, hdr, w, L, dict(seed=301, center=(0, 0, 0.6), floor_y=0.0, high_y=12.0, spread=4.0),
                             '15 balls of varied materials, 30 lights',
                             study_readme(name, 'Fifteen balls (matte, plastic, gold, silver, copper, aluminium, glass, water, mirror, uber) on a floor in front of a wall, lit by 10 sphere lights, 10 quad lights, 6 spot lights and 4 point lights.', 30,
                                          '400x300, halton 32 spp, path, maxdepth 8'), 4)


def scene_dragon(out: Output, dragon_tris: int, placement):
    name = 'dragon'
    w = SceneText()
    floor_and_wall(w, plastic((0.35, 0.33, 0.3), (0.15, 0.15, 0.15), 0.2), matte((0.45, 0.45, 0.5)), x=(-12, 12), z=(-12, 3.5), wall_h=9)
    w.comment('the dragon50 model (shared file)')
    place_dragon(w, '../dragon50/' + DRAGON_PLY, dragon_tris, placement)
    w.sphere((-2.1, 0.35, -0.6), 0.35, GOLD % '0.08')
    w.sphere((2.0, 0.3, -0.8), 0.3, glass(1.5))
    L = SceneText()
    L.comment('8 quad lights on a ring above, facing the model')
    for i in range(8):
        t = 2 * math.pi * i / 8 + 0.3
        c = (3.6 * math.cos(t), 5.0, 0.3 + 2.6 * math.sin(t))   # above the top of the view
        L.area_rect(c, normalize(sub((0, 1.0, 0.3), c)), 0.3, 0.3,
                    [(14, 12, 9), (9, 11, 15), (12, 12, 12), (15, 10, 8)][i % 4], 'ring quad %d' % i)
    L.comment('5 spot lights')
    for i in range(5):
        p = (-3.0 + 1.5 * i, 5.5, -3.0)
        L.spot(p, (-0.8 + 0.4 * i, 0.8, 0.3), (40, 38, 34), 18.0, 6.0, 'spot %d' % i)
    L.comment('4 small sphere lights near the floor')
    for i, p in enumerate([(-2.6, 0.25, 0.9), (2.6, 0.25, 0.9), (-1.2, 0.2, -1.6), (1.2, 0.2, -1.6)]):
        L.area_sphere(p, 0.08, [(30, 8, 4), (4, 10, 30), (25, 20, 5), (6, 25, 10)][i], 'floor sphere %d' % i)
    L.comment('2 point lights and a distant light')
    L.point((-4.0, 2.5, -3.0), (6, 6, 6), 'point 0')
    L.point((4.0, 2.5, -3.0), (6, 6, 6), 'point 1')
    L.distant((1.0, 3.0, -2.0), (0, 0, 0), (0.25, 0.25, 0.28), 'distant 0 (a weak sun)')
    assert L.lights == 20
    hdr = header(name, (0.4, 2.5, -7.4), (0, 1.35, 0.3), 38, spp=32, maxdepth=6, filename=False)
    return write_study_scene(out, name, hdr, w, L, dict(seed=302, center=(0, 0, 0.3), floor_y=0.0, high_y=12.0, spread=4.0),
                             'the dragon50 model with a gold and a glass ball, 20 lights',
                             study_readme(name, 'The procedural dragon of dragon50 (shared mesh, `../dragon50/geometry/`) on a glossy floor with a gold and a glass ball, lit by 8 quad lights, 5 spot lights, 4 small sphere lights, 2 point lights and a distant light.', 20,
                                          '400x300, halton 32 spp, path, maxdepth 6'), dragon_tris + 4)


def scene_corridor(out: Output):
    name = 'corridor'
    w = SceneText()
    x0, x1, y1, z0, z1 = -1.6, 1.6, 3.0, -2.0, 20.0
    wallm = matte((0.7, 0.66, 0.6))
    w.comment('glossy floor')
    w.mesh(quad_mesh([(x0, 0, z0), (x1, 0, z0), (x1, 0, z1), (x0, 0, z1)], (0, 1, 0)),
           '"uber" "rgb Kd" [ 0.12 0.1 0.09 ] "rgb Ks" [ 0.5 0.5 0.5 ] "rgb Kr" [ 0.05 0.05 0.05 ] "float roughness" [ 0.004 ]')
    w.comment('ceiling and near end wall')
    w.mesh(quad_mesh([(x0, y1, z0), (x1, y1, z0), (x1, y1, z1), (x0, y1, z1)], (0, -1, 0)), matte((0.75, 0.75, 0.75)))
    w.mesh(quad_mesh([(x0, 0, z0), (x1, 0, z0), (x1, y1, z0), (x0, y1, z0)], (0, 0, 1)), wallm)
    w.comment('left wall (solid)')
    w.mesh(quad_mesh([(x0, 0, z0), (x0, 0, z1), (x0, y1, z1), (x0, y1, z0)], (1, 0, 0)), wallm)
    w.comment('right wall with three window openings (z in [4,6], [9,11], [14,16]; y in [0.9, 2.3])')
    wins = [(4.0, 6.0), (9.0, 11.0), (14.0, 16.0)]
    wy0, wy1 = 0.9, 2.3
    zs = [z0] + [v for wz in wins for v in wz] + [z1]
    for k in range(0, len(zs), 2):
        a, b = zs[k], zs[k + 1]
        w.mesh(quad_mesh([(x1, 0, a), (x1, 0, b), (x1, y1, b), (x1, y1, a)], (-1, 0, 0)), wallm)
    for a, b in wins:
        w.mesh(quad_mesh([(x1, 0, a), (x1, 0, b), (x1, wy0, b), (x1, wy0, a)], (-1, 0, 0)), wallm)
        w.mesh(quad_mesh([(x1, wy1, a), (x1, wy1, b), (x1, y1, b), (x1, y1, a)], (-1, 0, 0)), wallm)
        w.comment('glass pane (closed thin box)')
        w.mesh(box((x1 - 0.02, wy0, a), (x1 + 0.02, wy1, b)), glass(1.5))
    w.comment('far end wall with a big window (x in [-0.9, 0.9], y in [0.6, 2.5])')
    ex0, ex1, ey0, ey1 = -0.9, 0.9, 0.6, 2.5
    for q in ([(x0, 0, z1), (ex0, 0, z1), (ex0, y1, z1), (x0, y1, z1)], [(ex1, 0, z1), (x1, 0, z1), (x1, y1, z1), (ex1, y1, z1)],
              [(ex0, 0, z1), (ex1, 0, z1), (ex1, ey0, z1), (ex0, ey0, z1)], [(ex0, ey1, z1), (ex1, ey1, z1), (ex1, y1, z1), (ex0, y1, z1)]):
        w.mesh(quad_mesh(q, (0, 0, -1)), wallm)
    w.mesh(box((ex0, ey0, z1 - 0.02), (ex1, ey1, z1 + 0.02)), glass(1.5))
    w.comment('a few objects along the corridor')
    w.mesh(box((-1.5, 0, 6.5), (-1.0, 0.9, 7.3)), plastic((0.5, 0.2, 0.08), (0.2, 0.2, 0.2), 0.05))
    w.sphere((0.6, 0.4, 8.0), 0.4, SILVER % '0.02')
    w.sphere((-0.5, 0.3, 12.5), 0.3, glass(1.5))
    w.mesh(box((0.8, 0, 17.0), (1.4, 1.2, 17.6)), matte((0.2, 0.35, 0.6)))
    L = SceneText()
    L.comment('7 ceiling lamps facing down')
    for i in range(7):
        z = -0.5 + 2.9 * i
        L.area_rect((0.0, y1 - 0.01, z), (0, -1, 0), 0.5, 0.18, (9.0, 8.5, 7.5), 'ceiling lamp %d' % i)
    L.comment('bright sky panels outside the far window and outside the first two side windows, facing in')
    L.area_rect((0.0, 1.55, z1 + 1.0), (0, 0, -1), 1.6, 1.4, (5.0, 6.0, 8.0), 'sky panel, far end window')
    for i, (a, b) in enumerate(wins[:2]):
        L.area_rect((x1 + 1.2, 1.6, 0.5 * (a + b)), (-1, 0, 0), 1.6, 1.2, (7.0, 7.0, 7.5), 'sky panel, side window %d' % i)
    assert L.lights == 10
    hdr = header(name, (-0.3, 1.55, -1.6), (0.05, 1.25, 8.0), 50, spp=32, maxdepth=8, filename=False)
    tris = 0
    return write_study_scene(out, name, hdr, w, L, dict(seed=303, center=(0, 0, 9.0), floor_y=0.0, high_y=y1 + 2.0, spread=1.2),
                             'a long corridor with glass windows and a glossy floor, 10 lights',
                             study_readme(name, 'A 22-unit corridor with a glossy (uber) floor, glass panes in three side windows and a big far window, 7 ceiling lamps and 3 bright sky panels outside the windows (their light only enters through the glass), plus a few objects. The extra variant\'s lights sit above the ceiling and under the floor, outside the corridor.', 10,
                                          '400x300, halton 32 spp, path, maxdepth 8'), tris)


def tube_along(points, radius, segments=12) -> Mesh:
    """Closed tube (capped by poles) along a polyline; rotation-minimising frames."""
    m = Mesh()
    n = len(points)
    T = [normalize(sub(points[min(i + 1, n - 1)], points[max(i - 1, 0)])) for i in range(n)]
    u = frame_facing(T[0])[0]
    rings = []
    for i in range(n):
        u = normalize(sub(u, mul(T[i], dot(u, T[i]))))
        v = cross(T[i], u)
        rings.append((u, v))
    for i in range(n):
        u, v = rings[i]
        for j in range(segments):
            a = 2 * math.pi * j / segments
            m.vertex(add(points[i], add(mul(u, radius * math.cos(a)), mul(v, radius * math.sin(a)))))
    grid_faces(m, 0, n, segments, False, True)
    p0 = m.vertex(sub(points[0], mul(T[0], radius * 0.5)))
    p1 = m.vertex(add(points[-1], mul(T[-1], radius * 0.5)))
    last = (n - 1) * segments
    for j in range(segments):
        m.tri(p0, j, (j + 1) % segments)
        m.tri(p1, last + (j + 1) % segments, last + j)
    m.orient_outwards()
    return m


def scene_cherry(out: Output):
    name = 'cherry'
    rnd = random.Random(304)
    water, tips = water_crown()
    water.quantize(1.0 / 8192)
    assert check_closed_consistent(water)
    out.ply('%s/geometry/water.ply.gz' % name, water, compress=True)
    w = SceneText()
    w.comment('dark tiled basin floor under the water (seen through it) and a dark backdrop')
    w.mesh(quad_mesh([(-14, -1.25, -14), (14, -1.25, -14), (14, -1.25, 14), (-14, -1.25, 14)], (0, 1, 0)), matte((0.12, 0.16, 0.22)))
    for i in range(-6, 7):
        w.mesh(box((i * 1.0 - 0.03, -1.25, -7.0), (i * 1.0 + 0.03, -1.22, 7.0)), matte((0.5, 0.5, 0.48)))
    w.mesh(quad_mesh([(-14, -1.25, 7.2), (14, -1.25, 7.2), (14, 9, 7.2), (-14, 9, 7.2)], (0, 0, -1)), matte((0.08, 0.08, 0.1)))
    w.comment('water: a closed slab with a crown splash (%d triangles)' % water.ntris)
    w.ply('geometry/water.ply.gz', glass(1.33), water.ntris)
    w.comment('the cherry, half under water, with its stem')
    w.sphere((0.0, 0.02, 0.0), 0.3, plastic((0.5, 0.02, 0.04), (0.35, 0.3, 0.3), 0.01))
    stem = [(0.02 * math.sin(3 * t), 0.3 + 0.5 * t, 0.12 * t * t) for t in (k / 20 for k in range(21))]
    stem_m = tube_along(stem, 0.015, 10)
    w.mesh(stem_m, plastic((0.25, 0.3, 0.05), (0.1, 0.1, 0.1), 0.2))
    w.comment('droplets thrown off the crown spikes, and a few further out')
    drops = 0
    for k, (x, y, z) in enumerate(tips):
        for j in range(2):
            up = 0.12 + 0.25 * j + rnd.uniform(0, 0.15)
            out_r = 1.0 + 0.25 * j
            w.sphere((x * out_r, y + up, z * out_r), rnd.uniform(0.025, 0.05) * (1.0 - 0.3 * j), glass(1.33))
            drops += 1
    for k in range(10):
        t = rnd.uniform(0, 2 * math.pi)
        r = rnd.uniform(0.9, 1.8)
        w.sphere((r * math.cos(t), rnd.uniform(0.1, 0.9), r * math.sin(t)), rnd.uniform(0.015, 0.035), glass(1.33))
        drops += 1
    L = SceneText()
    L.comment('key: a big soft box above and behind, facing the splash')
    c = (0.0, 4.0, 2.5)
    L.area_rect(c, normalize(sub((0, 0, 0), c)), 1.4, 0.8, (10.0, 9.5, 9.0), 'key soft box')
    L.comment('6 panels on a ring, facing the splash')
    for i in range(6):
        t = 2 * math.pi * i / 6 + 0.5
        c = (3.2 * math.cos(t), 2.4, 3.2 * math.sin(t))
        L.area_rect(c, normalize(sub((0, 0.3, 0), c)), 0.3, 0.4, (6.0, 6.5, 7.0), 'ring panel %d' % i)
    L.comment('24 small warm strip panels on two high arcs behind the splash (highlights in the water)')
    for i in range(24):
        row, k = divmod(i, 12)
        t = math.pi * (0.1 + 0.8 * k / 11)
        c = (3.8 * math.cos(t), 2.6 + 0.7 * row, 1.8 + 2.8 * math.sin(t))
        L.area_rect(c, normalize(sub((0, 0.2, 0), c)), 0.3, 0.12, (14.0, 11.0, 7.0), 'arc strip %d' % i)
    assert L.lights == 31
    hdr = header(name, (0.0, 1.3, -3.6), (0.0, 0.2, 0.2), 40, spp=32, maxdepth=10, filename=False)
    tris = water.ntris + stem_m.ntris
    return write_study_scene(out, name, hdr, w, L, dict(seed=304, center=(0, 0, 0), floor_y=-1.25, high_y=12.0, spread=4.0),
                             'a cherry splashing into water: glass-like liquid, 31 lights',
                             study_readme(name, 'A red cherry half under water in a crown splash: the water is a closed glass (index 1.33) slab whose top is a polar height field with a 14-spike crown, cavity and ripples (`geometry/water.ply.gz`, %d triangles); %d droplets are glass spheres. A tiled basin floor lies under the water. Lit by a big soft box, 6 ring panels and 24 small strip panels.' % (water.ntris, drops), 31,
                                          '400x300, halton 32 spp, path, maxdepth 10'), tris)


def scene_watch(out: Output):
    name = 'watch'
    w = SceneText()
    w.comment('wooden table: planks of varnished wood (glossy plastic in alternating browns)')
    browns = [(0.35, 0.18, 0.07), (0.42, 0.23, 0.1), (0.3, 0.15, 0.06), (0.38, 0.2, 0.08)]
    for i in range(-8, 8):
        w.mesh(box((-6, -0.1, i * 0.5 + 0.004), (6, 0.0, i * 0.5 + 0.496)), plastic(browns[i % 4], (0.25, 0.23, 0.2), 0.06))
    w.comment('back wall')
    w.mesh(quad_mesh([(-8, -0.1, 4.0), (8, -0.1, 4.0), (8, 6, 4.0), (-8, 6, 4.0)], (0, 0, -1)), matte((0.55, 0.55, 0.52)))
    # watch case: revolved profile (outer band, lugs are boxes)
    seg = 96
    case_prof = [(0.0, 0.02), (0.5, 0.02), (0.56, 0.05), (0.58, 0.12), (0.57, 0.2), (0.54, 0.24), (0.5, 0.25),
                 (0.47, 0.22), (0.46, 0.16), (0.0, 0.16)]
    case = lathe(case_prof, seg)
    assert check_closed_consistent(case)
    w.comment('steel case (revolved profile, %d triangles) and lugs' % case.ntris)
    w.mesh(case, SILVER % '0.03')
    for zs in (1, -1):
        for xs in (1, -1):
            w.mesh(box((xs * 0.32 - 0.07, 0.06, zs * 0.5), (xs * 0.32 + 0.07, 0.19, zs * 0.72)), SILVER % '0.03')
    w.comment('gold crown')
    crown = lathe([(0.0, 0.0), (0.06, 0.0), (0.065, 0.03), (0.06, 0.06), (0.0, 0.06)], 24)
    crown.transform(lambda x, y, z: (0.56 + y, 0.13 + x, z))
    crown.orient_outwards()
    w.mesh(crown, GOLD % '0.1')
    w.comment('dial: dark blue disk, sunk below the bezel, with gold hour markers and hands')
    w.add('AttributeBegin', '  Material ' + matte((0.03, 0.05, 0.1)), '  Translate 0 0.161 0', '  Rotate -90 1 0 0',
          '  Shape "disk" "float radius" [ 0.47 ]', 'AttributeEnd')
    for h in range(12):
        t = 2 * math.pi * h / 12
        cx, cz = 0.38 * math.cos(t), 0.38 * math.sin(t)
        m = box((-0.045, 0.0, -0.008), (0.045, 0.012, 0.008))
        ct, st = math.cos(t), math.sin(t)
        m.transform(lambda x, y, z, ct=ct, st=st, cx=cx, cz=cz: (cx + ct * x - st * z, 0.161 + y, cz + st * x + ct * z))
        w.mesh(m, GOLD % '0.05')
    for ang, ln, wd, hgt in ((70, 0.24, 0.018, 0.175), (-35, 0.34, 0.012, 0.185)):
        t = math.radians(ang)
        m = box((-0.04, 0.0, -wd), (ln, 0.006, wd))
        m.transform(lambda x, y, z, t=t, hgt=hgt: (math.cos(t) * x - math.sin(t) * z, hgt + y, math.sin(t) * x + math.cos(t) * z))
        w.mesh(m, GOLD % '0.05')
    w.comment('crystal: a glass lens (flat bottom, domed top), closed')
    lens_prof = [(0.0, 0.235)] + [(0.478 * math.cos(a), 0.25 + 0.03 * math.sin(a))
                                  for a in [k * math.pi / 2 / 12 for k in range(0, 13)]]
    lens_prof[-1] = (0.0, 0.28)
    lens_prof.insert(1, (0.478, 0.235))
    lens = lathe(lens_prof, seg)
    assert check_closed_consistent(lens)
    w.mesh(lens, glass(1.52))
    w.comment('leather strap: two bent bands')
    for zs in (1, -1):
        pts = []
        for k in range(13):
            s_ = k / 12
            pts.append((zs * (0.6 + 0.9 * s_), 0.12 - 0.1 * math.sin(min(1.0, s_ * 2.2) * math.pi / 2)))
        m = Mesh()
        for (z, y) in pts:
            for x in (-0.26, 0.26):
                for dy in (0.0, 0.05):
                    m.vertex((x, y + dy, z))
        # 4 vertices per section: (x-, y), (x-, y+), (x+, y), (x+, y+); ring order around the section
        ring = [0, 1, 3, 2]
        nsec = len(pts)
        for i in range(nsec - 1):
            for k in range(4):
                a, b = 4 * i + ring[k], 4 * i + ring[(k + 1) % 4]
                c, d = 4 * (i + 1) + ring[(k + 1) % 4], 4 * (i + 1) + ring[k]
                m.idx.extend((a, b, c, a, c, d))
        for i, order in ((0, (0, 1, 3, 2)), (nsec - 1, (0, 2, 3, 1))):
            a, b, c, d = (4 * i + o for o in order)
            m.idx.extend((a, b, c, a, c, d))
        m.orient_outwards()
        w.mesh(m, plastic((0.08, 0.04, 0.02), (0.08, 0.08, 0.08), 0.25))
    w.comment('a glass marble and a brass ring beside the watch')
    w.sphere((1.1, 0.12, -0.6), 0.12, glass(1.5))
    ring_m = lathe([(0.14, 0.0), (0.17, 0.0), (0.17, 0.05), (0.14, 0.05)], 64, closed_poles=False)
    w.comment('brass ring (open lathe, both sides visible)')
    ring_m.transform(lambda x, y, z: (x - 1.0, y, z + 0.7))
    w.mesh(ring_m, COPPER % '0.1')
    L = SceneText()
    L.comment('key soft box above left, fill quads, a rim light')
    for label, c, size, Lv in (('key soft box', (-1.8, 3.2, -1.6), (0.8, 0.5), (9.0, 8.7, 8.2)),
                               ('fill right', (2.6, 1.6, -1.8), (0.4, 0.4), (5.0, 5.2, 5.6)),
                               ('fill front', (0.0, 1.8, -3.2), (0.6, 0.3), (3.0, 3.0, 3.0)),
                               ('rim behind', (0.5, 1.6, 3.0), (0.6, 0.2), (8.0, 8.0, 8.0))):
        L.area_rect(c, normalize(sub((0, 0.15, 0), c)), size[0], size[1], Lv, label)
    L.comment('dial ring light: a thin annulus under the crystal facing the dial (nothing outside the')
    L.comment('crystal reaches the dial by light sampling: glass blocks shadow rays)')
    ring = Mesh()
    nseg = 64
    for j in range(nseg):
        t = 2 * math.pi * j / nseg
        ring.vertex((0.43 * math.cos(t), 0.232, 0.43 * math.sin(t)))
        ring.vertex((0.462 * math.cos(t), 0.232, 0.462 * math.sin(t)))
    for j in range(nseg):
        a, b, c, d = 2 * j, 2 * j + 1, 2 * ((j + 1) % nseg) + 1, 2 * ((j + 1) % nseg)
        ring.idx.extend((a, b, c, a, c, d))
    if ring.face_normal(0)[1] > 0:
        ring.flip()
    L.area_mesh(ring, (12.0, 11.6, 10.4), 'dial ring light (annulus, facing down onto the dial)')
    L.comment('3 small sphere lights for sparkle')
    for i, c in enumerate([(-1.2, 1.0, 1.2), (1.4, 0.9, 1.0), (1.6, 1.4, -0.3)]):
        L.area_sphere(c, 0.04, (80.0, 75.0, 65.0), 'sparkle %d' % i)
    L.comment('3 spot lights')
    for i, p in enumerate([(-2.0, 4.0, 0.5), (2.0, 4.0, 0.8), (0.0, 4.5, -2.5)]):
        L.spot(p, (0.0, 0.1, 0.0), (30.0, 29.0, 27.0), 12.0, 4.0, 'spot %d' % i)
    assert L.lights == 11
    hdr = header(name, (0.0, 2.2, -2.6), (0.0, 0.1, 0.05), 40, spp=32, maxdepth=8, filename=False)
    tris = 0
    return write_study_scene(out, name, hdr, w, L, dict(seed=305, center=(0, 0, 0), floor_y=-0.1, high_y=10.0, spread=3.0),
                             'a steel and gold watch with a glass crystal on a wooden table, 11 lights',
                             study_readme(name, 'A wristwatch - polished steel case, gold crown, markers and hands, glass crystal (closed lens), leather strap - with a glass marble and a copper ring on a table of varnished wooden planks, lit by a key soft box, two fills, a rim light, a thin ring light under the crystal (the only light that reaches the dial by light sampling), 3 tiny sparkle spheres and 3 spot lights.', 11,
                                          '400x300, halton 32 spp, path, maxdepth 8'), tris)

# ----------------------------------------------------------------------------- demo and simple

def scene_demo(out: Output):
    name = 'demo'
    s = SceneText()
    floor_and_wall(s, matte((0.5, 0.5, 0.5)), matte((0.6, 0.58, 0.55)), x=(-8, 8), z=(-8, 2.5), wall_h=6)
    s.sphere((-0.9, 0.5, 0.5), 0.5, plastic((0.1, 0.25, 0.6), (0.4, 0.4, 0.4), 0.02))
    s.sphere((0.5, 0.35, -0.2), 0.35, glass(1.5))
    s.mesh(box((0.9, 0.0, 0.4), (1.7, 0.8, 1.2)), matte((0.65, 0.35, 0.1)))
    s.add('')
    key = rect((-1.0, 3.2, -1.0), normalize(sub((0, 0.3, 0.3), (-1.0, 3.2, -1.0))), 0.5, 0.35)
    s.area_mesh(key, (7.0, 6.8, 6.4), 'key (useful)')
    s.area_mesh(key, (7.0, 6.8, 6.4), 'key duplicate: identical and coincident with the key')
    s.area_rect((-3.0, 1.8, -0.5), normalize(sub((0, 0.4, 0.5), (-3.0, 1.8, -0.5))), 0.3, 0.3, (4.0, 4.5, 5.5), 'fill left (useful)')
    s.area_rect((3.0, 1.6, -1.0), normalize(sub((0, 0.4, 0.5), (3.0, 1.6, -1.0))), 0.3, 0.3, (5.5, 4.5, 3.5), 'fill right (useful)')
    s.area_sphere((0.2, 1.6, 1.6), 0.1, (30.0, 30.0, 28.0), 'small sphere light (useful)')
    s.area_sphere((0.2, 1.6, 1.6), 0.1, (30.0, 30.0, 28.0), 'small sphere duplicate: identical and coincident')
    s.spot((1.3, 3.5, -0.5), (1.3, 0.8, 0.8), (20.0, 18.0, 15.0), 20.0, 5.0, 'spot on the box (useful)')
    s.point((-2.0, 1.0, -2.0), (1.5, 1.3, 1.0), 'warm point light, front left (useful)')
    s.point((0.0, -0.5, 0.0), (8.0, 8.0, 8.0), 'useless: point light under the floor')
    s.spot((0.0, 7.0, 0.0), (0.0, 20.0, 0.0), (50.0, 50.0, 50.0), 15.0, 5.0, 'useless: spot light pointing up into the void')
    s.point((60.0, 50.0, -40.0), (0.03, 0.03, 0.03), 'useless: dim point light far away')
    s.area_rect((2.0, 8.0, 0.0), (0, 1, 0), 0.3, 0.3, (5.0, 5.0, 5.0), 'useless: area light above the scene facing up')
    assert s.lights == 12
    hdr = header(name, (0, 1.6, -5.0), (0, 0.55, 0.5), 40, res=(320, 240), spp=16, maxdepth=5)
    out.text('%s/%s.pbrt' % (name, name), scene_file(name, hdr, s, 'the README demo: 12 lights, 2 duplicated, 4 useless'))
    out.text('%s/README.md' % name, """# demo

The scene the README's main command runs the LSC on: a blue plastic ball, a glass ball and an orange box
on a floor in front of a wall, **12 lights**: 6 useful ones (key quad, two fill quads, a small sphere
light, a spot light, a point light), an identical coincident duplicate of the key and of the sphere
light, and 4 useless ones (a point light under the floor, a spot light pointing up into the void, a dim
point light far away, an area light above the scene facing up).

**Known answer: 6 lights**: drop the 4 useless ones and one light of each duplicate pair, keeping its
twin with `"rgb scale" [2 2 2]`. That is the `--lsc-objective lights` answer; confirming the twin
merges needs about 1024 spp (their difference is as noisy as the pair; they are area lights, which
the exact duplicate merge of `src/lsc/duplicate_lights.h` leaves alone). With the default objective
(render time) the LSC removes useless lights, confirmed at the scene's own 16 spp (they change
nothing), because they are what wastes samples: 12 -> 8 or 9 lights at full resolution, measured
equal-quality speed-up 2.0-2.5x (2026-12-25; the pilot renders decide which removals pay).

320x240, halton 16 spp, path, maxdepth 5: a few seconds on 2 cores.
""")
    return dict(name=name, lights=12, triangles=s.triangles, note='README demo; known answer 6')


def scene_simple(out: Output):
    name = 'simple'
    s = SceneText()
    white, red, green = matte((0.72, 0.71, 0.68)), matte((0.63, 0.06, 0.05)), matte((0.14, 0.45, 0.09))
    s.comment('a Cornell-like box: x in [-1, 1], y in [0, 2], z in [-1, 1], open towards -z')
    s.mesh(quad_mesh([(-1, 0, -1), (1, 0, -1), (1, 0, 1), (-1, 0, 1)], (0, 1, 0)), white)
    s.mesh(quad_mesh([(-1, 2, -1), (1, 2, -1), (1, 2, 1), (-1, 2, 1)], (0, -1, 0)), white)
    s.mesh(quad_mesh([(-1, 0, 1), (1, 0, 1), (1, 2, 1), (-1, 2, 1)], (0, 0, -1)), white)
    s.mesh(quad_mesh([(-1, 0, -1), (-1, 0, 1), (-1, 2, 1), (-1, 2, -1)], (1, 0, 0)), red)
    s.mesh(quad_mesh([(1, 0, -1), (1, 0, 1), (1, 2, 1), (1, 2, -1)], (-1, 0, 0)), green)
    s.sphere((0.25, 0.45, 0.2), 0.45, plastic((0.5, 0.5, 0.55), (0.3, 0.3, 0.3), 0.05))
    s.area_rect((0.0, 1.99, 0.0), (0, -1, 0), 0.3, 0.3, (15.0, 13.0, 10.0), 'ceiling light (facing down)')
    assert s.lights == 1
    hdr = header(name, (0, 1.0, -3.6), (0, 1.0, 0), 39, res=(160, 120), spp=16, maxdepth=5)
    out.text('%s/%s.pbrt' % (name, name), scene_file(name, hdr, s, 'Cornell-like box, one area light, one sphere'))
    out.text('%s/README.md' % name, """# simple

A Cornell-like box (white floor, ceiling and back wall, red left wall, green right wall) with one glossy
sphere and **1 area light** (a 0.6 x 0.6 quad under the ceiling, facing down). 160x120, halton 16 spp,
path, maxdepth 5: renders in well under a second; for smoke tests. Known answer for the LSC: keep the light.
""")
    return dict(name=name, lights=1, triangles=s.triangles, note='smoke-test Cornell box')

# ----------------------------------------------------------------------------- main

def human(n: int) -> str:
    return '%.1f MB' % (n / 1e6) if n >= 1e5 else '%.0f kB' % (n / 1e3)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--out', default=os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'scenes'),
                    help='output directory (default: the repository\'s scenes/)')
    args = ap.parse_args(argv)
    out = Output(os.path.normpath(args.out))
    infos = [scene_luxballs33(out)]
    d50 = scene_dragon50(out)
    infos += [d50, scene_fish100(out), scene_balls(out), scene_dragon(out, d50['triangles'] - 2, d50['placement']),
              scene_corridor(out), scene_cherry(out), scene_watch(out), scene_demo(out), scene_simple(out)]
    sizes = {}
    for rel in out.written:
        top = rel.split('/')[0]
        sizes[top] = sizes.get(top, 0) + os.path.getsize(os.path.join(out.root, rel))
    rows = []
    for i in infos:
        lights = '%d' % i['lights'] if 'extra' not in i else '%d / %d' % (i['lights'], i['lights'] + i['extra'])
        rows.append('| [%s](%s/) | %s | %s | %s | %s |' % (i['name'], i['name'], lights, '{:,}'.format(i['triangles']),
                                                         human(sizes[i['name']]), i['note']))
    out.text('README.md', SCENES_README % '\n'.join(rows))
    for r in rows:
        print(r)


SCENES_README = """# Bundled scenes

All geometry is procedural, made by `scripts/gen_scenes.py` (Python 3 standard library, deterministic:
re-running it rewrites the same bytes). Every scene is plain pbrt-v3 syntax (large meshes are binary
little-endian PLY, gzip-compressed `.ply.gz`, which lsc reads; stock pbrt-v3 would need them gunzipped).
Each directory's README says what the scene is, its lights and the known answer for the LSC.

A "light" is one light directive: a `LightSource`, or an `AreaLightSource` with the one shape it
applies to (the unit the LSC scales). None of them has a `"string lightgroup"`, so each light is its own group.

| scene | lights | triangles | size | what |
|---|---|---|---|---|
%s

The five render-time study scenes (balls, dragon, corridor, cherry, watch) come in two variants:
`<name>.pbrt` with the useful lights only and `<name>_extra.pbrt`, the same bytes plus 17 unnecessary
lights; both include `<name>_world.pbrt` for the geometry. `dragon` uses dragon50's mesh
(`../dragon50/geometry/knot_dragon.ply.gz`).

Triangle counts are of meshes (trianglemesh and plymesh); spheres and disks are analytic shapes.
"""

if __name__ == '__main__':
    main()
