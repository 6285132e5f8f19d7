//! The colour ramp: matplotlib's viridis (van der Walt and Smith, 2015),
//! sampled at nine stops and interpolated linearly in sRGB.
//!
//! Why viridis and not Radiance's default `falsecolor` palette (blue ->
//! magenta -> red, Ward's `falsecolor.csh`): viridis's lightness rises
//! monotonically from end to end, so a grey print or a colour-blind
//! reader still orders the values, and no band looks like an edge that is
//! not in the data. The stops are matplotlib's own 8-bit values.

/// viridis at t = 0, 1/8, ..., 1 (sRGB, 8 bits).
const STOPS: [[u8; 3]; 9] = [
    [68, 1, 84],
    [71, 45, 123],
    [59, 82, 139],
    [44, 114, 142],
    [33, 145, 140],
    [40, 174, 128],
    [94, 201, 98],
    [173, 220, 48],
    [253, 231, 37],
];

/// The ramp's colour at `t` in [0, 1] (clamped; NaN is 0).
pub fn ramp(t: f64) -> [u8; 3] {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let x = t * (STOPS.len() - 1) as f64;
    let i = (x.floor() as usize).min(STOPS.len() - 2);
    let f = x - i as f64;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    std::array::from_fn(|c| (a[c] as f64 + f * (b[c] as f64 - a[c] as f64)).round() as u8)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Relative luminance (BT.709) of an 8-bit sRGB colour.
    fn lum(c: [u8; 3]) -> f64 {
        let lin = |v: u8| {
            let v = v as f64 / 255.0;
            if v <= 0.04045 {
                v / 12.92
            } else {
                ((v + 0.055) / 1.055).powf(2.4)
            }
        };
        0.2126 * lin(c[0]) + 0.7152 * lin(c[1]) + 0.0722 * lin(c[2])
    }

    /// The endpoints are viridis's, clamping holds outside [0, 1], and the
    /// displayed luminance rises along the ramp.
    #[test]
    fn endpoints_and_monotonic_luminance() {
        assert_eq!(ramp(0.0), [68, 1, 84]);
        assert_eq!(ramp(1.0), [253, 231, 37]);
        assert_eq!(ramp(-3.0), ramp(0.0));
        assert_eq!(ramp(7.0), ramp(1.0));
        assert_eq!(ramp(f64::NAN), ramp(0.0));
        // Strictly rising at 65 positions; at 257 the 8-bit rounding may
        // lose a sliver (a byte of red down before a byte of green up),
        // never more than one byte's worth.
        let mut prev = -1.0;
        for i in 0..=64 {
            let l = lum(ramp(i as f64 / 64.0));
            assert!(l > prev, "luminance falls at {i}/64: {l} after {prev}");
            prev = l;
        }
        let mut prev = -1.0;
        for i in 0..=256 {
            let l = lum(ramp(i as f64 / 256.0));
            assert!(
                l > prev - 1e-3,
                "luminance falls at {i}/256: {l} after {prev}"
            );
            prev = l;
        }
    }
}
