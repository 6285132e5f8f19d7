//! Windows into a virtual world (the paper's 3.12): the planar specular
//! surfaces of the mesh the preprocess looks through, mirrors reflecting
//! the world in their plane and thin filters passing the world behind them.
//!
//! Its own file because it is a query over the finished mesh, made by both
//! preprocesses (the hemi-cube's window passes, the ray tracer's rays that
//! pass on), not part of building it.

use std::ops::Range;

use serde::{Deserialize, Serialize};

use crate::base::math::Vec3;
use crate::mesh::{Mesh, Surface};

/// A planar specular surface seen as a window into a virtual world.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MirrorSurface {
    pub surface: u32,
    pub point: Vec3,
    pub normal: Vec3,
    pub patches: Range<u32>,
    /// A mirror (the world reflected through its plane) rather than a
    /// filter (the world behind it, as it is).
    pub reflect: bool,
}

impl Mesh {
    /// Planar specular surfaces that act as windows into a virtual world
    /// for the preprocess (the paper's 3.12): mirrors (specular
    /// reflectance with a spread at most `max_spread`; both faces of a
    /// two-sided one) and
    /// filters (specular transmittance on a thin sheet: the world behind,
    /// unreflected). Facets of curved surfaces (shading normals off the
    /// plane) are not windows: a facet would reflect as a flat mirror,
    /// which the curved surface does not.
    pub fn mirror_surfaces(&self, max_spread: f32) -> Vec<MirrorSurface> {
        let mut out = Vec::new();
        for (i, s) in self.surfaces.iter().enumerate() {
            let m = &self.materials[s.material.0 as usize];
            let specular = m.ks.max_component() > 0.0 || m.tf.max_component() > 0.0;
            if !specular || self.is_curved(s) {
                continue;
            }
            if m.ks.max_component() > 0.0 && m.spread <= max_spread {
                out.push(MirrorSurface {
                    surface: i as u32,
                    point: s.point,
                    normal: s.normal,
                    patches: s.patches.clone(),
                    reflect: true,
                });
            }
            if m.tf.max_component() > 0.0 && m.thin && m.tspread <= max_spread {
                out.push(MirrorSurface {
                    surface: i as u32,
                    point: s.point,
                    normal: s.normal,
                    patches: s.patches.clone(),
                    reflect: false,
                });
            }
        }
        out
    }

    /// Whether any vertex of surface `s` has a shading normal off its plane.
    fn is_curved(&self, s: &Surface) -> bool {
        s.patches.clone().any(|p| {
            self.patches[p as usize].elements.clone().any(|e| {
                self.elements[e as usize]
                    .vertex_ids()
                    .iter()
                    .any(|&v| self.normals[v as usize].dot(s.normal) < 0.9999)
            })
        })
    }
}
