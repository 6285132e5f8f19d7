//! Meshing: input polygons become *patches* (which shoot light) divided into
//! *elements* (which receive it), the substructuring of Cohen, Greenberg,
//! Immel & Brock 1986.
//!
//! A planar convex quad is divided on a regular bilinear lattice, a triangle
//! on a barycentric lattice, anything else is triangulated first. Elements of
//! one lattice share its vertices, and vertices that coincide across polygons
//! of the same material and orientation are welded, so the diffuse intensity
//! interpolates smoothly over a surface made of several polygons. Elements
//! tile their polygon exactly, so the image has no cracks.
//!
//! A two-sided polygon becomes two surfaces facing opposite ways, each with
//! its own patches and elements: each side is its own radiosity unknown.
//!
//! Invariants (tested below): element areas sum to their patch's area and
//! patch areas to their polygon's; no element is larger than the requested
//! size; each patch's elements are contiguous.

pub mod subdivide;
mod texture;

use std::collections::HashMap;
use std::ops::Range;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::light::Lights;
use crate::material::Material;
use crate::math::{self, Vec3};
use crate::scene::{MaterialId, ObjectId, Scene};
use crate::settings::{MeshSettings, DEFAULT_ELEMENT_DIVISOR, DEFAULT_PATCH_DIVISOR, MAX_ELEMENTS};
use crate::texture::Vec2;

/// Marks the unused fourth corner of a triangle.
pub const NO_VERTEX: u32 = u32::MAX;

/// One side of an input polygon.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Surface {
    /// Index of the input polygon in the scene.
    pub polygon: usize,
    pub material: MaterialId,
    pub object: ObjectId,
    /// Front normal of this side.
    pub normal: Vec3,
    /// This surface is one of a two-sided pair.
    pub two_sided: bool,
    /// This is the back side of a two-sided polygon.
    pub is_back: bool,
    /// A point of the surface's plane.
    pub point: Vec3,
    /// The surface's patches, contiguous.
    pub patches: Range<u32>,
}

/// A planar specular surface seen as a window into a virtual world.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MirrorSurface {
    pub surface: u32,
    pub point: Vec3,
    pub normal: Vec3,
    pub patches: Range<u32>,
    /// A mirror (the world reflected through its plane) rather than a
    /// filter (the world behind it, as it is).
    pub reflect: bool,
}

/// A shooter: a planar triangle or quad, the unit of the hemi-cube's item
/// buffer and of progressive shooting.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Patch {
    pub corners: [Vec3; 4],
    pub n_corners: u8,
    pub normal: Vec3,
    pub area: f64,
    pub surface: u32,
    /// The patch's elements, contiguous.
    pub elements: Range<u32>,
}

/// A receiver: a planar triangle or quad with shared vertices.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct Element {
    /// Vertex ids, counter-clockwise; the fourth is [`NO_VERTEX`] for a triangle.
    pub vertices: [u32; 4],
    pub patch: u32,
    pub area: f64,
    /// The point the element's hemi-cube stands on.
    pub centre: Vec3,
    /// The element on the other face of a two-sided polygon (same place,
    /// opposite normal), or [`NO_TWIN`].
    pub twin: u32,
}

/// Marks an element without a twin.
pub const NO_TWIN: u32 = u32::MAX;

impl Element {
    pub fn n_vertices(&self) -> usize {
        if self.vertices[3] == NO_VERTEX {
            3
        } else {
            4
        }
    }
    pub fn vertex_ids(&self) -> &[u32] {
        &self.vertices[..self.n_vertices()]
    }
}

/// The meshed scene.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Mesh {
    positions: Vec<Vec3>,
    /// Shading normal of each vertex (smooth on curved surfaces).
    normals: Vec<Vec3>,
    surfaces: Vec<Surface>,
    patches: Vec<Patch>,
    elements: Vec<Element>,
    materials: Vec<Material>,
    /// The scene's sky, suns and point lights, carried with the mesh so a
    /// saved solution renders with them.
    #[serde(default)]
    lights: Lights,
    object_names: Vec<String>,
    diagonal: f32,
    /// Shares vertices by position, material and normal (kept for
    /// refinement; rebuilt empty when a saved mesh is read).
    #[serde(skip, default = "Welder::empty")]
    welder: Welder,
    /// T-vertices left by adaptive subdivision: `(m, a, b)`, vertex `m` lies
    /// at the midpoint of a coarser element's edge `a`-`b`; longest edges
    /// first.
    hanging: Vec<(u32, u32, u32)>,
    /// The corner UVs of each element (`None`: untextured); empty when no
    /// element is textured ([`Mesh::element_uvs`]).
    #[serde(default)]
    element_uvs: Vec<Option<[Vec2; 4]>>,
    /// The mean reflectance of each textured element ([`Mesh::reflectance`]);
    /// empty when no element is textured.
    #[serde(default)]
    element_reflectance: Vec<crate::color::Rgb>,
    /// The area-weighted mean reflectance of the textured elements about
    /// each vertex ([`Mesh::vertex_reflectance`]); empty when no element is
    /// textured.
    #[serde(default)]
    vertex_reflectance: Vec<crate::color::Rgb>,
    /// Its inverse per band (0 where the mean is 0), for the display.
    #[serde(default)]
    vertex_inv_reflectance: Vec<crate::color::Rgb>,
}

