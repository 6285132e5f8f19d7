#!/usr/bin/env python3
"""Mitsuba 3 reference of a twopass TOML scene with specular materials (issue 12).

Reads a twopass scene file whose objects are OBJ files (one `usemtl` each,
materials from the MTL beside them: Kd, Ke; Lambertian, one-sided),
`quad`s (corner, u, v; front face u x v), `box`es (six quads, fronts out,
or in for `inward`) and `sphere`s (the same UV mesh as twopass's, default
8 x 12, with its exact vertex normals) with TOML materials made of `kd`
(Lambertian), `emission` (an `area` emitter on the front face) and:
- `ks` with `spread = 0` (an ideal mirror, reflectance ks, no Fresnel
  term): a material kd + ks is written as Mitsuba's `blendbsdf` of a
  `diffuse` and a `conductor` (`material` none: Fresnel factor 1,
  `specular_reflectance` the reflectance), weight w = ks / (kd + ks) and
  each part's reflectance divided by its weight, so the sum is exactly kd
  Lambert + ks mirror (the twopass material; docs/architecture.md);
- `ks` with `spread > 0`: `twopass_lobe`, a Python BSDF of the documented
  lobe (register_lobe);
- `dielectric` (kd 0, ks 1, tf 1: Fresnel reflection and Snell
  refraction): Mitsuba's `dielectric`, int_ior the material's ior, ext_ior 1;
- a sheet (`td > 0` or `thin`, no ks, no dielectric: kd, td and tf with
  `tspread > 0` or a `pattern:rings` map): `twopass_sheet`, a Python BSDF
  of the documented translucency model (register_sheet).
An MTL `map_Kd` (with Kd 1) is a `bitmap` texture; `[sky]` and `[sun]`
become emitters (daylight(): `constant` or a CIE overcast `envmap`;
`directional`, a disc sun only with --point-sun).

The camera is the file's, at --res x --height (default --res). The render
uses the `path` integrator (max_depth 65, rr_depth 5), a box pixel filter,
and is the mean of two independent renders of --spp / 2 samples; the
reference's clamped noise (half the RMS difference of the halves, clamped
to [0, 1]) goes in a JSON beside the EXR. --no-specular sets every TOML
material's ks to 0, and tf where it is not a dielectric (the same scene
without its mirrors' and sheets' specular light: what the two-pass
preprocess sees of glossy surfaces and glossy sheets).

Usage (from the repository root):
  /work/venv/bin/python bench/mitsuba/mitsuba_specular.py \
      examples/mirror-room/scene.toml --res 64 --spp 8192 \
      --out tests/data/mirror_room/reference.exr
"""
import argparse
import json
import math
import os
import sys
import tempfile
import time
import tomllib


def mtl_materials(path):
    mats, cur = {}, None
    for line in open(path):
        t = line.split()
        if not t or t[0].startswith("#"):
            continue
        if t[0] == "newmtl":
            cur = mats.setdefault(t[1], {})
        elif t[0] in ("Kd", "Ke", "Ks"):
            cur[t[0]] = [float(x) for x in t[1:4]]
        elif t[0] == "map_Kd":
            if len(t) != 2:
                raise SystemExit("%s: map_Kd options are not supported" % path)
            cur["map_Kd"] = os.path.join(os.path.dirname(path), t[1])
    return mats


def obj_material(path):
    names = [l.split()[1] for l in open(path) if l.startswith("usemtl")]
    if len(set(names)) != 1:
        raise SystemExit("%s: one usemtl expected, got %r" % (path, names))
    lib = [l.split()[1] for l in open(path) if l.startswith("mtllib")][0]
    return mtl_materials(os.path.join(os.path.dirname(path), lib))[names[0]]


def rgb(v):
    return [float(v)] * 3 if isinstance(v, (int, float)) else [float(x) for x in v]


def colour(v):
    return {"type": "rgb", "value": rgb(v)}


