//! Shooter clusters: elements grouped into compact, nearly coplanar regions
//! of one material, the shooters of the ray-cast preprocess.
//!
//! Real models are made of many small triangles; a shooter per triangle
//! makes the transport quadratic in the scene. Clusters decouple the two:
//! the number of shooters is set by the area and orientation of the scene,
//! not by how finely its modeller triangulated it (the face clusters of
//! Willmott, Heckbert & Garland 1999 and the clusters of Smits, Arvo &
//! Greenberg 1994, here grown top-down like a BVH over element centres).
//!
//! A cluster never mixes materials or faces whose normals differ by more
//! than [`MAX_NORMAL_ANGLE`], so it reflects like one surface; each ray it
//! shoots still starts on one of its own elements with that element's
//! normal, so a cluster need not be planar.
//!
//! Invariant (tested below): every element is in exactly one cluster, and
//! a cluster's area is the sum of its elements'.

use crate::base::math::Vec3;
use crate::mesh::Mesh;

/// Largest angle between an element's normal and its cluster's mean normal.
pub const MAX_NORMAL_ANGLE_DEG: f32 = 35.0;
const MAX_NORMAL_ANGLE: f32 = MAX_NORMAL_ANGLE_DEG * std::f32::consts::PI / 180.0;

/// The clusters of a mesh.
#[derive(Debug, Clone)]
pub struct Clusters {
    /// Cluster of each element.
    of: Vec<u32>,
    /// Members of cluster `c`: `members[start[c]..start[c + 1]]`.
    start: Vec<usize>,
    members: Vec<u32>,
    area: Vec<f64>,
}

impl Clusters {
    /// Clusters of about `total area / target` each (never more elements
    /// than the mesh has; larger where normals or materials force a split).
    pub fn build(mesh: &Mesh, target: usize) -> Clusters {
        let n = mesh.elements().len();
        let total: f64 = mesh.elements().iter().map(|e| e.area).sum();
        let max_area = total / target.max(1) as f64;
        let cos_max = MAX_NORMAL_ANGLE.cos();
        let normal = |e: u32| mesh.surface_of(e as usize).normal;
        let centre = |e: u32| mesh.elements()[e as usize].centre;
        // Group by material and side first: a cluster is one surface kind.
        let mut items: Vec<u32> = (0..n as u32).collect();
        items.sort_by_key(|&e| {
            let s = mesh.surface_of(e as usize);
            (s.material.0, s.is_back, e)
        });
        let mut groups = Vec::new();
        let mut lo = 0;
        for i in 1..=items.len() {
            let key = |e: u32| {
                let s = mesh.surface_of(e as usize);
                (s.material.0, s.is_back)
            };
            if i == items.len() || key(items[i]) != key(items[lo]) {
                groups.push((lo, i));
                lo = i;
            }
        }
        let mut of = vec![0u32; n];
        let mut start = vec![0usize];
        let mut members = Vec::with_capacity(n);
        let mut area = Vec::new();
        let mut stack = groups;
        while let Some((lo, hi)) = stack.pop() {
            let set = &mut items[lo..hi];
            let a: f64 = set.iter().map(|&e| mesh.elements()[e as usize].area).sum();
            let mut mean = Vec3::ZERO;
            for &e in set.iter() {
                mean += normal(e) * mesh.elements()[e as usize].area as f32;
            }
            let mean = mean.try_normalize().unwrap_or(Vec3::Z);
            let (far, far_cos) = set
                .iter()
                .map(|&e| (e, normal(e).dot(mean)))
                .fold((set[0], 2.0), |b, x| if x.1 < b.1 { x } else { b });
            let flat = far_cos >= cos_max;
            if set.len() == 1 || (flat && a <= max_area) {
                let c = area.len() as u32;
                for &e in set.iter() {
                    of[e as usize] = c;
                    members.push(e);
                }
                start.push(members.len());
                area.push(a);
                continue;
            }
            let mid = if !flat {
                // Two-means on the normals, seeded by the mean and the
                // farthest normal.
                let nf = normal(far);
                let k = partition(set, |e| normal(e).dot(nf) > normal(e).dot(mean));
                if k == 0 || k == set.len() {
                    spatial_split(set, centre)
                } else {
                    k
                }
            } else {
                spatial_split(set, centre)
            };
            stack.push((lo, lo + mid));
            stack.push((lo + mid, hi));
        }
        Clusters {
            of,
            start,
            members,
            area,
        }
    }

