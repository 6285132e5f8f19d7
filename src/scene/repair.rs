//! Repairs of the faces real exports carry (Sponza, Sibenik): what has an
//! obvious meaning is mended, each kind counted once per file, the way
//! Mitsuba, Blender and bakers load them; see [`super::obj`] for where the
//! warnings and the remaining errors come from.
//!
//! Invariant (tested below): a face kept always has a normal for the mesh,
//! keeps its orientation, and every piece of a triangulated face is planar.

use std::collections::HashMap;

use crate::base::error::Location;
use crate::base::math::{self, Vec3};
use crate::scene::texture::Vec2;
use crate::scene::MAX_COORDINATE;

/// Below this width (twice the area over the extent, relative to the
/// extent), a face is taken as flat and skipped. Collinear corners written in
/// decimal and read as f32 end up about 1e-7 of the extent off their line
/// (Sibenik's four such triangles: 1e-8 to 6.4e-7); the thinnest real
/// triangle there measures 2.2e-6. Stricter than [`math::polygon_normal`],
/// so a face kept here always has a normal for the mesh.
pub const FLAT_TOLERANCE: f64 = 1e-6;

/// Above this distance of a corner from the face's mean plane, relative to
/// the face's extent ([`math::non_planarity`]), a face of four or more
/// corners is triangulated so that each piece lies in its own plane. Below
/// it (a millimetre on a metre), the mesh takes the face as lying in its
/// mean plane.
pub const NON_PLANAR_TOLERANCE: f32 = 1e-3;

/// One corner of a face as read: its position and, when given, its normal
/// and texture coordinate.
#[derive(Debug, Clone, Copy)]
pub(super) struct Corner {
    pub position: Vec3,
    pub normal: Option<Vec3>,
    pub uv: Option<Vec2>,
    /// The light-map UV (glTF `TEXCOORD_1`).
    pub uv1: Option<Vec2>,
}

/// A repaired polygon: its corners' positions and, when every corner has
/// them, normals, UVs and light-map UVs.
pub(super) type Loop = (
    Vec<Vec3>,
    Option<Vec<Vec3>>,
    Option<Vec<Vec2>>,
    Option<Vec<Vec2>>,
);

/// What the loader does to a face it cannot take as it is. Each kind gives
/// one warning per file, with its count and the first face's line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Repair {
    /// Skipped: flat (zero area), or fewer than 3 distinct corners once
    /// repeats are removed.
    ZeroArea,
    /// Kept without its repeated corners (a face touching itself is split
    /// into its loops).
    RepeatedVertices,
    /// A zero or non-finite corner normal replaced by the face normal.
    BadNormals,
    /// Triangulated: not planar.
    NonPlanar,
}

impl Repair {
    const ALL: [Repair; 4] = [
        Repair::ZeroArea,
        Repair::RepeatedVertices,
        Repair::BadNormals,
        Repair::NonPlanar,
    ];

    fn describe(self, n: usize) -> String {
        let faces = if n == 1 { "face" } else { "faces" };
        match self {
            Repair::ZeroArea => format!("{n} zero-area {faces} skipped"),
            Repair::RepeatedVertices => {
                format!("{n} {faces} with repeated vertices: the repeats removed")
            }
            Repair::BadNormals => format!(
                "{n} {faces} with a zero or non-finite vertex normal: the face normal used instead"
            ),
            Repair::NonPlanar => format!("{n} non-planar {faces} triangulated"),
        }
    }
}

/// Counts of each repair in one file, with the first place each was made.
#[derive(Debug, Default)]
pub(super) struct Tally {
    counts: [(usize, Option<Location>); 4],
}

impl Tally {
    /// Repairs one face of a loader and adds what it becomes to `scene`
    /// (several polygons when it was triangulated), counting each repair;
    /// false when it was skipped (zero area). The one path OBJ and glTF
    /// faces take into a scene.
    pub fn add_face(
        &mut self,
        scene: &mut crate::scene::Scene,
        corners: Vec<Corner>,
        material: crate::scene::MaterialId,
        object: crate::scene::ObjectId,
        at: &Location,
    ) -> bool {
        match repair_face(corners) {
            Repaired::Kept(polygons, repairs) => {
                for r in repairs {
                    self.count(r, at);
                }
                for (vertices, normals, uvs, light_uvs) in polygons {
                    scene.add_polygon(crate::scene::Polygon {
                        vertices,
                        normals,
                        uvs,
                        light_uvs,
                        material,
                        object,
                        source: at.clone(),
                    });
                }
                true
            }
            Repaired::Skipped => {
                self.count(Repair::ZeroArea, at);
                false
            }
        }
    }

    pub fn count(&mut self, r: Repair, at: &Location) {
        let (n, first) = &mut self.counts[r as usize];
        *n += 1;
        first.get_or_insert_with(|| at.clone());
    }

