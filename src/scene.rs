//! The scene: polygons with materials, grouped into named objects, plus the
//! optional camera and settings that came with it.
//!
//! Loaders (`obj`, `mtl`, `file`, `gltf`) each build one [`Scene`] (the
//! `Scene::load_*` constructors live with their format, so this module uses
//! none of its loaders); the scene is validated as a whole ([`Scene::validate`]) and every problem is reported
//! with its file and line. The scene knows nothing of meshing or radiosity.

pub mod camera;
pub mod file;
pub mod gltf;
pub mod input;
pub mod light;
mod lights_file;
pub mod lobe;
pub mod material;
pub mod mtl;
pub mod obj;
pub mod photometry;
pub mod repair;
pub mod settings;
pub mod site;
pub mod texture;
pub mod units;
pub mod weather;

use crate::base::error::{Error, Location, Result};
use crate::base::math::{self, Vec3};
use crate::scene::light::Lights;
use crate::scene::material::Material;
use crate::scene::texture::Vec2;
use crate::scene::units::Units;

/// Coordinates beyond this magnitude are refused as absurd (f32 geometry
/// loses all precision long before it overflows).
pub const MAX_COORDINATE: f32 = 1e9;

#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
)]
pub struct MaterialId(pub u32);

#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
)]
pub struct ObjectId(pub u32);

/// Meshing sizes for one object; `None` falls back to the global setting.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ObjectMeshing {
    pub max_patch_size: Option<f32>,
    pub max_element_size: Option<f32>,
}

/// A named group of polygons (an OBJ `o`/`g`, a TOML object or primitive).
#[derive(Debug, Clone)]
pub struct Object {
    pub name: String,
    pub meshing: ObjectMeshing,
    /// Where it was defined (for error messages).
    pub source: Location,
}

/// One planar input polygon, counter-clockwise seen from its front.
#[derive(Debug, Clone)]
pub struct Polygon {
    pub vertices: Vec<Vec3>,
    /// Per-corner shading normals, when the file gives them.
    pub normals: Option<Vec<Vec3>>,
    /// Per-corner texture coordinates (see [`crate::scene::texture`] for the
    /// convention), when the file gives them.
    pub uvs: Option<Vec<Vec2>>,
    /// Per-corner light-map coordinates (glTF `TEXCOORD_1`, in [0, 1] with
    /// (0, 0) the image's top-left), when the file gives them: `twopass
    /// bake` keeps them as its atlas (`mesh::light_uv`).
    pub light_uvs: Option<Vec<Vec2>>,
    pub material: MaterialId,
    pub object: ObjectId,
    /// Where it was defined (file and line of the face).
    pub source: Location,
}

/// A whole scene, ready to be meshed.
#[derive(Debug, Clone, Default)]
pub struct Scene {
    polygons: Vec<Polygon>,
    materials: Vec<Material>,
    objects: Vec<Object>,
    lights: Lights,
    units: Units,
    site: Option<crate::scene::site::SiteSpec>,
    warnings: Vec<String>,
}

impl Scene {
    pub fn new() -> Scene {
        Scene::default()
    }

    pub fn polygons(&self) -> &[Polygon] {
        &self.polygons
    }
    pub fn materials(&self) -> &[Material] {
        &self.materials
    }
    pub fn objects(&self) -> &[Object] {
        &self.objects
    }
    pub fn material(&self, id: MaterialId) -> &Material {
        &self.materials[id.0 as usize]
    }
    pub fn object(&self, id: ObjectId) -> &Object {
        &self.objects[id.0 as usize]
    }
    /// The sky, suns and point lights (lights that are not polygons).
    pub fn lights(&self) -> &Lights {
        &self.lights
    }
    /// The scene lit by a CIE overcast sky of zenith radiance `zenith`
    /// alone, for the daylight factor: every light source and every
    /// surface's emission off; the geometry (ground, obstructions) and its
    /// reflectances stay.
    pub fn daylight_only(&mut self, zenith: crate::base::color::Rgb) {
        self.lights.retain(|_| false);
        self.lights.sky = Some(crate::scene::light::Sky {
            model: crate::scene::light::SkyModel::CieOvercast { zenith },
            up: Vec3::Y,
        });
        for m in &mut self.materials {
            m.emission = crate::base::color::Rgb::BLACK;
        }
    }

    /// The length unit lux and cd/m2 are per (`[units]`; metres by default).
    pub fn units(&self) -> Units {
        self.units
    }
    pub fn set_units(&mut self, units: Units) {
        self.units = units;
    }
    /// The `[site]` table, if the scene file has one.
    pub fn site(&self) -> Option<&crate::scene::site::SiteSpec> {
        self.site.as_ref()
    }
    pub fn set_site(&mut self, site: Option<crate::scene::site::SiteSpec>) {
        self.site = site;
    }
    pub fn lights_mut(&mut self) -> &mut Lights {
        &mut self.lights
    }
    /// Non-fatal problems met while loading (unknown statements, ...).
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    pub fn add_material(&mut self, m: Material) -> MaterialId {
        self.materials.push(m);
        MaterialId(self.materials.len() as u32 - 1)
    }

    pub fn find_material(&self, name: &str) -> Option<MaterialId> {
        self.materials
            .iter()
            .position(|m| m.name == name)
            .map(|i| MaterialId(i as u32))
    }

    pub fn add_object(&mut self, o: Object) -> ObjectId {
        self.objects.push(o);
        ObjectId(self.objects.len() as u32 - 1)
    }

    pub fn object_mut(&mut self, id: ObjectId) -> &mut Object {
        &mut self.objects[id.0 as usize]
    }

