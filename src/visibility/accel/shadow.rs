//! The one shadow-ray rule: what share of a light's radiance reaches a
//! point through the thin sheets in between (clear window panes for the
//! renderers, filter sheets for the preprocesses), written once for the
//! three callers (both preprocesses' direct light, the postprocess's
//! glints, the path tracer's next-event estimation). What a hit sheet
//! passes is the caller's (it knows its materials and windows); the walk,
//! its offset and its limit are here.

use super::{Bvh, Hit};
use crate::base::color::Rgb;
use crate::base::math::Vec3;

/// Most thin sheets a shadow ray passes before it counts as blocked (a
/// pane has two faces: eight double-glazed windows in a row).
pub const MAX_SHEETS: u32 = 16;

impl Bvh {
    /// The share of light travelling from `o` along unit `d` for up to
    /// `t_max` that arrives: white when nothing is hit, black at the first
    /// hit for which `sheet` says `None` (opaque), else the product of what
    /// `sheet` says each hit passes. The caller offsets `o` off its
    /// surface; after each sheet the ray goes on from `eps` beyond the hit
    /// (the one offset rule), and past [`MAX_SHEETS`] it counts as blocked.
    pub fn transmittance(
        &self,
        mut o: Vec3,
        d: Vec3,
        mut t_max: f32,
        eps: f32,
        mut sheet: impl FnMut(&Hit) -> Option<Rgb>,
    ) -> Rgb {
        let mut through = Rgb::WHITE;
        for _ in 0..MAX_SHEETS {
            let Some(hit) = self.intersect(o, d, 0.0, t_max) else {
                return through;
            };
            let Some(t) = sheet(&hit) else {
                return Rgb::BLACK;
            };
            through = through * t;
            if through.is_black() {
                return Rgb::BLACK;
            }
            o += d * (hit.t + eps);
            t_max -= hit.t + eps;
            if t_max <= 0.0 {
                return through;
            }
        }
        Rgb::BLACK
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Three parallel sheets across a ray: each passes its share, an
    /// opaque one blocks, and a ray stopping before a sheet ignores it.
    #[test]
    fn sheets_multiply_and_opaque_blocks() {
        let mut tris = Vec::new();
        for z in [1.0f32, 2.0, 3.0] {
            tris.push([
                Vec3::new(-1.0, -1.0, z),
                Vec3::new(3.0, -1.0, z),
                Vec3::new(-1.0, 3.0, z),
            ]);
        }
        let ids = [0u32, 1, 2];
        let bvh = Bvh::build(&tris, &ids);
        let pass = [Rgb::splat(0.5), Rgb::splat(0.8), Rgb::splat(0.25)];
        let t = bvh.transmittance(Vec3::ZERO, Vec3::Z, f32::INFINITY, 1e-4, |h| {
            Some(pass[h.id as usize])
        });
        assert!((t.r() - 0.1).abs() < 1e-6, "{t:?}");
        let t = bvh.transmittance(Vec3::ZERO, Vec3::Z, 2.5, 1e-4, |h| {
            Some(pass[h.id as usize])
        });
        assert!((t.r() - 0.4).abs() < 1e-6, "{t:?}");
        let t = bvh.transmittance(Vec3::ZERO, Vec3::Z, f32::INFINITY, 1e-4, |h| {
            (h.id != 1).then_some(pass[h.id as usize])
        });
        assert_eq!(t, Rgb::BLACK);
        let t = bvh.transmittance(Vec3::ZERO, -Vec3::Z, f32::INFINITY, 1e-4, |_| None);
        assert_eq!(t, Rgb::WHITE);
    }
}
