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
//!
//! This file holds the mesh's vocabulary (surfaces, patches, elements), its
//! accessors and [`Mesh::build`], which runs the stages kept in submodules:
//! `pieces` (a polygon into convex planar pieces), `lattice` (a piece into
//! patches and elements), `weld` (shared vertices), `twins` (the back faces
//! of two-sided polygons), `windows` (mirrors and filters for 3.12),
//! `texture` (UVs and mean reflectances) and `subdivide` (adaptive
//! refinement).

mod lattice;
pub mod light_uv;
mod pieces;
pub mod subdivide;
mod texture;
mod twins;
mod weld;
mod windows;

use std::ops::Range;

use serde::{Deserialize, Serialize};

use crate::base::error::{Error, Result};
use crate::base::math::{self, Vec3};
use crate::scene::light::Lights;
use crate::scene::material::Material;
use crate::scene::settings::{
    MeshSettings, DEFAULT_ELEMENT_DIVISOR, DEFAULT_PATCH_DIVISOR, MAX_ELEMENTS,
};
use crate::scene::texture::Vec2;
use crate::scene::{MaterialId, ObjectId, Scene};
use lattice::{planned_elements, Sizes};
use pieces::{polygon_pieces, Piece};
use weld::{WeldClass, Welder};
pub use windows::MirrorSurface;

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
    /// The scene's length unit (`[units]`), for the lighting analysis.
    #[serde(default)]
    units: crate::scene::units::Units,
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
    /// Each surface's light-map UVs from the input (`TEXCOORD_1`); empty
    /// when the input has none ([`Mesh::light_uv`]).
    #[serde(default)]
    light_uvs: Vec<Option<light_uv::LightUv>>,
    #[serde(default)]
    light_uv_input: light_uv::LightUvInput,
    /// The mean reflectance of each textured element ([`Mesh::reflectance`]);
    /// empty when no element is textured.
    #[serde(default)]
    element_reflectance: Vec<crate::base::color::Rgb>,
    /// The area-weighted mean reflectance of the textured elements about
    /// each vertex ([`Mesh::vertex_reflectance`]); empty when no element is
    /// textured.
    #[serde(default)]
    vertex_reflectance: Vec<crate::base::color::Rgb>,
    /// Its inverse per band (0 where the mean is 0), for the display.
    #[serde(default)]
    vertex_inv_reflectance: Vec<crate::base::color::Rgb>,
}

/// A polygon's surface, the pieces it is cut into and their sizes: what
/// [`Mesh::build`] meshes.
type Planned = (Surface, Vec<Piece>, Sizes);

/// Every polygon of `scene` as its surface, its pieces and its sizes (the
/// object's, else the defaults), with the number of elements they will
/// make: planned first so an oversized mesh is refused before it is built.
fn plan(scene: &Scene, default_patch: f32, default_element: f32) -> Result<(Vec<Planned>, f64)> {
    let mut pieces: Vec<Planned> = Vec::new();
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
        let ps = polygon_pieces(poly, material, normal);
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
    Ok((pieces, planned))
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
        let (pieces, planned) = plan(scene, default_patch, default_element)?;
        if planned > MAX_ELEMENTS as f64 {
            return Err(Error::setting(
                "max_element_size",
                format!("{default_element}"),
                format!(
                    "would make about {planned:.0} elements, more than the limit of {MAX_ELEMENTS}; use a larger size"
                ),
            ));
        }
        let mut mesh = Mesh::empty(scene, diagonal, planned as usize);
        let mut welder = Welder::new(diagonal);
        for (surface, ps, sizes) in pieces {
            mesh.mesh_surface(surface, ps, sizes, &mut welder);
        }
        mesh.welder = welder;
        (mesh.light_uvs, mesh.light_uv_input) = light_uv::maps(scene, &mesh.surfaces);
        mesh.update_reflectances(None);
        Ok(mesh)
    }

    /// A mesh of `scene`'s materials, lights and objects with no surface
    /// yet, room made for about `elements` elements.
    fn empty(scene: &Scene, diagonal: f32, elements: usize) -> Mesh {
        Mesh {
            positions: Vec::new(),
            normals: Vec::new(),
            surfaces: Vec::new(),
            patches: Vec::new(),
            elements: Vec::with_capacity(elements),
            materials: scene.materials().to_vec(),
            lights: scene.lights().clone(),
            units: scene.units(),
            object_names: scene.objects().iter().map(|o| o.name.clone()).collect(),
            diagonal,
            welder: Welder::new(diagonal),
            hanging: Vec::new(),
            element_uvs: Vec::new(),
            light_uvs: Vec::new(),
            light_uv_input: light_uv::LightUvInput::default(),
            element_reflectance: Vec::new(),
            vertex_reflectance: Vec::new(),
            vertex_inv_reflectance: Vec::new(),
        }
    }

    /// Adds one surface: its pieces' patches and elements, then its back
    /// twin when two-sided.
    fn mesh_surface(
        &mut self,
        surface: Surface,
        ps: Vec<Piece>,
        sizes: Sizes,
        welder: &mut Welder,
    ) {
        let sid = self.surfaces.len() as u32;
        let material = surface.material;
        let two_sided = surface.two_sided;
        self.surfaces.push(surface);
        let (p0, e0) = (self.patches.len(), self.elements.len());
        for p in ps {
            match p {
                Piece::Quad(q) => self.mesh_quad(q, sid, sizes, material, welder),
                Piece::Tri(t) => self.mesh_triangle(t, sid, sizes, material, welder),
            }
        }
        self.surfaces[sid as usize].patches = p0 as u32..self.patches.len() as u32;
        if two_sided {
            self.add_back_twin(sid, p0, e0, welder);
        }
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
    /// The scene's length unit.
    pub fn units(&self) -> crate::scene::units::Units {
        self.units
    }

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
    pub fn emitted_radiosity(&self, e: usize) -> crate::base::color::Rgb {
        if self.surface_of(e).is_back {
            crate::base::color::Rgb::BLACK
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
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::color::Rgb;
    use crate::base::error::Location;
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
                light_uvs: None,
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
