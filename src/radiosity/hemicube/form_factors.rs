//! Element-to-patch form factors by the hemi-cube (the paper's 3.1 and
//! 3.12): a hemi-cube at every element's centre sees every patch of the
//! mesh, directly and through mirror and filter windows, and its factors
//! are kept as one sparse row per element (CSR), with the row sums, the
//! back-face fractions and the sky each hemi-cube saw.
//!
//! Its own file because the factors are the solver's input, computed once
//! (and partly reused after a refinement) and read by every shot: how they
//! are found and stored is a concept apart from how they are solved
//! ([`super::progressive`]).
//!
//! Invariants (tests in `tests/`): rows close (sum to 1) in a closed scene;
//! agreement with the exact factor, also through mirrors.

use std::sync::Arc;

use rayon::prelude::*;

use super::{DeltaFormFactors, Hemicube, MirrorWindow, Occluder, Viewpoint, Windows};
use crate::base::color::Rgb;
use crate::base::math::{hash_unit, Frame};
use crate::base::progress::Progress;
use crate::mesh::Mesh;
use crate::mesh::MirrorSurface;
use crate::radiosity::report::FormFactorStats;
use crate::scene::light::patches::SkyPatches;
use crate::scene::settings::{HemicubeSettings, Mode};

/// Per element: its row, its rows through windows, (row sum, back-face
/// fraction), its irradiance from the sky, its factors to the sky
/// beyond each window chain and its factors to each sky patch.
type Row = (
    Vec<(u32, f32)>,
    Vec<(u32, u32, f32)>,
    (f64, f64),
    Rgb,
    Vec<(u32, f32)>,
    Vec<(u32, f32)>,
);

/// Element-to-patch form factors, one sparse row per element (CSR).
#[derive(Debug, Clone, Default)]
pub struct FormFactors {
    row_start: Vec<usize>,
    entries: Vec<(u32, f32)>,
    /// Fraction of each element's hemisphere covered by the backs of
    /// one-sided polygons.
    back: Vec<f32>,
    /// Each element's row sum (closure).
    row_sum: Vec<f32>,
    /// Factors on paths through mirror and filter windows: per element,
    /// `(chain, patch, F)` (see [`crate::radiosity::hemicube::mirror_chain`]).
    through_start: Vec<usize>,
    through: Vec<(u32, u32, f32)>,
    /// The window surfaces the chains refer to.
    windows: Vec<MirrorSurface>,
    /// Each element's irradiance from the sky its hemi-cube's empty pixels
    /// see (empty without a sky).
    sky: Vec<Rgb>,
    /// Per element (CSR, empty without a sky), `(chain, F)`: the factor to
    /// the empty pixels beyond each window chain.
    sky_windows_start: Vec<usize>,
    sky_windows: Vec<(u32, f32)>,
    /// Per element (CSR, empty unless asked for), `(bin, F)`: the factor
    /// to the empty pixels in each sky patch (daylight coefficients).
    sky_patches_start: Vec<usize>,
    sky_patches: Vec<(u32, f32)>,
    n_patches: usize,
    stats: FormFactorStats,
}

/// An element whose hemi-cube sees backs of one-sided polygons over more
/// than this fraction of its hemisphere is *buried*: it lies inside a closed
/// object (the floor under a block), receives no light and is never seen, so
/// it is left out of vertex averages and of its patch's shooting area.
pub const BURIED_BACK_FRACTION: f32 = 0.5;

impl FormFactors {
    /// From dense rows `F[e][j]` (for tests and for factors computed
    /// elsewhere).
    pub fn from_dense(rows: &[Vec<f64>]) -> FormFactors {
        let n_patches = rows.first().map_or(0, |r| r.len());
        let sparse: Vec<Vec<(u32, f32)>> = rows
            .iter()
            .map(|r| {
                r.iter()
                    .enumerate()
                    .filter(|(_, &f)| f != 0.0)
                    .map(|(j, &f)| (j as u32, f as f32))
                    .collect()
            })
            .collect();
        let sums: Vec<(f64, f64)> = rows.iter().map(|r| (r.iter().sum(), 0.0)).collect();
        FormFactors::from_rows(sparse, &sums, n_patches)
    }

