//! The irradiance H at a surface point (what `rpict -i` shows, and what
//! `export --quantity illuminance` bakes): the light falling on the
//! surface, not the light leaving it, so neither a texture nor kd nor the
//! surface's own emission shows in it.
//!
//! H = H_direct + H_rest:
//!
//! - `H_direct` by the render's own shadow rays ([`crate::render::direct`],
//!   the light sources and the split's sampled emitters), where this
//!   postprocess computes direct light per pixel; zero otherwise (then
//!   the solution's values hold it);
//! - `H_rest` from the solution: the interpolated `(B_rest - E) / kd` of
//!   the rest of the vertex radiosities (the split's rest, or all of them),
//!   `E` the surface's emitted radiosity, `kd` the material's (textured
//!   elements: each vertex's mean reflectance, as the display divides,
//!   `mesh::texture`), so a textured floor shows H, not its texture;
//! - where `kd` is below [`KD_MIN`] in a band (a black surface, most
//!   emitters) the radiosity holds no trace of H: `H_rest` is then the
//!   analysis's gather instead ([`Postprocess::gathered_irradiance`], the
//!   cosine rays over the hemisphere that a sensor lying on the surface
//!   casts), so black surfaces read what a sensor there would.
//!
//! Light reaching a surface through mirror windows is in the solution's
//! rest (so in `(B_rest - E) / kd`) but not in the gather (its rays see a
//! mirror's diffuse radiosity): a black surface lit only by a mirror
//! reads low.

use rayon::prelude::*;

use crate::base::color::Rgb;
use crate::base::math::{hash_u64, Vec3};

use super::display::DisplayElement;
use super::Postprocess;

/// A reflectance below this in any band carries no usable trace of the
/// irradiance (`(B - E) / kd`); the gather stands in.
pub const KD_MIN: f32 = 1e-3;

/// How a surface point's irradiance is estimated away from the image
/// (vertices): direct estimates and the gather rays of black surfaces.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IrradianceSettings {
    /// Direct-light estimates per point (as `analysis`'s sensors).
    pub direct_estimates: u32,
    /// Gather rays where kd is below [`KD_MIN`].
    pub gather_rays: u32,
    pub seed: u64,
}

impl Default for IrradianceSettings {
    fn default() -> Self {
        IrradianceSettings {
            direct_estimates: 16,
            gather_rays: 256,
            seed: 0,
        }
    }
}

impl Postprocess<'_> {
    /// The rest of the vertex radiosities: the split's where the render
    /// adds direct light per pixel, all of them otherwise.
    fn rest_radiosity(&self) -> &[Rgb] {
        match &self.pixel_direct {
            Some((_, rest)) => rest,
            None => self.solution.vertex_radiosity(),
        }
    }

    /// `H_rest` at corner weights `w` of element `e` (`el`) from the
    /// solution (see the module), `None` where its reflectance is below
    /// [`KD_MIN`] in some band.
    pub(super) fn rest_irradiance_with(
        &self,
        e: u32,
        el: &DisplayElement,
        w: &[f32; 4],
    ) -> Option<Rgb> {
        let mesh = self.solution.mesh();
        let eu = e as usize;
        if mesh.reflectance(eu).0.iter().any(|&k| k < KD_MIN) {
            return None;
        }
        let b = self.rest_radiosity();
        let surface = mesh.surface_of(eu);
        let emitted = if surface.is_back {
            Rgb::BLACK
        } else {
            mesh.material_of(eu).emitted_radiosity()
        };
        let ids = mesh.elements()[eu].vertex_ids();
        if el.textured && mesh.element_uvs(eu).is_some() {
            let mut h = Rgb::BLACK;
            for (k, &v) in ids.iter().enumerate() {
                let rho = mesh.vertex_reflectance(v as usize)?;
                if rho.0.iter().any(|&r| r < KD_MIN) {
                    return None;
                }
                h += (b[v as usize] - emitted) * rho.map(|r| 1.0 / r) * w[k];
            }
            return Some(h.map(|c| c.max(0.0)));
        }
        let kd = mesh.material_of(eu).kd;
        let mut sum = Rgb::BLACK;
        for (k, &v) in ids.iter().enumerate() {
            sum += b[v as usize] * w[k];
        }
        Some(((sum - emitted) * kd.map(|r| 1.0 / r)).map(|c| c.max(0.0)))
    }

    /// `H_rest` of a point of element `e` (`el`, corner weights `w`) at
    /// `p`: from the solution, or the gather of `rays` rays seeded by
    /// `key` over the geometric normal's hemisphere where kd is too small.
    pub(super) fn rest_or_gathered(
        &self,
        e: u32,
        el: &DisplayElement,
        w: &[f32; 4],
        p: Vec3,
        rays: u32,
        key: u64,
    ) -> Rgb {
        self.rest_irradiance_with(e, el, w)
            .unwrap_or_else(|| self.gathered_irradiance(p, el.normal, rays, key))
    }

    /// The irradiance (W m^-2 per band) at every mesh vertex, on the side
    /// of the first element (in element order) that uses it: direct light
    /// by shadow rays ([`Postprocess::direct_irradiance`], from the vertex
    /// moved a thousandth of the way towards that element's centre, so a
    /// shadow ray from a concave corner does not graze the other wall),
    /// plus `H_rest` there (see the module). What `analysis` computes for
    /// a sensor lying on the surface, with the solution's own values for
    /// the rest. Vertices no element uses are zero.
    pub fn vertex_irradiance(&self, s: &IrradianceSettings) -> Vec<Rgb> {
        let mesh = self.solution.mesh();
        let mut owner = vec![(u32::MAX, 0u8); mesh.n_vertices()];
        for (e, el) in mesh.elements().iter().enumerate() {
            for (k, &v) in el.vertex_ids().iter().enumerate() {
                if owner[v as usize].0 == u32::MAX {
                    owner[v as usize] = (e as u32, k as u8);
                }
            }
        }
        owner
            .par_iter()
            .enumerate()
            .map(|(v, &(e, k))| {
                if e == u32::MAX {
                    return Rgb::BLACK;
                }
                let el = &self.elements[e as usize];
                let mut w = [0f32; 4];
                w[k as usize] = 1.0;
                let key = s.seed ^ (v as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15);
                let (c, n) = mesh.element_corners(e as usize);
                let centre = c[..n].iter().copied().sum::<Vec3>() / n as f32;
                let at = mesh.positions()[v];
                let p = at + (centre - at) * 1e-3;
                let ns = self.shading_normal(el, &w);
                let direct = self
                    .direct_irradiance(p, el.normal, ns, s.direct_estimates.max(1), key)
                    .map_or(Rgb::BLACK, |d| d.map(|c| c.max(0.0)));
                let rays = s.gather_rays.max(1);
                direct + self.rest_or_gathered(e, el, &w, p, rays, hash_u64(key ^ 0x6a))
            })
            .collect()
    }
}
