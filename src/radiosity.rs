//! Pass 1, the preprocess: hemi-cube form factors from every element to the
//! patches it sees, then a progressive-refinement solution (Cohen, Chen,
//! Wallace & Greenberg 1988) of
//!
//!   B_e = E_e + rho_e sum_j F_ej B_j,
//!
//! where `e` runs over elements, `j` over patches and `B_j` is the area
//! average of patch `j`'s elements (Cohen et al. 1986 substructuring). Each
//! shot takes the patch with the most unshot power and adds
//! `rho_e F_ej dB_j` to every element that sees it; the elements' gains
//! become their patches' unshot radiosity. Radiosity is in W m^-2, per band;
//! E = pi L_e.
//!
//! Invariants (tests here and in `tests/`): with closed rows the furnace
//! B = E / (1 - rho) holds on any mesh; the solver alone reproduces the
//! direct solution of small systems; the energy bookkeeping closes
//! (emitted = absorbed + escaped + unshot).

pub mod cluster;
mod direct;
pub mod raycast;
pub mod solution;

pub use solution::{PreprocessReport, Solution};

use std::sync::Arc;

use rayon::prelude::*;

use crate::color::Rgb;
use crate::hemicube::{DeltaFormFactors, Hemicube, MirrorWindow, Occluder, Viewpoint, Windows};
use crate::math::{hash_unit, Frame};
use crate::mesh::Mesh;
use crate::mesh::MirrorSurface;
use crate::progress::Progress;
use crate::settings::{HemicubeSettings, Mode, SolverSettings};
pub use raycast::daylight::DirectLight;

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
    /// `(chain, patch, F)` (see [`crate::hemicube::mirror_chain`]).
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
    n_patches: usize,
    stats: FormFactorStats,
}

/// An element whose hemi-cube sees backs of one-sided polygons over more
/// than this fraction of its hemisphere is *buried*: it lies inside a closed
/// object (the floor under a block), receives no light and is never seen, so
/// it is left out of vertex averages and of its patch's shooting area.
pub const BURIED_BACK_FRACTION: f32 = 0.5;

