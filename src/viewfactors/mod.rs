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

use std::ops::Range;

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

/// Computes the view factors between the scene's objects: the whole
/// matrix as one share of rows ([`compute_rows`], [`assemble`]).
pub fn compute(
    scene: &Scene,
    settings: &ViewFactorSettings,
    progress: &dyn Progress,
) -> Result<ViewFactors> {
    let part = compute_rows(scene, settings, 0..scene.objects().len(), progress)?;
    assemble(scene, settings, vec![part])
}

/// What the rows `rows` (surfaces by index) contribute to the matrix, as
/// [`compute_rows`] finds it; [`assemble`] makes the matrix from shares
/// that cover every row once, in any order, bitwise equal to
/// [`compute`]'s (issue 23: rows spread over processes or machines).
///
/// A share holds what its rows computed, not the finished rows, because
/// the rows are coupled: the hemi-cube mode's reciprocity rule mixes
/// `F_ij` with `F_ji`, and the exact mode integrates each pair of
/// polygons once for both directions.
#[derive(Debug, Clone, PartialEq)]
pub struct RowsPart {
    pub rows: Range<usize>,
    /// Hemi-cube mode: every surface's area (the front elements'), and the
    /// rows' factors before the reciprocity rule, `rows.len()` x n,
    /// row-major. Exact mode: no areas, and for each polygon of the rows'
    /// surfaces in polygon order, `A_p F_pq` with every later polygon `q`.
    pub area: Vec<f64>,
    pub values: Vec<f64>,
}

/// The share of rows `rows` of the view factors of `scene` (a part of
/// [`compute`]'s work: the hemi-cubes of the rows' elements, or the exact
/// integrals of pairs whose first polygon is the rows').
pub fn compute_rows(
    scene: &Scene,
    settings: &ViewFactorSettings,
    rows: Range<usize>,
    progress: &dyn Progress,
) -> Result<RowsPart> {
    let n = scene.objects().len();
    if rows.start > rows.end || rows.end > n {
        return Err(Error::setting(
            "rows",
            format!("{}..{}", rows.start, rows.end),
            format!("the model has {n} surfaces"),
        ));
    }
    match settings.accuracy {
        Accuracy::Hemicube => {
            let (area, values) = hemicube(scene, settings, rows.clone(), progress)?;
            Ok(RowsPart { rows, area, values })
        }
        Accuracy::Exact => {
            let e = Exact::new(scene);
            let pairs = e.pairs_from(&rows);
            let products =
                exact::pair_products(&e.polys, &e.bvh, &pairs, scene.diagonal() as f64, progress);
            warn_unconverged(&products);
            let values = products.iter().map(|g| g.value).collect();
            Ok(RowsPart {
                rows,
                area: Vec::new(),
                values,
            })
        }
    }
}

