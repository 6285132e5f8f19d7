//! Wavefront OBJ, polygons only (`v`, `vn`, `vt`, `f`, `o`, `g`, `usemtl`,
//! `mtllib`), materials from the referenced MTL files. Texture coordinates
//! `vt u v` become UVs `(u, 1 - v)` (texture space has v downwards, see
//! [`crate::scene::texture`]) and follow their corners through the repairs.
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
//! - zero area ([`FLAT_TOLERANCE`](super::repair::FLAT_TOLERANCE)) or fewer than 3 distinct corners: the
//!   face is skipped;
//! - non-planar, 4 corners or more ([`NON_PLANAR_TOLERANCE`](super::repair::NON_PLANAR_TOLERANCE)): triangulated,
//!   keeping its orientation.
//!
//! What cannot be repaired stays an error with its file and line: bad syntax,
//! an index out of range, a non-finite or absurd coordinate (refused by
//! [`Scene::validate`]), a file none of whose faces is valid, an emitting
//! material none of whose faces is valid.

use std::collections::HashMap;
use std::path::Path;

use crate::base::color::Rgb;
use crate::base::error::{Error, Location, Result};
use crate::base::math::Vec3;
use crate::scene::material::Material;
use crate::scene::repair::{Corner, Tally};
use crate::scene::texture::Vec2;
use crate::scene::{mtl, MaterialId, Object, ObjectId, ObjectMeshing, Scene};

/// Loads one OBJ file and the MTL files it names.
pub fn load(path: &Path) -> Result<Scene> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let dir = path.parent().unwrap_or(Path::new("."));
    parse(&text, path, |name| mtl::load(&dir.join(name)))
}

/// The OBJ loaders of [`Scene`], here with the format they read (so the
/// scene module does not reach back into its loaders).
impl Scene {
    /// Loads OBJ files (each with its MTL) into one scene.
    pub fn load_obj_files<P: AsRef<Path>>(paths: &[P]) -> Result<Scene> {
        let mut scene = Scene::new();
        for p in paths {
            scene.merge(load(p.as_ref())?);
        }
        scene.validate()?;
        Ok(scene)
    }

    /// Loads every `.obj` file of a folder, in name order (a scene split
    /// into one OBJ per object, as `shared/scenes/cornell`).
    pub fn load_obj_dir(dir: &Path) -> Result<Scene> {
        let entries = std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))?;
        let mut objs = Vec::new();
        for e in entries {
            let p = e.map_err(|e| Error::io(dir, e))?.path();
            if p.extension().is_some_and(|x| x.eq_ignore_ascii_case("obj")) {
                objs.push(p);
            }
        }
        if objs.is_empty() {
            return Err(Error::invalid(
                Location::file(dir),
                "no .obj files in this folder",
            ));
        }
        objs.sort();
        Scene::load_obj_files(&objs)
    }
}

/// Parses OBJ text; `load_mtl` resolves `mtllib` names.
pub fn parse(
    text: &str,
    path: &Path,
    load_mtl: impl Fn(&str) -> Result<mtl::MtlFile>,
) -> Result<Scene> {
    let mut reader = Reader::new(path, load_mtl);
    for (i, raw) in text.lines().enumerate() {
        let at = Location::line(path, i + 1);
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let mut words = line.split_whitespace();
        let key = words.next().unwrap_or("");
        let args: Vec<&str> = words.collect();
        reader.statement(key, &args, &at);
        if reader.errors.len() >= 20 {
            break;
        }
    }
    reader.finish()
}

/// What the statements read so far have defined, and the scene they build:
/// one struct so each statement is a method rather than a branch of one
/// long loop.
struct Reader<'a, F> {
    scene: Scene,
    path: &'a Path,
    /// The file's name, for faces before any `o`/`g` and the default material.
    stem: String,
    load_mtl: F,
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    texcoords: Vec<Vec2>,
    materials: HashMap<String, MaterialId>,
    current_material: Option<MaterialId>,
    default_material: Option<MaterialId>,
    objects: HashMap<String, ObjectId>,
    current_object: Option<ObjectId>,
    errors: Vec<Error>,
    tally: Tally,
    uses: HashMap<MaterialId, MaterialUse>,
}

