//! Surface-to-surface view factors between the named objects of a scene, as
//! radiative heat-transfer engineers use them (the job of NIST's View3D),
//! computed with the renderer's own hemi-cube.
//!
//! `F[i][j]` is the fraction of the diffuse power leaving surface `i` from
//! its front side that arrives directly at surface `j`:
//! the area average over `i`'s elements of the hemi-cube factors from each
//! element's centre to `j`'s polygons. Accuracy is set by the hemi-cube
//! resolution and by how finely each polygon is divided into elements (the
//! emitter side of the average); see `tests/formfactors.rs` for the errors
//! these give on the closed-form cases.

use serde::Serialize;

use crate::error::{Error, Result};
use crate::math;
use crate::mesh::Mesh;
use crate::progress::Progress;
use crate::radiosity::FormFactors;
use crate::scene::{ObjectId, Scene};
use crate::settings::{HemicubeSettings, MeshSettings, Mode};

/// Accuracy settings of a view-factor computation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViewFactorSettings {
    /// Hemi-cube resolution (even, 4..=4096). Default 256.
    pub resolution: u32,
    /// Elements across each object's largest bounding-box side (1..=1024).
    /// Default 24.
    pub subdivisions: u32,
    /// Seed of the hemi-cube rotations.
    pub seed: u64,
}

impl Default for ViewFactorSettings {
    fn default() -> Self {
        ViewFactorSettings {
            resolution: 256,
            subdivisions: 24,
            seed: 0,
        }
    }
}

/// One surface of the result.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct SurfaceArea {
    pub name: String,
    pub area: f64,
}

/// The view-factor matrix.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ViewFactors {
    pub surfaces: Vec<SurfaceArea>,
    #[serde(rename = "F")]
    pub f: Vec<Vec<f64>>,
}

impl ViewFactors {
    /// Index of a surface by name.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.surfaces.iter().position(|s| s.name == name)
    }

    /// `F[from -> to]` by names.
    pub fn get(&self, from: &str, to: &str) -> Option<f64> {
        Some(self.f[self.index(from)?][self.index(to)?])
    }

    /// CSV: a header row of names, then one row per surface.
    pub fn to_csv(&self) -> String {
        let esc = |s: &str| {
            if s.contains([',', '"', '\n']) {
                format!("\"{}\"", s.replace('"', "\"\""))
            } else {
                s.to_string()
            }
        };
        let mut out = String::from("from\\to,area");
        for s in &self.surfaces {
            out.push(',');
            out.push_str(&esc(&s.name));
        }
        out.push('\n');
        for (i, s) in self.surfaces.iter().enumerate() {
            out.push_str(&format!("{},{}", esc(&s.name), s.area));
            for f in &self.f[i] {
                out.push_str(&format!(",{f}"));
            }
            out.push('\n');
        }
        out
    }
}

/// Computes the view factors between the scene's objects.
pub fn compute(
    scene: &Scene,
    settings: &ViewFactorSettings,
    progress: &dyn Progress,
) -> Result<ViewFactors> {
    if !(1..=1024).contains(&settings.subdivisions) {
        return Err(Error::setting(
            "subdivisions",
            settings.subdivisions,
            "must lie in 1..=1024",
        ));
    }
    // View factors are direct: no paths through mirrors.
    let hemicube = HemicubeSettings {
        resolution: settings.resolution,
        rotate: true,
        seed: settings.seed,
        mirror_depth: 0,
        mirror_spread: 0.0,
    };
    hemicube.validate()?;
    // One patch per polygon; elements of each object sized so that
    // `subdivisions` of them span the object's largest bounding-box side
    // (a tessellated sphere's facets are divided by the sphere's size, not
    // each by its own).
    let mut scene = scene.clone();
    let n_objects = scene.objects().len();
    let mut lo = vec![math::Vec3::splat(f32::INFINITY); n_objects];
    let mut hi = vec![math::Vec3::splat(f32::NEG_INFINITY); n_objects];
    for p in scene.polygons() {
        let (a, b) = math::bounds(p.vertices.iter().copied());
        let o = p.object.0 as usize;
        lo[o] = lo[o].min(a);
        hi[o] = hi[o].max(b);
    }
    let longest: Vec<f32> = lo
        .iter()
        .zip(&hi)
        .map(|(a, b)| (*b - *a).max_element())
        .collect();
    for (i, l) in longest.iter().enumerate() {
        let m = &mut scene.object_mut(ObjectId(i as u32)).meshing;
        m.max_patch_size = Some(f32::MAX);
        m.max_element_size = Some((l / settings.subdivisions as f32).max(f32::MIN_POSITIVE));
    }
    let mesh = Mesh::build(&scene, &MeshSettings::default())?;
    let ff = FormFactors::compute(&mesh, &hemicube, Mode::Diffuse, progress);
    let n = scene.objects().len();
    let mut f = vec![vec![0f64; n]; n];
    let mut area = vec![0f64; n];
    let patch_object: Vec<usize> = mesh
        .patches()
        .iter()
        .map(|p| mesh.surfaces()[p.surface as usize].object.0 as usize)
        .collect();
    for (e, el) in mesh.elements().iter().enumerate() {
        let s = mesh.surface_of(e);
        if s.is_back {
            continue;
        }
        let i = s.object.0 as usize;
        area[i] += el.area;
        for &(p, v) in ff.row(e) {
            f[i][patch_object[p as usize]] += el.area * v as f64;
        }
    }
    for i in 0..n {
        if area[i] > 0.0 {
            for v in &mut f[i] {
                *v /= area[i];
            }
        }
    }
    let surfaces = scene
        .objects()
        .iter()
        .zip(&area)
        .map(|(o, &a)| SurfaceArea {
            name: o.name.clone(),
            area: a,
        })
        .collect();
    Ok(ViewFactors { surfaces, f })
}
