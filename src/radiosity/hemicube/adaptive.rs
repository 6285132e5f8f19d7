//! Adaptive subdivision passes of the hemi-cube preprocess (Cohen et al.
//! 1986): after a solve, the elements whose radiosity the display's
//! interpolation misses are split, and the preprocess computes hemi-cubes
//! for the new elements only and solves again.
//!
//! Its own file because choosing what to split is a criterion of its own
//! (the interpolation error), apart from the solve it follows.

use crate::base::color::Rgb;
use crate::mesh::Mesh;
use crate::radiosity::vertex::vertex_values;
use crate::scene::settings::Settings;

use super::FormFactors;

/// The mesh of the next adaptive pass and, for each of its elements, the
/// element of `mesh` it is ([`Mesh::refine`], which also splits the
/// neighbours that keep the mesh 2:1 balanced); `None` when no element needs
/// splitting or splitting (balance included) would pass `budget` elements.
pub(super) fn refined(
    mesh: &Mesh,
    ff: &FormFactors,
    element_radiosity: &[Rgb],
    settings: &Settings,
    budget: usize,
) -> Option<(Mesh, Vec<Option<u32>>)> {
    let buried: Vec<bool> = (0..mesh.elements().len())
        .map(|e| ff.is_buried(e))
        .collect();
    let vertex = vertex_values(mesh, element_radiosity, &buried, true);
    let min_size = settings.mesh.adaptive_min_size.unwrap_or_else(|| {
        settings
            .mesh
            .max_element_size
            .unwrap_or(mesh.diagonal() / crate::scene::settings::DEFAULT_ELEMENT_DIVISOR)
            / 8.0
    });
    let split = marks(
        mesh,
        element_radiosity,
        &vertex,
        &buried,
        settings.mesh.adaptive_threshold,
        min_size,
    );
    let n_split = split.iter().filter(|&&b| b).count();
    if n_split == 0 || mesh.elements().len() + 3 * n_split > budget {
        return None;
    }
    let (fine, origin) = mesh.refine(&split);
    (fine.elements().len() <= budget).then_some((fine, origin))
}

/// Elements to split: visible, not emitting, larger than `min_size`, and
/// whose own radiosity (gathered at its centre) differs from what the
/// display interpolates there (the mean of its vertices) by more than
/// `threshold`, relative to the element's value or to 5 % of the scene's
/// mean where that is larger. That is the interpolation error itself: a
/// linear gradient, which Gouraud shading reproduces, is left alone;
/// shadow edges and corners, where it is not linear, are refined.
fn marks(
    mesh: &Mesh,
    element: &[Rgb],
    vertex: &[Rgb],
    buried: &[bool],
    threshold: f32,
    min_size: f32,
) -> Vec<bool> {
    let mean = element.iter().map(|v| v.sum() as f64).sum::<f64>() / element.len().max(1) as f64;
    let floor = (0.05 * mean) as f32;
    mesh.elements()
        .iter()
        .enumerate()
        .map(|(e, el)| {
            if buried[e] || mesh.material_of(e).is_emitter() {
                return false;
            }
            let ids = el.vertex_ids();
            let (c, n) = mesh.element_corners(e);
            let longest = (0..n)
                .map(|k| (c[k] - c[(k + 1) % n]).length())
                .fold(0.0, f32::max);
            if longest * 0.5 < min_size {
                return false;
            }
            let interpolated =
                ids.iter().map(|&v| vertex[v as usize].sum()).sum::<f32>() / ids.len() as f32;
            let own = element[e].sum();
            (own - interpolated).abs() > threshold * own.max(floor)
        })
        .collect()
}
