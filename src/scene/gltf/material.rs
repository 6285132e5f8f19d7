//! glTF's metallic-roughness materials as twopass materials, by the rule of
//! `docs/scene-format.md` (glTF section):
//!
//! - roughness r gives a GGX width alpha = r^2, and the Phong exponent of
//!   the same width `Ns = 2 / alpha^2 - 2` (Walter et al. 2007's
//!   Beckmann-Phong correspondence), whose spread is MTL's
//!   ([`crate::scene::material::spread_from_ns`]): r 0 is a mirror, r 0.3 gives
//!   Ns 245 (0.30 rad), r 0.5 Ns 30 (0.84 rad), r 0.8 Ns 2.9 (2.36 rad);
//! - below [`DIFFUSE_NS`] (r above 0.904, the default r = 1 included) the
//!   lobe is as wide as a diffuse one: kd = baseColor, ks = 0;
//! - otherwise the metallic part is specular, ks = metallic baseColor; the
//!   dielectric part's 4 % ([`F0`]) is specular only up to
//!   [`DIELECTRIC_GLOSS_ROUGHNESS`] (0.3, spread 0.30 rad), where a
//!   reflection shows: there ks += (1 - metallic) F0 and kd = (1 -
//!   metallic)(1 - F0) baseColor, above it kd = (1 - metallic) baseColor. A
//!   wider 4 % lobe is a faint sheen the postprocess would pay its frusta
//!   for on every surface (Blender's default roughness 0.5 on the Cornell
//!   box: the 128 x 128 render 84 s instead of 0.02 s). kd + ks <= 1.
//! - `KHR_materials_transmission` t (times 1 - metallic): a thin-walled
//!   dielectric (glTF's default without `KHR_materials_volume`) of index
//!   `KHR_materials_ior` (1.5), tf = t baseColor, kd = (1 - t)(1 - metallic)
//!   (1 - F0) baseColor, ks = 1 - max(kd) (the renderers weight ks and tf by
//!   Fresnel), spread = tspread from the roughness as above;
//! - emission = emissiveFactor x `KHR_materials_emissive_strength` (x the
//!   mean of `emissiveTexture`);
//! - `doubleSided` is two-sided.

use ::gltf::texture::WrappingMode;

use super::{data, Loader};
use crate::base::color::Rgb;
use crate::base::error::{Error, Location, Result};
use crate::scene::material::{spread_from_ns, Material};
use crate::scene::texture::{Texture, TextureMap, Wrap};
use crate::scene::MaterialId;

/// A dielectric's reflectance at normal incidence (glTF's 4 %, n = 1.5).
pub const F0: f32 = 0.04;

/// Phong exponents below this are taken as diffuse (roughness above
/// `(2/3)^(1/4)` = 0.904).
pub const DIFFUSE_NS: f32 = 1.0;

/// Above this roughness a dielectric's specular [`F0`] is folded into its
/// diffuse reflectance (see the module header).
pub const DIELECTRIC_GLOSS_ROUGHNESS: f32 = 0.3;

/// The glTF parameters the mapping reads, factors and textures folded in
/// as the loader decided (see the module header).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pbr {
    pub base: Rgb,
    pub metallic: f32,
    pub roughness: f32,
    pub emission: Rgb,
    pub transmission: f32,
    pub ior: f32,
    pub double_sided: bool,
}

impl Default for Pbr {
    /// glTF's defaults, but for the base colour: 0.5 grey rather than white
    /// (the OBJ loader's default), so a file without materials does not
    /// make a furnace of perfect reflectors.
    fn default() -> Pbr {
        Pbr {
            base: Rgb::splat(0.5),
            metallic: 1.0,
            roughness: 1.0,
            emission: Rgb::BLACK,
            transmission: 0.0,
            ior: 1.5,
            double_sided: false,
        }
    }
}

/// The Phong exponent of the lobe as wide as GGX of roughness `r`
/// (infinite at r = 0: a mirror).
pub fn ns_from_roughness(r: f32) -> f32 {
    let alpha = r.clamp(0.0, 1.0).powi(2);
    if alpha <= 0.0 {
        f32::INFINITY
    } else {
        2.0 / (alpha * alpha) - 2.0
    }
}

