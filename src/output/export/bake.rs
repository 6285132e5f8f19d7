//! Baking: a [`Solution`]'s mesh and vertex radiosities become per-object
//! triangle lists with per-vertex outgoing radiance, the form every
//! exporter (glTF, PLY) writes.
//!
//! Each scene object becomes one [`BakedObject`] holding one
//! [`BakedPrimitive`] for its untextured elements and one per textured
//! material. Quads are split into two triangles (corners 0 1 2 and
//! 0 2 3) and every triangle is wound counter-clockwise about its
//! element's surface normal, so a viewer's back-face culling shows each side
//! of a two-sided surface (two surfaces with vertices of their own) with its
//! own radiosity.
//!
//! Vertex rule: a primitive holds each distinct (mesh vertex, corner UV)
//! pair its triangles use once. An untextured primitive keys on the mesh
//! vertex alone, so the exported vertex count is the sum over objects of the
//! mesh vertices their untextured elements use, plus, per textured material,
//! the (vertex, UV) pairs of its elements (a vertex on a UV seam is
//! duplicated). The triangle count is the sum over elements of
//! `corners - 2`, every element exactly once.
//!
//! Sealed (the default, [`super::seal`]): an element whose edges hold
//! T-junctions (vertices of its object inside an edge: adaptive
//! subdivision's T-vertices, or a neighbouring surface cut finer) is instead
//! a fan of triangles from a new vertex at its centre (the corners' mean)
//! to each piece of its boundary, the junctions being new vertices with the
//! edge's values interpolated linearly and the mesh vertex's position, so
//! the mesh is watertight and shows the same values.
//!
//! Radiance: an untextured vertex carries L = B_v / pi, its vertex
//! radiosity over pi (what the two-pass image's diffuse part interpolates,
//! `postprocess::display`). A textured vertex carries the irradiance part
//! H_v / pi = B_v / (pi rho_v) (`mesh::texture`): the display shows
//! E + H x kd x texel(uv), so the exporter's material supplies kd and the
//! texture and the vertex colour supplies H / pi. Textured emitters are the
//! exception: they are baked untextured (B_v / pi), losing the texture's
//! variation of their reflected part (an unlit glTF material has no
//! separate emission term to hold E).

use std::collections::HashMap;
use std::sync::Arc;

use super::seal;
use crate::base::color::Rgb;
use crate::base::math::{self, Vec3};
use crate::scene::texture::{Texture, TextureMap, Wrap};
use crate::Solution;

/// What a primitive's vertex colour is multiplied by in the viewer.
#[derive(Debug, Clone, PartialEq)]
pub enum BakedMaterial {
    /// Nothing: the vertex colour is the radiance.
    Untextured,
    /// `kd` times the texture `texture` (an index into
    /// [`Baked::textures`]) at the vertex UVs.
    Textured {
        name: String,
        kd: Rgb,
        texture: usize,
    },
}

/// One material's triangles of one object.
#[derive(Debug, Clone)]
pub struct BakedPrimitive {
    pub material: BakedMaterial,
    pub positions: Vec<[f32; 3]>,
    /// Unit shading normals, on the side the triangle faces.
    pub normals: Vec<[f32; 3]>,
    /// Outgoing radiance L = B / pi (untextured), or the irradiance part
    /// H / pi (textured), W sr^-1 m^-2, unscaled.
    pub radiance: Vec<[f32; 3]>,
    /// Illuminance bakes only ([`bake_lux`]): each vertex's lux.
    pub illuminance: Vec<f32>,
    /// UVs (glTF convention: (0, 0) the image's top-left), textured only.
    pub uvs: Vec<[f32; 2]>,
    /// Triangles, counter-clockwise about the element's surface normal.
    pub indices: Vec<[u32; 3]>,
    /// Light-mapped bakes only: each vertex's surface (its chart) and the
    /// light-map UVs (`TEXCOORD_1`) filled in by `output::lightmap`.
    pub surfaces: Vec<u32>,
    pub uv1: Vec<[f32; 2]>,
    /// Light-mapped bakes only: the atlas page of the primitive's charts.
    pub page: Option<u32>,
}

/// One scene object: its name and its primitives (none if it has no
/// elements).
#[derive(Debug, Clone)]
pub struct BakedObject {
    pub name: String,
    pub primitives: Vec<BakedPrimitive>,
}

/// A texture the textured primitives use, with its sampler's wrap modes.
#[derive(Debug, Clone)]
pub struct BakedTexture {
    pub texture: Arc<Texture>,
    pub wrap: [Wrap; 2],
}