def toml_bsdf(name, m, plane=None):
    """The Mitsuba BSDF of TOML material `name`; `plane` (first vertex,
    unit front normal) of the polygon, for a translucency map."""
    for key in m:
        if key not in ("kd", "ks", "spread", "tf", "ior", "dielectric", "emission", "td",
                       "tspread", "thin", "tspread_map"):
            raise SystemExit("material %r: key %r not supported" % (name, key))
    kd, ks = rgb(m.get("kd", 0.0)), rgb(m.get("ks", 0.0))
    td, tf = rgb(m.get("td", 0.0)), rgb(m.get("tf", 0.0))
    if max(td) > 0.0 or m.get("thin", False):
        if m.get("dielectric", False) or max(ks) > 0.0:
            raise SystemExit("material %r: a sheet without ks or dielectric only" % name)
        mapped = "tspread_map" in m
        if len(set(tf)) != 1 or (max(tf) > 0.0 and float(m.get("tspread", 0.0)) == 0.0
                                 and not mapped):
            raise SystemExit("material %r: a sheet's tf grey, with tspread > 0 or a map" % name)
        register_sheet()
        d = {"type": "twopass_sheet", "kd_r": kd[0], "kd_g": kd[1], "kd_b": kd[2],
             "td_r": td[0], "td_g": td[1], "td_b": td[2], "tf": tf[0],
             "tspread": float(m.get("tspread", 0.0))}
        if mapped:
            tm = m["tspread_map"]
            if tm.get("map") != "pattern:rings" or plane is None:
                raise SystemExit("material %r: only pattern:rings maps, on quads" % name)
            t, b = tangent_frame(plane[1])
            d.update(map_black=float(tm["black"]), map_white=float(tm["white"]),
                     map_tile=float(tm.get("tile", 1.0)))
            for i in range(3):
                d["map_o%d" % i], d["map_t%d" % i], d["map_b%d" % i] = plane[0][i], t[i], b[i]
        return d
    if m.get("dielectric", False):
        if max(kd) != 0.0 or ks != [1.0] * 3 or rgb(m.get("tf", 0.0)) != [1.0] * 3:
            raise SystemExit("material %r: a dielectric with kd 0, ks 1, tf 1 only" % name)
        return {"type": "dielectric", "int_ior": float(m.get("ior", 1.5)), "ext_ior": 1.0}
    if max(rgb(m.get("tf", 0.0))) != 0.0:
        raise SystemExit("material %r: tf without dielectric is not supported" % name)
    if max(ks) == 0.0:
        return {"type": "diffuse", "reflectance": colour(kd)}
    if float(m.get("spread", 0.0)) != 0.0:
        if len(set(ks)) != 1:
            raise SystemExit("material %r: grey ks only" % name)
        register_lobe()
        return {"type": "twopass_lobe", "kd_r": kd[0], "kd_g": kd[1], "kd_b": kd[2],
                "ks": ks[0], "spread": float(m["spread"])}
    if len(set(kd)) != 1 or len(set(ks)) != 1:
        raise SystemExit("material %r: grey kd and ks only" % name)
    w = ks[0] / (kd[0] + ks[0])
    mirror = {"type": "conductor", "material": "none",
              "specular_reflectance": colour(ks[0] / w)}
    if kd[0] == 0.0:
        return mirror
    return {"type": "blendbsdf", "weight": w,
            "bsdf_0": {"type": "diffuse", "reflectance": colour(kd[0] / (1.0 - w))},
            "bsdf_1": mirror}


_REGISTERED = []