/// Sizes actually used for one polygon.
#[derive(Debug, Clone, Copy)]
struct Sizes {
    patch: f32,
    element: f32,
}

/// The corners of a convex planar piece of a polygon: positions, shading
/// normals and, on a textured surface, UVs.
#[derive(Clone, Copy)]
struct Corners<const N: usize> {
    p: [Vec3; N],
    n: [Vec3; N],
    uv: Option<[Vec2; N]>,
}

/// A convex planar piece of a polygon.
enum Piece {
    Quad(Corners<4>),
    Tri(Corners<3>),
}

impl Mesh {
    /// Meshes a validated scene.
    pub fn build(scene: &Scene, settings: &MeshSettings) -> Result<Mesh> {
        settings.validate()?;
        let diagonal = scene.diagonal();
        let default_patch = settings
            .max_patch_size
            .unwrap_or(diagonal / DEFAULT_PATCH_DIVISOR);
        let default_element = settings
            .max_element_size
            .unwrap_or(diagonal / DEFAULT_ELEMENT_DIVISOR);
        let mut pieces: Vec<(Surface, Vec<Piece>, Sizes)> = Vec::new();
        let mut planned: f64 = 0.0;
        for (pi, poly) in scene.polygons().iter().enumerate() {
            let object = scene.object(poly.object);
            let patch = object.meshing.max_patch_size.unwrap_or(default_patch);
            let element = object
                .meshing
                .max_element_size
                .unwrap_or(default_element)
                .min(patch);
            let sizes = Sizes { patch, element };
            let Some(normal) = math::polygon_normal(&poly.vertices) else {
                return Err(Error::invalid(poly.source.clone(), "degenerate polygon"));
            };
            let material = scene.material(poly.material);
            // Shading normals: the file's, turned to the front side, else the plane's.
            let corner_normals: Vec<Vec3> = match &poly.normals {
                Some(ns) => ns
                    .iter()
                    .map(|n| {
                        let n = n.normalize_or(normal);
                        if n.dot(normal) < 0.0 {
                            -n
                        } else {
                            n
                        }
                    })
                    .collect(),
                None => vec![normal; poly.vertices.len()],
            };
            // UVs only where they are used: a textured material.
            let uvs = poly
                .uvs
                .as_ref()
                .filter(|uv| material.kd_map.is_some() && uv.len() == poly.vertices.len());
            let ps = split_into_pieces(&poly.vertices, &corner_normals, uvs, normal);
            let sides = if material.two_sided { 2.0 } else { 1.0 };
            for p in &ps {
                planned += sides * planned_elements(p, sizes);
            }
            pieces.push((
                Surface {
                    polygon: pi,
                    material: poly.material,
                    object: poly.object,
                    normal,
                    two_sided: material.two_sided,
                    is_back: false,
                    point: poly.vertices[0],
                    patches: 0..0,
                },
                ps,
                sizes,
            ));
        }
        if planned > MAX_ELEMENTS as f64 {
            return Err(Error::setting(
                "max_element_size",
                format!("{default_element}"),
                format!(
                    "would make about {planned:.0} elements, more than the limit of {MAX_ELEMENTS}; use a larger size"
                ),
            ));
        }

        let mut mesh = Mesh {
            positions: Vec::new(),
            normals: Vec::new(),
            surfaces: Vec::new(),
            patches: Vec::new(),
            elements: Vec::with_capacity(planned as usize),
            materials: scene.materials().to_vec(),
            lights: scene.lights().clone(),
            object_names: scene.objects().iter().map(|o| o.name.clone()).collect(),
            diagonal,
            welder: Welder::new(diagonal),
            hanging: Vec::new(),
            element_uvs: Vec::new(),
            element_reflectance: Vec::new(),
            vertex_reflectance: Vec::new(),
            vertex_inv_reflectance: Vec::new(),
        };
        let mut welder = Welder::new(diagonal);
        for (surface, ps, sizes) in pieces {
            let sid = mesh.surfaces.len() as u32;
            let material = surface.material;
            let two_sided = surface.two_sided;
            mesh.surfaces.push(surface);
            let (p0, e0) = (mesh.patches.len(), mesh.elements.len());
            for p in ps {
                match p {
                    Piece::Quad(q) => mesh.mesh_quad(q, sid, sizes, material, &mut welder),
                    Piece::Tri(t) => mesh.mesh_triangle(t, sid, sizes, material, &mut welder),
                }
            }
            mesh.surfaces[sid as usize].patches = p0 as u32..mesh.patches.len() as u32;
            if two_sided {
                mesh.add_back_twin(sid, p0, e0, &mut welder);
            }
        }
        mesh.welder = welder;
        mesh.update_reflectances(None);
        Ok(mesh)
    }

