//! Materials, per SPEC's conventions: per band, all in [0, 1], with
//! `kd + ks + td + tf <= 1` for a non-dielectric.
//!
//! | field    | meaning                                             | MTL        |
//! |----------|-----------------------------------------------------|------------|
//! | kd       | diffuse reflectance                                 | `Kd`       |
//! | ks       | specular reflectance (constant over angle)          | `Ks`       |
//! | spread   | reflection frustum's full apex angle, rad; 0 mirror | `spread`, `Ns` |
//! | td       | diffuse transmittance (two-sided translucent sheet) | `Td`       |
//! | tf       | specular transmittance                              | `Tf`       |
//! | ior      | index of refraction                                 | `Ni`       |
//! | tspread  | transmission frustum's full apex angle, rad         | `tspread`  |
//! | emission | emitted radiance L_e, W sr^-1 m^-2, front face only | `Ke`       |
//!
//! | tspread_map | per-point transmission spread (etched glass) | `tspread_map` |
//! | kd_map   | diffuse reflectance texture, times `kd`       | `map_Kd`   |
//!
//! The diffuse preprocess uses `kd`, `td` and `emission`; the specular terms
//! are the postprocess's (and the path tracer's), through the lobe of
//! [`crate::scene::lobe`].

mod translucency;

use serde::{Deserialize, Serialize};

use crate::base::color::Rgb;
use crate::base::math::Vec3;
use crate::scene::lobe::{self, SpecularSplit};
use crate::scene::texture::TextureMap;

pub use translucency::{SpreadMap, MAP_LEVELS};

/// `Ns` at or above this is an ideal mirror.
pub const MIRROR_NS: f32 = 1000.0;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Material {
    pub name: String,
    pub kd: Rgb,
    pub ks: Rgb,
    pub spread: f32,
    pub td: Rgb,
    pub tf: Rgb,
    pub ior: f32,
    pub tspread: f32,
    pub emission: Rgb,
    /// A dielectric splits energy between reflection and transmission by
    /// Fresnel (MTL `illum` 4, 6 or 7 with `Ni`).
    pub dielectric: bool,
    /// A thin sheet (window pane): rays keep their direction.
    pub thin: bool,
    /// Both faces are surfaces, each its own radiosity unknown.
    pub two_sided: bool,
    /// A translucency map: the transmission spread per point (the paper's
    /// etched glass, Figure 9).
    #[serde(default)]
    pub tspread_map: Option<TranslucencyMap>,
    /// A diffuse reflectance texture (`map_Kd`, glTF `baseColorTexture`);
    /// the reflectance at a point is `kd` times the texel there.
    #[serde(default)]
    pub kd_map: Option<TextureMap>,
}

/// Where a translucency map's grey levels come from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum MapSource {
    /// A PNG (or any image the `image` crate reads), as grey levels.
    File(std::path::PathBuf),
    /// A built-in pattern.
    Pattern(Pattern),
}

/// Built-in procedural translucency patterns (grey level in [0, 1]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Pattern {
    /// Concentric rings about the tile's centre, four per tile.
    Rings,
    /// An 8 x 8 checkerboard per tile.
    Checker,
}

impl Pattern {
    pub fn from_name(name: &str) -> Option<Pattern> {
        match name {
            "rings" => Some(Pattern::Rings),
            "checker" => Some(Pattern::Checker),
            _ => None,
        }
    }

    /// Grey level at tile coordinates `(u, v)` in [0, 1)^2.
    pub fn value(self, u: f32, v: f32) -> f32 {
        match self {
            Pattern::Rings => {
                let r = ((u - 0.5).powi(2) + (v - 0.5).powi(2)).sqrt();
                0.5 + 0.5 * (std::f32::consts::TAU * 4.0 * r).cos()
            }
            Pattern::Checker => (((u * 8.0) as i32 + (v * 8.0) as i32) & 1) as f32,
        }
    }
}

