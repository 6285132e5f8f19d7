//! Sealing T-junctions: the points of an object's mesh that lie inside an
//! element's edge, so the exported triangles split that edge there and the
//! mesh is watertight.
//!
//! Adaptive subdivision (`mesh::subdivide`, `radiosity::raycast::refine`)
//! leaves T-vertices: a coarse element's edge runs past the vertex where
//! two finer neighbours meet. The display pins such a vertex to the mean of
//! the coarse edge's ends, so the image has no seam in value; but a
//! rasteriser drawing the coarse triangle's straight edge and the fine
//! ones' bent (to float precision) edge leaves one-pixel cracks along it.
//! Meshes of neighbouring surfaces cut at different spacings (a wall on a
//! floor, the faces of a box refined differently) meet the same way.
//!
//! Rule: vertices of one object closer than 1e-5 of its mean element edge
//! export at one position (the smallest-numbered one's): two faces' lattices
//! along a shared edge agree only to a few ulps. A vertex of the same object whose position lies on an element's
//! edge (within 1e-5 of the edge's length from the line, strictly between
//! its ends, by more than 1e-4 of the length) splits that edge. The point
//! takes the coarse side's interpolated value (linear along the edge, what
//! that side shows there), so the shading is unchanged and only the
//! topology is sealed. The invariant `tests/export.rs` checks: on a closed
//! surface every exported edge, by position, is shared by exactly two
//! triangles.

use std::collections::HashMap;

use crate::base::math::Vec3;
use crate::mesh::Mesh;

/// Relative distance from the edge's line within which a vertex lies on it.
const ON_LINE: f32 = 1e-5;
/// Relative distance from the edge's ends within which a vertex is an end.
const AT_END: f32 = 1e-4;

/// One point inside an element's edge: its parameter `t` from the edge's
/// first vertex (0) to its second (1), and the mesh vertex there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EdgePoint {
    pub t: f32,
    pub vertex: u32,
}

/// The points inside every element edge, keyed by (object, smaller vertex,
/// larger vertex), sorted by `t` from the smaller vertex.
#[derive(Debug, Default)]
pub struct EdgePoints {
    inside: HashMap<(u32, u32, u32), Vec<EdgePoint>>,
    /// Vertices that coincide with a smaller-numbered one of their object
    /// (two faces' lattices along a shared edge, a few ulps apart) and that
    /// one's position, so both export at the same bits.
    snapped: HashMap<u32, Vec3>,
}

impl EdgePoints {
    /// Finds every T-junction of `mesh`, object by object.
    pub fn find(mesh: &Mesh) -> EdgePoints {
        let positions = mesh.positions();
        // Each object's vertices and its elements.
        let n_objects = mesh.object_names().len();
        let mut objects: Vec<(Vec<u32>, Vec<u32>)> = vec![(vec![], vec![]); n_objects];
        for (e, el) in mesh.elements().iter().enumerate() {
            let o = mesh.surface_of(e).object.0 as usize;
            objects[o].0.extend_from_slice(el.vertex_ids());
            objects[o].1.push(e as u32);
        }
        let mut inside = HashMap::new();
        let mut snapped = HashMap::new();
        for (o, (mut verts, elems)) in objects.into_iter().enumerate() {
            verts.sort_unstable();
            verts.dedup();
            let spacing = mean_edge(mesh, &elems);
            let grid = Grid::new(positions, &verts, spacing);
            let mut near = Vec::new();
            for &v in &verts {
                let p = positions[v as usize];
                grid.near_segment(p, p, &mut near);
                let same = near
                    .iter()
                    .copied()
                    .find(|&w| w < v && (positions[w as usize] - p).length() <= ON_LINE * spacing);
                if let Some(w) = same {
                    let to = snapped.get(&w).copied().unwrap_or(positions[w as usize]);
                    snapped.insert(v, to);
                }
            }
            for &e in &elems {
                let ids = mesh.elements()[e as usize].vertex_ids();
                for k in 0..ids.len() {
                    let (a, b) = (
                        ids[k].min(ids[(k + 1) % ids.len()]),
                        ids[k].max(ids[(k + 1) % ids.len()]),
                    );
                    let key = (o as u32, a, b);
                    if inside.contains_key(&key) {
                        continue;
                    }
                    let (pa, pb) = (positions[a as usize], positions[b as usize]);
                    grid.near_segment(pa, pb, &mut near);
                    let points = on_segment(positions, pa, pb, &near, a, b);
                    if !points.is_empty() {
                        inside.insert(key, points);
                    }
                }
            }
        }
        EdgePoints { inside, snapped }
    }

