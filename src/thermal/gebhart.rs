//! Gebhart's absorption factors (B. Gebhart, "Unified treatment for
//! thermal radiation transfer processes", ASME 1957; Modest section 5.4;
//! also called script-F exchange factors up to a factor eps): `B_ij`, the
//! fraction of the power emitted by surface `i` that surface `j` absorbs,
//! directly or after any number of diffuse reflections,
//!
//! ```text
//!   B_ij = F_ij eps_j + sum_k F_ik (1 - eps_k) B_kj,
//! ```
//!
//! solved as `(I - F diag(1 - eps)) B = F diag(eps)`, with one more column
//! for the black surroundings (`B_is = F_is + sum_k F_ik (1 - eps_k) B_ks`).
//! Each row sums to 1 (all emitted power is absorbed somewhere) and
//! `eps_i A_i B_ij = eps_j A_j B_ji` where the view factors are reciprocal.
//! The script-F factor of the zone method is `A_i eps_i B_ij`.

use serde::Serialize;

use super::{dense::Lu, problem_error, surroundings_factors};
use crate::base::error::Result;
use crate::viewfactors::ViewFactors;

/// The matrix of Gebhart factors.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Gebhart {
    /// The columns: the surfaces in the model's order, then `surroundings`.
    pub to: Vec<String>,
    /// `B[i][j]`, one row per surface (`n` rows of `n + 1`).
    #[serde(rename = "B")]
    pub b: Vec<Vec<f64>>,
}

/// Gebhart factors of the surfaces of `vf` with these emissivities (one
/// per surface, in (0, 1]).
pub fn gebhart(vf: &ViewFactors, emissivity: &[f64]) -> Result<Gebhart> {
    let n = vf.surfaces.len();
    if emissivity.len() != n {
        return Err(problem_error(format!(
            "{} emissivities for {n} surfaces",
            emissivity.len()
        )));
    }
    for (s, &e) in vf.surfaces.iter().zip(emissivity) {
        if !(e > 0.0 && e <= 1.0) {
            return Err(problem_error(format!(
                "surface {}: emissivity {e} outside (0, 1]",
                s.name
            )));
        }
    }
    let f_s = surroundings_factors(vf);
    let mut a = vec![0f64; n * n];
    for i in 0..n {
        for k in 0..n {
            a[i * n + k] = f64::from(u8::from(i == k)) - vf.f[i][k] * (1.0 - emissivity[k]);
        }
    }
    let lu = Lu::new(n, a).ok_or_else(|| {
        problem_error(
            "Gebhart factors: I - F (1 - eps) is singular (a closed enclosure of perfect \
             reflectors?)"
                .to_string(),
        )
    })?;
    let mut b = vec![vec![0f64; n + 1]; n];
    for j in 0..=n {
        let rhs: Vec<f64> = (0..n)
            .map(|i| {
                if j < n {
                    vf.f[i][j] * emissivity[j]
                } else {
                    f_s[i]
                }
            })
            .collect();
        for (i, v) in lu.solve(&rhs).into_iter().enumerate() {
            b[i][j] = v;
        }
    }
    let mut to: Vec<String> = vf.surfaces.iter().map(|s| s.name.clone()).collect();
    to.push("surroundings".to_string());
    Ok(Gebhart { to, b })
}