/// The twopass material for glTF parameters `p`.
pub fn to_material(name: &str, p: &Pbr) -> Material {
    let unit = |x: f32| {
        if x.is_finite() {
            x.clamp(0.0, 1.0)
        } else {
            0.0
        }
    };
    let base = p.base.map(unit);
    let m = unit(p.metallic);
    let r = unit(p.roughness);
    let ns = ns_from_roughness(r);
    let t = unit(p.transmission) * (1.0 - m);
    let mut out = Material {
        name: name.to_string(),
        emission: p.emission,
        two_sided: p.double_sided,
        ..Material::default()
    };
    if t > 0.0 {
        out.dielectric = true;
        out.thin = true;
        out.ior = if p.ior.is_finite() && p.ior >= 1.0 {
            p.ior
        } else {
            1.5
        };
        out.kd = base * ((1.0 - t) * (1.0 - m) * (1.0 - F0));
        out.tf = base * t;
        out.ks = Rgb::splat(1.0 - out.kd.max_component());
        out.spread = spread_from_ns(ns);
        out.tspread = out.spread;
    } else if ns < DIFFUSE_NS {
        out.kd = base;
        out.ks = Rgb::BLACK;
    } else {
        let f0 = if r <= DIELECTRIC_GLOSS_ROUGHNESS {
            F0
        } else {
            0.0
        };
        out.kd = base * ((1.0 - m) * (1.0 - f0));
        out.ks = base * m + Rgb::splat((1.0 - m) * f0);
        out.spread = spread_from_ns(ns);
        if out.ks.is_black() {
            out.spread = 0.0;
        }
    }
    out
}

impl Loader {
    /// Our material for a glTF one (made on first use); `label` names the
    /// primitive that uses it, for the warnings.
    pub(super) fn material(&mut self, m: ::gltf::Material, label: &str) -> Result<MaterialId> {
        if let Some(&id) = self.materials.get(&m.index()) {
            return Ok(id);
        }
        let Some(index) = m.index() else {
            self.note(
                "primitives without a material get a grey diffuse one (Kd 0.5)",
                label,
            );
            let id = self.scene.add_material(to_material(
                &format!("{}-default", self.file),
                &Pbr::default(),
            ));
            self.materials.insert(None, id);
            return Ok(id);
        };
        let name = m
            .name()
            .map(str::to_string)
            .unwrap_or_else(|| format!("material {index}"));
        let pbr = m.pbr_metallic_roughness();
        let [r, g, b, _] = pbr.base_color_factor();
        let mut emission = Rgb(m.emissive_factor()) * m.emissive_strength().unwrap_or(1.0);
        if let Some(info) = m.emissive_texture() {
            let source = data::image_source(&info.texture().source(), &self.buffers, &self.path)?;
            let mean = Texture::load(source, true)?.mean();
            emission = emission * mean;
            self.note(
                "emissiveTexture averaged: the emission is uniform over each material",
                label,
            );
        }
        let kd_map = match pbr.base_color_texture() {
            Some(info) => {
                if info.tex_coord() != 0 {
                    self.note(
                        "baseColorTexture on a texCoord other than 0: TEXCOORD_0 used",
                        label,
                    );
                }
                Some(self.texture(info.texture())?)
            }
            None => None,
        };
        if pbr.metallic_roughness_texture().is_some() {
            self.note(
                "metallicRoughnessTexture ignored (the factors are used)",
                label,
            );
        }
        if m.normal_texture().is_some() || m.occlusion_texture().is_some() {
            self.note("normal and occlusion textures ignored", label);
        }
        if m.alpha_mode() != ::gltf::material::AlphaMode::Opaque {
            self.note(
                "alpha modes MASK and BLEND ignored (surfaces are opaque)",
                label,
            );
        }
        let params = Pbr {
            base: Rgb::new(r, g, b),
            metallic: pbr.metallic_factor(),
            roughness: pbr.roughness_factor(),
            emission,
            transmission: m.transmission().map_or(0.0, |t| t.transmission_factor()),
            ior: m.ior().unwrap_or(1.5),
            double_sided: m.double_sided(),
        };
        let mut mat = to_material(&name, &params);
        mat.kd_map = kd_map;
        if let Some(p) = mat.problems().into_iter().next() {
            return Err(Error::invalid(Location::file(label), p));
        }
        let id = self.scene.add_material(mat);
        self.materials.insert(Some(index), id);
        Ok(id)
    }