def register_lobe():
    """Registers `twopass_lobe`: kd Lambert plus ks times the lobe of
    docs/architecture.md ("The lobe"), written from that definition: about
    the mirror direction r, density p(alpha) = cos^N(alpha) (N + 1) /
    (2 pi (1 - cos^(N+1) h)) for alpha <= h = spread / 2, 0 beyond,
    N = ln(1/16) / ln cos h; the cosine to the normal taken as constant over
    the lobe, so light from a direction at alpha from r reflects as
    ks p(alpha) L d(omega) (the BSDF times the cosine is ks p(alpha)), and
    directions below the surface bring nothing. Sampled by the lobe (inverse
    CDF in cos alpha) or the cosine, mixed by ks : mean(kd)."""
    if "lobe" in _REGISTERED:
        return
    import drjit as dr
    import mitsuba as mi

    class TwopassLobe(mi.BSDF):
        def __init__(self, props):
            mi.BSDF.__init__(self, props)
            self.kd = mi.Color3f(props["kd_r"], props["kd_g"], props["kd_b"])
            self.ks = props["ks"]
            h = 0.5 * props["spread"]
            self.cos_h = math.cos(h)
            self.n = math.log(1.0 / 16.0) / math.log(self.cos_h)
            self.mass = 1.0 - self.cos_h ** (self.n + 1.0)
            kd_mean = (props["kd_r"] + props["kd_g"] + props["kd_b"]) / 3.0
            self.p_lobe = self.ks / (self.ks + kd_mean)
            flags = (mi.BSDFFlags.DiffuseReflection | mi.BSDFFlags.GlossyReflection
                     | mi.BSDFFlags.FrontSide)
            self.m_components = [mi.BSDFFlags.DiffuseReflection | mi.BSDFFlags.FrontSide,
                                 mi.BSDFFlags.GlossyReflection | mi.BSDFFlags.FrontSide]
            self.m_flags = flags

        def lobe_pdf(self, c):
            v = dr.power(dr.maximum(c, 1e-9), self.n) * (self.n + 1.0) / (2.0 * dr.pi * self.mass)
            return dr.select(c >= self.cos_h, v, 0.0)

        def both_pdf(self, wi, wo):
            r = mi.Vector3f(-wi.x, -wi.y, wi.z)
            cos_o = mi.Frame3f.cos_theta(wo)
            return (self.p_lobe * self.lobe_pdf(dr.dot(wo, r))
                    + (1.0 - self.p_lobe) * dr.maximum(cos_o, 0.0) / dr.pi)

        def value_cos(self, wi, wo):
            r = mi.Vector3f(-wi.x, -wi.y, wi.z)
            cos_o = mi.Frame3f.cos_theta(wo)
            v = self.kd * dr.maximum(cos_o, 0.0) / dr.pi + self.ks * self.lobe_pdf(dr.dot(wo, r))
            ok = (mi.Frame3f.cos_theta(wi) > 0.0) & (cos_o > 0.0)
            return dr.select(ok, v, 0.0)

        def sample(self, ctx, si, sample1, sample2, active):
            wi = si.wi
            r = mi.Vector3f(-wi.x, -wi.y, wi.z)
            c = dr.power(1.0 - sample2.x * self.mass, 1.0 / (self.n + 1.0))
            c = dr.clip(c, self.cos_h, 1.0)
            s = dr.sqrt(dr.maximum(1.0 - c * c, 0.0))
            phi = 2.0 * dr.pi * sample2.y
            lobe_dir = mi.Frame3f(r).to_world(mi.Vector3f(s * dr.cos(phi), s * dr.sin(phi), c))
            diff_dir = mi.warp.square_to_cosine_hemisphere(sample2)
            pick = sample1 < self.p_lobe
            wo = dr.select(pick, lobe_dir, diff_dir)
            bs = mi.BSDFSample3f()
            bs.wo = wo
            bs.pdf = self.both_pdf(wi, wo)
            bs.eta = 1.0
            bs.sampled_type = mi.UInt32(dr.select(pick, mi.UInt32(+mi.BSDFFlags.GlossyReflection),
                                                  mi.UInt32(+mi.BSDFFlags.DiffuseReflection)))
            bs.sampled_component = dr.select(pick, mi.UInt32(1), mi.UInt32(0))
            ok = active & (mi.Frame3f.cos_theta(wi) > 0.0) & (bs.pdf > 0.0)
            value = dr.select(ok, self.value_cos(wi, wo) / dr.maximum(bs.pdf, 1e-20), 0.0)
            return (bs, value)

        def eval(self, ctx, si, wo, active):
            return self.value_cos(si.wi, wo)

        def pdf(self, ctx, si, wo, active):
            return self.both_pdf(si.wi, wo)

        def eval_pdf(self, ctx, si, wo, active):
            return self.value_cos(si.wi, wo), self.both_pdf(si.wi, wo)

        def to_string(self):
            return "TwopassLobe[ks=%g, N=%g]" % (self.ks, self.n)

    mi.register_bsdf("twopass_lobe", lambda props: TwopassLobe(props))
    _REGISTERED.append("lobe")


