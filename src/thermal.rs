//! Radiative heat exchange between grey, diffuse surfaces by the net
//! radiation method (the radiosity equations of heat transfer: Hottel &
//! Sarofim 1967; Sparrow & Cess 1978; Modest, "Radiative Heat Transfer",
//! 3rd ed., section 5.3), on the view factors of [`crate::viewfactors`].
//!
//! Each surface `i` (area `A_i`, emissivity `eps_i` in (0, 1]) has one
//! radiosity `J_i` (W/m2 leaving it) and irradiation `G_i` (W/m2 arriving),
//! both uniform over it. What no surface covers is the surroundings, a
//! black surface at `T_s` (0 K when not given) that surface `i` sees with
//! `F_is = 1 - sum_j F_ij`:
//!
//! ```text
//!   G_i = sum_j F_ij J_j + F_is sigma T_s^4
//!   J_i = eps_i sigma T_i^4 + (1 - eps_i) G_i      (temperature known)
//!   J_i - G_i = q_i                                 (net flux known)
//! ```
//!
//! one linear equation per surface in the `J`s, solved densely
//! ([`dense`]). The net flux leaving a surface is `q_i = J_i - G_i`
//! (= `eps_i (sigma T_i^4 - G_i)`), its rate `Q_i = A_i q_i`; an unknown
//! temperature follows from `sigma T_i^4 = G_i + q_i / eps_i`. SI units,
//! sigma = 5.670374419e-8 W m^-2 K^-4 (CODATA 2018).
//!
//! Bookkeeping: with reciprocal factors `A_i F_ij = A_j F_ji` (both
//! `viewfactors` modes), what the surfaces lose is what the surroundings
//! take, `sum_i Q_i = sum_i A_i F_is (J_i - sigma T_s^4)`; the
//! [`Summary`] holds both sides and their difference.
//!
//! [`gebhart`] gives the exchange factors of Gebhart (1957): the fraction
//! of what `i` emits that `j` absorbs, after every diffuse reflection.
//!
//! Invariants its tests check (`tests/thermal.rs`): parallel plates,
//! concentric cylinders and spheres, a three-surface enclosure with one
//! re-radiating surface and a cavity's apparent emissivity against their
//! textbook formulas; the energy balance; Gebhart factors' rows summing to
//! 1, their reciprocity and their heat rates equal to the net radiation
//! method's.

pub mod dense;
pub mod gebhart;
pub mod surfaces_file;

use serde::Serialize;

use crate::base::error::{Error, Location, Result};
use crate::viewfactors::ViewFactors;

pub use gebhart::{gebhart, Gebhart};

/// Stefan-Boltzmann constant, W m^-2 K^-4 (CODATA 2018, exact in SI 2019).
pub const STEFAN_BOLTZMANN: f64 = 5.670_374_419e-8;

/// What is known about a surface besides its emissivity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Condition {
    /// Its temperature, K (> 0).
    Temperature(f64),
    /// Its net radiative flux leaving it, W/m2 (0: re-radiating, adiabatic).
    HeatFlux(f64),
}

/// One surface of the problem, in the view factors' order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceSpec {
    /// Hemispherical emissivity (= absorptivity, grey), in (0, 1].
    pub emissivity: f64,
    pub condition: Condition,
}

/// The surfaces' properties and the surroundings.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// One per surface of the view factors, in their order.
    pub surfaces: Vec<SurfaceSpec>,
    /// Temperature of the black surroundings (what no surface covers), K;
    /// `None`: 0 K (they emit nothing).
    pub surroundings_temperature: Option<f64>,
}

/// The result for one surface.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct SurfaceExchange {
    pub name: String,
    /// m2 (the model's length unit squared: give the model in metres).
    pub area: f64,
    /// K (imposed, or solved for where the flux was imposed).
    pub temperature: f64,
    /// Net radiative flux leaving the surface, `J - G`, W/m2.
    pub heat_flux: f64,
    /// `A q`, W.
    pub heat_rate: f64,
    /// `J`, W/m2.
    pub radiosity: f64,
    /// `G`, W/m2.
    pub irradiation: f64,
}

