//! Surface-to-surface view factors between the named objects of a scene, as
//! radiative heat-transfer engineers use them (the job of NIST's View3D).
//!
//! `F[i][j]` is the fraction of the diffuse power leaving surface `i` from
//! its front side that arrives directly at surface `j`. Two accuracies:
//!
//! - [`Accuracy::Hemicube`] (default): the area average over `i`'s elements
//!   of the hemi-cube factors from each element's centre to `j`'s polygons.
//!   Accuracy is set by the hemi-cube resolution and by how finely each
//!   polygon is divided into elements; see `tests/formfactors.rs` for the
//!   errors these give on the closed-form cases. Both directions of a pair
//!   are estimated; the output is made reciprocal by the rule of
//!   [`RECIPROCITY_RULE`].
//! - [`Accuracy::Exact`]: area integration of Lambert's exact contour
//!   integral with adaptive subdivision and ray-cast obstruction
//!   ([`exact`]); each pair is integrated once, so reciprocity holds by
//!   construction.
//!
//! Either way the result reports each row's closure (sum of F) and the
//! largest reciprocity correction made.

pub mod exact;
mod shadow;

use serde::Serialize;

use crate::visibility::accel::Bvh;

use crate::base::error::{Error, Result};
use crate::base::math;
use crate::base::progress::Progress;
use crate::mesh::Mesh;
use crate::radiosity::hemicube::FormFactors;
use crate::scene::settings::{HemicubeSettings, MeshSettings, Mode};
use crate::scene::{ObjectId, Scene};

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
    /// Hemi-cube estimates or exact integration.
    pub accuracy: Accuracy,
}

/// How view factors are computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Accuracy {
    /// Hemi-cubes at element centres (fast; about 1 % on moderate cases).
    #[default]
    Hemicube,
    /// Exact contour integrals, adaptively area-integrated (about 1e-5).
    Exact,
}

/// The rule that makes hemi-cube factors reciprocal.
pub const RECIPROCITY_RULE: &str = "for each pair, the factor from the smaller surface is kept (the \
larger factor: its hemi-cubes see the other surface over more pixels, the smaller relative error) \
and the other is set to A_i F_ij / A_j; for equal areas both become the mean of A_i F_ij and A_j F_ji";

impl Default for ViewFactorSettings {
    fn default() -> Self {
        ViewFactorSettings {
            resolution: 256,
            subdivisions: 24,
            seed: 0,
            accuracy: Accuracy::Hemicube,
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
    /// Each row's sum of F (1 for a surface inside a closed enclosure).
    pub closure: Vec<f64>,
    pub accuracy: Accuracy,
    pub reciprocity: Reciprocity,
}

/// What making the matrix reciprocal changed.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Reciprocity {
    pub rule: String,
    /// The largest relative change of a factor,
    /// `|A_i F_ij - A_j F_ji| / max(A_i F_ij, A_j F_ji)` before correction
    /// (0 in exact mode, where each pair is integrated once).
    pub max_correction: f64,
    /// The pair (`from`, `to`: the factor that was changed) where it was largest.
    pub pair: Option<(String, String)>,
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
        out.push_str(",closure\n");
        for (i, s) in self.surfaces.iter().enumerate() {
            out.push_str(&format!("{},{}", esc(&s.name), s.area));
            for f in &self.f[i] {
                out.push_str(&format!(",{f}"));
            }
            out.push_str(&format!(",{}\n", self.closure[i]));
        }
        out.push_str(&format!("# {}\n", self.summary()));
        out
    }

    /// One line: the mode, the closure range and the largest reciprocity
    /// correction.
    pub fn summary(&self) -> String {
        let lo = self.closure.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = self
            .closure
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max);
        let pair = match &self.reciprocity.pair {
            Some((a, b)) => format!(" ({a} -> {b})"),
            None => String::new(),
        };
        let mode = match self.accuracy {
            Accuracy::Hemicube => "hemicube",
            Accuracy::Exact => "exact",
        };
        format!(
            "accuracy {mode}; row sums {lo:.6}..{hi:.6}; largest reciprocity correction {:.3e}{pair}",
            self.reciprocity.max_correction
        )
    }
}

/// Computes the view factors between the scene's objects.
pub fn compute(
    scene: &Scene,
    settings: &ViewFactorSettings,
    progress: &dyn Progress,
) -> Result<ViewFactors> {
    let (area, f, reciprocity) = match settings.accuracy {
        Accuracy::Hemicube => {
            let (area, mut f) = hemicube(scene, settings, progress)?;
            let r = make_reciprocal(&area, &mut f);
            (area, f, r)
        }
        Accuracy::Exact => {
            let (area, f) = exact_factors(scene, progress);
            let r = (
                0.0,
                None,
                "exact mode: each pair's A_i F_ij = A_j F_ji is integrated once".to_string(),
            );
            (area, f, r)
        }
    };
    let names: Vec<String> = scene.objects().iter().map(|o| o.name.clone()).collect();
    let surfaces = names
        .iter()
        .zip(&area)
        .map(|(n, &a)| SurfaceArea {
            name: n.clone(),
            area: a,
        })
        .collect();
    let closure = f.iter().map(|row| row.iter().sum()).collect();
    let (max_correction, pair, rule) = reciprocity;
    Ok(ViewFactors {
        surfaces,
        f,
        closure,
        accuracy: settings.accuracy,
        reciprocity: Reciprocity {
            rule,
            max_correction,
            pair: pair.map(|(i, j): (usize, usize)| (names[i].clone(), names[j].clone())),
        },
    })
}