    fn from_rows(rows: Vec<Vec<(u32, f32)>>, sums: &[(f64, f64)], n_patches: usize) -> FormFactors {
        let mut row_start = Vec::with_capacity(rows.len() + 1);
        let mut entries = Vec::with_capacity(rows.iter().map(|r| r.len()).sum());
        row_start.push(0);
        for r in rows {
            entries.extend(r);
            row_start.push(entries.len());
        }
        let mut stats = FormFactorStats {
            n_rows: sums.len(),
            min_row_sum: f64::INFINITY,
            max_row_sum: 0.0,
            ..Default::default()
        };
        for &(s, back) in sums {
            stats.min_row_sum = stats.min_row_sum.min(s);
            stats.max_row_sum = stats.max_row_sum.max(s);
            stats.rows_above_one += (s > 1.0 + 1e-4) as usize;
            stats.rows_seeing_backs += (back > 0.01) as usize;
            stats.max_back_fraction = stats.max_back_fraction.max(back);
            stats.buried += (back > BURIED_BACK_FRACTION as f64) as usize;
        }
        if sums.is_empty() {
            stats.min_row_sum = 0.0;
        }
        FormFactors {
            row_start,
            entries,
            back: sums.iter().map(|&(_, b)| b as f32).collect(),
            row_sum: sums.iter().map(|&(s, _)| s as f32).collect(),
            through_start: vec![0; sums.len() + 1],
            through: Vec::new(),
            windows: Vec::new(),
            sky: Vec::new(),
            sky_windows_start: Vec::new(),
            sky_windows: Vec::new(),
            sky_patches_start: Vec::new(),
            sky_patches: Vec::new(),
            n_patches,
            stats,
        }
    }

    /// Hemi-cubes at every element's centre (in parallel), each seeing every
    /// patch of the mesh, and through mirrors and filters as `settings`
    /// and `mode` ask.
    pub fn compute(
        mesh: &Mesh,
        settings: &HemicubeSettings,
        mode: Mode,
        progress: &dyn Progress,
    ) -> FormFactors {
        FormFactors::compute_reusing(mesh, settings, mode, None, progress)
    }

    /// As [`compute`](Self::compute), copying the rows of elements that a
    /// refinement left unchanged: `previous` is the old factors and, per new
    /// element, the old element it is (see [`Mesh::refine`]).
    pub fn compute_reusing(
        mesh: &Mesh,
        settings: &HemicubeSettings,
        mode: Mode,
        previous: Option<(&FormFactors, &[Option<u32>])>,
        progress: &dyn Progress,
    ) -> FormFactors {
        FormFactors::compute_with(mesh, settings, mode, previous, None, progress)
    }

    /// As [`compute_reusing`](Self::compute_reusing); with `sky_patches`,
    /// each element's empty pixels are also binned by sky patch
    /// ([`sky_patch_row`](Self::sky_patch_row)), whatever sky the mesh
    /// has (a reused row must have been binned by the same patches).
    pub fn compute_with(
        mesh: &Mesh,
        settings: &HemicubeSettings,
        mode: Mode,
        previous: Option<(&FormFactors, &[Option<u32>])>,
        sky_patches: Option<&Arc<SkyPatches>>,
        progress: &dyn Progress,
    ) -> FormFactors {
        let n = mesh.elements().len();
        let all: Vec<usize> = (0..n).collect();
        let reused =
            |e: usize| previous.and_then(|(ff, origin)| origin[e].map(|o| (ff, o as usize)));
        progress.start("form factors", n as u64);
        let reuse = |e: usize| reused(e).map(|(ff, o)| ff.reused_row(o));
        let (results, mirrors) = rows_of(mesh, settings, mode, sky_patches, &all, &reuse, progress);
        progress.finish();
        let mut ff = FormFactors::assemble(
            results,
            n,
            mesh.lights().sky.is_some(),
            mirrors,
            mesh.patches().len(),
        );
        if sky_patches.is_none() {
            ff.sky_patches_start.clear();
            ff.sky_patches.clear();
        }
        ff
    }