    /// The colour map of a glTF texture (loaded once, shared by materials).
    fn texture(&mut self, t: ::gltf::Texture) -> Result<TextureMap> {
        if let Some(map) = self.textures.get(&t.index()) {
            return Ok(map.clone());
        }
        let wrap = |w: WrappingMode| match w {
            WrappingMode::ClampToEdge => Wrap::Clamp,
            WrappingMode::MirroredRepeat => Wrap::Mirror,
            WrappingMode::Repeat => Wrap::Repeat,
        };
        let sampler = t.sampler();
        let source = data::image_source(&t.source(), &self.buffers, &self.path)?;
        let map = TextureMap::load(source, [wrap(sampler.wrap_s()), wrap(sampler.wrap_t())])?;
        self.textures.insert(t.index(), map.clone());
        Ok(map)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pbr(base: f32, metallic: f32, roughness: f32) -> Pbr {
        Pbr {
            base: Rgb::splat(base),
            metallic,
            roughness,
            ..Pbr::default()
        }
    }

    #[test]
    fn rough_materials_are_diffuse_with_the_base_colour() {
        for (m, r) in [(0.0, 1.0), (1.0, 1.0), (0.5, 0.95)] {
            let mat = to_material("a", &pbr(0.7, m, r));
            assert_eq!(mat.kd, Rgb::splat(0.7), "{m} {r}");
            assert_eq!(mat.ks, Rgb::BLACK);
        }
        // The threshold: Ns = 1 at r = (2/3)^(1/4).
        let r = (2.0f32 / 3.0).powf(0.25);
        assert!((ns_from_roughness(r) - 1.0).abs() < 1e-4);
    }

    #[test]
    fn smooth_materials_split_energy_and_never_create_it() {
        // A smooth dielectric: 4 % white specular, the rest of the base diffuse.
        let d = to_material("d", &pbr(0.5, 0.0, 0.0));
        assert_eq!(d.ks, Rgb::splat(F0));
        assert!((d.kd.r() - 0.5 * 0.96).abs() < 1e-6);
        assert_eq!(d.spread, 0.0);
        // A rougher dielectric: diffuse, its 4 % folded in.
        let d = to_material("d", &pbr(0.5, 0.0, 0.5));
        assert_eq!((d.kd, d.ks, d.spread), (Rgb::splat(0.5), Rgb::BLACK, 0.0));
        // Half metal at r 0.5: the metal's share specular, the rest diffuse.
        let h = to_material("h", &pbr(0.8, 0.5, 0.5));
        assert_eq!((h.kd, h.ks), (Rgb::splat(0.4), Rgb::splat(0.4)));
        assert!((h.spread - 0.845).abs() < 0.01);
        // A polished metal: all specular, the base colour's.
        let g = to_material("g", &pbr(0.9, 1.0, 0.3));
        assert_eq!((g.kd, g.ks), (Rgb::BLACK, Rgb::splat(0.9)));
        // Ns 245 at r 0.3, the spread of that exponent.
        assert!((ns_from_roughness(0.3) - 244.9).abs() < 0.1);
        assert!((spread_from_ns(ns_from_roughness(0.5)) - 0.845).abs() < 0.01);
        assert!((spread_from_ns(ns_from_roughness(0.8)) - 2.357).abs() < 0.01);
        assert!((g.spread - spread_from_ns(ns_from_roughness(0.3))).abs() < 1e-6);
        for base in [0.0, 0.3, 1.0] {
            for m in [0.0, 0.25, 0.5, 1.0] {
                for r in [0.0, 0.2, 0.5, 0.8, 0.9, 1.0] {
                    for t in [0.0, 0.5, 1.0] {
                        let mut p = pbr(base, m, r);
                        p.transmission = t;
                        let mat = to_material("x", &p);
                        assert!(mat.problems().is_empty(), "{:?}", mat.problems());
                        let s = (mat.kd + mat.ks).max_component();
                        let st = (mat.kd + mat.tf).max_component();
                        assert!(s <= 1.0 + 1e-6 && st <= 1.0 + 1e-6, "{p:?}: {mat:?}");
                    }
                }
            }
        }
    }

    #[test]
    fn transmission_makes_a_thin_dielectric_tinted_by_the_base() {
        let mut p = pbr(0.8, 0.0, 0.0);
        p.transmission = 1.0;
        p.ior = 1.33;
        let g = to_material("glass", &p);
        assert!(g.dielectric && g.thin);
        assert_eq!(
            (g.kd, g.tf, g.ks),
            (Rgb::BLACK, Rgb::splat(0.8), Rgb::splat(1.0))
        );
        assert_eq!((g.ior, g.spread, g.tspread), (1.33, 0.0, 0.0));
    }
}
