//! The direct light kept apart from the rest of the solution (issue 19),
//! so a renderer can compute it at every pixel sample by shadow rays and
//! take only the rest from the interpolated vertex values: the two-pass
//! method's successors did this (Chen, Rushmeier, Miller & Turner 1991;
//! Shirley 1990; Radiance's direct calculation, Ward 1994), because direct
//! light carries the sharp shadows that interpolation between receivers
//! blurs, while indirect light is smooth.
//!
//! The split is exact bookkeeping, not an estimate: the vertex values here
//! are the solution's own radiosities less `kd` times the direct
//! irradiance the preprocess itself delivered from the same lights, so a
//! renderer adding its own direct light back counts nothing twice and
//! leaves nothing out. What stays in the rest: emission, indirect light,
//! the sky's direct light (smooth outdoors; the preprocess's hemispheres
//! see it), light that reached the surface through mirror windows, and
//! light a translucent sheet passes to its back.

use serde::{Deserialize, Serialize};

use crate::base::color::Rgb;
use crate::mesh::Mesh;

/// The direct light the vertex radiosities leave out, and the radiosities
/// without it.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct DirectSplit {
    /// The emitting patches whose direct light is left out, ascending:
    /// the renderer samples exactly these (a preprocess may leave an
    /// emitter to its gather, e.g. the ray-cast preprocess's furnace-sized
    /// emitters, and then that emitter's light stays in the rest).
    pub emitters: Vec<u32>,
    /// Each vertex's radiosity B less `kd H_d`, `H_d` the direct
    /// irradiance from `emitters` and from every light source (suns,
    /// point and spot lights, any [`crate::scene::light::Light`]) on its
    /// front side.
    pub vertex_radiosity: Vec<Rgb>,
}

impl DirectSplit {
    /// Whether the split fits `mesh`: one value per vertex, emitters that
    /// are patches of it, ascending.
    pub fn fits(&self, mesh: &Mesh) -> bool {
        self.vertex_radiosity.len() == mesh.n_vertices()
            && self.emitters.windows(2).all(|w| w[0] < w[1])
            && self
                .emitters
                .iter()
                .all(|&p| (p as usize) < mesh.patches().len())
    }
}

/// An emitting surface is left to the renderer when its size (the square
/// root of its area) is at most this many receiver spacings (the square
/// root of the mesh's mean element area). A light much wider than the
/// receivers' spacing casts penumbrae wide against it, which the vertices
/// resolve and interpolation renders smoothly, while per-pixel shadow rays
/// would turn its partial visibility into noise; a small one casts edges
/// the receivers cannot place. Measured (BENCHMARKS.md, issue 19): the
/// Cornell box's light is 6 spacings wide (per pixel 3.05 % against 3.27 %
/// interpolated), Sibenik's 43 (26.1 % against 11.0 %).
pub const PIXEL_EMITTER_SPACINGS: f64 = 16.0;

/// The front-side emitting patches of `mesh` whose element `sampled`
/// says yes and whose surface is small enough to be sampled per pixel
/// ([`PIXEL_EMITTER_SPACINGS`]), ascending.
pub(crate) fn emitting_patches(mesh: &Mesh, sampled: impl Fn(usize) -> bool) -> Vec<u32> {
    emitting_patches_within(mesh, sampled, PIXEL_EMITTER_SPACINGS)
}

/// Whether every emitting patch `sampled` names is small enough to be
/// sampled per pixel ([`emitting_patches`] leaves none out).
pub(crate) fn all_small(mesh: &Mesh, sampled: impl Fn(usize) -> bool + Copy) -> bool {
    emitting_patches(mesh, sampled) == emitting_patches_within(mesh, sampled, f64::INFINITY)
}

/// [`emitting_patches`] with surfaces up to `spacings` receiver spacings.
fn emitting_patches_within(
    mesh: &Mesh,
    sampled: impl Fn(usize) -> bool,
    spacings: f64,
) -> Vec<u32> {
    let n = mesh.elements().len().max(1);
    let total: f64 = mesh.elements().iter().map(|e| e.area).sum();
    let spacing = (total / n as f64).sqrt();
    let mut surface_area = vec![0f64; mesh.surfaces().len()];
    for p in mesh.patches() {
        surface_area[p.surface as usize] += p.area;
    }
    let small = |e: usize| {
        let s = mesh.patch_of(e).surface as usize;
        surface_area[s].sqrt() <= spacings * spacing
    };
    let mut out: Vec<u32> = (0..mesh.elements().len())
        .filter(|&e| sampled(e) && mesh.emitted_radiosity(e).max_component() > 0.0 && small(e))
        .map(|e| mesh.elements()[e].patch)
        .collect();
    out.sort_unstable();
    out.dedup();
    out
}
