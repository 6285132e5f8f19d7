//! The progressive refinement solver (Cohen, Chen, Wallace & Greenberg
//! 1988; the paper's 3.1, 3.11 and 3.13): each shot takes the patch with
//! the most unshot power and adds `rho_e F_ej dB_j` to every element that
//! sees it, directly, through its twin (diffuse transmission) and along
//! paths through mirror and filter windows; the elements' gains become
//! their patches' unshot radiosity.
//!
//! Its own file because the solver is a concept apart from how the factors
//! are found ([`super::form_factors`]): it reads them by patch and keeps the
//! energy bookkeeping (emitted = absorbed + escaped + unshot).
//!
//! Invariants (tests here and in `tests/`): the closed form of two patches;
//! the furnace; a shot cap stops early and the ambient term fills in.

use super::{direct, FormFactors};
use crate::base::color::Rgb;
use crate::base::progress::Progress;
use crate::radiosity::direct_light::DirectLight;
use crate::radiosity::report::SolveReport;
use crate::scene::settings::{Mode, SolverSettings};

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

/// Progressive refinement: returns element radiosities and the report.
pub fn solve_progressive(
    sys: &System,
    settings: &SolverSettings,
    progress: &dyn Progress,
) -> (Vec<Rgb>, SolveReport) {
    let (col_start, col) = sys.form_factors.columns();
    let (tcol_start, tcol) = sys.form_factors.through_columns();
    // Direct light only: emitted power is shot once, and what it lights
    // is not shot again.
    let direct_only = settings.mode == Mode::Direct;
    let (mut b, mut unshot, emitted) = emit(sys);
    let mut report = SolveReport {
        emitted_power: emitted,
        ..Default::default()
    };
    delivery_ratios(sys, &col_start, &col, &mut report);
    let absorbed = direct::receive_direct(sys, direct_only, &mut b, &mut unshot, &mut report);
    let input = report.input_power();
    let mut tally = Tally {
        absorbed,
        ..Default::default()
    };
    progress.start("solve", 100);
    let mut last_pct = 0u64;
    // A time limit bounds the shooting (the form factors are already paid).
    let deadline = settings
        .time_limit
        .map(|t| std::time::Instant::now() + std::time::Duration::from_secs_f64(t));
    loop {
        let (best, total) = largest_unshot(&unshot, sys.patch_area);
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
        let column = &col[col_start[best]..col_start[best + 1]];
        let received = shoot(
            sys,
            column,
            db,
            direct_only,
            &mut b,
            &mut unshot,
            &mut tally,
        );
        let through = &tcol[tcol_start[best]..tcol_start[best + 1]];
        shoot_through_windows(
            sys,
            through,
            db,
            direct_only,
            &mut b,
            &mut unshot,
            &mut tally,
        );
        tally.escaped += shot_power - received;
    }
    progress.finish();
    report.absorbed_power = tally.absorbed;
    report.escaped_power = tally.escaped + tally.forwarded - tally.through_received;
    if settings.ambient && !report.converged {
        add_ambient(sys, &unshot, &mut b, &mut report);
    }
    let out = b
        .iter()
        .map(|v| Rgb::new(v[0] as f32, v[1] as f32, v[2] as f32))
        .collect();
    (out, report)
}

/// Where the shots' power went, W (sums of bands), for the bookkeeping.
#[derive(Debug, Default)]
struct Tally {
    /// Absorbed by the elements (with the direct lights' first bounce).
    absorbed: f64,
    /// Shot but received by no element (seen nothing).
    escaped: f64,
    /// Passed on by window surfaces along window paths.
    forwarded: f64,
    /// Arrived along window paths.
    through_received: f64,
}

/// The emitted radiosity of every element, `(B, unshot per patch, emitted
/// power)`.
fn emit(sys: &System) -> (Vec<[f64; 3]>, Vec<[f64; 3]>, f64) {
    let n_e = sys.element_patch.len();
    let n_p = sys.patch_area.len();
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
    (b, unshot, emitted)
}

/// Delivery ratio of each patch's column (sum_e A_e F_ej / A_j): the
/// largest, and how many patches exceed 1.01.
fn delivery_ratios(
    sys: &System,
    col_start: &[usize],
    col: &[(u32, f32)],
    report: &mut SolveReport,
) {
    let n_p = sys.patch_area.len();
    for j in 0..n_p {
        let delivered: f64 = col[col_start[j]..col_start[j + 1]]
            .iter()
            .map(|&(e, f)| sys.element_area[e as usize] * f as f64)
            .sum();
        let r = delivered / sys.patch_area[j];
        report.max_delivery_ratio = report.max_delivery_ratio.max(r);
        report.patches_over_delivering += (r > 1.01) as usize;
    }
}

/// The patch with the most unshot power (`usize::MAX` if none) and the
/// total unshot power.
fn largest_unshot(unshot: &[[f64; 3]], patch_area: &[f64]) -> (usize, f64) {
    let mut best = usize::MAX;
    let mut best_power = 0.0;
    let mut total = 0.0;
    for (j, u) in unshot.iter().enumerate() {
        let p = (u[0] + u[1] + u[2]) * patch_area[j];
        total += p;
        if p > best_power {
            best_power = p;
            best = j;
        }
    }
    (best, total)
}

/// One shot's direct paths: the unshot radiosity `db` of a patch through
/// its `column` of `(element, F)` to every element that sees it, and from
/// there through twins (diffuse transmission). Returns the power received.
fn shoot(
    sys: &System,
    column: &[(u32, f32)],
    db: [f64; 3],
    direct_only: bool,
    b: &mut [[f64; 3]],
    unshot: &mut [[f64; 3]],
    tally: &mut Tally,
) -> f64 {
    let mut received = 0.0;
    for &(e, f) in column {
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
            tally.absorbed += (1.0 - rho[c] as f64 - fwd) * h * sys.element_area[e];
            tally.forwarded += fwd * h * sys.element_area[e];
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
                    tally.absorbed -= gain * sys.element_area[e];
                }
            }
        }
    }
    received
}

/// One shot's paths through mirrors and filters (specular-to-diffuse):
/// `db` through the patch's `(element, chain, F)` factors, attenuated by
/// each chain.
fn shoot_through_windows(
    sys: &System,
    through: &[(u32, u32, f32)],
    db: [f64; 3],
    direct_only: bool,
    b: &mut [[f64; 3]],
    unshot: &mut [[f64; 3]],
    tally: &mut Tally,
) {
    for &(e, chain, f) in through {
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
            tally.absorbed += (1.0 - rho[c] as f64) * h * sys.element_area[e];
            tally.through_received += h * sys.element_area[e];
        }
    }
}

/// Cohen et al. 1988's ambient term for a solution stopped early, added to
/// every element's radiosity for display.
fn add_ambient(sys: &System, unshot: &[[f64; 3]], b: &mut [[f64; 3]], report: &mut SolveReport) {
    let n_e = sys.element_patch.len();
    let n_p = sys.patch_area.len();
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::progress::Silent;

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