/// Says how many obstructed pairs stopped at their budget
/// ([`exact::OBSTRUCTED_BUDGET`]) before their error estimate met the
/// tolerance, and the largest estimated relative error among them.
fn warn_unconverged(products: &[exact::PairProduct]) {
    let unconverged: Vec<&exact::PairProduct> = products.iter().filter(|g| !g.converged).collect();
    if unconverged.is_empty() {
        return;
    }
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

/// The view-factor matrix of `scene` from shares of rows that cover every
/// surface once, in any order, made with the same `settings`: bitwise the
/// matrix [`compute`] gives.
pub fn assemble(
    scene: &Scene,
    settings: &ViewFactorSettings,
    mut parts: Vec<RowsPart>,
) -> Result<ViewFactors> {
    let n = scene.objects().len();
    if let Some(p) = parts
        .iter()
        .find(|p| p.rows.is_empty() && !p.values.is_empty())
    {
        return Err(mismatch(p, "it has values but no rows"));
    }
    parts.retain(|p| !p.rows.is_empty());
    parts.sort_by_key(|p| (p.rows.start, p.rows.end));
    let mut next = 0;
    for p in &parts {
        if p.rows.start != next || p.rows.end < p.rows.start {
            return Err(Error::setting(
                "rows",
                format!("{}..{}", p.rows.start, p.rows.end),
                format!("the shares must cover the {n} surfaces once each (row {next} is next)"),
            ));
        }
        next = p.rows.end;
    }
    if next != n {
        return Err(Error::setting(
            "rows",
            next,
            format!("the shares end at row {next}: the model has {n} surfaces"),
        ));
    }
    let (area, f, reciprocity) = match settings.accuracy {
        Accuracy::Hemicube => {
            let (area, mut f) = hemicube_matrix(n, &parts)?;
            let r = make_reciprocal(&area, &mut f);
            (area, f, r)
        }
        Accuracy::Exact => {
            let (area, f) = Exact::new(scene).matrix(n, &parts)?;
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

/// A share's values that do not fit the model.
fn mismatch(p: &RowsPart, what: &str) -> Error {
    Error::setting(
        "rows",
        format!("{}..{}", p.rows.start, p.rows.end),
        format!("{what}: the share was made of another model or with other settings"),
    )
}

/// The hemi-cube mode's matrix (before the reciprocity rule) from its
/// shares, with the areas (every share's).
fn hemicube_matrix(n: usize, parts: &[RowsPart]) -> Result<(Vec<f64>, Vec<Vec<f64>>)> {
    let area = parts.first().map(|p| p.area.clone()).unwrap_or_default();
    let mut f = Vec::with_capacity(n);
    for p in parts {
        if p.area != area || area.len() != n {
            return Err(mismatch(p, "its surface areas differ"));
        }
        if p.values.len() != p.rows.len() * n {
            return Err(mismatch(p, "its factors are not rows x surfaces"));
        }
        f.extend(p.values.chunks(n.max(1)).map(|r| r.to_vec()));
    }
    f.truncate(n);
    Ok((area, f))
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

/// The exact mode's polygons (each one of an object: `owner`) and the
/// ray-casting structure of their triangles.
struct Exact {
    polys: Vec<exact::Poly>,
    owner: Vec<usize>,
    bvh: Bvh,
}

impl Exact {
    fn new(scene: &Scene) -> Exact {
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
        Exact { polys, owner, bvh }
    }

    /// The pairs `(p, q)`, `p < q`, whose first polygon `p` belongs to a
    /// surface of `rows`, in order.
    fn pairs_from(&self, rows: &Range<usize>) -> Vec<(u32, u32)> {
        let m = self.polys.len() as u32;
        (0..m)
            .filter(|&p| rows.contains(&self.owner[p as usize]))
            .flat_map(|p| (p + 1..m).map(move |q| (p, q)))
            .collect()
    }

    /// The areas and factors of the scene's `n` objects from the shares'
    /// pair integrals, added in the order of all pairs.
    fn matrix(&self, n: usize, parts: &[RowsPart]) -> Result<(Vec<f64>, Vec<Vec<f64>>)> {
        let m = self.polys.len();
        // Each polygon's integrals with the later polygons, from its share.
        let mut later: Vec<&[f64]> = vec![&[]; m];
        for part in parts {
            let mut rest = part.values.as_slice();
            for p in (0..m).filter(|&p| part.rows.contains(&self.owner[p])) {
                let k = m - p - 1;
                if rest.len() < k {
                    return Err(mismatch(part, "it has too few pair integrals"));
                }
                let (mine, tail) = rest.split_at(k);
                later[p] = mine;
                rest = tail;
            }
            if !rest.is_empty() {
                return Err(mismatch(part, "it has too many pair integrals"));
            }
        }
        let mut area = vec![0f64; n];
        for (p, &o) in self.polys.iter().zip(&self.owner) {
            area[o] += p.area;
        }
        let mut f = vec![vec![0f64; n]; n];
        for (p, values) in later.iter().enumerate() {
            for (q, &g) in (p + 1..m).zip(values.iter()) {
                let (a, b) = (self.owner[p], self.owner[q]);
                f[a][b] += g;
                f[b][a] += g;
            }
        }
        for (i, row) in f.iter_mut().enumerate() {
            if area[i] > 0.0 {
                row.iter_mut().for_each(|v| *v /= area[i]);
            }
        }
        Ok((area, f))
    }
}

/// The hemi-cube mode's mesh and hemi-cube settings.
fn hemicube_mesh(scene: &Scene, settings: &ViewFactorSettings) -> Result<(Mesh, HemicubeSettings)> {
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
    Ok((Mesh::build(&scene, &MeshSettings::default())?, hemicube))
}

/// The hemi-cube mode: every surface's area and the factors of `rows`
/// (not yet reciprocal, row-major), from the hemi-cubes of the rows'
/// front elements; each row's sum runs over its elements in mesh order,
/// whatever the range.
fn hemicube(
    scene: &Scene,
    settings: &ViewFactorSettings,
    rows: Range<usize>,
    progress: &dyn Progress,
) -> Result<(Vec<f64>, Vec<f64>)> {
    let (mesh, hemicube) = hemicube_mesh(scene, settings)?;
    let n = scene.objects().len();
    let front: Vec<usize> = (0..mesh.elements().len())
        .filter(|&e| {
            let s = mesh.surface_of(e);
            !s.is_back && rows.contains(&(s.object.0 as usize))
        })
        .collect();
    let factors = FormFactors::element_rows(&mesh, &hemicube, Mode::Diffuse, &front, progress);
    let mut f = vec![0f64; rows.len() * n];
    let mut area = vec![0f64; n];
    let patch_object: Vec<usize> = mesh
        .patches()
        .iter()
        .map(|p| mesh.surfaces()[p.surface as usize].object.0 as usize)
        .collect();
    for (e, el) in mesh.elements().iter().enumerate() {
        let s = mesh.surface_of(e);
        if !s.is_back {
            area[s.object.0 as usize] += el.area;
        }
    }
    for (&e, row) in front.iter().zip(&factors) {
        let el = &mesh.elements()[e];
        let i = mesh.surface_of(e).object.0 as usize - rows.start;
        for &(p, v) in row {
            f[i * n + patch_object[p as usize]] += el.area * v as f64;
        }
    }
    for (i, row) in f.chunks_mut(n.max(1)).enumerate() {
        let a = area[rows.start + i];
        if a > 0.0 {
            row.iter_mut().for_each(|v| *v /= a);
        }
    }
    Ok((area, f))
}