/// A per-point transmission spread: `black + grey * (white - black)`, the
/// map tiled over each surface's plane in squares of side `tile` (scene
/// units) from its first vertex, u along the first tangent of the
/// [`crate::base::math::Frame`] of its front normal.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TranslucencyMap {
    pub source: MapSource,
    /// Spread where the map is black, radians.
    pub black: f32,
    /// Spread where the map is white, radians.
    pub white: f32,
    /// Side of one tile of the map, scene units.
    pub tile: f32,
}

impl Default for Material {
    fn default() -> Self {
        Material {
            name: String::new(),
            kd: Rgb::splat(0.5),
            ks: Rgb::BLACK,
            spread: 0.0,
            td: Rgb::BLACK,
            tf: Rgb::BLACK,
            ior: 1.5,
            tspread: 0.0,
            emission: Rgb::BLACK,
            dielectric: false,
            thin: false,
            two_sided: false,
            tspread_map: None,
            kd_map: None,
        }
    }
}

/// The documented mapping from a Phong exponent `Ns` to a spread: the spread
/// whose lobe ([`crate::scene::lobe`]) is exactly cos^Ns, i.e. the full angle at
/// which cos^Ns falls to [`lobe::EDGE_FRACTION`] (1/16) of its peak,
/// 2 acos(EDGE_FRACTION^(1/Ns)), capped at 2 [`lobe::MAX_HALF_ANGLE`];
/// `Ns >= 1000` is an ideal mirror (spread 0). For example Ns 10 -> 1.43,
/// Ns 100 -> 0.47, Ns 500 -> 0.21 rad.
pub fn spread_from_ns(ns: f32) -> f32 {
    let max = 2.0 * lobe::MAX_HALF_ANGLE;
    if ns >= MIRROR_NS {
        0.0
    } else if ns <= 0.0 {
        max
    } else {
        let c = lobe::EDGE_FRACTION.powf(1.0 / ns as f64);
        ((2.0 * c.acos()) as f32).min(max)
    }
}

impl Material {
    /// A thin clear sheet (a window pane: `thin`, specular transmission of
    /// spread 0, no translucency map): the renderers' shadow rays to suns
    /// and point lights pass it, weighted by its transmittance.
    pub fn is_clear_pane(&self) -> bool {
        self.thin
            && !self.tf.is_black()
            && lobe::Lobe::new(self.tspread).is_none()
            && self.tspread_map.is_none()
    }

    /// What a shadow ray along unit `d` keeps when it crosses this surface
    /// (geometric normal `ng`, either side): a clear pane's specular
    /// transmittance at that angle (Fresnel of a thin slab for a
    /// dielectric), `None` when it is not a clear pane and stops the ray.
    /// The one rule the postprocess's and the path tracer's shadow rays to
    /// suns and point lights share.
    pub fn pane_transmittance(&self, d: Vec3, ng: Vec3) -> Option<Rgb> {
        if !self.is_clear_pane() {
            return None;
        }
        let n = if ng.dot(d) < 0.0 { ng } else { -ng };
        Some(SpecularSplit::new(self, d, n, n, false).transmit)
    }

    /// The diffuse reflectance at texture coordinate `uv`: `kd` times the
    /// texel there (bilinear), `kd` without a texture. The one lookup the
    /// postprocess, the mesh's display and the path tracer share.
    pub fn kd_at(&self, uv: crate::scene::texture::Vec2) -> Rgb {
        match &self.kd_map {
            Some(map) => self.kd * map.sample(uv),
            None => self.kd,
        }
    }

    /// A plain Lambertian material.
    pub fn diffuse(name: &str, kd: Rgb) -> Material {
        Material {
            name: name.to_string(),
            kd,
            ..Material::default()
        }
    }

    /// Emitted radiosity (exitance) E = pi L_e of the front face.
    pub fn emitted_radiosity(&self) -> Rgb {
        self.emission * std::f32::consts::PI
    }