    /// The factor rows of the listed `elements` alone, each bitwise its
    /// [`row`](Self::row) in [`compute`](Self::compute) (each hemi-cube's
    /// rotation is seeded by its element's index): the unit a share of the
    /// work computes when the rows are spread over processes or machines
    /// (`viewfactors::compute_rows`, issue 23).
    pub fn element_rows(
        mesh: &Mesh,
        settings: &HemicubeSettings,
        mode: Mode,
        elements: &[usize],
        progress: &dyn Progress,
    ) -> Vec<Vec<(u32, f32)>> {
        progress.start("form factors", elements.len() as u64);
        let (results, _) = rows_of(mesh, settings, mode, None, elements, &|_| None, progress);
        progress.finish();
        results.into_iter().flatten().map(|r| r.0).collect()
    }

    /// Element `o`'s row as a refinement that left it unchanged copies it.
    fn reused_row(&self, o: usize) -> Row {
        let ff = self;
        let sums = (ff.row_sum[o] as f64, ff.back[o] as f64);
        let h = ff.sky.get(o).copied().unwrap_or(Rgb::BLACK);
        let sw = ff.sky_through_windows(o).to_vec();
        let sp = ff.sky_patch_row(o).to_vec();
        (
            ff.row(o).to_vec(),
            ff.through_row(o).to_vec(),
            sums,
            h,
            sw,
            sp,
        )
    }

    /// The factors from the rows of all `n` elements, in element order;
    /// the sky's parts are kept only `with_sky`.
    fn assemble(
        results: Vec<Vec<Row>>,
        n: usize,
        with_sky: bool,
        mirrors: Vec<MirrorSurface>,
        n_patches: usize,
    ) -> FormFactors {
        let mut rows = Vec::with_capacity(n);
        let mut sums = Vec::with_capacity(n);
        let mut through_start = Vec::with_capacity(n + 1);
        let mut through = Vec::new();
        let mut sky_irradiance = Vec::new();
        let (mut sky_windows_start, mut sky_windows) = (Vec::new(), Vec::new());
        let (mut sky_patches_start, mut sky_patches) = (vec![0], Vec::new());
        through_start.push(0);
        for (r, t, s, h, sw, sp) in results.into_iter().flatten() {
            sky_patches.extend(sp);
            sky_patches_start.push(sky_patches.len());
            rows.push(r);
            sums.push(s);
            if with_sky {
                sky_irradiance.push(h);
                sky_windows_start.push(sky_windows.len());
                sky_windows.extend(sw);
            }
            through.extend(t);
            through_start.push(through.len());
        }
        let mut ff = FormFactors::from_rows(rows, &sums, n_patches);
        ff.through_start = through_start;
        ff.through = through;
        ff.windows = mirrors;
        ff.sky = sky_irradiance;
        if with_sky {
            sky_windows_start.push(sky_windows.len());
        }
        ff.sky_windows_start = sky_windows_start;
        ff.sky_windows = sky_windows;
        ff.sky_patches_start = sky_patches_start;
        ff.sky_patches = sky_patches;
        ff
    }

    /// `(bin, F)`: element `e`'s factor to the empty pixels in each sky
    /// patch, sorted by bin (empty unless computed with sky patches,
    /// [`compute_with`](Self::compute_with)). The sky seen through mirror
    /// and filter windows is not binned ([`sky_through_windows`](Self::sky_through_windows)).
    pub fn sky_patch_row(&self, e: usize) -> &[(u32, f32)] {
        match self.sky_patches_start.get(e + 1) {
            Some(&end) => &self.sky_patches[self.sky_patches_start[e]..end],
            None => &[],
        }
    }