impl<'a, F: Fn(&str) -> Result<mtl::MtlFile>> Reader<'a, F> {
    /// An empty scene for the file at `path`.
    fn new(path: &'a Path, load_mtl: F) -> Self {
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "object".into());
        Reader {
            scene: Scene::new(),
            path,
            stem,
            load_mtl,
            positions: Vec::new(),
            normals: Vec::new(),
            texcoords: Vec::new(),
            materials: HashMap::new(),
            current_material: None,
            default_material: None,
            objects: HashMap::new(),
            current_object: None,
            errors: Vec::new(),
            tally: Tally::default(),
            uses: HashMap::new(),
        }
    }

    /// One statement (`key args`, at `at`); errors are collected, not returned,
    /// so a file reports its first few problems at once.
    fn statement(&mut self, key: &str, args: &[&str], at: &Location) {
        match key {
            "v" => match floats(args, 3, 4, at, "v") {
                Ok(v) => self.positions.push(Vec3::new(v[0], v[1], v[2])),
                Err(e) => self.errors.push(e),
            },
            "vn" => match floats(args, 3, 3, at, "vn") {
                Ok(v) => self.normals.push(Vec3::new(v[0], v[1], v[2])),
                Err(e) => self.errors.push(e),
            },
            // v up in OBJ, down in texture space (crate::scene::texture).
            "vt" => match floats(args, 1, 3, at, "vt") {
                Ok(t) => self
                    .texcoords
                    .push(Vec2::new(t[0], 1.0 - t.get(1).copied().unwrap_or(0.0))),
                Err(e) => self.errors.push(e),
            },
            "o" | "g" => {
                let name = if args.is_empty() {
                    self.stem.clone()
                } else {
                    args.join(" ")
                };
                self.current_object = Some(self.object_named(&name, at));
            }
            "mtllib" => self.mtllib(args, at),
            "usemtl" => {
                let name = args.join(" ");
                match self.materials.get(&name) {
                    Some(&id) => self.current_material = Some(id),
                    None => self.errors.push(Error::invalid(
                        at.clone(),
                        format!("material `{name}` is not defined in any `mtllib` loaded so far"),
                    )),
                }
            }
            "f" => match corners(args, &self.positions, &self.normals, &self.texcoords, at) {
                Err(e) => self.errors.push(e),
                Ok(corners) => self.face(corners, at),
            },
            "s" => {}
            "l" | "p" | "curv" | "curv2" | "surf" | "cstype" | "deg" | "vp" => self
                .scene
                .warn(format!("{at}: `{key}` is not a polygon; ignored")),
            other => self
                .scene
                .warn(format!("{at}: unknown OBJ statement `{other}`; ignored")),
        }
    }

    /// The object called `name`, made at its first mention.
    fn object_named(&mut self, name: &str, at: &Location) -> ObjectId {
        let scene = &mut self.scene;
        *self.objects.entry(name.to_string()).or_insert_with(|| {
            scene.add_object(Object {
                name: name.to_string(),
                meshing: ObjectMeshing::default(),
                source: at.clone(),
            })
        })
    }

    /// `mtllib a.mtl b.mtl`: every material of each library, by name; an
    /// unreadable library is an error at this line.
    fn mtllib(&mut self, args: &[&str], at: &Location) {
        for name in args {
            match (self.load_mtl)(name) {
                Ok(f) => {
                    for w in f.warnings {
                        self.scene.warn(w);
                    }
                    for (m, _) in f.materials {
                        let name = m.name.clone();
                        let id = self.scene.add_material(m);
                        self.materials.insert(name, id);
                    }
                }
                Err(e) => self.errors.push(match e {
                    Error::Io { path: p, source } => Error::invalid(
                        at.clone(),
                        format!("cannot read material library {}: {source}", p.display()),
                    ),
                    other => other,
                }),
            }
        }
    }

    /// The material of the next face: the current `usemtl`, or the grey
    /// default made (with its warning) at the first face without one.
    fn face_material(&mut self, at: &Location) -> MaterialId {
        if let Some(m) = self.current_material {
            return m;
        }
        let (scene, stem) = (&mut self.scene, &self.stem);
        *self.default_material.get_or_insert_with(|| {
            scene.warn(format!(
                "{at}: faces without `usemtl` get a grey diffuse material (Kd 0.5)"
            ));
            scene.add_material(Material::diffuse(
                &format!("{stem}-default"),
                Rgb::splat(0.5),
            ))
        })
    }

    /// One face's corners, repaired into polygons (or skipped and counted).
    fn face(&mut self, corners: Vec<Corner>, at: &Location) {
        let object = match self.current_object {
            Some(o) => o,
            None => {
                let stem = self.stem.clone();
                let o = self.object_named(&stem, at);
                self.current_object = Some(o);
                o
            }
        };
        let material = self.face_material(at);
        let use_of = self.uses.entry(material).or_default();
        if self
            .tally
            .add_face(&mut self.scene, corners, material, object, at)
        {
            use_of.kept += 1;
        } else {
            use_of.first_skipped.get_or_insert_with(|| at.clone());
            use_of.skipped += 1;
        }
    }

    /// The scene, or the errors collected, a file without a valid face, or
    /// an emitter without one; the repairs' warnings last.
    fn finish(mut self) -> Result<Scene> {
        if let Some(e) = Error::collect(std::mem::take(&mut self.errors)) {
            return Err(e);
        }
        if self.scene.polygons().is_empty() {
            return Err(match self.tally.first_skip() {
                Some((at, n)) => Error::invalid(
                    at.clone(),
                    format!("no valid face in the OBJ file: {}", all_degenerate("", n)),
                ),
                None => Error::invalid(Location::file(self.path), "no faces in the OBJ file"),
            });
        }
        if let Some(e) = Error::collect(self.dark_emitters()) {
            return Err(e);
        }
        for w in self.tally.warnings() {
            self.scene.warn(w);
        }
        Ok(self.scene)
    }

    /// An error for each emitting material none of whose faces is valid
    /// (it would light nothing), in material order.
    fn dark_emitters(&self) -> Vec<Error> {
        let scene = &self.scene;
        let mut dark: Vec<(MaterialId, &MaterialUse)> = self
            .uses
            .iter()
            .filter(|(&m, u)| u.kept == 0 && scene.material(m).is_emitter())
            .map(|(&m, u)| (m, u))
            .collect();
        dark.sort_by_key(|&(m, _)| m);
        dark.into_iter()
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
            .collect()
    }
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

/// How the faces of one material fared (an emitter none of whose faces is
/// valid is an error).
#[derive(Debug, Default)]
struct MaterialUse {
    kept: usize,
    skipped: usize,
    first_skipped: Option<Location>,
}

/// The corners of a face statement (`f v`, `f v/vt`, `f v/vt/vn`, `f v//vn`).
fn corners(
    args: &[&str],
    positions: &[Vec3],
    normals: &[Vec3],
    texcoords: &[Vec2],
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
        let uv = match parts.next().filter(|s| !s.is_empty()) {
            Some(t) => Some(texcoords[index(Some(t), texcoords.len(), at, "texture coordinate")?]),
            None => None,
        };
        let normal = match parts.next().filter(|s| !s.is_empty()) {
            Some(n) => Some(normals[index(Some(n), normals.len(), at, "normal")?]),
            None => None,
        };
        corners.push(Corner {
            position: positions[vi],
            normal,
            uv,
            uv1: None,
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