    /// What a planar window of this material passes on in the preprocess
    /// (3.12): (as a mirror, as a filter). Plain materials give `ks` and
    /// `tf`; a dielectric splits them by its Fresnel reflectance R at normal
    /// incidence (the preprocess's window carries no angle), `ks R` and
    /// `tf (1 - R)`, R of a thin slab for a thin sheet.
    pub fn window_weights(&self) -> (Rgb, Rgb) {
        if !self.dielectric {
            return (self.ks, self.tf);
        }
        let r = if self.thin {
            lobe::fresnel_thin(1.0, self.ior)
        } else {
            lobe::fresnel_dielectric(1.0, 1.0 / self.ior)
        };
        (self.ks * r, self.tf * (1.0 - r))
    }

    pub fn is_emitter(&self) -> bool {
        self.emission.max_component() > 0.0
    }

    /// Every problem with this material, as sentences (empty when valid).
    pub fn problems(&self) -> Vec<String> {
        let mut out = Vec::new();
        let unit = [
            ("Kd", self.kd),
            ("Ks", self.ks),
            ("Td", self.td),
            ("Tf", self.tf),
        ];
        for (name, v) in unit {
            if !v.is_finite() || v.min_component() < 0.0 || v.max_component() > 1.0 {
                out.push(format!(
                    "material `{}`: {name} {:?} must lie in [0, 1] per band",
                    self.name, v.0
                ));
            }
        }
        if !self.emission.is_finite() || self.emission.min_component() < 0.0 {
            out.push(format!(
                "material `{}`: Ke {:?} must be finite and non-negative",
                self.name, self.emission.0
            ));
        } else if self.emission.max_component() > 1e12 {
            out.push(format!(
                "material `{}`: Ke {:?} is absurdly large",
                self.name, self.emission.0
            ));
        }
        if !self.dielectric {
            let total = self.kd + self.ks + self.td + self.tf;
            if total.max_component() > 1.0 + 1e-6 {
                out.push(format!(
                    "material `{}`: Kd + Ks + Td + Tf = {:?} exceeds 1 in some band (energy would be created)",
                    self.name, total.0
                ));
            }
        }
        if !(self.ior.is_finite() && self.ior >= 1.0 && self.ior <= 10.0) {
            out.push(format!(
                "material `{}`: Ni = {} must lie in [1, 10]",
                self.name, self.ior
            ));
        }
        let mut spreads = vec![("spread", self.spread), ("tspread", self.tspread)];
        if let Some(map) = &self.tspread_map {
            spreads.push(("tspread_map black", map.black));
            spreads.push(("tspread_map white", map.white));
            if !(map.tile.is_finite() && map.tile > 0.0) {
                out.push(format!(
                    "material `{}`: tspread_map tile = {} must be a positive size",
                    self.name, map.tile
                ));
            }
            if let MapSource::File(p) = &map.source {
                if !p.is_file() {
                    out.push(format!(
                        "material `{}`: translucency map {} does not exist",
                        self.name,
                        p.display()
                    ));
                }
            }
        }
        for (name, v) in spreads {
            if !(v.is_finite() && (0.0..=std::f32::consts::PI).contains(&v)) {
                out.push(format!(
                    "material `{}`: {name} = {v} must lie in [0, pi] radians",
                    self.name
                ));
            }
        }
        out
    }
}

