//! Adaptive subdivision of elements (Cohen et al. 1986): an element is split
//! into four (quads at their edge midpoints and centre, triangles at their
//! edge midpoints) where the radiosity varies too much across it. Patches do
//! not change, so the form factors of the elements that stay remain valid
//! and only the new elements need hemi-cubes.
//!
//! Neighbours at different levels meet at T-vertices; they are recorded
//! ([`Mesh::hanging_vertices`]) so the display can pin each one to the mean
//! of the coarser edge's ends: the image has no cracks and no seams.
//!
//! The refinement is kept 2:1 balanced (a restricted quadtree: Baum et al.
//! 1991, Sullivan & Heckbert): an element next to one two levels finer is
//! split too, until none is. Pinning throws away the finer side's values
//! along a coarse edge; with the balance only the edge's midpoint is pinned,
//! not its quarter points and beyond, so little is thrown away.

use std::collections::HashMap;

use crate::base::math::{self, Vec3};
use crate::mesh::{Element, Mesh, WeldClass, NO_TWIN, NO_VERTEX};
use crate::scene::texture::Vec2;

impl Mesh {
    /// Splits the elements marked in `split` (and their twins) into four,
    /// then, in turn, every element with a neighbour two levels finer
    /// (balance). Returns the refined mesh and, for each of its elements,
    /// the element of `self` it is (unchanged), or `None` for a new child.
    pub fn refine(&self, split: &[bool]) -> (Mesh, Vec<Option<u32>>) {
        let (mesh, origin, _) = self.refine_traced(split);
        (mesh, origin)
    }

    /// [`Mesh::refine`], also returning the two vertices each new vertex
    /// was made between, in the order the vertices were made (the new
    /// vertex `self.n_vertices() + i` lies midway between `parents[i]`,
    /// which are older): a field linear over the old elements is carried
    /// to the new vertices by averaging, and exactly so on triangles.
    pub fn refine_traced(&self, split: &[bool]) -> (Mesh, Vec<Option<u32>>, Vec<[u32; 2]>) {
        let mut parents = Vec::new();
        let (mut mesh, mut origin) = self.refine_once(split, &mut parents);
        // Each round splits coarse elements only towards the finest level
        // there is, which it never deepens: the loop ends.
        loop {
            let unbalanced = mesh.unbalanced();
            if !unbalanced.iter().any(|&b| b) {
                return (mesh, origin, parents);
            }
            let (next, o) = mesh.refine_once(&unbalanced, &mut parents);
            origin = o
                .into_iter()
                .map(|x| x.and_then(|i| origin[i as usize]))
                .collect();
            mesh = next;
        }
    }

    /// The elements with an edge whose quarter point is a vertex: a
    /// neighbour across it is two or more levels finer.
    pub(crate) fn unbalanced(&self) -> Vec<bool> {
        self.elements
            .iter()
            .map(|el| {
                let material = self.element_material(el);
                let ids = el.vertex_ids();
                (0..ids.len()).any(|k| {
                    let (a, b) = (ids[k], ids[(k + 1) % ids.len()]);
                    self.midpoint(a, b, material).is_some_and(|m| {
                        self.midpoint(a, m, material).is_some()
                            || self.midpoint(m, b, material).is_some()
                    })
                })
            })
            .collect()
    }

    fn element_material(&self, el: &Element) -> crate::scene::MaterialId {
        self.surfaces[self.patches[el.patch as usize].surface as usize].material
    }

    /// The vertex at the midpoint of `a`-`b` of the same material and
    /// normal, other than `a` and `b`: what [`Mesh::find_hanging`] takes
    /// for a T-vertex.
    fn midpoint(&self, a: u32, b: u32, material: crate::scene::MaterialId) -> Option<u32> {
        let (pa, pb) = (self.positions[a as usize], self.positions[b as usize]);
        let n = (self.normals[a as usize] + self.normals[b as usize])
            .normalize_or(self.normals[a as usize]);
        self.welder
            .find((pa + pb) * 0.5, WeldClass::new(material, n))
            .filter(|&m| m != a && m != b)
    }