    pub fn len(&self) -> usize {
        self.area.len()
    }
    pub fn is_empty(&self) -> bool {
        self.area.is_empty()
    }
    /// The cluster of element `e`.
    pub fn of(&self, e: usize) -> u32 {
        self.of[e]
    }
    /// The elements of cluster `c`.
    pub fn members(&self, c: usize) -> &[u32] {
        &self.members[self.start[c]..self.start[c + 1]]
    }
    /// Picks cluster `c`'s unburied elements by area (the starting points
    /// of its transport rays and of its daylight shadow rays).
    pub fn area_sampler<'a>(&'a self, c: usize, mesh: &Mesh, buried: &[bool]) -> AreaSampler<'a> {
        let members = self.members(c);
        let mut cdf = Vec::with_capacity(members.len());
        let mut total = 0.0;
        for &e in members {
            if !buried[e as usize] {
                total += mesh.elements()[e as usize].area;
            }
            cdf.push(total);
        }
        AreaSampler {
            members,
            cdf,
            total,
        }
    }
    pub fn area(&self, c: usize) -> f64 {
        self.area[c]
    }
}

/// Moves the items for which `pred` holds to the front; returns how many.
fn partition(set: &mut [u32], pred: impl Fn(u32) -> bool) -> usize {
    let mut k = 0;
    for i in 0..set.len() {
        if pred(set[i]) {
            set.swap(i, k);
            k += 1;
        }
    }
    k
}

/// Splits at the median centre along the longest axis of the centres'
/// box; returns the split index (1..len).
fn spatial_split(set: &mut [u32], centre: impl Fn(u32) -> Vec3) -> usize {
    let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    for &e in set.iter() {
        lo = lo.min(centre(e));
        hi = hi.max(centre(e));
    }
    let axis = (hi - lo).max_position();
    let mid = set.len() / 2;
    set.select_nth_unstable_by(mid, |&a, &b| {
        centre(a)[axis]
            .partial_cmp(&centre(b)[axis])
            .unwrap_or(std::cmp::Ordering::Equal)
            .then(a.cmp(&b))
    });
    mid.max(1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::file;
    use crate::scene::settings::Settings;

    #[test]
    fn every_element_is_in_one_cluster_of_one_material_and_orientation() {
        let text = r#"
[materials.white]
kd = 0.7
[materials.red]
kd = [0.6, 0.1, 0.1]
[[objects]]
box = { min = [0, 0, 0], max = [4, 3, 2], inward = true }
material = "white"
[[objects]]
sphere = { center = [2, 1.5, 1], radius = 0.5 }
material = "red"
"#;
        let f = file::parse(text, std::path::Path::new("t.toml")).unwrap();
        let mut s = Settings::default();
        s.mesh.max_element_size = Some(0.1);
        let mesh = Mesh::build(&f.scene, &s.mesh).unwrap();
        let c = Clusters::build(&mesh, 64);
        assert!(c.len() >= 64 && c.len() < 400, "{}", c.len());
        let mut seen = vec![0u32; mesh.elements().len()];
        for k in 0..c.len() {
            let m = c.members(k);
            let a: f64 = m.iter().map(|&e| mesh.elements()[e as usize].area).sum();
            assert!((a - c.area(k)).abs() < 1e-9 * a.max(1.0));
            let s0 = mesh.surface_of(m[0] as usize);
            for &e in m {
                seen[e as usize] += 1;
                assert_eq!(c.of(e as usize) as usize, k);
                let s = mesh.surface_of(e as usize);
                assert_eq!(s.material, s0.material);
                // Within twice the allowed angle of each other.
                assert!(s.normal.dot(s0.normal) >= (2.0 * MAX_NORMAL_ANGLE).cos() - 1e-5);
            }
        }
        assert!(seen.iter().all(|&k| k == 1));
    }
}

/// Stratified picks of a cluster's unburied elements, each in proportion
/// to its area ([`Clusters::area_sampler`]).
#[derive(Debug)]
pub struct AreaSampler<'a> {
    members: &'a [u32],
    cdf: Vec<f64>,
    total: f64,
}

impl AreaSampler<'_> {
    /// The unburied area; nothing can be picked when it is 0.
    pub fn total(&self) -> f64 {
        self.total
    }

    /// The element of stratum `k` of `n`, jittered by the uniform `u`.
    pub fn pick(&self, k: u32, n: u32, u: f32) -> usize {
        let x = (k as f64 + u as f64) / n as f64 * self.total;
        let i = self.cdf.partition_point(|&v| v < x);
        self.members[i.min(self.members.len() - 1)] as usize
    }
}