    pub fn positions(&self) -> &[Vec3] {
        &self.positions
    }
    /// Shading normals of the vertices: interpolated from the file's vertex
    /// normals (or a primitive's exact ones), so curved surfaces shade
    /// smoothly; the plane normal on flat ones.
    pub fn normals(&self) -> &[Vec3] {
        &self.normals
    }
    pub fn surfaces(&self) -> &[Surface] {
        &self.surfaces
    }
    pub fn patches(&self) -> &[Patch] {
        &self.patches
    }
    pub fn elements(&self) -> &[Element] {
        &self.elements
    }
    pub fn materials(&self) -> &[Material] {
        &self.materials
    }
    /// The sky, suns and point lights.
    pub fn lights(&self) -> &Lights {
        &self.lights
    }
    pub fn object_names(&self) -> &[String] {
        &self.object_names
    }
    /// Every element as triangles (quads split at their first vertex), with
    /// the element's id: the input of a ray-casting hierarchy.
    pub fn element_triangles(&self) -> (Vec<[Vec3; 3]>, Vec<u32>) {
        let mut tris = Vec::with_capacity(2 * self.elements.len());
        let mut ids = Vec::with_capacity(2 * self.elements.len());
        for e in 0..self.elements.len() {
            let (c, n) = self.element_corners(e);
            for k in 1..n - 1 {
                tris.push([c[0], c[k], c[k + 1]]);
                ids.push(e as u32);
            }
        }
        (tris, ids)
    }

    /// The front-side elements as triangles (quads split at their first
    /// vertex), each with its element and the corner `k` it starts from (the
    /// triangle is corners `0, k, k + 1`): what ray casting needs, a back
    /// side being reached through its front's twin.
    pub fn front_triangles(&self) -> (Vec<[Vec3; 3]>, Vec<(u32, u8)>) {
        let mut tris = Vec::with_capacity(2 * self.elements.len());
        let mut ids = Vec::with_capacity(2 * self.elements.len());
        for e in 0..self.elements.len() {
            if self.surface_of(e).is_back {
                continue;
            }
            let (c, n) = self.element_corners(e);
            for k in 1..n - 1 {
                tris.push([c[0], c[k], c[k + 1]]);
                ids.push((e as u32, k as u8));
            }
        }
        (tris, ids)
    }

    /// Emitted radiosity E = pi L_e of element `e` (W m^-2): its material's
    /// on a front face, nothing on a back face.
    pub fn emitted_radiosity(&self, e: usize) -> crate::color::Rgb {
        if self.surface_of(e).is_back {
            crate::color::Rgb::BLACK
        } else {
            self.material_of(e).emitted_radiosity()
        }
    }

    /// Whether every index in the mesh points at something that exists (a
    /// check for meshes read from files).
    pub fn is_consistent(&self) -> bool {
        let nv = self.positions.len() as u32;
        let (np, ne, ns) = (
            self.patches.len() as u32,
            self.elements.len() as u32,
            self.surfaces.len() as u32,
        );
        self.normals.len() == self.positions.len()
            && self.elements.iter().all(|e| {
                e.patch < np
                    && e.vertex_ids().iter().all(|&v| v < nv)
                    && (e.twin == NO_TWIN || e.twin < ne)
            })
            && self.patches.iter().all(|p| {
                p.surface < ns && p.elements.end <= ne && p.elements.start <= p.elements.end
            })
            && self.surfaces.iter().all(|s| {
                (s.material.0 as usize) < self.materials.len()
                    && (s.object.0 as usize) < self.object_names.len()
            })
            && self
                .hanging
                .iter()
                .all(|&(m, a, b)| m < nv && a < nv && b < nv)
            && (self.element_uvs.is_empty()
                || (self.element_uvs.len() == ne as usize
                    && self.element_reflectance.len() == ne as usize
                    && self.vertex_reflectance.len() == nv as usize
                    && self.vertex_inv_reflectance.len() == nv as usize))
    }