    /// Whether the empty pixels were binned by sky patch.
    pub fn has_sky_patches(&self) -> bool {
        !self.sky_patches_start.is_empty()
    }

    /// `(chain, F)`: element `e`'s factor to the empty pixels beyond each
    /// window chain (the sky through mirrors and filters).
    pub fn sky_through_windows(&self, e: usize) -> &[(u32, f32)] {
        match self.sky_windows_start.get(e + 1) {
            Some(&end) => &self.sky_windows[self.sky_windows_start[e]..end],
            None => &[],
        }
    }

    /// Each element's irradiance from the sky its hemi-cube saw through its
    /// empty pixels (W m^-2; empty without a sky); the sky seen through
    /// mirror and filter windows is in [`sky_through_windows`](Self::sky_through_windows).
    pub fn sky_irradiance(&self) -> &[Rgb] {
        &self.sky
    }

    /// `(chain, patch, F)` factors of element `e` through windows.
    pub fn through_row(&self, e: usize) -> &[(u32, u32, f32)] {
        &self.through[self.through_start[e]..self.through_start[e + 1]]
    }

    /// The mirror and filter surfaces that chains pass through.
    pub fn windows(&self) -> &[MirrorSurface] {
        &self.windows
    }

    pub fn n_rows(&self) -> usize {
        self.row_start.len().saturating_sub(1)
    }
    pub fn n_patches(&self) -> usize {
        self.n_patches
    }
    /// `(patch, F_ej)` pairs of element `e`, sorted by patch.
    pub fn row(&self, e: usize) -> &[(u32, f32)] {
        &self.entries[self.row_start[e]..self.row_start[e + 1]]
    }
    /// Back-face fraction of element `e`'s hemisphere.
    pub fn back_fraction(&self, e: usize) -> f32 {
        self.back[e]
    }
    /// Whether element `e` is buried inside a closed object.
    pub fn is_buried(&self, e: usize) -> bool {
        self.back[e] > BURIED_BACK_FRACTION
    }
    pub fn stats(&self) -> &FormFactorStats {
        &self.stats
    }
    /// Number of non-zero factors.
    pub fn n_entries(&self) -> usize {
        self.entries.len()
    }

    /// The window factors by patch: for each patch `j`, `(element, chain,
    /// F)`.
    pub(super) fn through_columns(&self) -> (Vec<usize>, Vec<(u32, u32, f32)>) {
        let mut count = vec![0usize; self.n_patches + 1];
        for &(_, j, _) in &self.through {
            count[j as usize + 1] += 1;
        }
        for j in 0..self.n_patches {
            count[j + 1] += count[j];
        }
        let mut fill = count.clone();
        let mut out = vec![(0u32, 0u32, 0f32); self.through.len()];
        for e in 0..self.n_rows() {
            for &(chain, j, f) in self.through_row(e) {
                out[fill[j as usize]] = (e as u32, chain, f);
                fill[j as usize] += 1;
            }
        }
        (count, out)
    }

    /// The same factors by patch: for each patch `j`, the `(element, F_ej)`
    /// pairs, as a shot needs them.
    pub(super) fn columns(&self) -> (Vec<usize>, Vec<(u32, f32)>) {
        let mut count = vec![0usize; self.n_patches + 1];
        for &(j, _) in &self.entries {
            count[j as usize + 1] += 1;
        }
        for j in 0..self.n_patches {
            count[j + 1] += count[j];
        }
        let mut fill = count.clone();
        let mut out = vec![(0u32, 0f32); self.entries.len()];
        for e in 0..self.n_rows() {
            for &(j, f) in self.row(e) {
                out[fill[j as usize]] = (e as u32, f);
                fill[j as usize] += 1;
            }
        }
        (count, out)
    }
}