# A map's spread below this is taken as this (radians): the lobe of a
# spread of 0 (clear) is a delta, which a Python BSDF mixing it per point
# with glossy lobes cannot be; 0.01 rad blurs by 1.5 cm at 3 m, far below a
# pixel of these references.
MIN_MAP_SPREAD = 0.01

# Grey levels of a translucency map are quantised to this many steps
# (src/scene/material/translucency.rs, MAP_LEVELS).
MAP_LEVELS = 32


def rings_spread(dr, u, v, black, white):
    """The transmission spread of the `pattern:rings` translucency map at
    tile coordinates (u, v) (docs/scene-format.md: `tspread_map`, the map
    tiled over the polygon's plane in squares of side `tile` from its first
    vertex, u along the first tangent of the frame of its front normal):
    the pattern's grey g = 1/2 + 1/2 cos(2 pi 4 r), r the distance from the
    tile's centre (four rings a tile: `Pattern::Rings`), quantised to
    MAP_LEVELS steps, the spread black + g (white - black)."""
    u = u - dr.floor(u)
    v = v - dr.floor(v)
    r = dr.sqrt((u - 0.5) ** 2 + (v - 0.5) ** 2)
    g = 0.5 + 0.5 * dr.cos(2.0 * dr.pi * 4.0 * r)
    level = dr.round(dr.clip(g, 0.0, 1.0) * MAP_LEVELS)
    return black + (white - black) * (level / MAP_LEVELS)


def tangent_frame(n):
    """The first tangent and the bitangent of unit normal n, as twopass's
    `math::Frame::from_normal` and Mitsuba's `coordinate_system` make them
    (Duff et al. 2017, "Building an orthonormal basis, revisited")."""
    sign = math.copysign(1.0, n[2])
    a = -1.0 / (sign + n[2])
    b = n[0] * n[1] * a
    return ([1.0 + sign * n[0] * n[0] * a, sign * b, -sign * n[0]],
            [b, sign + n[1] * n[1] * a, -n[1]])