    /// T-vertices `(m, a, b)`: vertex `m` sits at the midpoint of the edge
    /// `a`-`b` of a coarser element; its displayed value must be the mean of
    /// `a`'s and `b`'s so the image has no seams. Longest edges first.
    pub fn hanging_vertices(&self) -> &[(u32, u32, u32)] {
        &self.hanging
    }

    /// The scene's bounding-box diagonal (its scale).
    pub fn diagonal(&self) -> f32 {
        self.diagonal
    }
    pub fn n_vertices(&self) -> usize {
        self.positions.len()
    }

    pub fn patch_of(&self, element: usize) -> &Patch {
        &self.patches[self.elements[element].patch as usize]
    }
    pub fn surface_of(&self, element: usize) -> &Surface {
        &self.surfaces[self.patch_of(element).surface as usize]
    }
    pub fn material_of(&self, element: usize) -> &Material {
        &self.materials[self.surface_of(element).material.0 as usize]
    }
    /// Corner positions of an element.
    pub fn element_corners(&self, element: usize) -> ([Vec3; 4], usize) {
        let e = &self.elements[element];
        let n = e.n_vertices();
        let mut c = [Vec3::ZERO; 4];
        for k in 0..n {
            c[k] = self.positions[e.vertices[k] as usize];
        }
        (c, n)
    }

    /// The back face of surface `front`, whose patches and elements start at
    /// `p0` and `e0`: the same patches and elements with the winding
    /// reversed and vertices of their own, each element the twin of its
    /// front one.
    fn add_back_twin(&mut self, front: u32, p0: usize, e0: usize, w: &mut Welder) {
        let mut back = self.surfaces[front as usize].clone();
        back.normal = -back.normal;
        back.is_back = true;
        let bid = self.surfaces.len() as u32;
        let material = back.material;
        self.surfaces.push(back);
        let (p1, e1) = (self.patches.len(), self.elements.len());
        for p in p0..p1 {
            let src = self.patches[p].clone();
            let mut c: Vec<Vec3> = src.corners[..src.n_corners as usize].to_vec();
            c.reverse();
            let patch = self.push_patch(&c, bid);
            for e in src.elements.start..src.elements.end {
                let el = self.elements[e as usize];
                let mut vs = [NO_VERTEX; 4];
                let n = el.n_vertices();
                for k in 0..n {
                    let src = el.vertices[n - 1 - k] as usize;
                    let (pos, nrm) = (self.positions[src], -self.normals[src]);
                    vs[k] = self.vertex(w, pos, nrm, material);
                }
                let uv = self.element_uvs(e as usize).map(|uv| {
                    let mut r = [Vec2::ZERO; 4];
                    for k in 0..n {
                        r[k] = uv[n - 1 - k];
                    }
                    r
                });
                self.push_element(vs, patch, uv);
                let b = self.elements.len() - 1;
                self.elements[b].twin = e;
                self.elements[e as usize].twin = b as u32;
            }
        }
        debug_assert_eq!(self.elements.len() - e1, e1 - e0);
        self.surfaces[bid as usize].patches = p1 as u32..self.patches.len() as u32;
    }

    /// Planar specular surfaces that act as windows into a virtual world
    /// for the preprocess (the paper's 3.12): mirrors (specular
    /// reflectance with a spread at most `max_spread`; both faces of a
    /// two-sided one) and
    /// filters (specular transmittance on a thin sheet: the world behind,
    /// unreflected). Facets of curved surfaces (shading normals off the
    /// plane) are not windows: a facet would reflect as a flat mirror,
    /// which the curved surface does not.
    pub fn mirror_surfaces(&self, max_spread: f32) -> Vec<MirrorSurface> {
        let mut out = Vec::new();
        for (i, s) in self.surfaces.iter().enumerate() {
            let m = &self.materials[s.material.0 as usize];
            let specular = m.ks.max_component() > 0.0 || m.tf.max_component() > 0.0;
            if !specular || self.is_curved(s) {
                continue;
            }
            if m.ks.max_component() > 0.0 && m.spread <= max_spread {
                out.push(MirrorSurface {
                    surface: i as u32,
                    point: s.point,
                    normal: s.normal,
                    patches: s.patches.clone(),
                    reflect: true,
                });
            }
            if m.tf.max_component() > 0.0 && m.thin && m.tspread <= max_spread {
                out.push(MirrorSurface {
                    surface: i as u32,
                    point: s.point,
                    normal: s.normal,
                    patches: s.patches.clone(),
                    reflect: false,
                });
            }
        }
        out
    }