    /// The first skipped face and how many were skipped.
    pub fn first_skip(&self) -> Option<(&Location, usize)> {
        let (n, first) = &self.counts[Repair::ZeroArea as usize];
        Some((first.as_ref()?, *n))
    }

    /// One line per kind of repair made: `file:line: N ... (first here)`.
    pub fn warnings(&self) -> Vec<String> {
        Repair::ALL
            .iter()
            .filter_map(|&r| {
                let (n, first) = &self.counts[r as usize];
                let at = first.as_ref()?;
                Some(format!("{at}: {} (first here)", r.describe(*n)))
            })
            .collect()
    }
}

/// What [`repair_face`] made of a face.
#[derive(Debug)]
pub(super) enum Repaired {
    /// The polygons to add (vertices, corner normals, corner UVs) and the
    /// repairs made.
    Kept(Vec<Loop>, Vec<Repair>),
    /// No polygon: the face is degenerate (zero area, or fewer than 3
    /// distinct corners).
    Skipped,
}

/// Repairs one face of a real export: repeated corners are removed (a face
/// touching itself is split into its loops), flat loops and loops of fewer
/// than 3 corners dropped, zero or non-finite corner normals replaced by the
/// face normal, non-planar faces triangulated (keeping their orientation).
/// A face with a non-finite or absurd coordinate is kept as it is, for
/// [`Scene::validate`] to refuse with its line.
pub(super) fn repair_face(corners: Vec<Corner>) -> Repaired {
    let sane =
        |c: &Corner| c.position.is_finite() && c.position.abs().max_element() <= MAX_COORDINATE;
    if !corners.iter().all(sane) {
        return Repaired::Kept(vec![split(&corners)], Vec::new());
    }
    let n_corners = corners.len();
    let loops = loops(corners);
    let mut repairs = Vec::new();
    if loops.len() != 1 || loops[0].len() != n_corners {
        repairs.push(Repair::RepeatedVertices);
    }
    let mut kept = Vec::new();
    for l in loops {
        if l.len() < 3 {
            continue;
        }
        let (vertices, normals, uvs, light_uvs) = split(&l);
        let Some(normal) = solid_normal(&vertices) else {
            continue;
        };
        let normals = normals.map(|ns| {
            if ns.iter().any(|n| n.try_normalize().is_none()) {
                push_once(&mut repairs, Repair::BadNormals);
            }
            ns.into_iter()
                .map(|n| {
                    if n.try_normalize().is_some() {
                        n
                    } else {
                        normal
                    }
                })
                .collect::<Vec<_>>()
        });
        if vertices.len() > 3 && math::non_planarity(&vertices, normal) > NON_PLANAR_TOLERANCE {
            push_once(&mut repairs, Repair::NonPlanar);
            for t in math::triangulate(&vertices, normal) {
                let tv: Vec<Vec3> = t.iter().map(|&k| vertices[k]).collect();
                if solid_normal(&tv).is_some() {
                    let tn = normals
                        .as_ref()
                        .map(|ns| t.iter().map(|&k| ns[k]).collect());
                    let tu = uvs.as_ref().map(|us| t.iter().map(|&k| us[k]).collect());
                    let tl = light_uvs
                        .as_ref()
                        .map(|us| t.iter().map(|&k| us[k]).collect());
                    kept.push((tv, tn, tu, tl));
                }
            }
        } else {
            kept.push((vertices, normals, uvs, light_uvs));
        }
    }
    if kept.is_empty() {
        return Repaired::Skipped;
    }
    Repaired::Kept(kept, repairs)
}

fn push_once(repairs: &mut Vec<Repair>, r: Repair) {
    if !repairs.contains(&r) {
        repairs.push(r);
    }
}

/// The unit normal of a face that is not flat ([`FLAT_TOLERANCE`]).
fn solid_normal(vertices: &[Vec3]) -> Option<Vec3> {
    let extent = math::polygon_extent(vertices) as f64;
    let width = math::newell(vertices).length();
    if width <= FLAT_TOLERANCE * extent * extent {
        return None;
    }
    math::polygon_normal(vertices)
}

/// Positions, and normals, UVs and light-map UVs when every corner has one.
fn split(corners: &[Corner]) -> Loop {
    let vertices = corners.iter().map(|c| c.position).collect();
    let normals = corners.iter().map(|c| c.normal).collect();
    let uvs = corners.iter().map(|c| c.uv).collect();
    let light_uvs = corners.iter().map(|c| c.uv1).collect();
    (vertices, normals, uvs, light_uvs)
}