/// A whole solution, baked.
#[derive(Debug, Clone)]
pub struct Baked {
    /// In the mesh's object order (`Mesh::object_names`).
    pub objects: Vec<BakedObject>,
    pub textures: Vec<BakedTexture>,
}

impl Baked {
    pub fn n_vertices(&self) -> usize {
        self.primitives().map(|p| p.positions.len()).sum()
    }
    pub fn n_triangles(&self) -> usize {
        self.primitives().map(|p| p.indices.len()).sum()
    }
    pub fn primitives(&self) -> impl Iterator<Item = &BakedPrimitive> {
        self.objects.iter().flat_map(|o| o.primitives.iter())
    }
    /// The smallest and largest position over all primitives (zero for an
    /// empty scene).
    pub fn bounds(&self) -> ([f32; 3], [f32; 3]) {
        let mut lo = [f32::INFINITY; 3];
        let mut hi = [f32::NEG_INFINITY; 3];
        for p in self.primitives().flat_map(|p| p.positions.iter()) {
            for c in 0..3 {
                lo[c] = lo[c].min(p[c]);
                hi[c] = hi[c].max(p[c]);
            }
        }
        if lo[0] > hi[0] {
            return ([0.0; 3], [0.0; 3]);
        }
        (lo, hi)
    }
}

/// A primitive under construction: its vertex map.
struct Builder {
    prim: BakedPrimitive,
    /// (mesh vertex, UV bits, surface or `u32::MAX`) -> exported vertex.
    index: HashMap<(u32, [u32; 2], u32), u32>,
    /// The surface that vertices are keyed on (light-mapped bakes), or
    /// `u32::MAX`.
    surface: u32,
    /// (exported edge ends, mesh vertex) -> the T-junction's vertex.
    between: HashMap<(u32, u32, u32), u32>,
}

/// Bakes `solution` with its textures (see the module documentation for
/// the rules).
pub fn bake(solution: &Solution) -> Baked {
    bake_with(solution, true, true)
}

/// Bakes `solution`; without `textures`, every element is baked untextured
/// (B_v / pi, the vertex radiosity the display averages), as for formats
/// without textures (PLY); with `seal`, element edges are split at the
/// T-junctions [`seal`] finds, so the mesh is watertight.
pub fn bake_with(solution: &Solution, with_textures: bool, seal: bool) -> Baked {
    bake_charted(solution, with_textures, seal, None)
}

/// As [`bake_with`], with each vertex's illuminance taken from `lux`
/// (one value per mesh vertex; T-junction and fan-centre vertices
/// interpolated as the radiance is) when given.
pub fn bake_lux(
    solution: &Solution,
    with_textures: bool,
    seal: bool,
    lux: Option<&[f32]>,
) -> Baked {
    bake_all(solution, with_textures, seal, None, lux)
}

/// As [`bake_with`], for a light map: with `page_of_surface`, vertices are
/// not shared between surfaces (each is its own chart), each primitive
/// holds the surfaces of one atlas page, and each vertex records its
/// surface ([`BakedPrimitive::surfaces`]).
pub fn bake_charted(
    solution: &Solution,
    with_textures: bool,
    seal: bool,
    page_of_surface: Option<&[u32]>,
) -> Baked {
    bake_all(solution, with_textures, seal, page_of_surface, None)
}