    /// Whether any vertex of surface `s` has a shading normal off its plane.
    fn is_curved(&self, s: &Surface) -> bool {
        s.patches.clone().any(|p| {
            self.patches[p as usize].elements.clone().any(|e| {
                self.elements[e as usize]
                    .vertex_ids()
                    .iter()
                    .any(|&v| self.normals[v as usize].dot(s.normal) < 0.9999)
            })
        })
    }

    /// The vertex at `p` with shading normal `n`, shared with any earlier
    /// one of the same material and (nearly) the same normal there.
    fn vertex(&mut self, w: &mut Welder, p: Vec3, n: Vec3, material: MaterialId) -> u32 {
        let before = self.positions.len();
        let id = w.vertex(&mut self.positions, p, WeldClass::new(material, n));
        if self.positions.len() > before {
            self.normals.push(n);
        }
        id
    }

    fn push_patch(&mut self, corners: &[Vec3], surface: u32) -> u32 {
        let mut c = [Vec3::ZERO; 4];
        c[..corners.len()].copy_from_slice(corners);
        let normal = self.surfaces[surface as usize].normal;
        let first = self.elements.len() as u32;
        self.patches.push(Patch {
            corners: c,
            n_corners: corners.len() as u8,
            normal,
            area: math::polygon_area(corners),
            surface,
            elements: first..first,
        });
        self.patches.len() as u32 - 1
    }

    /// Adds an element to `patch`, with its corner UVs if it is textured.
    fn push_element(&mut self, vertices: [u32; 4], patch: u32, uv: Option<[Vec2; 4]>) {
        if uv.is_some() || !self.element_uvs.is_empty() {
            self.element_uvs.resize(self.elements.len(), None);
            self.element_uvs.push(uv);
        }
        let n = if vertices[3] == NO_VERTEX { 3 } else { 4 };
        let mut c = [Vec3::ZERO; 4];
        for k in 0..n {
            c[k] = self.positions[vertices[k] as usize];
        }
        let centre = c[..n].iter().copied().sum::<Vec3>() / n as f32;
        self.elements.push(Element {
            vertices,
            patch,
            area: math::polygon_area(&c[..n]),
            centre,
            twin: NO_TWIN,
        });
        self.patches[patch as usize].elements.end = self.elements.len() as u32;
    }

