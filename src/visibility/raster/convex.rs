//! Scan conversion of one convex polygon already clipped and snapped to
//! fixed-point screen coordinates: its edges with the top-left bias, the
//! affine 1/w plane, the per-row spans found exactly in integers, and the
//! depth-tested fill of each span. Its own file because it is the inner
//! loop of every rasterised view and shares with the clipping and the
//! buffer types only the fixed-point constants.

use super::{ItemBuffer, MAX_CLIPPED, ONE, SUBPIXEL_BITS};

#[inline]
fn is_top_left(dx: i64, dy: i64) -> bool {
    dy < 0 || (dy == 0 && dx > 0)
}

/// floor(a / b) for b > 0.
#[inline]
fn floor_div(a: i64, b: i64) -> i64 {
    a.div_euclid(b)
}

/// ceil(a / b) for b > 0.
#[inline]
fn ceil_div(a: i64, b: i64) -> i64 {
    -(-a).div_euclid(b)
}

/// Scan-converts a convex polygon in fixed-point screen coordinates: for
/// each pixel row, the span of pixel centres where every edge function is
/// non-negative (with the top-left bias) is found exactly in integers, then
/// depth-tested pixel by pixel.
pub(super) fn convex(target: &mut ItemBuffer, xs: &[i64], ys: &[i64], iw: &[f32], item: u32) {
    let area = twice_area(xs, ys);
    if area == 0 {
        return;
    }
    let edges = Edges::new(xs, ys, area);
    let width = target.width as i64;
    let height = target.height as i64;
    let (min_y, max_y) = ys
        .iter()
        .fold((i64::MAX, i64::MIN), |(lo, hi), &y| (lo.min(y), hi.max(y)));
    let py0 = ceil_div(min_y - ONE / 2, ONE).max(0);
    let py1 = floor_div(max_y - ONE / 2, ONE).min(height - 1);
    if py0 > py1 {
        return;
    }
    let Some(plane) = DepthPlane::new(xs, ys, iw) else {
        return;
    };
    let dz_px = (plane.dzdx * ONE as f64) as f32;
    let mut spans = Spans::new(&edges, py0 * ONE + ONE / 2);
    for py in py0..=py1 {
        let cy = py * ONE + ONE / 2;
        let (lo, hi) = spans.next_row(&edges, width);
        if lo > hi {
            continue;
        }
        let cx = lo * ONE + ONE / 2;
        let z_start = plane.at(cx, cy);
        fill_span(target, py, (lo, hi), z_start, dz_px, item);
    }
}

/// A convex polygon's edges (a -> b) in positive winding order, zero-length
/// ones dropped: what each row's span is bounded by.
struct Edges {
    ex: [i64; MAX_CLIPPED],
    ey: [i64; MAX_CLIPPED],
    edx: [i64; MAX_CLIPPED],
    edy: [i64; MAX_CLIPPED],
    bias: [i64; MAX_CLIPPED],
    n: usize,
}

impl Edges {
    /// The edges of the polygon `xs, ys` of twice signed area `area` (not
    /// zero), made positive in winding.
    #[inline]
    fn new(xs: &[i64], ys: &[i64], area: i64) -> Edges {
        let n = xs.len();
        let mut e = Edges {
            ex: [0i64; MAX_CLIPPED],
            ey: [0i64; MAX_CLIPPED],
            edx: [0i64; MAX_CLIPPED],
            edy: [0i64; MAX_CLIPPED],
            bias: [0i64; MAX_CLIPPED],
            n: 0,
        };
        let mut m = 0;
        for k in 0..n {
            let (a, b) = if area > 0 {
                (k, (k + 1) % n)
            } else {
                ((k + 1) % n, k)
            };
            // Clipping and snapping can repeat a vertex: a zero-length edge
            // bounds nothing.
            if xs[a] == xs[b] && ys[a] == ys[b] {
                continue;
            }
            e.ex[m] = xs[a];
            e.ey[m] = ys[a];
            // Our y runs down, so a positive shoelace area is clockwise on
            // screen; the edge function below is positive inside for it.
            e.edx[m] = xs[b] - xs[a];
            e.edy[m] = ys[b] - ys[a];
            e.bias[m] = if is_top_left(e.edx[m], e.edy[m]) {
                0
            } else {
                -1
            };
            m += 1;
        }
        e.n = m;
        e
    }
}

/// Twice the signed (shoelace) area of the polygon `xs, ys`.
#[inline]
fn twice_area(xs: &[i64], ys: &[i64]) -> i64 {
    let n = xs.len();
    let mut area = 0i64;
    for k in 0..n {
        let l = (k + 1) % n;
        area += xs[k] * ys[l] - xs[l] * ys[k];
    }
    area
}

/// 1/w as an affine function of the screen position (fixed-point units).
struct DepthPlane {
    x0: f64,
    y0: f64,
    z0: f64,
    dzdx: f64,
    dzdy: f64,
}