fn bake_all(
    solution: &Solution,
    with_textures: bool,
    seal: bool,
    page_of_surface: Option<&[u32]>,
    lux: Option<&[f32]>,
) -> Baked {
    let mesh = solution.mesh();
    let b = solution.vertex_radiosity();
    let n_objects = mesh.object_names().len();
    // Per object: the untextured builder, then textured ones by material.
    type Key = (Option<u32>, Option<u32>);
    let mut builders: Vec<Vec<(Key, Builder)>> = (0..n_objects).map(|_| vec![]).collect();
    let mut textures: Vec<BakedTexture> = Vec::new();
    let seal = if seal {
        seal::EdgePoints::find(mesh)
    } else {
        seal::EdgePoints::default()
    };
    for e in 0..mesh.elements().len() {
        let el = &mesh.elements()[e];
        let surface = mesh.surface_of(e);
        let material = mesh.material_of(e);
        let front_emitter = !surface.is_back && material.is_emitter();
        let uv = mesh
            .element_uvs(e)
            .filter(|_| with_textures && !front_emitter);
        let key = match (uv, &material.kd_map) {
            (Some(_), Some(_)) => Some(surface.material.0),
            _ => None,
        };
        let surface_id = mesh.patch_of(e).surface;
        let page = page_of_surface.map(|p| p[surface_id as usize]);
        let list = &mut builders[surface.object.0 as usize];
        let slot = match list.iter().position(|(k, _)| *k == (key, page)) {
            Some(i) => i,
            None => {
                let bm = match (key, &material.kd_map) {
                    (Some(_), Some(map)) => BakedMaterial::Textured {
                        name: material.name.clone(),
                        kd: material.kd,
                        texture: texture_index(map, &mut textures),
                    },
                    _ => BakedMaterial::Untextured,
                };
                let mut b = Builder::new(bm);
                b.prim.page = page;
                list.push(((key, page), b));
                list.len() - 1
            }
        };
        let builder = &mut list[slot].1;
        builder.surface = if page.is_some() { surface_id } else { u32::MAX };
        let uv = uv.filter(|_| key.is_some());
        let ids = el.vertex_ids();
        let mut local = [0u32; 4];
        for (k, &v) in ids.iter().enumerate() {
            let corner_uv = uv.map(|u| u[k]);
            let at = seal.position(mesh, v);
            local[k] = builder.vertex(solution, v, corner_uv, surface.normal, b, at);
            if let Some(lux) = lux {
                let p = &mut builder.prim;
                if p.illuminance.len() < p.positions.len() {
                    p.illuminance.push(lux[v as usize]);
                }
            }
        }
        // The boundary with the T-junctions on it (`seal`).
        let n = ids.len();
        let mut ring: Vec<u32> = Vec::with_capacity(n);
        for k in 0..n {
            ring.push(local[k]);
            let next = (k + 1) % n;
            for p in seal.along(surface.object.0, ids[k], ids[next]) {
                let pos = seal.position(mesh, p.vertex);
                ring.push(builder.between(local[k], local[next], p, pos));
            }
        }
        // Wind each triangle about the surface normal.
        let (c, _) = mesh.element_corners(e);
        let facing = math::polygon_normal(&c[..n]).map_or(1.0, |m| m.dot(surface.normal));
        // A split element is a fan about its centre (the corners' mean, the
        // bilinear value there): a fan from a corner would hold flat
        // triangles.
        let apex = (ring.len() > n).then(|| builder.centre(&local[..n]));
        let mut push = |t: [u32; 3]| {
            builder
                .prim
                .indices
                .push(if facing < 0.0 { [t[0], t[2], t[1]] } else { t });
        };
        match apex {
            None => {
                for k in 1..n - 1 {
                    push([local[0], local[k], local[k + 1]]);
                }
            }
            Some(o) => {
                for k in 0..ring.len() {
                    push([o, ring[k], ring[(k + 1) % ring.len()]]);
                }
            }
        }
    }
    let objects = mesh
        .object_names()
        .iter()
        .zip(builders)
        .map(|(name, list): (&String, Vec<(Key, Builder)>)| BakedObject {
            name: name.clone(),
            primitives: list.into_iter().map(|(_, b)| b.prim).collect(),
        })
        .collect();
    Baked { objects, textures }
}

/// The index of `map`'s texture in `textures`, added on first use (one
/// entry per decoded image and wrap pair; scenes have few).
fn texture_index(map: &TextureMap, textures: &mut Vec<BakedTexture>) -> usize {
    let same = |t: &BakedTexture| Arc::ptr_eq(&t.texture, &map.texture) && t.wrap == map.wrap;
    if let Some(i) = textures.iter().position(same) {
        return i;
    }
    textures.push(BakedTexture {
        texture: map.texture.clone(),
        wrap: map.wrap,
    });
    textures.len() - 1
}

impl Builder {
    fn new(material: BakedMaterial) -> Builder {
        Builder {
            prim: BakedPrimitive {
                material,
                positions: vec![],
                normals: vec![],
                radiance: vec![],
                illuminance: vec![],
                uvs: vec![],
                indices: vec![],
                surfaces: vec![],
                uv1: vec![],
                page: None,
            },
            index: HashMap::new(),
            surface: u32::MAX,
            between: HashMap::new(),
        }
    }