    /// Where vertex `v` is exported: its own position, or that of the
    /// vertex of its object it coincides with.
    pub fn position(&self, mesh: &Mesh, v: u32) -> Vec3 {
        self.snapped
            .get(&v)
            .copied()
            .unwrap_or(mesh.positions()[v as usize])
    }

    /// The points inside the edge from `a` to `b` of an element of object
    /// `object`, in order from `a` (empty where the edge is whole).
    pub fn along(&self, object: u32, a: u32, b: u32) -> Vec<EdgePoint> {
        let Some(p) = self.inside.get(&(object, a.min(b), a.max(b))) else {
            return Vec::new();
        };
        if a < b {
            p.clone()
        } else {
            p.iter()
                .rev()
                .map(|q| EdgePoint {
                    t: 1.0 - q.t,
                    vertex: q.vertex,
                })
                .collect()
        }
    }

    /// The number of edges split.
    pub fn n_split_edges(&self) -> usize {
        self.inside.len()
    }
}

/// The mean edge length of elements `elems` (the grid's cell size).
fn mean_edge(mesh: &Mesh, elems: &[u32]) -> f32 {
    let (mut sum, mut n) = (0.0f64, 0usize);
    for &e in elems {
        let (c, k) = mesh.element_corners(e as usize);
        for i in 0..k {
            sum += (c[i] - c[(i + 1) % k]).length() as f64;
            n += 1;
        }
    }
    if n == 0 {
        1.0
    } else {
        (sum / n as f64) as f32
    }
}

/// The vertices among `near` strictly inside segment `pa`-`pb` (not `a`
/// or `b` themselves), sorted by parameter, one per place.
fn on_segment(
    positions: &[Vec3],
    pa: Vec3,
    pb: Vec3,
    near: &[u32],
    a: u32,
    b: u32,
) -> Vec<EdgePoint> {
    let d = pb - pa;
    let len2 = d.length_squared();
    if len2 <= 0.0 {
        return Vec::new();
    }
    let len = len2.sqrt();
    let mut out: Vec<EdgePoint> = Vec::new();
    for &v in near {
        if v == a || v == b {
            continue;
        }
        let p = positions[v as usize];
        let t = (p - pa).dot(d) / len2;
        if !(t > AT_END && t < 1.0 - AT_END) {
            continue;
        }
        if (pa + d * t - p).length() <= ON_LINE * len {
            out.push(EdgePoint { t, vertex: v });
        }
    }
    out.sort_by(|x, y| x.t.total_cmp(&y.t).then(x.vertex.cmp(&y.vertex)));
    // Coincident vertices (a two-sided surface's twins, welds apart by
    // normal) are one point: keep the first.
    out.dedup_by(|x, y| (x.t - y.t).abs() * len <= ON_LINE * len);
    out
}

/// A uniform grid of vertices, for the vertices near a segment.
struct Grid {
    cell: f32,
    cells: HashMap<[i32; 3], Vec<u32>>,
}

impl Grid {
    fn new(positions: &[Vec3], verts: &[u32], cell: f32) -> Grid {
        let cell = if cell.is_finite() && cell > 0.0 {
            cell
        } else {
            1.0
        };
        let mut cells: HashMap<[i32; 3], Vec<u32>> = HashMap::new();
        for &v in verts {
            cells
                .entry(Self::key(positions[v as usize], cell))
                .or_default()
                .push(v);
        }
        Grid { cell, cells }
    }

    fn key(p: Vec3, cell: f32) -> [i32; 3] {
        let q = (p / cell).floor();
        [q.x as i32, q.y as i32, q.z as i32]
    }

    /// Every vertex within a cell of the segment (and some beyond), sorted
    /// and unique, into `out`: the 3 x 3 x 3 cells about points a cell apart
    /// along it cover a tube of radius one cell.
    fn near_segment(&self, pa: Vec3, pb: Vec3, out: &mut Vec<u32>) {
        out.clear();
        let steps = ((pb - pa).length() / self.cell).ceil().min(1e6) as usize;
        let mut keys: Vec<[i32; 3]> = Vec::new();
        for s in 0..=steps {
            let p = pa.lerp(pb, s as f32 / steps.max(1) as f32);
            let k = Self::key(p, self.cell);
            for dx in -1..=1 {
                for dy in -1..=1 {
                    for dz in -1..=1 {
                        keys.push([k[0] + dx, k[1] + dy, k[2] + dz]);
                    }
                }
            }
        }
        keys.sort_unstable();
        keys.dedup();
        for k in &keys {
            if let Some(vs) = self.cells.get(k) {
                out.extend_from_slice(vs);
            }
        }
        out.sort_unstable();
        out.dedup();
    }
}