    pub fn add_polygon(&mut self, p: Polygon) {
        self.polygons.push(p);
    }

    pub fn warn(&mut self, w: impl Into<String>) {
        self.warnings.push(w.into());
    }

    /// Gives every polygon the one material `m` (a scene file's override of
    /// an OBJ's own materials).
    pub fn use_only_material(&mut self, m: Material) {
        self.materials = vec![m];
        for p in &mut self.polygons {
            p.material = MaterialId(0);
        }
    }

    /// Appends another scene (materials and objects renumbered).
    pub fn merge(&mut self, other: Scene) {
        let m0 = self.materials.len() as u32;
        let o0 = self.objects.len() as u32;
        self.materials.extend(other.materials);
        self.objects.extend(other.objects);
        self.warnings.extend(other.warnings);
        self.lights.extend(other.lights);
        if other.site.is_some() {
            self.site = other.site;
        }
        for mut p in other.polygons {
            p.material = MaterialId(p.material.0 + m0);
            p.object = ObjectId(p.object.0 + o0);
            self.polygons.push(p);
        }
    }

    /// Axis-aligned bounds of all polygons.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        math::bounds(
            self.polygons
                .iter()
                .flat_map(|p| p.vertices.iter().copied()),
        )
    }

    /// Length of the bounding box's diagonal (the scene's scale).
    pub fn diagonal(&self) -> f32 {
        let (lo, hi) = self.bounds();
        if self.polygons.is_empty() {
            0.0
        } else {
            (hi - lo).length()
        }
    }

    /// Checks the whole scene and reports every problem with its location:
    /// non-finite or absurd coordinates, degenerate polygons, invalid
    /// materials, an empty scene. The OBJ loader has already repaired what
    /// real exports get wrong (zero-area faces, bad vertex normals, ...; see
    /// [`obj`]), so a degenerate polygon here is one a user wrote (a scene
    /// file's primitive) or a program built.
    pub fn validate(&self) -> Result<()> {
        let mut errors = Vec::new();
        if self.polygons.is_empty() {
            errors.push(Error::invalid(
                Location::file(""),
                "the scene has no polygons",
            ));
        }
        for m in &self.materials {
            for p in m.problems() {
                errors.push(Error::invalid(Location::file(""), p));
            }
        }
        for p in &self.polygons {
            if let Some(msg) = polygon_problem(p) {
                errors.push(Error::invalid(p.source.clone(), msg));
            }
            if errors.len() >= 20 {
                errors.push(Error::invalid(
                    Location::file(""),
                    "(more problems not listed)",
                ));
                break;
            }
        }
        match Error::collect(errors) {
            None => Ok(()),
            Some(e) => Err(e),
        }
    }

    /// Total area of all polygons.
    pub fn total_area(&self) -> f64 {
        self.polygons
            .iter()
            .map(|p| math::polygon_area(&p.vertices))
            .sum()
    }
}

fn polygon_problem(p: &Polygon) -> Option<String> {
    if p.vertices.len() < 3 {
        return Some(format!(
            "polygon has {} vertices; at least 3 are needed",
            p.vertices.len()
        ));
    }
    if let Some(v) = p.vertices.iter().find(|v| !v.is_finite()) {
        return Some(format!("vertex {v} is not a finite number"));
    }
    if let Some(v) = p
        .vertices
        .iter()
        .find(|v| v.abs().max_element() > MAX_COORDINATE)
    {
        return Some(format!(
            "vertex {v} is absurdly large (|coordinate| > {MAX_COORDINATE:e})"
        ));
    }
    if let Some(ns) = &p.normals {
        if ns.iter().any(|n| !n.is_finite() || n.length() == 0.0) {
            return Some("a vertex normal is zero or not finite".into());
        }
    }
    if math::polygon_normal(&p.vertices).is_none() {
        return Some("polygon is degenerate (zero area)".into());
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::color::Rgb;

    fn tri(scene: &mut Scene, vs: [[f32; 3]; 3]) {
        let m = scene.add_material(Material::diffuse("m", Rgb::splat(0.5)));
        let o = scene.add_object(Object {
            name: "o".into(),
            meshing: ObjectMeshing::default(),
            source: Location::file("t"),
        });
        scene.add_polygon(Polygon {
            vertices: vs.iter().map(|v| Vec3::from(*v)).collect(),
            normals: None,
            uvs: None,
            light_uvs: None,
            material: m,
            object: o,
            source: Location::line("t.obj", 7),
        });
    }

    /// Validation itself still refuses degenerate polygons (scene-file
    /// primitives, scenes built in code); OBJ faces are repaired before it
    /// (`tests/repair.rs`).
    #[test]
    fn degenerate_and_non_finite_polygons_are_reported_with_their_line() {
        let mut s = Scene::new();
        tri(&mut s, [[0.0; 3], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]]);
        let e = s.validate().unwrap_err().to_string();
        assert!(e.contains("t.obj:7") && e.contains("degenerate"), "{e}");
        let mut s = Scene::new();
        tri(&mut s, [[0.0; 3], [f32::NAN, 0.0, 0.0], [0.0, 1.0, 0.0]]);
        assert!(s.validate().unwrap_err().to_string().contains("finite"));
        let mut s = Scene::new();
        tri(&mut s, [[0.0; 3], [1e20, 0.0, 0.0], [0.0, 1.0, 0.0]]);
        assert!(s.validate().unwrap_err().to_string().contains("absurd"));
        let mut s = Scene::new();
        tri(&mut s, [[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
        assert!(s.validate().is_ok());
        assert!(Scene::new().validate().is_err());
    }
}