/// Applies [`RECIPROCITY_RULE`]; returns the largest relative correction,
/// the factor it changed and the rule.
fn make_reciprocal(area: &[f64], f: &mut [Vec<f64>]) -> (f64, Option<(usize, usize)>, String) {
    let n = area.len();
    let (mut worst, mut at) = (0.0, None);
    for i in 0..n {
        for j in i + 1..n {
            let (gi, gj) = (area[i] * f[i][j], area[j] * f[j][i]);
            if gi.max(gj) <= 0.0 || area[i] <= 0.0 || area[j] <= 0.0 {
                continue;
            }
            let c = (gi - gj).abs() / gi.max(gj);
            // Keep the factor from the smaller surface (equal areas: the mean).
            let same = (area[i] - area[j]).abs() <= 1e-9 * area[i].max(area[j]);
            let (g, changed) = if same {
                ((gi + gj) / 2.0, if gi >= gj { (j, i) } else { (i, j) })
            } else if area[i] < area[j] {
                (gi, (j, i))
            } else {
                (gj, (i, j))
            };
            if c > worst {
                worst = c;
                at = Some(changed);
            }
            f[i][j] = g / area[i];
            f[j][i] = g / area[j];
        }
    }
    (worst, at, RECIPROCITY_RULE.to_string())
}

/// The exact mode: areas and factors of the scene's objects.
fn exact_factors(scene: &Scene, progress: &dyn Progress) -> (Vec<f64>, Vec<Vec<f64>>) {
    let n = scene.objects().len();
    let polys: Vec<exact::Poly> = scene
        .polygons()
        .iter()
        .map(|p| exact::Poly::new(&p.vertices))
        .collect();
    let owner: Vec<usize> = scene
        .polygons()
        .iter()
        .map(|p| p.object.0 as usize)
        .collect();
    let mut tris = Vec::new();
    let mut ids = Vec::new();
    for (k, p) in scene.polygons().iter().enumerate() {
        for t in 1..p.vertices.len().saturating_sub(1) {
            tris.push([p.vertices[0], p.vertices[t], p.vertices[t + 1]]);
            ids.push(k as u32);
        }
    }
    let bvh = Bvh::build(&tris, &ids);
    let m = polys.len() as u32;
    let pairs: Vec<(u32, u32)> = (0..m)
        .flat_map(|i| (i + 1..m).map(move |j| (i, j)))
        .collect();
    let products = exact::pair_products(&polys, &bvh, &pairs, scene.diagonal() as f64, progress);
    let mut area = vec![0f64; n];
    for (p, &o) in polys.iter().zip(&owner) {
        area[o] += p.area;
    }
    let unconverged: Vec<&exact::PairProduct> = products.iter().filter(|g| !g.converged).collect();
    if !unconverged.is_empty() {
        let worst = unconverged
            .iter()
            .map(|g| g.error / g.value.abs().max(f64::MIN_POSITIVE))
            .fold(0.0, f64::max);
        log::warn!(
            "exact view factors: {} obstructed pairs stopped at their budget of {} rule evaluations; largest estimated relative error {worst:.1e}",
            unconverged.len(),
            exact::OBSTRUCTED_BUDGET
        );
    }
    let mut f = vec![vec![0f64; n]; n];
    for (&(i, j), g) in pairs.iter().zip(products) {
        let (a, b) = (owner[i as usize], owner[j as usize]);
        f[a][b] += g.value;
        f[b][a] += g.value;
    }
    for (i, row) in f.iter_mut().enumerate() {
        if area[i] > 0.0 {
            row.iter_mut().for_each(|v| *v /= area[i]);
        }
    }
    (area, f)
}

/// The hemi-cube mode: areas and factors (not yet reciprocal).
fn hemicube(
    scene: &Scene,
    settings: &ViewFactorSettings,
    progress: &dyn Progress,
) -> Result<(Vec<f64>, Vec<Vec<f64>>)> {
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
    // `subdivisions` of them span its size (a tessellated sphere's facets
    // are divided by the sphere's size, not each by its own). The size is
    // the largest bounding-box side, or the square root of the area where
    // that is smaller: an elongated surface (a 20 x 1 strip) would
    // otherwise get one or two elements across its width, and the point
    // collocation error across it (1.9 % on Howell C-11's 20 x 1 strips 1
    // apart; `tests/viewfactors_mc.rs`). Squares, boxes and spheres keep
    // the bounding-box rule (their root area is not smaller).
    let mut scene = scene.clone();
    let n_objects = scene.objects().len();
    let mut lo = vec![math::Vec3::splat(f32::INFINITY); n_objects];
    let mut hi = vec![math::Vec3::splat(f32::NEG_INFINITY); n_objects];
    let mut object_area = vec![0f64; n_objects];
    for p in scene.polygons() {
        let (a, b) = math::bounds(p.vertices.iter().copied());
        let o = p.object.0 as usize;
        lo[o] = lo[o].min(a);
        hi[o] = hi[o].max(b);
        object_area[o] += math::newell(&p.vertices).length() / 2.0;
    }
    let size: Vec<f32> = lo
        .iter()
        .zip(&hi)
        .zip(&object_area)
        .map(|((a, b), &area)| (*b - *a).max_element().min(area.sqrt() as f32))
        .collect();
    for (i, l) in size.iter().enumerate() {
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
    Ok((area, f))
}
