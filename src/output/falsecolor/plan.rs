//! A sensor grid seen from above (`twopass illuminance --plot`): each
//! sensor a square cell of the grid spacing in its ramp colour, isolux
//! lines at the legend's ticks, and the legend (Radiance `falsecolor -cl`
//! on a plan).
//!
//! The plane is the one the sensors face: seen against the first
//! sensor's direction, the picture's right the world axis least along it
//! (X for a work plane facing +Y), its top the direction x right. The
//! spacing is the smallest gap between distinct sensor coordinates along
//! each axis (cells are rectangles where the two differ). Sensors on one regular lattice (the work-plane grid, or any
//! `.pts` file that is one) get contours; others are splatted on the
//! lattice of that spacing (a cell takes the mean of its sensors; empty
//! cells stay background) and get none, since marching squares needs the
//! full grid.

use glam::DVec3;

use super::canvas::Canvas;
use super::contour::isolines;
use super::legend::{with_legend, Layout};
use super::ramp::ramp;
use super::scale::Scale;
use crate::base::error::{Error, Result};

const EMPTY: [u8; 3] = [24, 24, 24];
const LINE: [u8; 3] = [0, 0, 0];

/// The sensors on a lattice in their plane.
#[derive(Debug, Clone, PartialEq)]
pub struct Lattice {
    pub nu: usize,
    pub nv: usize,
    /// Row-major (`nu` columns, row 0 the plane's lowest v); NaN empty.
    pub values: Vec<f64>,
    /// Every node holds exactly one sensor.
    pub regular: bool,
    /// The cells' height over their width (the v spacing over the u).
    pub aspect: f64,
}

/// The lattice of `positions` seen along `normal`, with `values`.
pub fn lattice(positions: &[DVec3], normal: DVec3, values: &[f64]) -> Result<Lattice> {
    let n = normal.normalize_or_zero();
    if positions.is_empty() || positions.len() != values.len() || n == DVec3::ZERO {
        return Err(Error::setting(
            "--plot",
            positions.len(),
            "a plan needs sensors, each with a value",
        ));
    }
    let axes = [DVec3::X, DVec3::Y, DVec3::Z];
    let least = axes
        .into_iter()
        .min_by(|a, b| a.dot(n).abs().total_cmp(&b.dot(n).abs()))
        .unwrap_or(DVec3::X);
    let u_axis = (least - n * least.dot(n)).normalize();
    let v_axis = n.cross(u_axis);
    let uv: Vec<(f64, f64)> = positions
        .iter()
        .map(|p| (p.dot(u_axis), p.dot(v_axis)))
        .collect();
    let (du, u0, nu) = axis(uv.iter().map(|p| p.0));
    let (dv, v0, nv) = axis(uv.iter().map(|p| p.1));
    // One spacing per axis (the work-plane grid's may differ); a single
    // row or column takes the other's.
    let su = du.or(dv).unwrap_or(1.0);
    let sv = dv.or(du).unwrap_or(1.0);
    let (nu, nv) = (nu.max(1), nv.max(1));
    if nu * nv > 4_000_000 {
        return Err(Error::setting(
            "--plot",
            nu * nv,
            "the sensors' lattice is too fine to draw (over 4 million cells)",
        ));
    }
    let mut sum = vec![0.0; nu * nv];
    let mut count = vec![0u32; nu * nv];
    let mut on_node = true;
    for (&(u, v), &e) in uv.iter().zip(values) {
        let (fi, fj) = ((u - u0) / su, (v - v0) / sv);
        let (i, j) = (fi.round() as usize, fj.round() as usize);
        on_node &= (fi - i as f64).abs() < 1e-3 && (fj - j as f64).abs() < 1e-3;
        let k = j.min(nv - 1) * nu + i.min(nu - 1);
        sum[k] += e;
        count[k] += 1;
    }
    let regular = on_node && count.iter().all(|&c| c == 1);
    let values = sum
        .iter()
        .zip(&count)
        .map(|(s, &c)| if c == 0 { f64::NAN } else { s / c as f64 })
        .collect();
    Ok(Lattice {
        nu,
        nv,
        values,
        regular,
        aspect: sv / su,
    })
}