    fn mesh_quad(
        &mut self,
        piece: Corners<4>,
        surface: u32,
        s: Sizes,
        material: MaterialId,
        w: &mut Welder,
    ) {
        let (q, qn) = (piece.p, piece.n);
        let lu = (q[1] - q[0]).length().max((q[2] - q[3]).length());
        let lv = (q[3] - q[0]).length().max((q[2] - q[1]).length());
        let (pu, ku) = divisions(lu, s);
        let (pv, kv) = divisions(lv, s);
        let (nu, nv) = (pu * ku, pv * kv);
        let point = |i: u32, j: u32| {
            let (a, b) = (i as f32 / nu as f32, j as f32 / nv as f32);
            let lo = q[0] * (1.0 - a) + q[1] * a;
            let hi = q[3] * (1.0 - a) + q[2] * a;
            lo * (1.0 - b) + hi * b
        };
        let normal_at = |i: u32, j: u32| {
            let (a, b) = (i as f32 / nu as f32, j as f32 / nv as f32);
            let lo = qn[0] * (1.0 - a) + qn[1] * a;
            let hi = qn[3] * (1.0 - a) + qn[2] * a;
            (lo * (1.0 - b) + hi * b).normalize_or(qn[0])
        };
        let mut ids = vec![0u32; ((nu + 1) * (nv + 1)) as usize];
        for j in 0..=nv {
            for i in 0..=nu {
                ids[(j * (nu + 1) + i) as usize] =
                    self.vertex(w, point(i, j), normal_at(i, j), material);
            }
        }
        let id = |i: u32, j: u32| ids[(j * (nu + 1) + i) as usize];
        let uvs = |c: [(u32, u32); 4]| {
            piece.uv.map(|uv| {
                c.map(|(i, j)| texture::quad_uv(&uv, i as f32 / nu as f32, j as f32 / nv as f32))
            })
        };
        for pj in 0..pv {
            for pi in 0..pu {
                let (i0, j0) = (pi * ku, pj * kv);
                let corners = [
                    point(i0, j0),
                    point(i0 + ku, j0),
                    point(i0 + ku, j0 + kv),
                    point(i0, j0 + kv),
                ];
                let patch = self.push_patch(&corners, surface);
                for j in j0..j0 + kv {
                    for i in i0..i0 + ku {
                        let c = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)];
                        self.push_element(c.map(|(i, j)| id(i, j)), patch, uvs(c));
                    }
                }
            }
        }
    }

    fn mesh_triangle(
        &mut self,
        piece: Corners<3>,
        surface: u32,
        s: Sizes,
        material: MaterialId,
        w: &mut Welder,
    ) {
        let (t, tn) = (piece.p, piece.n);
        let l = (t[1] - t[0])
            .length()
            .max((t[2] - t[1]).length())
            .max((t[0] - t[2]).length());
        let (np, ke) = divisions(l, s);
        let n = np * ke;
        let point = |i: u32, j: u32| {
            let (a, b) = (i as f32 / n as f32, j as f32 / n as f32);
            t[0] * (1.0 - a - b).max(0.0) + t[1] * a + t[2] * b
        };
        let normal_at = |i: u32, j: u32| {
            let (a, b) = (i as f32 / n as f32, j as f32 / n as f32);
            (tn[0] * (1.0 - a - b).max(0.0) + tn[1] * a + tn[2] * b).normalize_or(tn[0])
        };
        let mut ids: HashMap<(u32, u32), u32> = HashMap::new();
        for j in 0..=n {
            for i in 0..=n - j {
                let v = self.vertex(w, point(i, j), normal_at(i, j), material);
                ids.insert((i, j), v);
            }
        }
        let id = |i: u32, j: u32| ids[&(i, j)];
        // Lattice corners of the "up" and "down" triangles at (i, j).
        let up = |i: u32, j: u32| [(i, j), (i + 1, j), (i, j + 1)];
        let down = |i: u32, j: u32| [(i + 1, j), (i + 1, j + 1), (i, j + 1)];
        let ids_of = |c: [(u32, u32); 3]| {
            let [a, b, d] = c.map(|(i, j)| id(i, j));
            [a, b, d, NO_VERTEX]
        };
        let uvs = |c: [(u32, u32); 3]| -> Option<[Vec2; 4]> {
            let uv = piece.uv?;
            let at = |(i, j): (u32, u32)| {
                texture::triangle_uv(&uv, i as f32 / n as f32, j as f32 / n as f32)
            };
            Some([at(c[0]), at(c[1]), at(c[2]), Vec2::ZERO])
        };
        let element = |m: &mut Mesh, c: [(u32, u32); 3], patch: u32| {
            m.push_element(ids_of(c), patch, uvs(c));
        };
        for cj in 0..np {
            for ci in 0..np - cj {
                let (i0, j0) = (ci * ke, cj * ke);
                // The coarse "up" triangle (ci, cj).
                let corners = [point(i0, j0), point(i0 + ke, j0), point(i0, j0 + ke)];
                let patch = self.push_patch(&corners, surface);
                for b in 0..ke {
                    for a in 0..ke - b {
                        element(self, up(i0 + a, j0 + b), patch);
                        if a + b + 1 < ke {
                            element(self, down(i0 + a, j0 + b), patch);
                        }
                    }
                }
                // The coarse "down" triangle (ci, cj), where it exists.
                if ci + cj + 1 < np {
                    let corners = [
                        point(i0 + ke, j0),
                        point(i0 + ke, j0 + ke),
                        point(i0, j0 + ke),
                    ];
                    let patch = self.push_patch(&corners, surface);
                    for b in 0..ke {
                        for a in 0..ke {
                            if a + b + 1 >= ke {
                                element(self, down(i0 + a, j0 + b), patch);
                            }
                            if a + b >= ke {
                                element(self, up(i0 + a, j0 + b), patch);
                            }
                        }
                    }
                }
            }
        }
    }
}

/// Patches along a length, and elements per patch along it.
fn divisions(length: f32, s: Sizes) -> (u32, u32) {
    let np = (length / s.patch).ceil().max(1.0) as u32;
    let ke = (length / np as f32 / s.element).ceil().max(1.0) as u32;
    (np, ke)
}

fn planned_elements(p: &Piece, s: Sizes) -> f64 {
    match p {
        Piece::Quad(Corners { p: q, .. }) => {
            let lu = (q[1] - q[0]).length().max((q[2] - q[3]).length());
            let lv = (q[3] - q[0]).length().max((q[2] - q[1]).length());
            let ((a, b), (c, d)) = (divisions_f(lu, s), divisions_f(lv, s));
            a * b * c * d
        }
        Piece::Tri(Corners { p: t, .. }) => {
            let l = (t[1] - t[0])
                .length()
                .max((t[2] - t[1]).length())
                .max((t[0] - t[2]).length());
            let (a, b) = divisions_f(l, s);
            (a * b) * (a * b)
        }
    }
}