impl DepthPlane {
    /// From the polygon's widest-spread corner triple; `None` when that
    /// triple is degenerate.
    #[inline]
    fn new(xs: &[i64], ys: &[i64], iw: &[f32]) -> Option<DepthPlane> {
        let n = xs.len();
        let (mut best, mut tri) = (0i64, (0, 1, 2));
        for k in 1..n - 1 {
            let a2 = ((xs[k] - xs[0]) * (ys[k + 1] - ys[0])
                - (ys[k] - ys[0]) * (xs[k + 1] - xs[0]))
                .abs();
            if a2 > best {
                best = a2;
                tri = (0, k, k + 1);
            }
        }
        let (i0, i1, i2) = tri;
        let (x0, y0, z0) = (xs[i0] as f64, ys[i0] as f64, iw[i0] as f64);
        let (x1, y1, z1) = (xs[i1] as f64, ys[i1] as f64, iw[i1] as f64);
        let (x2, y2, z2) = (xs[i2] as f64, ys[i2] as f64, iw[i2] as f64);
        let det = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0);
        if det == 0.0 {
            return None;
        }
        let dzdx = ((z1 - z0) * (y2 - y0) - (z2 - z0) * (y1 - y0)) / det;
        let dzdy = ((x1 - x0) * (z2 - z0) - (x2 - x0) * (z1 - z0)) / det;
        Some(DepthPlane {
            x0,
            y0,
            z0,
            dzdx,
            dzdy,
        })
    }

    /// 1/w at the screen position (`cx`, `cy`).
    #[inline]
    fn at(&self, cx: i64, cy: i64) -> f32 {
        (self.z0 + self.dzdx * (cx as f64 - self.x0) + self.dzdy * (cy as f64 - self.y0)) as f32
    }
}

/// Each edge's bound on the row's span, stepped row by row: a sloped edge
/// bounds it by floor(c / |dy|), where c = dx (cy - ay) + dy ax + bias grows
/// by dx ONE per row, kept exactly as a quotient and remainder (no division
/// in the loop); a flat edge by the sign of c. The edges are split by the
/// side of the span they bound.
struct Spans {
    q: [i64; MAX_CLIPPED],
    r: [i64; MAX_CLIPPED],
    dq: [i64; MAX_CLIPPED],
    dr: [i64; MAX_CLIPPED],
    flat_c: [i64; MAX_CLIPPED],
    left: [usize; MAX_CLIPPED],
    right: [usize; MAX_CLIPPED],
    flat: [usize; MAX_CLIPPED],
    nl: usize,
    nr: usize,
    nf: usize,
}

impl Spans {
    /// The edges' bounds at the first row, whose pixel centres are at `cy0`.
    #[inline]
    fn new(e: &Edges, cy0: i64) -> Spans {
        let mut s = Spans {
            q: [0i64; MAX_CLIPPED],
            r: [0i64; MAX_CLIPPED],
            dq: [0i64; MAX_CLIPPED],
            dr: [0i64; MAX_CLIPPED],
            flat_c: [0i64; MAX_CLIPPED],
            left: [0usize; MAX_CLIPPED],
            right: [0usize; MAX_CLIPPED],
            flat: [0usize; MAX_CLIPPED],
            nl: 0,
            nr: 0,
            nf: 0,
        };
        for k in 0..e.n {
            let c = e.edx[k] * (cy0 - e.ey[k]) + e.edy[k] * e.ex[k] + e.bias[k];
            let step = e.edx[k] * ONE;
            let m = e.edy[k].abs();
            if m == 0 {
                s.flat_c[k] = c;
                continue;
            }
            s.q[k] = floor_div(c, m);
            s.r[k] = c - s.q[k] * m;
            s.dq[k] = floor_div(step, m);
            s.dr[k] = step - s.dq[k] * m;
        }
        for k in 0..e.n {
            match e.edy[k].signum() {
                1 => {
                    s.right[s.nr] = k;
                    s.nr += 1;
                }
                -1 => {
                    s.left[s.nl] = k;
                    s.nl += 1;
                }
                _ => {
                    s.flat[s.nf] = k;
                    s.nf += 1;
                }
            }
        }
        s
    }

    /// The span [lo, hi] of this row's pixel columns (within `width`) whose
    /// centres x = px ONE + ONE/2 satisfy every edge: x <= c/dy (dy > 0) or
    /// x >= -c/|dy| (dy < 0); then steps every bound to the next row.
    #[inline]
    fn next_row(&mut self, e: &Edges, width: i64) -> (i64, i64) {
        let mut lo = 0i64;
        let mut hi = width - 1;
        for &k in &self.right[..self.nr] {
            hi = hi.min((self.q[k] - ONE / 2) >> SUBPIXEL_BITS);
            step(
                &mut self.q[k],
                &mut self.r[k],
                self.dq[k],
                self.dr[k],
                e.edy[k],
            );
        }
        for &k in &self.left[..self.nl] {
            lo = lo.max(-((ONE / 2 + self.q[k]) >> SUBPIXEL_BITS));
            step(
                &mut self.q[k],
                &mut self.r[k],
                self.dq[k],
                self.dr[k],
                -e.edy[k],
            );
        }
        for &k in &self.flat[..self.nf] {
            if self.flat_c[k] < 0 {
                hi = -1;
            }
            self.flat_c[k] += e.edx[k] * ONE;
        }
        (lo, hi)
    }
}

/// Steps a bound's quotient `q` and remainder `r` (divisor `m`) by one row.
#[inline]
fn step(q: &mut i64, r: &mut i64, dq: i64, dr: i64, m: i64) {
    *q += dq;
    *r += dr;
    if *r >= m {
        *q += 1;
        *r -= m;
    }
}

/// Depth-tests the pixels `lo..=hi` of row `py` against `item`, whose 1/w
/// is `z_start` at `lo` and grows by `dz_px` a pixel (nearer wins, ties to
/// the lower item).
#[inline]
fn fill_span(
    target: &mut ItemBuffer,
    py: i64,
    (lo, hi): (i64, i64),
    z_start: f32,
    dz_px: f32,
    item: u32,
) {
    let base = py as usize * target.width as usize;
    let depth = &mut target.inv_depth[base + lo as usize..=base + hi as usize];
    let items = &mut target.items[base + lo as usize..=base + hi as usize];
    for (i, (d, it)) in depth.iter_mut().zip(items.iter_mut()).enumerate() {
        let z = z_start + dz_px * i as f32;
        if z > *d || (z == *d && item < *it) {
            *d = z;
            *it = item;
        }
    }
}