def register_sheet():
    """Registers `twopass_sheet`: a two-sided sheet (docs/scene-format.md:
    `td > 0` or `thin` makes a material two-sided, each face its own
    surface), written from the documented model: on the side the light
    arrives, kd Lambert reflection; on the far side td Lambert transmission
    (B_front = E + kd H_front + td H_back) and tf times the lobe of
    docs/architecture.md ("The lobe") about the straight-through direction
    (a thin sheet keeps the direction; without `dielectric` there is no
    Fresnel factor; the cosine to the normal held constant over the lobe,
    so BSDF times cosine is tf p(alpha)). Sampled by the three parts in
    proportion to mean(kd) : mean(td) : tf."""
    if "sheet" in _REGISTERED:
        return
    import drjit as dr
    import mitsuba as mi

    class TwopassSheet(mi.BSDF):
        def __init__(self, props):
            mi.BSDF.__init__(self, props)
            kd = [props["kd_r"], props["kd_g"], props["kd_b"]]
            td = [props["td_r"], props["td_g"], props["td_b"]]
            self.kd, self.td = mi.Color3f(*kd), mi.Color3f(*td)
            self.tf = props["tf"]
            w = [sum(kd) / 3.0, sum(td) / 3.0, self.tf]
            self.w = [x / sum(w) for x in w]
            self.spread = props["tspread"]
            # A translucency map: (black, white, tile, origin, t, b).
            self.map = None
            if props.has_property("map_black"):
                self.map = (props["map_black"], props["map_white"], props["map_tile"],
                            [props["map_o%d" % i] for i in range(3)],
                            [props["map_t%d" % i] for i in range(3)],
                            [props["map_b%d" % i] for i in range(3)])
            F = mi.BSDFFlags
            self.m_components = [F.DiffuseReflection | F.FrontSide | F.BackSide,
                                 F.DiffuseTransmission | F.FrontSide | F.BackSide,
                                 F.GlossyTransmission | F.FrontSide | F.BackSide]
            self.m_flags = (F.DiffuseReflection | F.DiffuseTransmission | F.GlossyTransmission
                            | F.FrontSide | F.BackSide)

        def lobe(self, si):
            """(cos of the half-angle, N, mass) of the transmission lobe at
            si.p; the map's spread (rings_spread) at least MIN_MAP_SPREAD."""
            if self.map is None:
                cos_h = mi.Float(math.cos(0.5 * self.spread))
            else:
                black, white, tile, o, t, b = self.map
                d = si.p - mi.Vector3f(*o)
                spread = rings_spread(dr, dr.dot(d, mi.Vector3f(*t)) / tile,
                                      dr.dot(d, mi.Vector3f(*b)) / tile, black, white)
                cos_h = dr.cos(0.5 * dr.maximum(spread, MIN_MAP_SPREAD))
            n = math.log(1.0 / 16.0) / dr.log(cos_h)
            return cos_h, n, 1.0 - dr.power(cos_h, n + 1.0)

        def lobe_pdf(self, c, lobe):
            if self.tf == 0.0:
                return mi.Float(0.0)
            cos_h, n, mass = lobe
            v = dr.power(dr.maximum(c, 1e-9), n) * (n + 1.0) / (2.0 * dr.pi * mass)
            return dr.select(c >= cos_h, v, 0.0)

        def parts(self, si, wo):
            """(same side, |cos_o|, lobe density) of wo for light from si.wi."""
            wi = si.wi
            same = mi.Frame3f.cos_theta(wi) * mi.Frame3f.cos_theta(wo) > 0.0
            cos_o = dr.abs(mi.Frame3f.cos_theta(wo))
            return same, cos_o, self.lobe_pdf(dr.dot(wo, -wi), self.lobe(si))

        def value_cos(self, si, wo):
            same, cos_o, lp = self.parts(si, wo)
            refl = self.kd * cos_o / dr.pi
            trans = self.td * cos_o / dr.pi + self.tf * lp
            return dr.select(same, refl, trans)

        def both_pdf(self, si, wo):
            same, cos_o, lp = self.parts(si, wo)
            return dr.select(same, self.w[0] * cos_o / dr.pi,
                             self.w[1] * cos_o / dr.pi + self.w[2] * lp)

        def sample(self, ctx, si, sample1, sample2, active):
            wi = si.wi
            side = dr.select(mi.Frame3f.cos_theta(wi) >= 0.0, 1.0, -1.0)
            cosine = mi.warp.square_to_cosine_hemisphere(sample2)
            refl = mi.Vector3f(cosine.x, cosine.y, cosine.z * side)
            diff_t = mi.Vector3f(cosine.x, cosine.y, -cosine.z * side)
            wo = dr.select(sample1 < self.w[0], refl, diff_t)
            kind = dr.select(sample1 < self.w[0], mi.UInt32(0), mi.UInt32(1))
            if self.tf > 0.0:
                cos_h, n, mass = self.lobe(si)
                c = dr.clip(dr.power(1.0 - sample2.x * mass, 1.0 / (n + 1.0)), cos_h, 1.0)
                s = dr.sqrt(dr.maximum(1.0 - c * c, 0.0))
                phi = 2.0 * dr.pi * sample2.y
                glossy = mi.Frame3f(-wi).to_world(mi.Vector3f(s * dr.cos(phi), s * dr.sin(phi), c))
                pick = sample1 >= self.w[0] + self.w[1]
                wo = dr.select(pick, glossy, wo)
                kind = dr.select(pick, mi.UInt32(2), kind)
            bs = mi.BSDFSample3f()
            bs.wo = wo
            bs.pdf = self.both_pdf(si, wo)
            bs.eta = 1.0
            F = mi.BSDFFlags
            bs.sampled_type = dr.select(
                kind == 0, mi.UInt32(+F.DiffuseReflection),
                dr.select(kind == 1, mi.UInt32(+F.DiffuseTransmission),
                          mi.UInt32(+F.GlossyTransmission)))
            bs.sampled_component = kind
            ok = active & (bs.pdf > 0.0)
            value = dr.select(ok, self.value_cos(si, wo) / dr.maximum(bs.pdf, 1e-20), 0.0)
            return (bs, value)

        def eval(self, ctx, si, wo, active):
            return self.value_cos(si, wo)

        def pdf(self, ctx, si, wo, active):
            return self.both_pdf(si, wo)

        def eval_pdf(self, ctx, si, wo, active):
            return self.value_cos(si, wo), self.both_pdf(si, wo)

        def to_string(self):
            return "TwopassSheet[tf=%g]" % self.tf

    mi.register_bsdf("twopass_sheet", lambda props: TwopassSheet(props))
    _REGISTERED.append("sheet")