/// The smallest gap between distinct coordinates (None: all one), the
/// lowest coordinate, and the nodes at that gap.
fn axis(c: impl Iterator<Item = f64>) -> (Option<f64>, f64, usize) {
    let mut v: Vec<f64> = c.collect();
    v.sort_by(f64::total_cmp);
    let lo = v.first().copied().unwrap_or(0.0);
    let extent = v.last().copied().unwrap_or(0.0) - lo;
    let tol = 1e-6 * extent.max(1e-9);
    let gap = v
        .windows(2)
        .map(|w| w[1] - w[0])
        .filter(|&d| d > tol)
        .min_by(f64::total_cmp);
    let n = gap.map_or(1, |g| (extent / g).round() as usize + 1);
    (gap, lo, n)
}

/// The plan picture of `grid` on `scale` with the legend; contours at
/// the ticks strictly inside the scale where the lattice is regular.
pub fn plan_picture(grid: &Lattice, scale: &Scale, unit: &str) -> (Canvas, Layout) {
    let aspect = grid.aspect.clamp(0.05, 20.0);
    let px = (480.0 / (grid.nu as f64).max(grid.nv as f64 * aspect)).clamp(2.0, 64.0);
    let (pw, ph) = (px.round() as u32, (px * aspect).round().max(1.0) as u32);
    let (w, h) = (grid.nu as u32 * pw, grid.nv as u32 * ph);
    let mut body = Canvas::new(w, h, EMPTY);
    for (k, &e) in grid.values.iter().enumerate() {
        if e.is_nan() {
            continue;
        }
        let (i, j) = ((k % grid.nu) as u32, (k / grid.nu) as u32);
        let c = ramp(scale.fraction(e));
        let y0 = (grid.nv as u32 - 1 - j) * ph;
        for y in y0..y0 + ph {
            for x in i * pw..(i + 1) * pw {
                body.set(x as i64, y as i64, c);
            }
        }
    }
    if grid.regular {
        let to_px = |(x, y): (f64, f64)| {
            (
                (x + 0.5) * pw as f64,
                (grid.nv as f64 - 0.5 - y) * ph as f64,
            )
        };
        for t in scale.ticks() {
            if t <= 0.0 || t >= scale.max() {
                continue;
            }
            for [a, b] in isolines(&grid.values, grid.nu, grid.nv, t) {
                line(&mut body, to_px(a), to_px(b));
            }
        }
    }
    with_legend(&body, scale, unit)
}

/// A one-pixel line from `a` to `b` (pixel coordinates, DDA).
fn line(c: &mut Canvas, a: (f64, f64), b: (f64, f64)) {
    let steps = (b.0 - a.0).abs().max((b.1 - a.1).abs()).ceil().max(1.0) as usize;
    for k in 0..=steps {
        let t = k as f64 / steps as f64;
        let (x, y) = (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
        c.set(x.floor() as i64, y.floor() as i64, LINE);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 5 x 3 work-plane grid facing up is regular, X to the right and
    /// -Z up the picture; one sensor missing leaves it irregular.
    #[test]
    fn workplane_is_regular() {
        let mut p = Vec::new();
        let mut e = Vec::new();
        for j in 0..3 {
            for i in 0..5 {
                p.push(DVec3::new(
                    0.5 + 0.25 * i as f64,
                    0.8,
                    2.0 - 0.25 * j as f64,
                ));
                e.push(i as f64 + 10.0 * j as f64);
            }
        }
        let g = lattice(&p, DVec3::Y, &e).unwrap();
        assert!(g.regular && g.nu == 5 && g.nv == 3);
        // Row 0 is the lowest v = -z: the largest z, j = 0.
        assert_eq!(g.values[..5], [0.0, 1.0, 2.0, 3.0, 4.0]);
        let g = lattice(&p[1..], DVec3::Y, &e[1..]).unwrap();
        assert!(!g.regular && g.values[0].is_nan());
    }
}