/// Numerical symptoms of the form factors, counted rather than corrected.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FormFactorStats {
    pub n_rows: usize,
    /// Smallest and largest row sum (closure: 1 for a closed scene).
    pub min_row_sum: f64,
    pub max_row_sum: f64,
    /// Rows whose sum exceeds 1 by more than 1e-4 (cannot happen with one
    /// item per pixel; a sign of a broken table or buffer).
    pub rows_above_one: usize,
    /// Elements whose hemi-cube saw the back of a one-sided polygon over more
    /// than 1 % of its solid angle (elements inside closed objects, or
    /// geometry facing the wrong way).
    pub rows_seeing_backs: usize,
    /// Largest such back-face fraction.
    pub max_back_fraction: f64,
    /// Elements buried inside closed objects (see [`BURIED_BACK_FRACTION`]).
    pub buried: usize,
}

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
        let n = mesh.elements().len();
        let reused =
            |e: usize| previous.and_then(|(ff, origin)| origin[e].map(|o| (ff, o as usize)));
        progress.start("form factors", n as u64);
        let chunk = 64;
        // Per element: its row, its rows through windows, and (row sum,
        // back-face fraction).
        type Row = (
            Vec<(u32, f32)>,
            Vec<(u32, u32, f32)>,
            (f64, f64),
            Rgb,
            Vec<(u32, f32)>,
        );
        let sky = mesh.lights().sky;
        let results: Vec<Vec<Row>> = (0..n.div_ceil(chunk))
            .into_par_iter()
            .map(|c| {
                let mut hemicube = Hemicube::new(delta.clone());
                hemicube.set_sky(sky);
                let lo = c * chunk;
                let hi = (lo + chunk).min(n);
                let rows = (lo..hi)
                    .map(|e| {
                        if let Some((ff, o)) = reused(e) {
                            let sums = (ff.row_sum[o] as f64, ff.back[o] as f64);
                            let h = ff.sky.get(o).copied().unwrap_or(Rgb::BLACK);
                            let sw = ff.sky_through_windows(o).to_vec();
                            return (ff.row(o).to_vec(), ff.through_row(o).to_vec(), sums, h, sw);
                        }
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
                            &occluders,
                            &windows,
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
                        (row, through, (s.items, s.back), h, sw)
                    })
                    .collect();
                progress.advance((hi - lo) as u64);
                rows
            })
            .collect();
        progress.finish();
        let mut rows = Vec::with_capacity(n);
        let mut sums = Vec::with_capacity(n);
        let mut through_start = Vec::with_capacity(n + 1);
        let mut through = Vec::new();
        let mut sky_irradiance = Vec::new();
        let (mut sky_windows_start, mut sky_windows) = (Vec::new(), Vec::new());
        through_start.push(0);
        for (r, t, s, h, sw) in results.into_iter().flatten() {
            rows.push(r);
            sums.push(s);
            if sky.is_some() {
                sky_irradiance.push(h);
                sky_windows_start.push(sky_windows.len());
                sky_windows.extend(sw);
            }
            through.extend(t);
            through_start.push(through.len());
        }
        let mut ff = FormFactors::from_rows(rows, &sums, mesh.patches().len());
        ff.through_start = through_start;
        ff.through = through;
        ff.windows = mirrors;
        ff.sky = sky_irradiance;
        if sky.is_some() {
            sky_windows_start.push(sky_windows.len());
        }
        ff.sky_windows_start = sky_windows_start;
        ff.sky_windows = sky_windows;
        ff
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
    fn through_columns(&self) -> (Vec<usize>, Vec<(u32, u32, f32)>) {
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
    fn columns(&self) -> (Vec<usize>, Vec<(u32, f32)>) {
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

/// The linear system in the solver's terms.
#[derive(Debug)]
pub struct System<'a> {
    /// Patch of each element.
    pub element_patch: &'a [u32],
    pub element_area: &'a [f64],
    pub patch_area: &'a [f64],
    /// Diffuse reflectance of each element.
    pub reflectance: &'a [Rgb],
    /// Diffuse transmittance of each element: light arriving at an element
    /// leaves its twin (the other face) with this fraction (the paper's
    /// 3.11: the twin's hemi-cube is the "hemi-cube on the back"). Empty
    /// when nothing transmits.
    pub transmittance: &'a [Rgb],
    /// The twin of each element ([`crate::mesh::NO_TWIN`] if none); empty
    /// when nothing transmits.
    pub twin: &'a [u32],
    /// Emitted radiosity E (W m^-2) of each element.
    pub emission: &'a [Rgb],
    pub form_factors: &'a FormFactors,
    /// Attenuation of each window chain of the form factors' paths.
    pub chain_attenuation: &'a std::collections::HashMap<u32, Rgb>,
    /// Per element, the fraction of arriving light a window surface passes
    /// on along window paths (not absorbed there); empty if none.
    pub forward: &'a [Rgb],
    /// Per element, the irradiance straight from the sky, the suns and the
    /// point lights (their exact first bounce); empty if none.
    pub direct: &'a [DirectLight],
}

/// What the solver did.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SolveReport {
    pub shots: u64,
    /// Unshot power over emitted power when it stopped.
    pub residual: f64,
    pub converged: bool,
    /// Total emitted power, W (sum of bands).
    pub emitted_power: f64,
    /// Power absorbed by the elements, and lost to the outside (rays that
    /// saw nothing), W; emitted = absorbed + escaped + unshot.
    pub absorbed_power: f64,
    pub escaped_power: f64,
    pub unshot_power: f64,
    /// Largest ratio of the power a patch's shot delivers to the power it
    /// shoots (sum_e A_e F_ej / A_j; above 1 the hemi-cube's lack of
    /// reciprocity creates energy), and how many patches exceed 1.01.
    pub max_delivery_ratio: f64,
    pub patches_over_delivering: usize,
    /// The ambient radiosity added for display (zero unless asked for).
    pub ambient: [f64; 3],
    /// Power the sky, the suns and the point lights deliver to the
    /// surfaces straight (their first bounce), W (sum of bands); the
    /// bookkeeping's input is `emitted + sky + sun + point`
    /// ([`SolveReport::input_power`]). What windows pass on counts where
    /// it lands, not at the window.
    #[serde(default)]
    pub sky_power: f64,
    #[serde(default)]
    pub sun_power: f64,
    #[serde(default)]
    pub point_power: f64,
}

impl SolveReport {
    /// All the power that entered: emitted by polygons and delivered by
    /// the sky, suns and point lights. input = absorbed + escaped + unshot.
    pub fn input_power(&self) -> f64 {
        self.emitted_power + self.sky_power + self.sun_power + self.point_power
    }
}