    /// One round of [`Mesh::refine`]: the marked elements and their twins,
    /// without the balance.
    fn refine_once(&self, split: &[bool], parents: &mut Vec<[u32; 2]>) -> (Mesh, Vec<Option<u32>>) {
        let mut split = split.to_vec();
        for (e, el) in self.elements.iter().enumerate() {
            if split[e] && el.twin != NO_TWIN {
                split[el.twin as usize] = true;
            }
        }
        let mut out = self.clone();
        out.elements.clear();
        let textured = !self.element_uvs.is_empty();
        out.element_uvs.clear();
        out.element_reflectance.clear();
        let mut fresh = Vec::new();
        let mut origin = Vec::with_capacity(self.elements.len());
        for p in 0..self.patches.len() {
            let range = self.patches[p].elements.clone();
            let first = out.elements.len() as u32;
            let material = self.surfaces[self.patches[p].surface as usize].material;
            for e in range {
                let el = self.elements[e as usize];
                if !split[e as usize] {
                    out.elements.push(Element {
                        twin: NO_TWIN,
                        ..el
                    });
                    origin.push(Some(e));
                    if textured {
                        out.element_uvs.push(self.element_uvs[e as usize]);
                        out.element_reflectance
                            .push(self.element_reflectance[e as usize]);
                        fresh.push(false);
                    }
                    continue;
                }
                let child_uvs = self
                    .element_uvs(e as usize)
                    .map(|uv| child_uvs(uv, el.n_vertices()));
                let v: Vec<u32> = el.vertex_ids().to_vec();
                let children = out.children(&v, material, parents);
                for (ci, c) in children.into_iter().enumerate() {
                    if textured {
                        out.element_uvs.push(child_uvs.as_ref().map(|u| u[ci]));
                        out.element_reflectance.push(crate::base::color::Rgb::BLACK);
                        fresh.push(true);
                    }
                    out.push_child(c, el.patch);
                    origin.push(None);
                }
            }
            out.patches[p].elements = first..out.elements.len() as u32;
        }
        out.pair_twins();
        out.find_hanging();
        if textured {
            out.update_reflectances(Some(&fresh));
        }
        (out, origin)
    }

    /// The four children of the element with corners `v` (a quad or a
    /// triangle, `NO_VERTEX` past a triangle's third corner), its edge
    /// midpoints (and a quad's centre) made or shared; each vertex made is
    /// recorded in `parents` with the two it lies between.
    fn children(
        &mut self,
        v: &[u32],
        material: crate::scene::MaterialId,
        parents: &mut Vec<[u32; 2]>,
    ) -> Vec<[u32; 4]> {
        let mut mid = |a: u32, b: u32| {
            let pos = (self.positions[a as usize] + self.positions[b as usize]) * 0.5;
            let nrm = (self.normals[a as usize] + self.normals[b as usize])
                .normalize_or(self.normals[a as usize]);
            let before = self.positions.len();
            let id = self.vertex_at(pos, nrm, material);
            if self.positions.len() > before {
                parents.push([a, b]);
            }
            id
        };
        if v.len() == 4 {
            let (ab, bc, cd, da) = (
                mid(v[0], v[1]),
                mid(v[1], v[2]),
                mid(v[2], v[3]),
                mid(v[3], v[0]),
            );
            let o = mid(ab, cd);
            vec![
                [v[0], ab, o, da],
                [ab, v[1], bc, o],
                [o, bc, v[2], cd],
                [da, o, cd, v[3]],
            ]
        } else {
            let (ab, bc, ca) = (mid(v[0], v[1]), mid(v[1], v[2]), mid(v[2], v[0]));
            vec![
                [v[0], ab, ca, NO_VERTEX],
                [ab, v[1], bc, NO_VERTEX],
                [ca, bc, v[2], NO_VERTEX],
                [ab, bc, ca, NO_VERTEX],
            ]
        }
    }

    /// Adds the child element with corners `c` to patch `patch`, its area and
    /// centre from its corners.
    fn push_child(&mut self, c: [u32; 4], patch: u32) {
        let k = if c[3] == NO_VERTEX { 3 } else { 4 };
        let corners: Vec<Vec3> = c[..k].iter().map(|&i| self.positions[i as usize]).collect();
        self.elements.push(Element {
            vertices: c,
            patch,
            area: math::polygon_area(&corners),
            centre: corners.iter().copied().sum::<Vec3>() / k as f32,
            twin: NO_TWIN,
        });
    }

    /// The vertex at `p` (shared if one of the same class is there).
    fn vertex_at(&mut self, p: Vec3, n: Vec3, material: crate::scene::MaterialId) -> u32 {
        let before = self.positions.len();
        let id = self
            .welder
            .vertex(&mut self.positions, p, WeldClass::new(material, n));
        if self.positions.len() > before {
            self.normals.push(n);
        }
        id
    }

    /// Pairs the elements of two-sided polygons with their twins again, by
    /// place.
    fn pair_twins(&mut self) {
        let step = self.diagonal * 1e-6;
        let key = |c: Vec3, poly: usize| {
            let q = |v: f32| (v / step).round() as i64;
            (poly, q(c.x), q(c.y), q(c.z))
        };
        let mut fronts = HashMap::new();
        for (e, el) in self.elements.iter().enumerate() {
            let s = &self.surfaces[self.patches[el.patch as usize].surface as usize];
            if s.two_sided && !s.is_back {
                fronts.insert(key(el.centre, s.polygon), e as u32);
            }
        }
        for e in 0..self.elements.len() {
            let el = self.elements[e];
            let s = &self.surfaces[self.patches[el.patch as usize].surface as usize];
            if s.two_sided && s.is_back {
                if let Some(&f) = fronts.get(&key(el.centre, s.polygon)) {
                    self.elements[e].twin = f;
                    self.elements[f as usize].twin = e as u32;
                }
            }
        }
    }