/// The energy balance and what the result rests on.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Summary {
    /// K (0 when the file gave none).
    pub surroundings_temperature: f64,
    /// `sum_i A_i F_is / sum_i A_i`: the area-weighted share of the
    /// surfaces' view that falls on the surroundings (0 for a closed
    /// enclosure, up to the view factors' closure error).
    pub surroundings_view: f64,
    /// Net rate the surroundings absorb, `sum_i A_i F_is (J_i - sigma T_s^4)`, W.
    pub surroundings_heat_rate: f64,
    /// `sum_i Q_i`, W.
    pub total_heat_rate: f64,
    /// `total_heat_rate - surroundings_heat_rate`, W (0 up to rounding).
    pub balance: f64,
    /// `|balance|` over the largest `|Q_i|` (or the surroundings' rate).
    pub balance_relative: f64,
    pub stefan_boltzmann: f64,
    /// The view factors' own summary line (mode, row sums, reciprocity).
    pub view_factors: String,
}

/// The net radiation method's result.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Exchange {
    pub surfaces: Vec<SurfaceExchange>,
    pub summary: Summary,
}

/// The share of a closed enclosure's view below which every surface
/// having an imposed flux leaves the temperatures undetermined (the
/// system's matrix `I - F` is singular for a closed enclosure).
const CLOSED: f64 = 1e-3;

fn problem_error(message: String) -> Error {
    Error::invalid(Location::file(""), message)
}

/// Checks the problem against the view factors: one spec per surface,
/// emissivities in (0, 1], temperatures above 0 K, fluxes finite.
pub fn validate(vf: &ViewFactors, problem: &Problem) -> Result<()> {
    if problem.surfaces.len() != vf.surfaces.len() {
        return Err(problem_error(format!(
            "{} surface specifications for {} surfaces",
            problem.surfaces.len(),
            vf.surfaces.len()
        )));
    }
    let mut errors = Vec::new();
    for (s, spec) in vf.surfaces.iter().zip(&problem.surfaces) {
        let e = spec.emissivity;
        if !(e > 0.0 && e <= 1.0) {
            errors.push(problem_error(format!(
                "surface {}: emissivity {e} outside (0, 1]",
                s.name
            )));
        }
        match spec.condition {
            Condition::Temperature(t) if !(t > 0.0 && t.is_finite()) => errors.push(problem_error(
                format!("surface {}: temperature {t} K is not above 0", s.name),
            )),
            Condition::HeatFlux(q) if !q.is_finite() => errors.push(problem_error(format!(
                "surface {}: heat flux {q} is not finite",
                s.name
            ))),
            _ => {}
        }
    }
    if let Some(t) = problem.surroundings_temperature {
        if !(t > 0.0 && t.is_finite()) {
            errors.push(problem_error(format!(
                "surroundings: temperature {t} K is not above 0"
            )));
        }
    }
    Error::collect(errors).map_or(Ok(()), Err)
}

/// `F_is = 1 - sum_j F_ij`, the view of the surroundings.
pub fn surroundings_factors(vf: &ViewFactors) -> Vec<f64> {
    vf.f.iter()
        .map(|row| 1.0 - row.iter().sum::<f64>())
        .collect()
}