/// Progressive refinement: returns element radiosities and the report.
pub fn solve_progressive(
    sys: &System,
    settings: &SolverSettings,
    progress: &dyn Progress,
) -> (Vec<Rgb>, SolveReport) {
    let n_e = sys.element_patch.len();
    let n_p = sys.patch_area.len();
    let (col_start, col) = sys.form_factors.columns();
    let (tcol_start, tcol) = sys.form_factors.through_columns();
    // Direct light only: emitted power is shot once, and what it lights
    // is not shot again.
    let direct_only = settings.mode == Mode::Direct;
    let mut b = vec![[0f64; 3]; n_e];
    let mut unshot = vec![[0f64; 3]; n_p];
    let mut emitted = 0.0;
    for e in 0..n_e {
        let p = sys.element_patch[e] as usize;
        let w = sys.element_area[e] / sys.patch_area[p];
        for c in 0..3 {
            let v = sys.emission[e][c] as f64;
            b[e][c] = v;
            unshot[p][c] += v * w;
            emitted += v * sys.element_area[e];
        }
    }
    // Delivery ratio of each patch's column.
    let mut report = SolveReport {
        emitted_power: emitted,
        ..Default::default()
    };
    for j in 0..n_p {
        let delivered: f64 = col[col_start[j]..col_start[j + 1]]
            .iter()
            .map(|&(e, f)| sys.element_area[e as usize] * f as f64)
            .sum();
        let r = delivered / sys.patch_area[j];
        report.max_delivery_ratio = report.max_delivery_ratio.max(r);
        report.patches_over_delivering += (r > 1.01) as usize;
    }
    let mut absorbed = direct::receive_direct(sys, direct_only, &mut b, &mut unshot, &mut report);
    let input = report.input_power();
    let mut escaped = 0.0;
    // Light windows pass on, and light that arrived along window paths.
    let mut forwarded = 0.0;
    let mut through_received = 0.0;
    progress.start("solve", 100);
    let mut last_pct = 0u64;
    // A time limit bounds the shooting (the form factors are already paid).
    let deadline = settings
        .time_limit
        .map(|t| std::time::Instant::now() + std::time::Duration::from_secs_f64(t));
    loop {
        let mut best = usize::MAX;
        let mut best_power = 0.0;
        let mut total = 0.0;
        for (j, u) in unshot.iter().enumerate() {
            let p = (u[0] + u[1] + u[2]) * sys.patch_area[j];
            total += p;
            if p > best_power {
                best_power = p;
                best = j;
            }
        }
        report.residual = if input > 0.0 { total / input } else { 0.0 };
        report.unshot_power = total;
        if input > 0.0 {
            // Progress in decades of the residual, towards the threshold.
            let done = ((report.residual.max(settings.threshold).ln() / settings.threshold.ln())
                * 100.0)
                .clamp(0.0, 100.0) as u64;
            if done > last_pct {
                progress.advance(done - last_pct);
                last_pct = done;
            }
        }
        if best == usize::MAX || report.residual <= settings.threshold {
            report.converged = true;
            break;
        }
        if report.shots >= settings.max_shots
            || (report.shots % 64 == 0 && deadline.is_some_and(|d| std::time::Instant::now() > d))
        {
            break;
        }
        report.shots += 1;
        let db = unshot[best];
        unshot[best] = [0.0; 3];
        let shot_power = (db[0] + db[1] + db[2]) * sys.patch_area[best];
        let mut received = 0.0;
        for &(e, f) in &col[col_start[best]..col_start[best + 1]] {
            let e = e as usize;
            let f = f as f64;
            let rho = sys.reflectance[e];
            let p = sys.element_patch[e] as usize;
            let w = sys.element_area[e] / sys.patch_area[p];
            let mut inc = 0.0;
            for c in 0..3 {
                let h = db[c] * f; // irradiance gain, W m^-2
                let gain = rho[c] as f64 * h;
                b[e][c] += gain;
                if !direct_only {
                    unshot[p][c] += gain * w;
                }
                inc += h;
                let fwd = sys.forward.get(e).map_or(0.0, |v| v[c] as f64);
                absorbed += (1.0 - rho[c] as f64 - fwd) * h * sys.element_area[e];
                forwarded += fwd * h * sys.element_area[e];
            }
            received += inc * sys.element_area[e];
            // Diffuse transmission: the other face re-emits td of it.
            if let (Some(&t), Some(&td)) = (sys.twin.get(e), sys.transmittance.get(e)) {
                if t != crate::mesh::NO_TWIN {
                    let t = t as usize;
                    let pt = sys.element_patch[t] as usize;
                    let wt = sys.element_area[t] / sys.patch_area[pt];
                    for c in 0..3 {
                        let gain = td[c] as f64 * db[c] * f;
                        b[t][c] += gain;
                        if !direct_only {
                            unshot[pt][c] += gain * wt;
                        }
                        absorbed -= gain * sys.element_area[e];
                    }
                }
            }
        }
        // Paths through mirrors and filters (specular-to-diffuse).
        for &(e, chain, f) in &tcol[tcol_start[best]..tcol_start[best + 1]] {
            let e = e as usize;
            let f = f as f64;
            let att = sys
                .chain_attenuation
                .get(&chain)
                .copied()
                .unwrap_or(Rgb::BLACK);
            let rho = sys.reflectance[e];
            let p = sys.element_patch[e] as usize;
            let w = sys.element_area[e] / sys.patch_area[p];
            for c in 0..3 {
                let h = db[c] * att[c] as f64 * f;
                let gain = rho[c] as f64 * h;
                b[e][c] += gain;
                if !direct_only {
                    unshot[p][c] += gain * w;
                }
                absorbed += (1.0 - rho[c] as f64) * h * sys.element_area[e];
                through_received += h * sys.element_area[e];
            }
        }
        escaped += shot_power - received;
    }
    progress.finish();
    report.absorbed_power = absorbed;
    report.escaped_power = escaped + forwarded - through_received;
    if settings.ambient && !report.converged {
        // Cohen et al. 1988: ambient = R * (sum unshot A) / (sum A),
        // R = 1 / (1 - average reflectance).
        let area: f64 = sys.element_area.iter().sum();
        for c in 0..3 {
            let rho_avg: f64 = (0..n_e)
                .map(|e| sys.reflectance[e][c] as f64 * sys.element_area[e])
                .sum::<f64>()
                / area;
            let u: f64 = (0..n_p)
                .map(|j| unshot[j][c] * sys.patch_area[j])
                .sum::<f64>()
                / area;
            report.ambient[c] = u / (1.0 - rho_avg).max(1e-3);
        }
        for e in 0..n_e {
            for c in 0..3 {
                b[e][c] += sys.reflectance[e][c] as f64 * report.ambient[c];
            }
        }
    }
    let out = b
        .iter()
        .map(|v| Rgb::new(v[0] as f32, v[1] as f32, v[2] as f32))
        .collect();
    (out, report)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::progress::Silent;

    /// Two facing unit squares 1 apart, open (case c1 of
    /// radiosity_cases.json): the closed form
    /// B1 = (E1 + rho1 F E2) / (1 - rho1 rho2 F^2).
    #[test]
    fn two_patch_system_matches_the_closed_form() {
        let f = 0.199_824_895_698_387_46;
        let ff = FormFactors::from_dense(&[vec![0.0, f], vec![f, 0.0]]);
        let sys = System {
            element_patch: &[0, 1],
            element_area: &[1.0, 1.0],
            patch_area: &[1.0, 1.0],
            reflectance: &[Rgb::splat(0.3), Rgb::splat(0.6)],
            transmittance: &[],
            twin: &[],
            emission: &[Rgb::splat(1.0), Rgb::BLACK],
            form_factors: &ff,
            chain_attenuation: &Default::default(),
            forward: &[],
            direct: &[],
        };
        let settings = SolverSettings {
            threshold: 1e-9,
            ..Default::default()
        };
        let (b, r) = solve_progressive(&sys, &settings, &Silent);
        let d = 1.0 - 0.3 * 0.6 * f * f;
        assert!((b[0].r() as f64 - 1.0 / d).abs() < 1e-5);
        assert!((b[1].r() as f64 - 0.6 * f / d).abs() < 1e-5);
        assert!(r.converged);
        let balance = r.emitted_power - r.absorbed_power - r.escaped_power - r.unshot_power;
        assert!(balance.abs() < 1e-6 * r.emitted_power, "{r:?}");
    }

    #[test]
    fn the_shot_cap_stops_early_and_ambient_fills_in() {
        let f = 0.2;
        let rows: Vec<Vec<f64>> = (0..6)
            .map(|i| (0..6).map(|j| if i == j { 0.0 } else { f }).collect())
            .collect();
        let ff = FormFactors::from_dense(&rows);
        let ones = [1.0; 6];
        let refl = [Rgb::splat(0.5); 6];
        let mut em = [Rgb::BLACK; 6];
        em[0] = Rgb::splat(1.0);
        let sys = System {
            element_patch: &[0, 1, 2, 3, 4, 5],
            element_area: &ones,
            patch_area: &ones,
            reflectance: &refl,
            transmittance: &[],
            twin: &[],
            emission: &em,
            form_factors: &ff,
            chain_attenuation: &Default::default(),
            forward: &[],
            direct: &[],
        };
        let capped = SolverSettings {
            max_shots: 3,
            ..Default::default()
        };
        let (_, r) = solve_progressive(&sys, &capped, &Silent);
        assert_eq!(r.shots, 3);
        assert!(!r.converged && r.residual > 1e-3);
        // With the ambient term, the total power is already near the answer
        // sum A B = sum A E / (1 - rho) = 2.
        let (b, _) = solve_progressive(
            &sys,
            &SolverSettings {
                ambient: true,
                ..capped
            },
            &Silent,
        );
        let total: f32 = b.iter().map(|v| v.r()).sum();
        assert!((total - 2.0).abs() < 0.1, "{total}");
        let (b, _) = solve_progressive(&sys, &SolverSettings::default(), &Silent);
        let total: f32 = b.iter().map(|v| v.r()).sum();
        assert!((total - 2.0).abs() < 1e-3, "{total}");
    }
}