    /// Records the T-vertices: a vertex at the midpoint of an element's
    /// edge that is not one of the element's vertices, and, where the
    /// neighbour across is two or more levels finer, the midpoints of the
    /// halves in turn (the quarter points and so on lie on no element's
    /// edge, but on the coarse one all the same).
    fn find_hanging(&mut self) {
        let mut found: Vec<(f32, (u32, u32, u32))> = Vec::new();
        let mut halves: Vec<(u32, u32)> = Vec::new();
        for el in &self.elements {
            let material = self.element_material(el);
            let ids = el.vertex_ids();
            for k in 0..ids.len() {
                halves.push((ids[k], ids[(k + 1) % ids.len()]));
                while let Some((a, b)) = halves.pop() {
                    if let Some(m) = self.midpoint(a, b, material) {
                        let len =
                            (self.positions[a as usize] - self.positions[b as usize]).length();
                        found.push((len, (m, a.min(b), a.max(b))));
                        halves.push((a, m));
                        halves.push((m, b));
                    }
                }
            }
        }
        found.sort_by(|x, y| y.0.total_cmp(&x.0).then(x.1.cmp(&y.1)));
        found.dedup_by(|x, y| x.1 == y.1);
        self.hanging = found.into_iter().map(|(_, h)| h).collect();
    }
}

/// The corner UVs of the four children of an element with corner UVs
/// `uv` and `n` corners, in the order [`Mesh::refine`] makes them (edge
/// midpoints, and the centre of a quad).
fn child_uvs(uv: &[Vec2; 4], n: usize) -> [[Vec2; 4]; 4] {
    let mid = |a: Vec2, b: Vec2| (a + b) * 0.5;
    let v = uv;
    if n == 4 {
        let (ab, bc, cd, da) = (
            mid(v[0], v[1]),
            mid(v[1], v[2]),
            mid(v[2], v[3]),
            mid(v[3], v[0]),
        );
        let o = mid(ab, cd);
        [
            [v[0], ab, o, da],
            [ab, v[1], bc, o],
            [o, bc, v[2], cd],
            [da, o, cd, v[3]],
        ]
    } else {
        let (ab, bc, ca) = (mid(v[0], v[1]), mid(v[1], v[2]), mid(v[2], v[0]));
        let z = Vec2::ZERO;
        [
            [v[0], ab, ca, z],
            [ab, v[1], bc, z],
            [ca, bc, v[2], z],
            [ab, bc, ca, z],
        ]
    }
}

#[cfg(test)]
mod tests {
    use crate::base::color::Rgb;
    use crate::base::error::Location;
    use crate::base::math::{self, Vec3};
    use crate::mesh::Mesh;
    use crate::scene::material::Material;
    use crate::scene::settings::MeshSettings;
    use crate::scene::{Object, ObjectMeshing, Polygon, Scene};

    fn square_scene() -> Scene {
        let mut s = Scene::new();
        let m = s.add_material(Material::diffuse("m", Rgb::splat(0.5)));
        let o = s.add_object(Object {
            name: "o".into(),
            meshing: ObjectMeshing::default(),
            source: Location::file("t"),
        });
        s.add_polygon(Polygon {
            vertices: vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y],
            normals: None,
            uvs: None,
            light_uvs: None,
            material: m,
            object: o,
            source: Location::file("t"),
        });
        s
    }

    #[test]
    fn refining_keeps_areas_and_records_t_vertices() {
        let mesh = Mesh::build(
            &square_scene(),
            &MeshSettings {
                max_patch_size: Some(0.5),
                max_element_size: Some(0.25),
                ..Default::default()
            },
        )
        .unwrap();
        let n = mesh.elements().len();
        assert_eq!(n, 16);
        let mut split = vec![false; n];
        split[0] = true;
        let (fine, origin) = mesh.refine(&split);
        assert_eq!(fine.elements().len(), 19);
        assert_eq!(origin.iter().filter(|o| o.is_none()).count(), 4);
        let area: f64 = fine.elements().iter().map(|e| e.area).sum();
        assert!((area - 1.0).abs() < 1e-6);
        for p in fine.patches() {
            let s: f64 = fine.elements()[p.elements.start as usize..p.elements.end as usize]
                .iter()
                .map(|e| e.area)
                .sum();
            assert!((s - p.area).abs() < 1e-6);
        }
        // Element 0's two inner edges now carry midpoints of its neighbours'
        // edges: two T-vertices.
        assert_eq!(
            fine.hanging_vertices().len(),
            2,
            "{:?}",
            fine.hanging_vertices()
        );
        for &(m, a, b) in fine.hanging_vertices() {
            let mid = (fine.positions()[a as usize] + fine.positions()[b as usize]) * 0.5;
            assert!((fine.positions()[m as usize] - mid).length() < 1e-6);
        }
        // Refining again, deeper, orders the constraints coarse to fine.
        let mut split = vec![false; fine.elements().len()];
        let child = origin.iter().position(|o| o.is_none()).unwrap();
        split[child] = true;
        let (finer, _) = fine.refine(&split);
        let len = |h: &(u32, u32, u32)| {
            (finer.positions()[h.1 as usize] - finer.positions()[h.2 as usize]).length()
        };
        assert!(finer
            .hanging_vertices()
            .windows(2)
            .all(|w| len(&w[0]) >= len(&w[1])));
        assert!(math::polygon_area(&[Vec3::ZERO, Vec3::X, Vec3::Y]) > 0.0);
    }
}