/// The split is made here, where the material's coefficients are: the
/// lobe module's optics (Fresnel, Snell) stand below materials.
impl SpecularSplit {
    /// For unit `d` (towards the surface) meeting a surface of geometric
    /// normal `ng` and shading normal `ns` (both facing the side `d` comes
    /// from); `inside`: `d` travels inside a one-sided solid (index `ior`
    /// behind it, 1 in front).
    ///
    /// A shading normal can tilt a lobe's axis past the geometric surface
    /// (at a curved surface's silhouette); such an axis is mirrored back
    /// about the geometric plane rather than lost.
    pub fn new(m: &Material, d: Vec3, ng: Vec3, ns: Vec3, inside: bool) -> SpecularSplit {
        let ns = if ns.dot(d) < 0.0 { ns } else { ng };
        let cos_i = (-d.dot(ns)).clamp(0.0, 1.0);
        let transmits = !m.tf.is_black();
        let (fresnel, refracted) = if m.thin {
            (
                m.dielectric.then(|| lobe::fresnel_thin(cos_i, m.ior)),
                Some(d),
            )
        } else {
            let eta = if inside { m.ior } else { 1.0 / m.ior };
            let t = if transmits {
                lobe::refract(d, ns, eta)
            } else {
                None
            };
            (
                m.dielectric.then(|| lobe::fresnel_dielectric(cos_i, eta)),
                t,
            )
        };
        let (reflect_w, transmit_w) = match fresnel {
            Some(f) => (m.ks * f, m.tf * (1.0 - f)),
            None => (m.ks, m.tf),
        };
        let keep_side = |v: Vec3, side: f32| {
            let h = v.dot(ng) * side;
            if h > 1e-4 {
                v
            } else {
                (v - ng * (side * (2.0 * h - 1e-3))).normalize()
            }
        };
        let reflected = keep_side(lobe::reflect(d, ns), 1.0);
        let (transmitted, transmits_through) = match refracted {
            Some(t) => (keep_side(t, -1.0), true),
            None => (reflected, false),
        };
        SpecularSplit {
            reflect: reflect_w,
            transmit: transmit_w,
            reflected,
            transmitted,
            transmits_through,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ns_mapping_is_monotone_and_mirrors_at_1000() {
        assert_eq!(spread_from_ns(1000.0), 0.0);
        assert_eq!(spread_from_ns(5000.0), 0.0);
        let mut last = f32::INFINITY;
        for ns in [5.0, 10.0, 100.0, 999.0] {
            let s = spread_from_ns(ns);
            assert!(s < last && s > 0.0);
            last = s;
        }
        // cos(s/2)^Ns = 1/16, and the lobe of that spread is cos^Ns.
        let s = spread_from_ns(50.0);
        assert!(((s / 2.0).cos().powf(50.0) - 1.0 / 16.0).abs() < 1e-4);
        let lobe = lobe::Lobe::new(s).unwrap();
        assert!((lobe.exponent - 50.0).abs() < 0.05, "{}", lobe.exponent);
    }

    #[test]
    fn dielectric_windows_pass_on_the_fresnel_shares() {
        let mut m = Material::diffuse("glass", Rgb::BLACK);
        m.ks = Rgb::splat(1.0);
        m.tf = Rgb::splat(0.9);
        assert_eq!(m.window_weights(), (m.ks, m.tf));
        m.dielectric = true;
        m.thin = true;
        let r = 0.08 / 1.04; // thin slab, n = 1.5
        let (a, b) = m.window_weights();
        assert!((a.r() - r).abs() < 1e-6 && (b.r() - 0.9 * (1.0 - r)).abs() < 1e-6);
        m.thin = false;
        assert!((m.window_weights().0.r() - 0.04).abs() < 1e-6);
    }

    #[test]
    fn energy_creating_materials_are_reported() {
        let mut m = Material::diffuse("a", Rgb::splat(0.7));
        assert!(m.problems().is_empty());
        m.ks = Rgb::splat(0.5);
        assert!(m.problems()[0].contains("exceeds 1"));
        let m = Material::diffuse("b", Rgb::new(1.2, 0.0, 0.0));
        assert!(m.problems()[0].contains("[0, 1]"));
        let mut m = Material::diffuse("c", Rgb::splat(0.5));
        m.emission = Rgb::new(f32::NAN, 0.0, 0.0);
        assert!(!m.problems().is_empty());
    }
}