def write_sphere(path, c, r, stacks, slices):
    """The UV sphere twopass makes of a `sphere` object (docs/scene-format.md:
    quads between latitudes, triangles at the poles, every corner with the
    sphere's exact normal), each quad as two triangles; Mitsuba interpolates
    the vertex normals (shading normals) as twopass does."""
    def d(i, j):
        th = math.pi * i / stacks
        ph = 2.0 * math.pi * (j % slices) / slices
        return (math.sin(th) * math.cos(ph), math.cos(th), math.sin(th) * math.sin(ph))
    vs, faces = [], []

    def vert(i, j):
        vs.append(d(i, j))
        return len(vs)
    for i in range(stacks):
        for j in range(slices):
            if i == 0:
                ring = [(0, 0), (1, j + 1), (1, j)]
            elif i == stacks - 1:
                ring = [(i, j), (i, j + 1), (stacks, 0)]
            else:
                ring = [(i, j), (i, j + 1), (i + 1, j + 1), (i + 1, j)]
            ids = [vert(*p) for p in ring]
            faces.append(ids[:3])
            if len(ids) == 4:
                faces.append([ids[0], ids[2], ids[3]])
    with open(path, "w") as f:
        for n in vs:
            f.write("v %.9g %.9g %.9g\n" % tuple(c[k] + r * n[k] for k in range(3)))
        for n in vs:
            f.write("vn %.9g %.9g %.9g\n" % n)
        for t in faces:
            f.write("f %d//%d %d//%d %d//%d\n" % (t[0], t[0], t[1], t[1], t[2], t[2]))


def write_quads(path, quads):
    """An OBJ of parallelograms (corner, u, v), each face counter-clockwise
    seen from its front u x v."""
    with open(path, "w") as out:
        for c, u, v in quads:
            for p in (c, [c[i] + u[i] for i in range(3)],
                      [c[i] + u[i] + v[i] for i in range(3)], [c[i] + v[i] for i in range(3)]):
                out.write("v %.9g %.9g %.9g\n" % tuple(p))
        for k in range(len(quads)):
            out.write("f %d %d %d %d\n" % (4 * k + 1, 4 * k + 2, 4 * k + 3, 4 * k + 4))


def box_quads(lo, hi, inward):
    """The six faces of an axis-aligned box as (corner, u, v), fronts
    outwards, or inwards for `inward` (a room)."""
    out = []
    for axis in range(3):
        a, b = (axis + 1) % 3, (axis + 2) % 3
        for side, plane in ((-1.0, lo[axis]), (1.0, hi[axis])):
            c = [0.0] * 3
            c[axis], c[a], c[b] = plane, lo[a], lo[b]
            u, v = [0.0] * 3, [0.0] * 3
            u[a], v[b] = hi[a] - lo[a], hi[b] - lo[b]
            # u x v points along +axis; swap for a front facing -axis.
            if (side < 0.0) != inward:
                u, v = v, u
            out.append((c, u, v))
    return out


def quad_plane(q):
    """(first vertex, unit front normal u x v) of a TOML quad."""
    u, v = q["u"], q["v"]
    n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
    ln = math.sqrt(sum(x * x for x in n))
    return q["corner"], [x / ln for x in n]


def toml_shape(filename, name, mats, face_normals, plane=None):
    """A shape of TOML material `name`: its BSDF, and an area emitter on the
    front where the material has `emission` (front face only, as twopass)."""
    m = mats[name]
    shape = {"type": "obj", "filename": filename, "face_normals": face_normals,
             "bsdf": toml_bsdf(name, m, plane)}
    if max(rgb(m.get("emission", 0.0))) > 0.0:
        shape["emitter"] = {"type": "area", "radiance": colour(m["emission"])}
    return shape


