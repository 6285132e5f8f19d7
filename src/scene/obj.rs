//! Wavefront OBJ, polygons only (`v`, `vn`, `vt`, `f`, `o`, `g`, `usemtl`,
//! `mtllib`), materials from the referenced MTL files.
//!
//! Hand-written rather than `tobj` because every error must name the file and
//! line, and SPEC's extension statements live in the MTL, which we parse
//! ourselves anyway. Each `o`/`g` name becomes an [`Object`]; faces before any
//! name belong to an object named after the file. `l`, `p` and curve
//! statements are ignored with a warning; `s` (smoothing groups) is ignored.
//!
//! Real exports (Sponza, Sibenik) hold a few faces no renderer can take as
//! they are; the loader repairs them and says so once per kind and file,
//! with the count and the first face's line
//! (`sibenik.obj:43886: 13 zero-area faces skipped (first here)`):
//! - a zero or non-finite vertex normal: the face normal is used there;
//! - repeated corners (consecutive ones, or a face touching itself): removed,
//!   the face cut into its simple loops;
//! - zero area ([`FLAT_TOLERANCE`]) or fewer than 3 distinct corners: the
//!   face is skipped;
//! - non-planar, 4 corners or more ([`NON_PLANAR_TOLERANCE`]): triangulated,
//!   keeping its orientation.
//!
//! What cannot be repaired stays an error with its file and line: bad syntax,
//! an index out of range, a non-finite or absurd coordinate (refused by
//! [`Scene::validate`]), a file none of whose faces is valid, an emitting
//! material none of whose faces is valid.

use std::collections::HashMap;
use std::path::Path;

use crate::color::Rgb;
use crate::error::{Error, Location, Result};
use crate::material::Material;
use crate::math::{self, Vec3};
use crate::scene::{
    mtl, MaterialId, Object, ObjectId, ObjectMeshing, Polygon, Scene, MAX_COORDINATE,
};

/// Loads one OBJ file and the MTL files it names.
pub fn load(path: &Path) -> Result<Scene> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let dir = path.parent().unwrap_or(Path::new("."));
    parse(&text, path, |name| mtl::load(&dir.join(name)))
}

