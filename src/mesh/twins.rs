//! Two-sided polygons: the back face of a surface is a surface of its own,
//! with the front's patches and elements mirrored (winding reversed,
//! normals negated, vertices of its own) and each element paired with its
//! front one as twins, so each side is its own radiosity unknown and light
//! passes between twins by transmission.
//!
//! Its own file because twins are a relation between elements, built once
//! after a surface's lattices and kept by refinement and texturing.

use crate::base::math::Vec3;
use crate::mesh::{Mesh, NO_VERTEX};
use crate::scene::texture::Vec2;

use super::weld::Welder;

impl Mesh {
    /// The back face of surface `front`, whose patches and elements start at
    /// `p0` and `e0`: the same patches and elements with the winding
    /// reversed and vertices of their own, each element the twin of its
    /// front one.
    pub(super) fn add_back_twin(&mut self, front: u32, p0: usize, e0: usize, w: &mut Welder) {
        let mut back = self.surfaces[front as usize].clone();
        back.normal = -back.normal;
        back.is_back = true;
        let bid = self.surfaces.len() as u32;
        let material = back.material;
        self.surfaces.push(back);
        let (p1, e1) = (self.patches.len(), self.elements.len());
        for p in p0..p1 {
            let src = self.patches[p].clone();
            let mut c: Vec<Vec3> = src.corners[..src.n_corners as usize].to_vec();
            c.reverse();
            let patch = self.push_patch(&c, bid);
            for e in src.elements.start..src.elements.end {
                let el = self.elements[e as usize];
                let mut vs = [NO_VERTEX; 4];
                let n = el.n_vertices();
                for k in 0..n {
                    let src = el.vertices[n - 1 - k] as usize;
                    let (pos, nrm) = (self.positions[src], -self.normals[src]);
                    vs[k] = self.vertex(w, pos, nrm, material);
                }
                let uv = self.element_uvs(e as usize).map(|uv| {
                    let mut r = [Vec2::ZERO; 4];
                    for k in 0..n {
                        r[k] = uv[n - 1 - k];
                    }
                    r
                });
                self.push_element(vs, patch, uv);
                let b = self.elements.len() - 1;
                self.elements[b].twin = e;
                self.elements[e as usize].twin = b as u32;
            }
        }
        debug_assert_eq!(self.elements.len() - e1, e1 - e0);
        self.surfaces[bid as usize].patches = p1 as u32..self.patches.len() as u32;
    }
}