    /// A new vertex at `pos`, the T-junction `p` of the edge from exported
    /// vertex `a` to `b`: the edge's values interpolated linearly (what the
    /// coarse side shows there), the position the mesh vertex's own, so the
    /// fine side's vertex and this one coincide bitwise.
    fn between(&mut self, a: u32, b: u32, p: seal::EdgePoint, pos: Vec3) -> u32 {
        let key = (a.min(b), a.max(b), p.vertex);
        if let Some(&i) = self.between.get(&key) {
            return i;
        }
        let (a, b, t) = (a as usize, b as usize, p.t);
        let lerp3 = |x: [f32; 3], y: [f32; 3]| std::array::from_fn(|c| x[c] + (y[c] - x[c]) * t);
        let q = &mut self.prim;
        let i = q.positions.len() as u32;
        let n = Vec3::from(lerp3(q.normals[a], q.normals[b]));
        let n = n.try_normalize().unwrap_or(Vec3::from(q.normals[a]));
        q.positions.push(pos.to_array());
        q.normals.push(n.to_array());
        let l = lerp3(q.radiance[a], q.radiance[b]);
        q.radiance.push(l);
        if !q.illuminance.is_empty() {
            let (ea, eb) = (q.illuminance[a], q.illuminance[b]);
            q.illuminance.push(ea + (eb - ea) * t);
        }
        if !q.uvs.is_empty() {
            let (ua, ub) = (q.uvs[a], q.uvs[b]);
            q.uvs
                .push([ua[0] + (ub[0] - ua[0]) * t, ua[1] + (ub[1] - ua[1]) * t]);
        }
        self.between.insert(key, i);
        self.record_surface();
        i
    }

    /// A new vertex at the mean of exported vertices `corners` (position,
    /// normal, radiance and UV): an element's centre, the apex of its fan.
    fn centre(&mut self, corners: &[u32]) -> u32 {
        let q = &mut self.prim;
        let k = corners.len() as f32;
        let mean3 = |a: &[[f32; 3]]| -> [f32; 3] {
            std::array::from_fn(|c| corners.iter().map(|&i| a[i as usize][c]).sum::<f32>() / k)
        };
        let i = q.positions.len() as u32;
        let pos = mean3(&q.positions);
        let n = Vec3::from(mean3(&q.normals));
        let n = n
            .try_normalize()
            .unwrap_or(Vec3::from(q.normals[corners[0] as usize]));
        let l = mean3(&q.radiance);
        if !q.illuminance.is_empty() {
            let e = corners
                .iter()
                .map(|&j| q.illuminance[j as usize])
                .sum::<f32>()
                / k;
            q.illuminance.push(e);
        }
        q.positions.push(pos);
        q.normals.push(n.to_array());
        q.radiance.push(l);
        if !q.uvs.is_empty() {
            let uv = std::array::from_fn(|c| {
                corners.iter().map(|&j| q.uvs[j as usize][c]).sum::<f32>() / k
            });
            q.uvs.push(uv);
        }
        self.record_surface();
        i
    }

    /// The exported vertex for mesh vertex `v` (with `uv` on a textured
    /// primitive), added on first use.
    fn vertex(
        &mut self,
        solution: &Solution,
        v: u32,
        uv: Option<crate::scene::texture::Vec2>,
        surface_normal: Vec3,
        b: &[Rgb],
        at: Vec3,
    ) -> u32 {
        let bits = uv.map_or([0; 2], |u| [u.x.to_bits(), u.y.to_bits()]);
        if let Some(&i) = self.index.get(&(v, bits, self.surface)) {
            return i;
        }
        let mesh = solution.mesh();
        let vi = v as usize;
        let n = mesh.normals()[vi];
        let n = if n.dot(surface_normal) < 0.0 { -n } else { n };
        let n = n.try_normalize().unwrap_or(surface_normal);
        let radiance = match uv {
            // The irradiance part, H_v = B_v / rho_v (0 where rho_v = 0).
            Some(_) => {
                let rho = mesh.vertex_reflectance(vi).unwrap_or(Rgb::WHITE);
                let inv = rho.map(|r| if r > 0.0 { 1.0 / r } else { 0.0 });
                b[vi] * inv * std::f32::consts::FRAC_1_PI
            }
            None => b[vi] * std::f32::consts::FRAC_1_PI,
        };
        let p = &mut self.prim;
        let i = p.positions.len() as u32;
        p.positions.push(at.to_array());
        p.normals.push(n.to_array());
        p.radiance.push(radiance.0);
        if let Some(u) = uv {
            p.uvs.push(u.to_array());
        }
        self.index.insert((v, bits, self.surface), i);
        self.record_surface();
        i
    }

    /// Records the new vertex's surface on a light-mapped bake.
    fn record_surface(&mut self) {
        if self.surface != u32::MAX {
            self.prim.surfaces.push(self.surface);
        }
    }
}
