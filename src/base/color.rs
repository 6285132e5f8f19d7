//! Linear RGB, three independent bands (the paper's "independent equations for
//! each wavelength band"). No spectral data, no colour management: values are
//! linear and unbounded; only display output applies a transfer curve.

use std::ops::{Add, AddAssign, Div, Index, Mul, MulAssign, Sub};

use serde::{Deserialize, Serialize};

/// A linear RGB triple. Depending on context it holds radiance
/// (W sr^-1 m^-2), radiosity (W m^-2) or a reflectance in [0, 1].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Rgb(pub [f32; 3]);

impl Rgb {
    pub const BLACK: Rgb = Rgb([0.0; 3]);
    pub const WHITE: Rgb = Rgb([1.0; 3]);

    pub const fn new(r: f32, g: f32, b: f32) -> Self {
        Rgb([r, g, b])
    }
    pub const fn splat(v: f32) -> Self {
        Rgb([v, v, v])
    }
    pub fn r(self) -> f32 {
        self.0[0]
    }
    pub fn g(self) -> f32 {
        self.0[1]
    }
    pub fn b(self) -> f32 {
        self.0[2]
    }
    /// Sum of the three bands (used to rank unshot power).
    pub fn sum(self) -> f32 {
        self.0[0] + self.0[1] + self.0[2]
    }
    pub fn max_component(self) -> f32 {
        self.0[0].max(self.0[1]).max(self.0[2])
    }
    pub fn min_component(self) -> f32 {
        self.0[0].min(self.0[1]).min(self.0[2])
    }
    pub fn is_black(self) -> bool {
        self.0 == [0.0; 3]
    }
    pub fn is_finite(self) -> bool {
        self.0.iter().all(|v| v.is_finite())
    }
    pub fn map(self, f: impl Fn(f32) -> f32) -> Rgb {
        Rgb([f(self.0[0]), f(self.0[1]), f(self.0[2])])
    }
}

impl Index<usize> for Rgb {
    type Output = f32;
    fn index(&self, i: usize) -> &f32 {
        &self.0[i]
    }
}

impl Add for Rgb {
    type Output = Rgb;
    fn add(self, o: Rgb) -> Rgb {
        Rgb([self.0[0] + o.0[0], self.0[1] + o.0[1], self.0[2] + o.0[2]])
    }
}
impl AddAssign for Rgb {
    fn add_assign(&mut self, o: Rgb) {
        *self = *self + o;
    }
}
impl Sub for Rgb {
    type Output = Rgb;
    fn sub(self, o: Rgb) -> Rgb {
        Rgb([self.0[0] - o.0[0], self.0[1] - o.0[1], self.0[2] - o.0[2]])
    }
}
impl Mul for Rgb {
    type Output = Rgb;
    fn mul(self, o: Rgb) -> Rgb {
        Rgb([self.0[0] * o.0[0], self.0[1] * o.0[1], self.0[2] * o.0[2]])
    }
}
impl Mul<f32> for Rgb {
    type Output = Rgb;
    fn mul(self, s: f32) -> Rgb {
        Rgb([self.0[0] * s, self.0[1] * s, self.0[2] * s])
    }
}
impl MulAssign<f32> for Rgb {
    fn mul_assign(&mut self, s: f32) {
        *self = *self * s;
    }
}
impl Div<f32> for Rgb {
    type Output = Rgb;
    fn div(self, s: f32) -> Rgb {
        Rgb([self.0[0] / s, self.0[1] / s, self.0[2] / s])
    }
}

/// The sRGB transfer curve (IEC 61966-2-1) of a linear value in [0, 1].
pub fn srgb_encode(linear: f32) -> f32 {
    let v = linear.clamp(0.0, 1.0);
    if v <= 0.003_130_8 {
        12.92 * v
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    }
}

/// The inverse sRGB curve: an encoded value in [0, 1] to linear (texture
/// decoding).
pub fn srgb_to_linear(encoded: f32) -> f32 {
    let v = encoded.clamp(0.0, 1.0);
    if v <= 0.040_45 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_curve_hits_its_anchor_points() {
        assert_eq!(srgb_encode(0.0), 0.0);
        assert!((srgb_encode(1.0) - 1.0).abs() < 1e-6);
        // 18 % grey encodes to about 0.4614.
        assert!((srgb_encode(0.18) - 0.4614).abs() < 1e-3);
        assert_eq!(srgb_encode(-1.0), 0.0);
        assert!((srgb_encode(7.0) - 1.0).abs() < 1e-6);
        for v in [0.0, 0.002, 0.18, 0.5, 1.0] {
            assert!((srgb_to_linear(srgb_encode(v)) - v).abs() < 1e-5, "{v}");
        }
    }

    #[test]
    fn rgb_arithmetic_is_per_band() {
        let a = Rgb::new(1.0, 2.0, 3.0);
        let b = Rgb::new(0.5, 0.25, 2.0);
        assert_eq!(a * b, Rgb::new(0.5, 0.5, 6.0));
        assert_eq!(a + b, Rgb::new(1.5, 2.25, 5.0));
        assert_eq!((a * 2.0).sum(), 12.0);
    }
}
