//! The TOML scene file: camera, settings of both passes, materials and
//! objects (OBJ files by relative path, and built-in primitives). Unknown keys
//! are errors. The format is documented in `docs/scene-format.md`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::camera::Camera;
use crate::color::Rgb;
use crate::error::{Error, Location, Result};
use crate::material::{spread_from_ns, MapSource, Material, Pattern, TranslucencyMap};
use crate::math::Vec3;
use crate::scene::lights_file::{lights_from_defs, PointDef, SkyDef, SunDef};
use crate::scene::{obj, Object, ObjectMeshing, Polygon, Scene};
use crate::settings::{
    HemicubeSettings, MeshSettings, RaycastSettings, RenderSettings, Settings, SolverSettings,
};
use crate::texture::{TextureMap, TextureSource, Wrap};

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
    raycast: RaycastSettings,
    #[serde(default)]
    render: RenderSettings,
    #[serde(default)]
    materials: BTreeMap<String, MaterialDef>,
    #[serde(default)]
    objects: Vec<ObjectDef>,
    sky: Option<SkyDef>,
    sun: Option<SunDef>,
    #[serde(default)]
    light: Vec<PointDef>,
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
    tspread_map: Option<MapDef>,
    /// A diffuse texture (PNG or JPEG, sRGB) relative to the scene file,
    /// times `kd`; repeated outside [0, 1]. Only polygons with UVs (an
    /// `obj` with `vt`) show it.
    kd_map: Option<String>,
}

/// A translucency map: `map` a PNG relative to the scene file, or
/// `pattern:rings` / `pattern:checker`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MapDef {
    map: String,
    black: f32,
    white: f32,
    #[serde(default = "unit_tile")]
    tile: f32,
}

fn unit_tile() -> f32 {
    1.0
}

/// `p` made absolute where it exists, so a saved solution still finds the
/// file from another working directory.
pub(crate) fn absolute(p: &Path) -> PathBuf {
    std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf())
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
    /// An OBJ file (or a glTF 2.0 `.gltf`/`.glb`), relative to the scene
    /// file.
    obj: Option<String>,
    /// A planar polygon, counter-clockwise seen from its front.
    polygon: Option<Vec<[f32; 3]>>,
    /// A quad given by its corner and two edge vectors: corner, corner + u,
    /// corner + u + v, corner + v.
    quad: Option<QuadDef>,
    #[serde(rename = "box")]
    cuboid: Option<BoxDef>,
    sphere: Option<SphereDef>,
    cylinder: Option<CylinderDef>,
    /// Material name from `[materials]` (primitives: required; OBJ:
    /// overrides the MTL materials).
    material: Option<String>,
    max_patch_size: Option<f32>,
    max_element_size: Option<f32>,
}

fn default_stacks() -> u32 {
    8
}
fn default_slices() -> u32 {
    12
}
fn yes() -> bool {
    true
}

/// A sphere faceted into `stacks x slices` patches (the paper's Figure 7
/// uses 96: 8 x 12), with exact normals for smooth shading.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SphereDef {
    center: [f32; 3],
    radius: f32,
    #[serde(default = "default_stacks")]
    stacks: u32,
    #[serde(default = "default_slices")]
    slices: u32,
    /// Faces point to the centre (a dome or an enclosing sphere).
    #[serde(default)]
    inward: bool,
}