/// Parses OBJ text; `load_mtl` resolves `mtllib` names.
pub fn parse(
    text: &str,
    path: &Path,
    load_mtl: impl Fn(&str) -> Result<mtl::MtlFile>,
) -> Result<Scene> {
    let mut scene = Scene::new();
    let mut positions: Vec<Vec3> = Vec::new();
    let mut normals: Vec<Vec3> = Vec::new();
    let mut n_texcoords = 0usize;
    let mut materials: HashMap<String, MaterialId> = HashMap::new();
    let mut current_material: Option<MaterialId> = None;
    let mut default_material: Option<MaterialId> = None;
    let mut objects: HashMap<String, ObjectId> = HashMap::new();
    let mut current_object: Option<ObjectId> = None;
    let mut errors: Vec<Error> = Vec::new();
    let mut tally = Tally::default();
    let mut uses: HashMap<MaterialId, MaterialUse> = HashMap::new();
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "object".into());

    let mut object_named = |scene: &mut Scene, name: &str, at: &Location| -> ObjectId {
        *objects.entry(name.to_string()).or_insert_with(|| {
            scene.add_object(Object {
                name: name.to_string(),
                meshing: ObjectMeshing::default(),
                source: at.clone(),
            })
        })
    };

    for (i, raw) in text.lines().enumerate() {
        let at = Location::line(path, i + 1);
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let mut words = line.split_whitespace();
        let key = words.next().unwrap_or("");
        let args: Vec<&str> = words.collect();
        match key {
            "v" => match floats(&args, 3, 4, &at, "v") {
                Ok(v) => positions.push(Vec3::new(v[0], v[1], v[2])),
                Err(e) => errors.push(e),
            },
            "vn" => match floats(&args, 3, 3, &at, "vn") {
                Ok(v) => normals.push(Vec3::new(v[0], v[1], v[2])),
                Err(e) => errors.push(e),
            },
            "vt" => match floats(&args, 1, 3, &at, "vt") {
                Ok(_) => n_texcoords += 1,
                Err(e) => errors.push(e),
            },
            "o" | "g" => {
                let name = if args.is_empty() {
                    stem.clone()
                } else {
                    args.join(" ")
                };
                current_object = Some(object_named(&mut scene, &name, &at));
            }
            "mtllib" => {
                for name in &args {
                    match load_mtl(name) {
                        Ok(f) => {
                            for w in f.warnings {
                                scene.warn(w);
                            }
                            for (m, _) in f.materials {
                                let name = m.name.clone();
                                let id = scene.add_material(m);
                                materials.insert(name, id);
                            }
                        }
                        Err(e) => errors.push(match e {
                            Error::Io { path: p, source } => Error::invalid(
                                at.clone(),
                                format!("cannot read material library {}: {source}", p.display()),
                            ),
                            other => other,
                        }),
                    }
                }
            }
            "usemtl" => {
                let name = args.join(" ");
                match materials.get(&name) {
                    Some(&id) => current_material = Some(id),
                    None => errors.push(Error::invalid(
                        at.clone(),
                        format!("material `{name}` is not defined in any `mtllib` loaded so far"),
                    )),
                }
            }
            "f" => match corners(&args, &positions, &normals, n_texcoords, &at) {
                Err(e) => errors.push(e),
                Ok(corners) => {
                    let object = match current_object {
                        Some(o) => o,
                        None => {
                            let o = object_named(&mut scene, &stem, &at);
                            current_object = Some(o);
                            o
                        }
                    };
                    let material = match current_material {
                        Some(m) => m,
                        None => *default_material.get_or_insert_with(|| {
                            scene.warn(format!(
                                "{at}: faces without `usemtl` get a grey diffuse material (Kd 0.5)"
                            ));
                            scene.add_material(Material::diffuse(
                                &format!("{stem}-default"),
                                Rgb::splat(0.5),
                            ))
                        }),
                    };
                    let use_of = uses.entry(material).or_default();
                    match repair_face(corners) {
                        Repaired::Kept(polygons, repairs) => {
                            for r in repairs {
                                tally.count(r, &at);
                            }
                            use_of.kept += 1;
                            for (vertices, normals) in polygons {
                                scene.add_polygon(Polygon {
                                    vertices,
                                    normals,
                                    material,
                                    object,
                                    source: at.clone(),
                                });
                            }
                        }
                        Repaired::Skipped => {
                            tally.count(Repair::ZeroArea, &at);
                            use_of.first_skipped.get_or_insert_with(|| at.clone());
                            use_of.skipped += 1;
                        }
                    }
                }
            },
            "s" => {}
            "l" | "p" | "curv" | "curv2" | "surf" | "cstype" | "deg" | "vp" => {
                scene.warn(format!("{at}: `{key}` is not a polygon; ignored"))
            }
            other => scene.warn(format!("{at}: unknown OBJ statement `{other}`; ignored")),
        }
        if errors.len() >= 20 {
            break;
        }
    }
    if let Some(e) = Error::collect(errors) {
        return Err(e);
    }
    if scene.polygons().is_empty() {
        return Err(match tally.first_skip() {
            Some((at, n)) => Error::invalid(
                at.clone(),
                format!("no valid face in the OBJ file: {}", all_degenerate("", n)),
            ),
            None => Error::invalid(Location::file(path), "no faces in the OBJ file"),
        });
    }
    let mut dark: Vec<(MaterialId, &MaterialUse)> = uses
        .iter()
        .filter(|(&m, u)| u.kept == 0 && scene.material(m).is_emitter())
        .map(|(&m, u)| (m, u))
        .collect();
    dark.sort_by_key(|&(m, _)| m);
    let errors: Vec<Error> = dark
        .into_iter()
        .filter_map(|(m, u)| {
            Some(Error::invalid(
                u.first_skipped.clone()?,
                format!(
                    "emitter material `{}` has no valid face: {}",
                    scene.material(m).name,
                    all_degenerate("its ", u.skipped)
                ),
            ))
        })
        .collect();
    if let Some(e) = Error::collect(errors) {
        return Err(e);
    }
    for w in tally.warnings() {
        scene.warn(w);
    }
    Ok(scene)
}