/// The simple loops of a face: consecutive repeats of a position removed
/// (the last corner against the first too), then the face cut at each corner
/// it visits twice. Loops keep the face's order, so its orientation.
fn loops(mut corners: Vec<Corner>) -> Vec<Vec<Corner>> {
    // -0.0 and 0.0 are the same place.
    let key = |c: &Corner| (c.position + Vec3::ZERO).to_array().map(f32::to_bits);
    let mut out = Vec::new();
    loop {
        corners.dedup_by(|b, a| key(a) == key(b));
        while corners.len() > 1 && key(&corners[0]) == key(&corners[corners.len() - 1]) {
            corners.pop();
        }
        let mut seen = HashMap::new();
        let repeat = corners
            .iter()
            .enumerate()
            .find_map(|(j, c)| seen.insert(key(c), j).map(|i| (i, j)));
        let Some((i, j)) = repeat else {
            out.push(corners);
            return out;
        };
        // corners[i..j] is a loop of its own; the rest goes round again.
        out.push(corners[i..j].to_vec());
        let rest: Vec<Corner> = corners[j..].iter().chain(&corners[..i]).copied().collect();
        corners = rest;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn corners_at(ps: &[[f32; 3]]) -> Vec<Corner> {
        ps.iter()
            .map(|&p| Corner {
                position: Vec3::from(p),
                normal: None,
                uv: None,
                uv1: None,
            })
            .collect()
    }

    #[test]
    fn repeated_corners_are_removed_and_a_face_touching_itself_is_cut() {
        let (a, b, c, d, e) = (
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [-1.0, 0.0, 0.0],
            [-1.0, -1.0, 0.0],
        );
        // Consecutive repeats, the last against the first too.
        let Repaired::Kept(ps, rs) = repair_face(corners_at(&[a, b, b, c, a])) else {
            panic!("a triangle with repeats is kept");
        };
        assert_eq!(ps.len(), 1);
        assert_eq!(ps[0].0, vec![a.into(), b.into(), c.into()]);
        assert_eq!(rs, vec![Repair::RepeatedVertices]);
        // Two triangles meeting at `a`: both kept, both facing +z.
        let Repaired::Kept(ps, rs) = repair_face(corners_at(&[a, b, c, a, d, e])) else {
            panic!("a bow tie is kept");
        };
        assert_eq!(ps.len(), 2, "{ps:?}");
        assert_eq!(rs, vec![Repair::RepeatedVertices]);
        for (vs, _, _, _) in &ps {
            assert_eq!(vs.len(), 3);
            assert!(math::polygon_normal(vs).unwrap().dot(Vec3::Z) > 0.99);
        }
        // Fewer than 3 distinct corners, a spike, a collinear triangle.
        for face in [
            vec![a, b, a],
            vec![a, b, b],
            vec![a, b, c, b],
            vec![a, b, [2.0, 0.0, 0.0]],
        ] {
            assert!(
                matches!(repair_face(corners_at(&face)), Repaired::Skipped),
                "{face:?}"
            );
        }
        // -0.0 is 0.0.
        let Repaired::Kept(ps, _) = repair_face(corners_at(&[a, [-0.0, 0.0, 0.0], b, c])) else {
            panic!("kept");
        };
        assert_eq!(ps[0].0.len(), 3);
    }

    #[test]
    fn a_non_planar_quad_becomes_two_triangles_facing_its_way() {
        let q = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.3],
            [0.0, 1.0, 0.0],
        ];
        let Repaired::Kept(ps, rs) = repair_face(corners_at(&q)) else {
            panic!("kept");
        };
        assert_eq!(rs, vec![Repair::NonPlanar]);
        assert_eq!(ps.len(), 2);
        let n = math::polygon_normal(
            &corners_at(&q)
                .iter()
                .map(|c| c.position)
                .collect::<Vec<_>>(),
        )
        .unwrap();
        let area: f64 = ps.iter().map(|(vs, _, _, _)| math::polygon_area(vs)).sum();
        assert!(area > 1.0 && area < 1.1, "{area}");
        for (vs, _, _, _) in &ps {
            assert!(math::polygon_normal(vs).unwrap().dot(n) > 0.9);
        }
        // Nearly planar (1e-4 of its size): left whole, for the mesh.
        let flat = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 1e-4],
            [0.0, 1.0, 0.0],
        ];
        let Repaired::Kept(ps, rs) = repair_face(corners_at(&flat)) else {
            panic!("kept");
        };
        assert!(rs.is_empty() && ps.len() == 1 && ps[0].0.len() == 4);
    }

    #[test]
    fn a_bad_corner_normal_becomes_the_face_normal() {
        let mut cs = corners_at(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
        cs[0].normal = Some(Vec3::ZERO);
        cs[1].normal = Some(Vec3::new(f32::NAN, 0.0, 1.0));
        cs[2].normal = Some(Vec3::new(0.0, 0.6, 0.8));
        let Repaired::Kept(ps, rs) = repair_face(cs) else {
            panic!("kept");
        };
        assert_eq!(rs, vec![Repair::BadNormals]);
        assert_eq!(
            ps[0].1,
            Some(vec![Vec3::Z, Vec3::Z, Vec3::new(0.0, 0.6, 0.8)])
        );
    }
}