/// The hemi-cube rows of `elements`, in the list's order, in chunks of 64
/// in parallel (a row `reuse` gives is taken as it is), and the mirror
/// surfaces the rows' chains refer to.
fn rows_of(
    mesh: &Mesh,
    settings: &HemicubeSettings,
    mode: Mode,
    sky_patches: Option<&Arc<SkyPatches>>,
    elements: &[usize],
    reuse: &(dyn Fn(usize) -> Option<Row> + Sync),
    progress: &dyn Progress,
) -> (Vec<Vec<Row>>, Vec<MirrorSurface>) {
    let occluders = occluders(mesh);
    let delta = Arc::new(DeltaFormFactors::new(settings.resolution));
    let near = mesh.diagonal() * 1e-5;
    let depth = if mode == Mode::Full {
        settings.mirror_depth
    } else {
        0
    };
    let mirrors = if depth > 0 {
        mesh.mirror_surfaces(settings.mirror_spread)
    } else {
        Vec::new()
    };
    let window_list: Vec<MirrorWindow> = mirrors
        .iter()
        .map(|m| MirrorWindow {
            point: m.point,
            normal: m.normal,
            items: m.patches.clone(),
            reflect: m.reflect,
        })
        .collect();
    let windows = Windows {
        list: &window_list,
        depth,
    };
    let sky = mesh.lights().sky;
    let results: Vec<Vec<Row>> = elements
        .par_chunks(64)
        .map(|chunk| {
            let mut hemicube = Hemicube::new(delta.clone());
            hemicube.set_sky(sky);
            hemicube.set_sky_patches(sky_patches.cloned());
            let rows = chunk
                .iter()
                .map(|&e| {
                    reuse(e).unwrap_or_else(|| {
                        element_row(mesh, settings, &mut hemicube, &occluders, &windows, near, e)
                    })
                })
                .collect();
            progress.advance(chunk.len() as u64);
            rows
        })
        .collect();
    (results, mirrors)
}

/// A new element's row: its hemi-cube at its centre, turned by a hashed
/// angle about the normal if `settings.rotate`.
fn element_row(
    mesh: &Mesh,
    settings: &HemicubeSettings,
    hemicube: &mut Hemicube,
    occluders: &[Occluder],
    windows: &Windows,
    near: f32,
    e: usize,
) -> Row {
    let el = &mesh.elements()[e];
    let patch = &mesh.patches()[el.patch as usize];
    let mut frame = Frame::from_normal(patch.normal);
    if settings.rotate {
        let a = hash_unit(settings.seed, e as u64) * std::f32::consts::TAU;
        frame = frame.rotated(a);
    }
    let mut row = Vec::new();
    let mut through = Vec::new();
    let at = Viewpoint {
        origin: el.centre,
        frame,
        near,
    };
    let s = hemicube.form_factors_through(
        &at,
        occluders,
        windows,
        mesh.patches().len(),
        el.patch,
        &mut row,
        &mut through,
    );
    let h = Rgb::new(s.sky[0] as f32, s.sky[1] as f32, s.sky[2] as f32);
    let sw = hemicube
        .sky_through_windows()
        .iter()
        .map(|&(c, f)| (c, f as f32))
        .collect();
    let sp = hemicube.take_sky_patch_factors();
    (row, through, (s.items, s.back), h, sw, sp)
}

/// The mesh's patches as hemi-cube occluders (item = patch id).
pub fn occluders(mesh: &Mesh) -> Vec<Occluder> {
    mesh.patches()
        .iter()
        .enumerate()
        .map(|(j, p)| Occluder {
            corners: p.corners,
            n_corners: p.n_corners,
            normal: p.normal,
            item: j as u32,
            two_sided: mesh.surfaces()[p.surface as usize].two_sided,
        })
        .collect()
}
