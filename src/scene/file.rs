//! The TOML scene file: camera, settings of both passes, materials and
//! objects (OBJ files by relative path, and built-in primitives). Unknown keys
//! are errors. The format is documented in `docs/scene-format.md`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::camera::Camera;
use crate::color::Rgb;
use crate::error::{Error, Location, Result};
use crate::material::{spread_from_ns, Material};
use crate::math::Vec3;
use crate::scene::{obj, Object, ObjectMeshing, Polygon, Scene};
use crate::settings::{HemicubeSettings, MeshSettings, RenderSettings, Settings, SolverSettings};

/// A loaded scene file: the scene and what came with it.
#[derive(Debug, Clone)]
pub struct SceneFile {
    pub scene: Scene,
    pub camera: Option<Camera>,
    pub settings: Settings,
    pub path: PathBuf,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileDef {
    camera: Option<Camera>,
    #[serde(default)]
    mesh: MeshSettings,
    #[serde(default)]
    hemicube: HemicubeSettings,
    #[serde(default)]
    solver: SolverSettings,
    #[serde(default)]
    render: RenderSettings,
    #[serde(default)]
    materials: BTreeMap<String, MaterialDef>,
    #[serde(default)]
    objects: Vec<ObjectDef>,
}

#[derive(Deserialize)]
#[serde(untagged)]
enum ColorDef {
    Grey(f32),
    Rgb([f32; 3]),
}

impl ColorDef {
    fn rgb(&self) -> Rgb {
        match *self {
            ColorDef::Grey(v) => Rgb::splat(v),
            ColorDef::Rgb([r, g, b]) => Rgb::new(r, g, b),
        }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MaterialDef {
    kd: Option<ColorDef>,
    ks: Option<ColorDef>,
    spread: Option<f32>,
    ns: Option<f32>,
    td: Option<ColorDef>,
    tf: Option<ColorDef>,
    ior: Option<f32>,
    tspread: Option<f32>,
    emission: Option<ColorDef>,
    #[serde(default)]
    dielectric: bool,
    #[serde(default)]
    thin: bool,
    #[serde(default)]
    two_sided: bool,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct BoxDef {
    min: [f32; 3],
    max: [f32; 3],
    /// Faces point into the box (a room) instead of out of it (a block).
    #[serde(default)]
    inward: bool,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ObjectDef {
    name: Option<String>,
    /// An OBJ file, relative to the scene file.
    obj: Option<String>,
    /// A planar polygon, counter-clockwise seen from its front.
    polygon: Option<Vec<[f32; 3]>>,
    /// A quad given by its corner and two edge vectors: corner, corner + u,
    /// corner + u + v, corner + v.
    quad: Option<QuadDef>,
    #[serde(rename = "box")]
    cuboid: Option<BoxDef>,
    /// Material name from `[materials]` (primitives: required; OBJ:
    /// overrides the MTL materials).
    material: Option<String>,
    max_patch_size: Option<f32>,
    max_element_size: Option<f32>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct QuadDef {
    corner: [f32; 3],
    u: [f32; 3],
    v: [f32; 3],
}

/// Reads and validates a TOML scene file.
pub fn load(path: &Path) -> Result<SceneFile> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    parse(&text, path)
}

/// Parses TOML scene text; relative OBJ paths resolve against `path`'s folder.
pub fn parse(text: &str, path: &Path) -> Result<SceneFile> {
    let def: FileDef = toml::from_str(text).map_err(|e| {
        let line = e
            .span()
            .map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1);
        let at = match line {
            Some(l) => Location::line(path, l),
            None => Location::file(path),
        };
        Error::parse(at, e.message().to_string())
    })?;
    let at = Location::file(path);
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut scene = Scene::new();
    let mut errors = Vec::new();

    let mut material_ids = BTreeMap::new();
    for (name, m) in &def.materials {
        let mat = material_from_def(name, m);
        for p in mat.problems() {
            errors.push(Error::invalid(at.clone(), p));
        }
        material_ids.insert(name.clone(), scene.add_material(mat));
    }

    for (k, o) in def.objects.iter().enumerate() {
        let label = o.name.clone().unwrap_or_else(|| format!("objects[{k}]"));
        let meshing = ObjectMeshing {
            max_patch_size: o.max_patch_size,
            max_element_size: o.max_element_size,
        };
        for (n, v) in [
            ("max_patch_size", o.max_patch_size),
            ("max_element_size", o.max_element_size),
        ] {
            if let Some(v) = v {
                if !(v.is_finite() && v > 0.0) {
                    errors.push(Error::invalid(
                        at.clone(),
                        format!("object `{label}`: {n} = {v} must be positive"),
                    ));
                }
            }
        }
        let material = match &o.material {
            Some(name) => match material_ids.get(name) {
                Some(&id) => Some(id),
                None => {
                    errors.push(Error::invalid(
                        at.clone(),
                        format!(
                            "object `{label}`: material `{name}` is not defined in [materials]"
                        ),
                    ));
                    continue;
                }
            },
            None => None,
        };
        let kinds = [
            o.obj.is_some(),
            o.polygon.is_some(),
            o.quad.is_some(),
            o.cuboid.is_some(),
        ]
        .iter()
        .filter(|&&b| b)
        .count();
        if kinds != 1 {
            errors.push(Error::invalid(
                at.clone(),
                format!(
                    "object `{label}` must have exactly one of `obj`, `polygon`, `quad`, `box`"
                ),
            ));
            continue;
        }
        if let Some(file) = &o.obj {
            match obj::load(&dir.join(file)) {
                Ok(mut sub) => {
                    for i in 0..sub.objects().len() {
                        sub.object_mut(crate::scene::ObjectId(i as u32)).meshing = meshing;
                    }
                    if let Some(mid) = material {
                        sub.use_only_material(scene.material(mid).clone());
                    }
                    scene.merge(sub);
                }
                Err(e) => errors.push(e),
            }
            continue;
        }
        let Some(mid) = material else {
            errors.push(Error::invalid(
                at.clone(),
                format!("object `{label}`: primitives need a `material`"),
            ));
            continue;
        };
        let oid = scene.add_object(Object {
            name: label.clone(),
            meshing,
            source: at.clone(),
        });
        let mut add = |vs: Vec<Vec3>| {
            scene.add_polygon(Polygon {
                vertices: vs,
                normals: None,
                material: mid,
                object: oid,
                source: at.clone(),
            })
        };
        if let Some(vs) = &o.polygon {
            add(vs.iter().map(|v| Vec3::from(*v)).collect());
        } else if let Some(q) = &o.quad {
            let (c, u, v) = (Vec3::from(q.corner), Vec3::from(q.u), Vec3::from(q.v));
            add(vec![c, c + u, c + u + v, c + v]);
        } else if let Some(b) = &o.cuboid {
            let (lo, hi) = (Vec3::from(b.min), Vec3::from(b.max));
            if !(lo.cmplt(hi).all()) {
                errors.push(Error::invalid(
                    at.clone(),
                    format!("object `{label}`: box min {lo} must be below max {hi} on every axis"),
                ));
                continue;
            }
            for mut face in box_faces(lo, hi) {
                if b.inward {
                    face.reverse();
                }
                add(face);
            }
        }
    }
    if let Some(e) = Error::collect(errors) {
        return Err(e);
    }
    let settings = Settings {
        mesh: def.mesh,
        hemicube: def.hemicube,
        solver: def.solver,
        render: def.render,
    };
    settings
        .validate()
        .map_err(|e| Error::invalid(at.clone(), e.to_string()))?;
    if let Some(c) = &def.camera {
        c.validate(&at)?;
    }
    scene.validate()?;
    Ok(SceneFile {
        scene,
        camera: def.camera,
        settings,
        path: path.to_path_buf(),
    })
}

fn material_from_def(name: &str, m: &MaterialDef) -> Material {
    let rgb = |c: &Option<ColorDef>, d: Rgb| c.as_ref().map(ColorDef::rgb).unwrap_or(d);
    let mut mat = Material {
        name: name.to_string(),
        kd: rgb(&m.kd, Rgb::splat(0.5)),
        ks: rgb(&m.ks, Rgb::BLACK),
        spread: m.spread.or(m.ns.map(spread_from_ns)).unwrap_or(0.0),
        td: rgb(&m.td, Rgb::BLACK),
        tf: rgb(&m.tf, Rgb::BLACK),
        ior: m.ior.unwrap_or(1.5),
        tspread: m.tspread.unwrap_or(0.0),
        emission: rgb(&m.emission, Rgb::BLACK),
        dielectric: m.dielectric,
        thin: m.thin,
        two_sided: m.two_sided,
    };
    mat.two_sided = mat.two_sided || mat.thin || mat.td.max_component() > 0.0;
    mat
}

/// The six faces of an axis-aligned box, counter-clockwise seen from outside.
pub fn box_faces(lo: Vec3, hi: Vec3) -> Vec<Vec<Vec3>> {
    let p = |x: bool, y: bool, z: bool| {
        Vec3::new(
            if x { hi.x } else { lo.x },
            if y { hi.y } else { lo.y },
            if z { hi.z } else { lo.z },
        )
    };
    let (f, t) = (false, true);
    vec![
        vec![p(f, f, f), p(f, f, t), p(f, t, t), p(f, t, f)], // -x
        vec![p(t, f, f), p(t, t, f), p(t, t, t), p(t, f, t)], // +x
        vec![p(f, f, f), p(t, f, f), p(t, f, t), p(f, f, t)], // -y
        vec![p(f, t, f), p(f, t, t), p(t, t, t), p(t, t, f)], // +y
        vec![p(f, f, f), p(f, t, f), p(t, t, f), p(t, f, f)], // -z
        vec![p(f, f, t), p(t, f, t), p(t, t, t), p(f, t, t)], // +z
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{polygon_centroid, polygon_normal};

    #[test]
    fn box_faces_point_outwards() {
        let (lo, hi) = (Vec3::ZERO, Vec3::new(1.0, 2.0, 3.0));
        let c = (lo + hi) * 0.5;
        for f in box_faces(lo, hi) {
            let n = polygon_normal(&f).unwrap();
            assert!(n.dot(polygon_centroid(&f) - c) > 0.0);
        }
    }

    const GOOD: &str = r#"
[camera]
eye = [0, 1, -3]
target = [0, 1, 0]
up = [0, 1, 0]
vfov_deg = 40
width = 32
height = 24

[hemicube]
resolution = 64

[materials.white]
kd = [0.7, 0.7, 0.7]
[materials.lamp]
kd = 0
emission = [5, 5, 5]

[[objects]]
name = "room"
box = { min = [-1, 0, -1], max = [1, 2, 1], inward = true }
material = "white"
max_element_size = 0.25

[[objects]]
name = "lamp"
quad = { corner = [-0.2, 1.99, -0.2], u = [0.4, 0, 0], v = [0, 0, 0.4] }
material = "lamp"
"#;

    #[test]
    fn parses_a_complete_scene() {
        let f = parse(GOOD, Path::new("s.toml")).unwrap();
        assert_eq!(f.scene.polygons().len(), 7);
        assert_eq!(f.settings.hemicube.resolution, 64);
        assert_eq!(f.camera.unwrap().width, 32);
        assert_eq!(f.scene.objects()[0].meshing.max_element_size, Some(0.25));
        // The lamp quad faces down: corner + u (x) then + v (z) is clockwise
        // from above, so its normal is -y.
        let lamp = &f.scene.polygons()[6];
        assert!(polygon_normal(&lamp.vertices).unwrap().y < -0.99);
    }

    #[test]
    fn unknown_keys_and_bad_values_are_errors_with_lines() {
        let bad = GOOD.replace("resolution = 64", "resolutoin = 64");
        let e = parse(&bad, Path::new("s.toml")).unwrap_err().to_string();
        assert!(e.contains("s.toml:") && e.contains("resolutoin"), "{e}");
        let bad = GOOD.replace("resolution = 64", "resolution = 63");
        assert!(parse(&bad, Path::new("s.toml")).is_err());
        let bad = GOOD.replace("material = \"lamp\"", "material = \"lmap\"");
        let e = parse(&bad, Path::new("s.toml")).unwrap_err().to_string();
        assert!(e.contains("lmap"), "{e}");
        let bad = GOOD.replace("kd = [0.7, 0.7, 0.7]", "kd = [1.7, 0.7, 0.7]");
        assert!(parse(&bad, Path::new("s.toml")).is_err());
        let bad = GOOD.replace(
            "[[objects]]\nname = \"lamp\"",
            "[[objects]]\nname = \"lamp\"\nobj = \"x.obj\"",
        );
        assert!(parse(&bad, Path::new("s.toml"))
            .unwrap_err()
            .to_string()
            .contains("exactly one"));
        let e = parse("[camera\n", Path::new("s.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("s.toml:1"), "{e}");
        let bad = GOOD.replace("max = [1, 2, 1]", "max = [1, -2, 1]");
        assert!(parse(&bad, Path::new("s.toml")).is_err());
    }

    #[test]
    fn missing_obj_files_name_the_path() {
        let text = "[materials.w]\nkd = 0.5\n[[objects]]\nobj = \"nope/missing.obj\"\n";
        let e = parse(text, Path::new("dir/s.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("missing.obj"), "{e}");
    }
}