/// "its only face is degenerate ..." or "all N of its faces are ...".
fn all_degenerate(whose: &str, n: usize) -> String {
    let what = "degenerate (zero area or fewer than 3 distinct vertices) and skipped";
    if n == 1 {
        format!("{whose}only face is {what}")
    } else {
        let of = if whose.is_empty() { "" } else { "of " };
        format!("all {n} {of}{whose}faces are {what} (first here)")
    }
}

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

/// One corner of a face as read: its position and, when given, its normal.
#[derive(Debug, Clone, Copy)]
struct Corner {
    position: Vec3,
    normal: Option<Vec3>,
}

/// What the loader does to a face it cannot take as it is. Each kind gives
/// one warning per file, with its count and the first face's line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Repair {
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
struct Tally {
    counts: [(usize, Option<Location>); 4],
}

impl Tally {
    fn count(&mut self, r: Repair, at: &Location) {
        let (n, first) = &mut self.counts[r as usize];
        *n += 1;
        first.get_or_insert_with(|| at.clone());
    }

    /// The first skipped face and how many were skipped.
    fn first_skip(&self) -> Option<(&Location, usize)> {
        let (n, first) = &self.counts[Repair::ZeroArea as usize];
        Some((first.as_ref()?, *n))
    }

    /// One line per kind of repair made: `file:line: N ... (first here)`.
    fn warnings(&self) -> Vec<String> {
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

/// How the faces of one material fared (an emitter none of whose faces is
/// valid is an error).
#[derive(Debug, Default)]
struct MaterialUse {
    kept: usize,
    skipped: usize,
    first_skipped: Option<Location>,
}

/// What [`repair_face`] made of a face.
#[derive(Debug)]
enum Repaired {
    /// The polygons to add (vertices, corner normals) and the repairs made.
    Kept(Vec<(Vec<Vec3>, Option<Vec<Vec3>>)>, Vec<Repair>),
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
fn repair_face(corners: Vec<Corner>) -> Repaired {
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
        let (vertices, normals) = split(&l);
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
                    kept.push((tv, tn));
                }
            }
        } else {
            kept.push((vertices, normals));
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

/// Positions, and normals when every corner has one.
fn split(corners: &[Corner]) -> (Vec<Vec3>, Option<Vec<Vec3>>) {
    let vertices = corners.iter().map(|c| c.position).collect();
    let normals = corners.iter().map(|c| c.normal).collect();
    (vertices, normals)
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

/// The corners of a face statement (`f v`, `f v/vt`, `f v/vt/vn`, `f v//vn`).
fn corners(
    args: &[&str],
    positions: &[Vec3],
    normals: &[Vec3],
    n_texcoords: usize,
    at: &Location,
) -> Result<Vec<Corner>> {
    if args.len() < 3 {
        return Err(Error::parse(
            at.clone(),
            format!("a face needs at least 3 vertices, got {}", args.len()),
        ));
    }
    let mut corners = Vec::with_capacity(args.len());
    for a in args {
        let mut parts = a.split('/');
        let vi = index(parts.next(), positions.len(), at, "vertex")?;
        if let Some(t) = parts.next().filter(|s| !s.is_empty()) {
            index(Some(t), n_texcoords, at, "texture coordinate")?;
        }
        let normal = match parts.next().filter(|s| !s.is_empty()) {
            Some(n) => Some(normals[index(Some(n), normals.len(), at, "normal")?]),
            None => None,
        };
        corners.push(Corner {
            position: positions[vi],
            normal,
        });
    }
    Ok(corners)
}

fn floats(args: &[&str], min: usize, max: usize, at: &Location, key: &str) -> Result<Vec<f32>> {
    if args.len() < min || args.len() > max {
        return Err(Error::parse(
            at.clone(),
            format!("`{key}` takes {min} to {max} numbers, got {}", args.len()),
        ));
    }
    args.iter()
        .map(|a| {
            a.parse::<f32>()
                .map_err(|_| Error::parse(at.clone(), format!("`{key}`: `{a}` is not a number")))
        })
        .collect()
}

/// Resolves a 1-based (or negative, relative) OBJ index.
fn index(s: Option<&str>, len: usize, at: &Location, what: &str) -> Result<usize> {
    let Some(s) = s else {
        return Err(Error::parse(at.clone(), format!("missing {what} index")));
    };
    let i: i64 = s
        .parse()
        .map_err(|_| Error::parse(at.clone(), format!("`{s}` is not a {what} index")))?;
    let r = if i > 0 {
        i - 1
    } else if i < 0 {
        len as i64 + i
    } else {
        -1
    };
    if r < 0 || r >= len as i64 {
        return Err(Error::parse(
            at.clone(),
            format!("{what} index {i} is out of range (1..={len} defined so far)"),
        ));
    }
    Ok(r as usize)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mtl_lib(text: &'static str) -> impl Fn(&str) -> Result<mtl::MtlFile> {
        move |_| mtl::parse(text, Path::new("m.mtl"))
    }

    const MTL: &str = "newmtl white\nKd 0.7 0.7 0.7\nnewmtl light\nKd 0 0 0\nKe 5 5 5\n";

    #[test]
    fn parses_objects_materials_and_polygons() {
        let s = parse(
            "mtllib m.mtl\no floor\nv 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\nvn 0 1 0\nusemtl white\nf 1//1 4//1 3//1 2//1\n\
             o lamp\nusemtl light\nf -4 -3 -2\n",
            Path::new("a.obj"),
            mtl_lib(MTL),
        )
        .unwrap();
        assert_eq!(s.polygons().len(), 2);
        assert_eq!(s.objects().len(), 2);
        assert_eq!(s.objects()[1].name, "lamp");
        let p0 = &s.polygons()[0];
        assert_eq!(p0.vertices.len(), 4);
        assert!(p0.normals.is_some());
        assert_eq!(s.material(p0.material).name, "white");
        assert_eq!(
            s.material(s.polygons()[1].material).emission,
            Rgb::splat(5.0)
        );
        assert!(s.validate().is_ok());
    }

    #[test]
    fn errors_name_file_and_line() {
        let e = parse("v 0 0 0\nv 1 0 zz\n", Path::new("a.obj"), mtl_lib(MTL))
            .unwrap_err()
            .to_string();
        assert!(e.contains("a.obj:2"), "{e}");
        let e = parse(
            "v 0 0 0\nv 1 0 0\nf 1 2 3\n",
            Path::new("a.obj"),
            mtl_lib(MTL),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("a.obj:3") && e.contains("out of range"), "{e}");
        let e = parse(
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl nope\nf 1 2 3\n",
            Path::new("a.obj"),
            mtl_lib(MTL),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("a.obj:4") && e.contains("nope"), "{e}");
        let e = parse(
            "v 0 0 0\nv 1 0 0\nf 1 2\n",
            Path::new("a.obj"),
            mtl_lib(MTL),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("at least 3"), "{e}");
        let e = parse("# nothing\n", Path::new("a.obj"), mtl_lib(MTL))
            .unwrap_err()
            .to_string();
        assert!(e.contains("no faces"), "{e}");
    }

    fn corners_at(ps: &[[f32; 3]]) -> Vec<Corner> {
        ps.iter()
            .map(|&p| Corner {
                position: Vec3::from(p),
                normal: None,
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
        for (vs, _) in &ps {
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
        let area: f64 = ps.iter().map(|(vs, _)| math::polygon_area(vs)).sum();
        assert!(area > 1.0 && area < 1.1, "{area}");
        for (vs, _) in &ps {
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

    #[test]
    fn unknown_statements_are_warnings() {
        let s = parse(
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nfoo bar\nl 1 2\nf 1 2 3\n",
            Path::new("a.obj"),
            mtl_lib(MTL),
        )
        .unwrap();
        assert!(s.warnings().iter().any(|w| w.contains("a.obj:4")));
        assert!(s.warnings().iter().any(|w| w.contains("a.obj:5")));
    }
}
