//! Isolines of a field sampled on a regular grid: marching squares
//! (Lorensen and Cline's marching cubes in two dimensions), the isolux
//! lines of a lighting plan (Radiance `falsecolor -cl`).

/// A segment's two ends in grid coordinates (x = column, y = row index).
pub type Segment = [(f64, f64); 2];

/// The segments of the isoline `level` of `values` (row-major, `nx`
/// columns, `ny` rows): in each cell the crossings on its edges, linearly
/// interpolated, joined; a saddle (corners alternating) is decided by the
/// cell's mean. Cells with a NaN corner are skipped.
pub fn isolines(values: &[f64], nx: usize, ny: usize, level: f64) -> Vec<Segment> {
    let mut out = Vec::new();
    if nx < 2 || ny < 2 || values.len() != nx * ny {
        return out;
    }
    let at = |i: usize, j: usize| values[j * nx + i];
    for j in 0..ny - 1 {
        for i in 0..nx - 1 {
            let c = [at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)];
            if c.iter().any(|v| v.is_nan()) {
                continue;
            }
            cell(i as f64, j as f64, c, level, &mut out);
        }
    }
    out
}

/// One cell: corners c0 (i, j), c1 (i+1, j), c2 (i+1, j+1), c3 (i, j+1);
/// edge k runs from corner k to corner k+1.
fn cell(x: f64, y: f64, c: [f64; 4], level: f64, out: &mut Vec<Segment>) {
    const P: [(f64, f64); 4] = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)];
    let above = c.map(|v| v >= level);
    let cross = |k: usize| -> Option<(f64, f64)> {
        let (a, b) = (k, (k + 1) % 4);
        if above[a] == above[b] {
            return None;
        }
        let t = (level - c[a]) / (c[b] - c[a]);
        Some((
            x + P[a].0 + t * (P[b].0 - P[a].0),
            y + P[a].1 + t * (P[b].1 - P[a].1),
        ))
    };
    let e: Vec<(usize, (f64, f64))> = (0..4).filter_map(|k| cross(k).map(|p| (k, p))).collect();
    let p = |k: usize| e.iter().find(|(kk, _)| *kk == k).map(|(_, p)| *p);
    match e.len() {
        2 => out.push([e[0].1, e[1].1]),
        4 => {
            let centre_above = (c.iter().sum::<f64>() / 4.0) >= level;
            // The centre joins c0 and c2 when it is on their side.
            let pairs = if centre_above == above[0] {
                [(0, 1), (2, 3)]
            } else {
                [(3, 0), (1, 2)]
            };
            for (a, b) in pairs {
                if let (Some(pa), Some(pb)) = (p(a), p(b)) {
                    out.push([pa, pb]);
                }
            }
        }
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A radial field's isoline lies on the circle (within a tenth of a
    /// cell: linear interpolation of r across a cell), and closes.
    #[test]
    fn radial_isoline_on_the_circle() {
        let (n, cx, cy, r0) = (41, 20.3, 19.7, 12.0);
        let f: Vec<f64> = (0..n * n)
            .map(|k| (((k % n) as f64 - cx).powi(2) + ((k / n) as f64 - cy).powi(2)).sqrt())
            .collect();
        let segs = isolines(&f, n, n, r0);
        assert!(segs.len() > 60, "{} segments", segs.len());
        for s in &segs {
            for (x, y) in s {
                let r = ((x - cx).powi(2) + (y - cy).powi(2)).sqrt();
                assert!((r - r0).abs() < 0.1, "({x}, {y}) at r {r}");
            }
        }
        let len: f64 = segs
            .iter()
            .map(|[a, b]| ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt())
            .sum();
        let circ = 2.0 * std::f64::consts::PI * r0;
        assert!((len - circ).abs() < 0.01 * circ, "length {len} vs {circ}");
    }

    /// A linear field's isoline is exactly the line x = level.
    #[test]
    fn linear_isoline_is_exact() {
        let (nx, ny) = (8, 5);
        let f: Vec<f64> = (0..nx * ny).map(|k| (k % nx) as f64 * 2.0).collect();
        let segs = isolines(&f, nx, ny, 7.0);
        assert_eq!(segs.len(), ny - 1);
        for s in &segs {
            for (x, _) in s {
                assert!((x - 3.5).abs() < 1e-12);
            }
        }
    }
}