/// A cylinder from `base` to `top`, faceted into `slices`, with caps.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CylinderDef {
    base: [f32; 3],
    top: [f32; 3],
    radius: f32,
    #[serde(default = "default_slices")]
    slices: u32,
    #[serde(default = "yes")]
    caps: bool,
    #[serde(default)]
    inward: bool,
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
        let mat = match material_from_def(name, m, dir) {
            Ok(mat) => mat,
            Err(problem) => {
                errors.push(Error::invalid(at.clone(), problem));
                continue;
            }
        };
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
            o.sphere.is_some(),
            o.cylinder.is_some(),
        ]
        .iter()
        .filter(|&&b| b)
        .count();
        if kinds != 1 {
            errors.push(Error::invalid(
                at.clone(),
                format!(
                    "object `{label}` must have exactly one of `obj`, `polygon`, `quad`, `box`, `sphere`, `cylinder`"
                ),
            ));
            continue;
        }
        if let Some(file) = &o.obj {
            let path = dir.join(file);
            let is_gltf = path
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("gltf") || e.eq_ignore_ascii_case("glb"));
            let loaded = if is_gltf {
                // Its geometry, materials and lights; the scene file's
                // [camera] is the view.
                crate::scene::gltf::load(&path).map(|(s, _)| s)
            } else {
                obj::load(&path)
            };
            match loaded {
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
        let mut add_smooth = |vs: Vec<Vec3>, normals: Option<Vec<Vec3>>| {
            scene.add_polygon(Polygon {
                vertices: vs,
                normals,
                uvs: None,
                material: mid,
                object: oid,
                source: at.clone(),
            })
        };
        let bad_count = |n: u32, lo: u32| !(lo..=1024).contains(&n);
        if let Some(sp) = &o.sphere {
            if !(sp.radius.is_finite() && sp.radius > 0.0)
                || bad_count(sp.stacks, 2)
                || bad_count(sp.slices, 3)
            {
                errors.push(Error::invalid(
                    at.clone(),
                    format!("object `{label}`: sphere needs radius > 0, stacks in 2..=1024, slices in 3..=1024"),
                ));
                continue;
            }
            for (vs, ns) in sphere_faces(
                Vec3::from(sp.center),
                sp.radius,
                sp.stacks,
                sp.slices,
                sp.inward,
            ) {
                add_smooth(vs, Some(ns));
            }
            continue;
        }
        if let Some(cy) = &o.cylinder {
            let (b, t) = (Vec3::from(cy.base), Vec3::from(cy.top));
            if !(cy.radius.is_finite() && cy.radius > 0.0)
                || bad_count(cy.slices, 3)
                || (t - b).length() == 0.0
            {
                errors.push(Error::invalid(
                    at.clone(),
                    format!("object `{label}`: cylinder needs radius > 0, slices in 3..=1024 and base != top"),
                ));
                continue;
            }
            for (vs, ns) in cylinder_faces(b, t, cy.radius, cy.slices, cy.caps, cy.inward) {
                add_smooth(vs, ns);
            }
            continue;
        }
        let mut add = |vs: Vec<Vec3>| add_smooth(vs, None);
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
    match lights_from_defs(def.sky.as_ref(), def.sun.as_ref(), &def.light) {
        Ok(lights) => match lights.validate(&at) {
            // The file's lights join those its glTF objects brought; its
            // sky replaces theirs.
            Ok(()) => {
                let l = scene.lights_mut();
                if lights.sky.is_some() {
                    l.sky = lights.sky;
                }
                l.suns.extend(lights.suns);
                l.points.extend(lights.points);
            }
            Err(e) => errors.push(e),
        },
        Err(problem) => errors.push(Error::invalid(at.clone(), problem)),
    }
    if let Some(e) = Error::collect(errors) {
        return Err(e);
    }
    let settings = Settings {
        mesh: def.mesh,
        hemicube: def.hemicube,
        solver: def.solver,
        raycast: def.raycast,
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

fn material_from_def(name: &str, m: &MaterialDef, dir: &Path) -> Result<Material, String> {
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
        tspread_map: None,
        kd_map: None,
    };
    if let Some(map) = &m.tspread_map {
        let source = match map.map.strip_prefix("pattern:") {
            Some(p) => MapSource::Pattern(Pattern::from_name(p).ok_or_else(|| {
                format!("material `{name}`: unknown pattern `{p}` (rings, checker)")
            })?),
            None => MapSource::File(absolute(&dir.join(&map.map))),
        };
        mat.tspread_map = Some(TranslucencyMap {
            source,
            black: map.black,
            white: map.white,
            tile: map.tile,
        });
    }
    if let Some(file) = &m.kd_map {
        let full = absolute(&dir.join(file));
        let map = TextureMap::load(TextureSource::File(full.clone()), [Wrap::Repeat; 2]).map_err(
            |e| {
                let why = match e {
                    Error::Io { source, .. } => source.to_string(),
                    Error::Invalid { message, .. } => message,
                    other => other.to_string(),
                };
                format!(
                    "material `{name}`: cannot read the texture {}: {why}",
                    full.display()
                )
            },
        )?;
        mat.kd_map = Some(map);
    }
    mat.two_sided = mat.two_sided || mat.thin || mat.td.max_component() > 0.0;
    Ok(mat)
}

/// A UV sphere: quads between latitudes (planar trapezoids), triangles at
/// the poles, each corner with the sphere's exact normal; counter-clockwise
/// seen from outside unless `inward`.
pub fn sphere_faces(
    c: Vec3,
    r: f32,
    stacks: u32,
    slices: u32,
    inward: bool,
) -> Vec<(Vec<Vec3>, Vec<Vec3>)> {
    let dir = |i: u32, j: u32| {
        let th = std::f32::consts::PI * i as f32 / stacks as f32;
        let ph = std::f32::consts::TAU * (j % slices) as f32 / slices as f32;
        Vec3::new(th.sin() * ph.cos(), th.cos(), th.sin() * ph.sin())
    };
    let mut out = Vec::new();
    for i in 0..stacks {
        for j in 0..slices {
            // Counter-clockwise from outside, +y the pole.
            let ring: Vec<Vec3> = if i == 0 {
                vec![dir(0, 0), dir(1, j + 1), dir(1, j)]
            } else if i == stacks - 1 {
                vec![dir(i, j), dir(i, j + 1), dir(stacks, 0)]
            } else {
                vec![dir(i, j), dir(i, j + 1), dir(i + 1, j + 1), dir(i + 1, j)]
            };
            let mut vs: Vec<Vec3> = ring.iter().map(|d| c + *d * r).collect();
            let mut ns = ring;
            if inward {
                vs.reverse();
                ns.reverse();
                ns.iter_mut().for_each(|n| *n = -*n);
            }
            out.push((vs, ns));
        }
    }
    out
}

/// A cylinder's side quads (exact normals) and, with `caps`, its two end
/// polygons (flat); counter-clockwise seen from outside unless `inward`.
pub fn cylinder_faces(
    base: Vec3,
    top: Vec3,
    r: f32,
    slices: u32,
    caps: bool,
    inward: bool,
) -> Vec<(Vec<Vec3>, Option<Vec<Vec3>>)> {
    let axis = (top - base).normalize();
    let f = crate::math::Frame::from_normal(axis);
    let radial = |j: u32| {
        let ph = std::f32::consts::TAU * (j % slices) as f32 / slices as f32;
        f.t * ph.cos() + f.b * ph.sin()
    };
    let mut out = Vec::new();
    let fix = |mut vs: Vec<Vec3>, ns: Option<Vec<Vec3>>| {
        if inward {
            vs.reverse();
            let ns = ns.map(|mut n| {
                n.reverse();
                n.iter_mut().for_each(|v| *v = -*v);
                n
            });
            (vs, ns)
        } else {
            (vs, ns)
        }
    };
    for j in 0..slices {
        let (a, b) = (radial(j), radial(j + 1));
        let vs = vec![base + a * r, base + b * r, top + b * r, top + a * r];
        out.push(fix(vs, Some(vec![a, b, b, a])));
    }
    if caps {
        let top_cap: Vec<Vec3> = (0..slices).map(|j| top + radial(j) * r).collect();
        let mut bottom_cap: Vec<Vec3> = (0..slices).map(|j| base + radial(j) * r).collect();
        bottom_cap.reverse();
        out.push(fix(top_cap, None));
        out.push(fix(bottom_cap, None));
    }
    out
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

    #[test]
    fn sphere_and_cylinder_faces_point_outwards_with_matching_normals() {
        let c = Vec3::new(1.0, 2.0, 3.0);
        let faces = sphere_faces(c, 0.5, 8, 12, false);
        assert_eq!(faces.len(), 96);
        let area: f64 = faces
            .iter()
            .map(|(v, _)| crate::math::polygon_area(v))
            .sum();
        // Inscribed: a little below 4 pi r^2.
        let sphere = 4.0 * std::f64::consts::PI * 0.25;
        assert!(area < sphere && area > 0.95 * sphere, "{area}");
        for (vs, ns) in &faces {
            let n = polygon_normal(vs).unwrap();
            assert!(n.dot(polygon_centroid(vs) - c) > 0.0);
            for (v, vn) in vs.iter().zip(ns) {
                assert!(((*v - c).normalize() - *vn).length() < 1e-5);
            }
        }
        let (b, t) = (Vec3::ZERO, Vec3::new(0.0, 0.0, 2.0));
        for (vs, _) in cylinder_faces(b, t, 1.0, 16, true, false) {
            let n = polygon_normal(&vs).unwrap();
            let cen = polygon_centroid(&vs);
            assert!(
                n.dot(cen - Vec3::new(0.0, 0.0, cen.z.clamp(0.1, 1.9))) > 0.0 || n.z.abs() > 0.99
            );
            assert!(n.z.abs() < 1e-5 || n.z.signum() == (cen.z - 1.0).signum());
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