/// Solves the net radiation method for `problem` on the view factors `vf`.
pub fn solve(vf: &ViewFactors, problem: &Problem) -> Result<Exchange> {
    validate(vf, problem)?;
    let n = vf.surfaces.len();
    let sigma = STEFAN_BOLTZMANN;
    let t_s = problem.surroundings_temperature.unwrap_or(0.0);
    let e_s = sigma * t_s.powi(4);
    let f_s = surroundings_factors(vf);
    let area: Vec<f64> = vf.surfaces.iter().map(|s| s.area).collect();
    let total_area: f64 = area.iter().sum();
    let view = if total_area > 0.0 {
        area.iter().zip(&f_s).map(|(a, f)| a * f).sum::<f64>() / total_area
    } else {
        0.0
    };
    let any_temperature = problem
        .surfaces
        .iter()
        .any(|s| matches!(s.condition, Condition::Temperature(_)));
    if !any_temperature && view.abs() < CLOSED {
        return Err(problem_error(format!(
            "every surface has an imposed heat flux and the enclosure is closed (the surroundings \
             take {view:.1e} of the view): the temperatures are undetermined; give one surface a \
             temperature"
        )));
    }
    // Row i: J_i - c_i sum_j F_ij J_j = r_i, c_i = 1 - eps_i (known T) or 1.
    let mut a = vec![0f64; n * n];
    let mut rhs = vec![0f64; n];
    for (i, spec) in problem.surfaces.iter().enumerate() {
        let (c, r) = match spec.condition {
            Condition::Temperature(t) => {
                let eps = spec.emissivity;
                (
                    1.0 - eps,
                    eps * sigma * t.powi(4) + (1.0 - eps) * f_s[i] * e_s,
                )
            }
            Condition::HeatFlux(q) => (1.0, q + f_s[i] * e_s),
        };
        for j in 0..n {
            a[i * n + j] = f64::from(u8::from(i == j)) - c * vf.f[i][j];
        }
        rhs[i] = r;
    }
    let lu = dense::Lu::new(n, a).ok_or_else(|| {
        problem_error(
            "the net radiation equations are singular: the temperatures are undetermined \
             (a closed enclosure whose surfaces all have an imposed heat flux?)"
                .to_string(),
        )
    })?;
    let j = lu.solve(&rhs);
    let mut surfaces = Vec::with_capacity(n);
    let mut errors = Vec::new();
    for (i, spec) in problem.surfaces.iter().enumerate() {
        let g = vf.f[i].iter().zip(&j).map(|(f, j)| f * j).sum::<f64>() + f_s[i] * e_s;
        let (t, q) = match spec.condition {
            Condition::Temperature(t) => (t, j[i] - g),
            Condition::HeatFlux(q) => {
                let eb = g + q / spec.emissivity;
                if eb <= 0.0 {
                    errors.push(problem_error(format!(
                        "surface {}: an imposed heat flux of {q} W/m2 would need a temperature \
                         at or below 0 K (it may absorb at most eps G = {:.6e} W/m2)",
                        vf.surfaces[i].name,
                        spec.emissivity * g
                    )));
                }
                ((eb.max(0.0) / sigma).powf(0.25), q)
            }
        };
        surfaces.push(SurfaceExchange {
            name: vf.surfaces[i].name.clone(),
            area: area[i],
            temperature: t,
            heat_flux: q,
            heat_rate: area[i] * q,
            radiosity: j[i],
            irradiation: g,
        });
    }
    if let Some(e) = Error::collect(errors) {
        return Err(e);
    }
    let total: f64 = surfaces.iter().map(|s| s.heat_rate).sum();
    let taken: f64 = (0..n).map(|i| area[i] * f_s[i] * (j[i] - e_s)).sum();
    let largest = surfaces
        .iter()
        .map(|s| s.heat_rate.abs())
        .fold(taken.abs(), f64::max);
    let balance = total - taken;
    Ok(Exchange {
        surfaces,
        summary: Summary {
            surroundings_temperature: t_s,
            surroundings_view: view,
            surroundings_heat_rate: taken,
            total_heat_rate: total,
            balance,
            balance_relative: if largest > 0.0 {
                balance.abs() / largest
            } else {
                0.0
            },
            stefan_boltzmann: sigma,
            view_factors: vf.summary(),
        },
    })
}

/// Quotes a CSV field where it needs it (RFC 4180).
pub(crate) fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

impl Exchange {
    /// CSV: `name,area,temperature,heat_flux,heat_rate,radiosity,irradiation`,
    /// one row per surface in the model's order, then the summary as `#`
    /// comment lines.
    pub fn to_csv(&self) -> String {
        let mut out =
            String::from("name,area,temperature,heat_flux,heat_rate,radiosity,irradiation\n");
        for s in &self.surfaces {
            out.push_str(&format!(
                "{},{},{},{},{},{},{}\n",
                csv_field(&s.name),
                s.area,
                s.temperature,
                s.heat_flux,
                s.heat_rate,
                s.radiosity,
                s.irradiation
            ));
        }
        for line in self.summary_lines() {
            out.push_str(&format!("# {line}\n"));
        }
        out
    }

    /// The summary in words, a few lines.
    pub fn summary_lines(&self) -> Vec<String> {
        let s = &self.summary;
        vec![
            format!(
                "surroundings: {} K, {:.4e} of the view, absorbing {:.6e} W",
                s.surroundings_temperature, s.surroundings_view, s.surroundings_heat_rate
            ),
            format!(
                "energy balance: surfaces lose {:.6e} W, surroundings take {:.6e} W, difference {:.3e} W ({:.1e} relative)",
                s.total_heat_rate, s.surroundings_heat_rate, s.balance, s.balance_relative
            ),
            format!("view factors: {}", s.view_factors),
        ]
    }
}