def build(mi, path, res, tmp, no_specular=False, height=None, point_sun=False):
    """The Mitsuba scene of twopass scene file `path`, its camera at res x
    height (height: res when None)."""
    scene = tomllib.load(open(path, "rb"))
    if no_specular:
        for m in scene.get("materials", {}).values():
            m["ks"] = 0.0
            if not m.get("dielectric", False):
                m["tf"] = 0.0
    here = os.path.dirname(path)
    cam = scene["camera"]
    T = mi.ScalarTransform4f
    # 1 (mm) for the Cornell box; smaller for scenes in metres.
    near = min(1.0, 0.01 * math.dist(cam["eye"], cam["target"]))
    d = {
        "type": "scene",
        "integrator": {"type": "path", "max_depth": 65, "rr_depth": 5, "hide_emitters": False},
        "sensor": {
            "type": "perspective", "fov_axis": "y", "fov": float(cam["vfov_deg"]),
            "near_clip": near, "far_clip": 1e5,
            "to_world": T().look_at(origin=cam["eye"], target=cam["target"], up=cam["up"]),
            "sampler": {"type": "independent", "sample_count": 4},
            "film": {"type": "hdrfilm", "width": res, "height": height or res,
                     "pixel_format": "rgb", "component_format": "float32",
                     "rfilter": {"type": "box"}},
        },
    }
    mats = scene.get("materials", {})
    for k, o in enumerate(scene["objects"]):
        if "obj" in o:
            f = os.path.join(here, o["obj"])
            m = obj_material(f)
            reflectance = colour(m.get("Kd", 0.0))
            if "map_Kd" in m:
                if m.get("Kd") != [1.0] * 3:
                    raise SystemExit("%s: a texture with Kd 1 1 1 only" % f)
                # twopass: 8-bit sRGB texels, bilinear, wrap repeat; Mitsuba's
                # OBJ loader flips v as ours does (mitsuba_texture.py).
                reflectance = {"type": "bitmap", "filename": m["map_Kd"],
                               "filter_type": "bilinear", "wrap_mode": "repeat", "raw": False}
            shape = {"type": "obj", "filename": f, "face_normals": True,
                     "bsdf": {"type": "diffuse", "reflectance": reflectance}}
            if max(m.get("Ke", [0.0])) > 0.0:
                shape["emitter"] = {"type": "area", "radiance": colour(m["Ke"])}
        elif "quad" in o:
            q = o["quad"]
            f = os.path.join(tmp, "quad%d.obj" % k)
            write_quads(f, [(q["corner"], q["u"], q["v"])])
            shape = toml_shape(f, o["material"], mats, True, quad_plane(q))
        elif "box" in o:
            q = o["box"]
            f = os.path.join(tmp, "box%d.obj" % k)
            write_quads(f, box_quads(q["min"], q["max"], bool(q.get("inward", False))))
            shape = toml_shape(f, o["material"], mats, True)
        elif "sphere" in o:
            q = o["sphere"]
            f = os.path.join(tmp, "sphere%d.obj" % k)
            write_sphere(f, q["center"], float(q["radius"]), int(q.get("stacks", 8)),
                         int(q.get("slices", 12)))
            shape = toml_shape(f, o["material"], mats, False)
        else:
            raise SystemExit("object %d: only `obj`, `quad`, `box` and `sphere` objects are supported" % k)
        d["shape%d" % k] = shape
    d.update(daylight(mi, scene, tmp, point_sun))
    return mi.load_dict(d)