/// As [`divisions`], in f64 so that absurd sizes do not overflow.
fn divisions_f(length: f32, s: Sizes) -> (f64, f64) {
    let np = (length as f64 / s.patch as f64).ceil().max(1.0);
    let ke = (length as f64 / np / s.element as f64).ceil().max(1.0);
    (np, ke)
}

/// Splits a polygon into convex planar quads and triangles, each corner
/// with its shading normal and (when `uvs` is given) its UV.
fn split_into_pieces(
    vs: &[Vec3],
    ns: &[Vec3],
    uvs: Option<&Vec<Vec2>>,
    normal: Vec3,
) -> Vec<Piece> {
    let tri = |a: usize, b: usize, c: usize| {
        Piece::Tri(Corners {
            p: [vs[a], vs[b], vs[c]],
            n: [ns[a], ns[b], ns[c]],
            uv: uvs.map(|uv| [uv[a], uv[b], uv[c]]),
        })
    };
    if vs.len() == 3 {
        return vec![tri(0, 1, 2)];
    }
    let flat_convex = math::is_convex(vs, normal) && math::non_planarity(vs, normal) < 1e-5;
    if vs.len() == 4 && flat_convex {
        return vec![Piece::Quad(Corners {
            p: [vs[0], vs[1], vs[2], vs[3]],
            n: [ns[0], ns[1], ns[2], ns[3]],
            uv: uvs.map(|uv| [uv[0], uv[1], uv[2], uv[3]]),
        })];
    }
    if vs.len() > 4 && flat_convex {
        // A fan from the centroid keeps the triangles well shaped (a
        // polygonal disk becomes pie slices, not slivers).
        let c = math::polygon_centroid(vs);
        let nc = ns.iter().copied().sum::<Vec3>().normalize_or(normal);
        let uc = uvs.map(|uv| texture::uv_of_point(vs, uv, c, normal));
        let m = vs.len();
        return (0..m)
            .map(|k| {
                let j = (k + 1) % m;
                Piece::Tri(Corners {
                    p: [c, vs[k], vs[j]],
                    n: [nc, ns[k], ns[j]],
                    uv: uvs.zip(uc).map(|(uv, uc)| [uc, uv[k], uv[j]]),
                })
            })
            .collect();
    }
    math::triangulate(vs, normal)
        .into_iter()
        .filter(|&[a, b, c]| math::polygon_area(&[vs[a], vs[b], vs[c]]) > 0.0)
        .map(|[a, b, c]| tri(a, b, c))
        .collect()
}

/// Vertices are shared between polygons of the same material facing the same
/// way.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
struct WeldClass {
    material: u32,
    normal: [i32; 3],
}

impl WeldClass {
    fn new(material: MaterialId, n: Vec3) -> WeldClass {
        let q = |v: f32| (v * 1000.0).round() as i32;
        WeldClass {
            material: material.0,
            normal: [q(n.x), q(n.y), q(n.z)],
        }
    }
}

#[derive(Debug, Clone)]
struct Welder {
    step: f32,
    map: HashMap<(WeldClass, [i64; 3]), u32>,
}

impl Welder {
    fn empty() -> Welder {
        Welder::new(1.0)
    }

    fn new(diagonal: f32) -> Welder {
        Welder {
            step: (diagonal * 1e-6).max(f32::MIN_POSITIVE),
            map: HashMap::new(),
        }
    }

    fn key(&self, p: Vec3, class: WeldClass) -> (WeldClass, [i64; 3]) {
        let q = |v: f32| (v / self.step).round() as i64;
        (class, [q(p.x), q(p.y), q(p.z)])
    }

    /// The vertex already at `p`, if any.
    fn find(&self, p: Vec3, class: WeldClass) -> Option<u32> {
        self.map.get(&self.key(p, class)).copied()
    }