def daylight(mi, scene, tmp, point_sun):
    """The scene file's `[sky]` and `[sun]` as Mitsuba emitters (src/scene/light.rs
    conventions): a uniform sky of radiance L is `constant`; the CIE
    overcast sky, L_z (1 + 2 cos theta) / 3 above the horizon and nothing
    below (theta from +Y), an `envmap` of a latitude-longitude image of it
    written here (1024 rows: the horizon's step smeared over 0.18 deg); the
    sun, an irradiance E on a plane facing it from unit `direction` (towards
    the sun), `directional` with irradiance E shining along -direction. A
    disc sun is refused unless `point_sun` (then rendered as a point sun:
    the scene's twopass side must be told `disc = false`)."""
    import numpy as np
    out = {}
    sky = scene.get("sky")
    if sky is not None:
        if sky.get("up", [0, 1, 0]) != [0, 1, 0]:
            raise SystemExit("[sky]: up = +Y only")
        model = sky.get("model", "uniform")
        if model == "uniform":
            out["sky"] = {"type": "constant", "radiance": colour(sky["radiance"])}
        elif model == "cie-overcast":
            h, w = 1024, 16
            theta = (np.arange(h) + 0.5) / h * np.pi
            c = np.cos(theta)
            f = np.where(c > 0.0, (1.0 + 2.0 * c) / 3.0, 0.0)
            z = np.array(rgb(sky["zenith_radiance"]))
            img = np.repeat((f[:, None] * z[None, :])[:, None, :], w, axis=1)
            path = os.path.join(tmp, "cie_sky.exr")
            mi.Bitmap(img.astype(np.float32)).write(path)
            out["sky"] = {"type": "envmap", "filename": path}
        else:
            raise SystemExit("[sky]: model %r not supported" % model)
    sun = scene.get("sun")
    if sun is not None:
        if sun.get("disc", False) and not point_sun:
            raise SystemExit("[sun]: a disc sun; --point-sun renders it as a point sun")
        dv = [float(x) for x in sun["direction"]]
        ln = math.sqrt(sum(x * x for x in dv))
        out["sun"] = {"type": "directional", "direction": [-x / ln for x in dv],
                      "irradiance": colour(sun["irradiance"])}
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("scene")
    ap.add_argument("--res", type=int, default=64)
    ap.add_argument("--height", type=int, help="image height (default: --res)")
    ap.add_argument("--spp", type=int, default=8192)
    ap.add_argument("--out", required=True)
    ap.add_argument("--variant", default="llvm_ad_rgb")
    ap.add_argument("--point-sun", action="store_true",
                    help="render a disc sun ([sun] disc = true) as a point sun")
    ap.add_argument("--no-specular", action="store_true",
                    help="set every TOML material's ks to 0, and tf where it is no dielectric "
                         "(the scene without its mirrors' and sheets' specular light)")
    args = ap.parse_args(argv)
    import drjit as dr
    import mitsuba as mi
    import numpy as np
    mi.set_variant(args.variant)
    with tempfile.TemporaryDirectory() as tmp:
        sc = build(mi, args.scene, args.res, tmp, args.no_specular, args.height,
                   args.point_sun)
        t0 = time.perf_counter()
        halves = []
        for seed in (1, 2):
            img = mi.render(sc, spp=args.spp // 2, seed=seed)
            dr.eval(img)
            halves.append(np.array(img, dtype=np.float64))
        secs = time.perf_counter() - t0
    mean = 0.5 * (halves[0] + halves[1])
    mi.Bitmap(mean.astype(np.float32)).write(args.out)
    c = [np.clip(h, 0, 1) for h in halves]
    info = dict(renderer="Mitsuba %s (drjit %s), variant %s" % (mi.__version__, dr.__version__,
                                                               mi.variant()),
                scene=args.scene, spp=args.spp, res=args.res, height=args.height or args.res, seconds=round(secs, 1),
                integrator="path, max_depth 65, rr_depth 5, box filter, mean of two seeds",
                noise_clamped_abs=float(np.sqrt(np.mean((c[0] - c[1]) ** 2)) / 2.0),
                mean_clamped=float(np.mean(np.clip(mean, 0, 1))),
                made_by="bench/mitsuba/mitsuba_specular.py %s --res %d%s --spp %d --out %s%s"
                % (args.scene, args.res, " --height %d" % args.height if args.height else "",
                   args.spp, args.out,
                   (" --no-specular" if args.no_specular else "")
                   + (" --point-sun" if args.point_sun else "")))
    with open(os.path.splitext(args.out)[0] + ".json", "w") as f:
        json.dump(info, f, indent=2)
        f.write("\n")
    print(json.dumps(info, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