    fn vertex(&mut self, positions: &mut Vec<Vec3>, p: Vec3, class: WeldClass) -> u32 {
        let key = self.key(p, class);
        *self.map.entry(key).or_insert_with(|| {
            positions.push(p);
            positions.len() as u32 - 1
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::color::Rgb;
    use crate::error::Location;
    use crate::scene::{Object, ObjectMeshing, Polygon};

    fn scene_of(polys: &[Vec<Vec3>], two_sided: bool) -> Scene {
        let mut s = Scene::new();
        let mut m = Material::diffuse("m", Rgb::splat(0.5));
        m.two_sided = two_sided;
        let mid = s.add_material(m);
        let oid = s.add_object(Object {
            name: "o".into(),
            meshing: ObjectMeshing::default(),
            source: Location::file("t"),
        });
        for p in polys {
            s.add_polygon(Polygon {
                vertices: p.clone(),
                normals: None,
                uvs: None,
                material: mid,
                object: oid,
                source: Location::file("t"),
            });
        }
        s
    }

    fn check_areas(mesh: &Mesh, scene: &Scene) {
        for p in mesh.patches() {
            let sum: f64 = mesh.elements()[p.elements.start as usize..p.elements.end as usize]
                .iter()
                .map(|e| e.area)
                .sum();
            assert!((sum - p.area).abs() < 1e-4 * p.area, "{sum} vs {}", p.area);
        }
        for (k, s) in mesh.surfaces().iter().enumerate() {
            let sum: f64 = mesh
                .patches()
                .iter()
                .filter(|p| p.surface as usize == k)
                .map(|p| p.area)
                .sum();
            let a = math::polygon_area(&scene.polygons()[s.polygon].vertices);
            assert!((sum - a).abs() < 1e-4 * a, "{sum} vs {a}");
        }
    }

    #[test]
    fn quads_and_triangles_tile_their_polygons() {
        let quad = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(3.0, 0.0, 0.0),
            Vec3::new(2.5, 2.0, 0.0),
            Vec3::new(0.5, 2.0, 0.0),
        ];
        let tri = vec![
            Vec3::new(0.0, 0.0, 1.0),
            Vec3::new(2.0, 0.0, 1.0),
            Vec3::new(0.0, 3.0, 1.0),
        ];
        let lshape = vec![
            Vec3::new(0.0, 0.0, 2.0),
            Vec3::new(2.0, 0.0, 2.0),
            Vec3::new(2.0, 1.0, 2.0),
            Vec3::new(1.0, 1.0, 2.0),
            Vec3::new(1.0, 2.0, 2.0),
            Vec3::new(0.0, 2.0, 2.0),
        ];
        let scene = scene_of(&[quad, tri, lshape], false);
        let settings = MeshSettings {
            max_patch_size: Some(1.0),
            max_element_size: Some(0.3),
            ..Default::default()
        };
        let mesh = Mesh::build(&scene, &settings).unwrap();
        check_areas(&mesh, &scene);
        for e in mesh.elements() {
            let vs: Vec<Vec3> = e
                .vertex_ids()
                .iter()
                .map(|&v| mesh.positions()[v as usize])
                .collect();
            for k in 0..vs.len() {
                assert!(
                    (vs[k] - vs[(k + 1) % vs.len()]).length() <= 0.3 * 1.0001 + 1e-6
                        || vs.len() == 3
                );
            }
            let n = math::polygon_normal(&vs).unwrap();
            assert!(
                n.dot(Vec3::Z) > 0.999,
                "elements keep the polygon's orientation"
            );
        }
        // Elements share vertices: a 4x4 lattice of a quad has 25 vertices, not 64.
        assert!(mesh.n_vertices() < mesh.elements().len() * 3);
    }

    #[test]
    fn two_sided_polygons_get_two_opposite_surfaces() {
        let quad = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        ];
        let scene = scene_of(&[quad], true);
        let mesh = Mesh::build(&scene, &MeshSettings::default()).unwrap();
        assert_eq!(mesh.surfaces().len(), 2);
        assert!((mesh.surfaces()[0].normal + mesh.surfaces()[1].normal).length() < 1e-6);
        assert!(mesh.surfaces()[1].is_back);
        check_areas(&mesh, &scene);
        // Every element has a twin on the other face, at the same place.
        for (e, el) in mesh.elements().iter().enumerate() {
            let t = &mesh.elements()[el.twin as usize];
            assert_eq!(t.twin as usize, e);
            assert!((t.centre - el.centre).length() < 1e-6);
            assert!((t.area - el.area).abs() < 1e-9);
            let n = mesh.surface_of(e).normal;
            assert!((mesh.surface_of(el.twin as usize).normal + n).length() < 1e-6);
        }
    }

    #[test]
    fn absurd_element_counts_are_refused() {
        let quad = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        ];
        let scene = scene_of(&[quad], false);
        let settings = MeshSettings {
            max_patch_size: None,
            max_element_size: Some(1e-6),
            ..Default::default()
        };
        let e = Mesh::build(&scene, &settings).unwrap_err().to_string();
        assert!(e.contains("elements"), "{e}");
    }
}
