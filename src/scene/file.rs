//! The TOML scene file: camera, settings of both passes, materials and
//! objects (OBJ files by relative path, and built-in primitives). Unknown keys
//! are errors. The format is documented in `docs/scene-format.md`.
//!
//! This file reads the whole table and puts the parts together; each part
//! has its own file: `materials`, `objects`, `primitives` (whose face
//! generators are public here: [`sphere_faces`], [`cylinder_faces`],
//! [`box_faces`]) and the lights (`lights_file`).

mod materials;
mod objects;
mod primitives;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::base::error::{Error, Location, Result};
use crate::scene::camera::Camera;
use crate::scene::lights_file::{
    lights_from_defs, luminaires_from_defs, LuminaireDef, PointDef, SkyDef, SunDef,
};
use crate::scene::settings::{
    HemicubeSettings, MeshSettings, RaycastSettings, RenderSettings, Settings, SolverSettings,
};
use crate::scene::site::SiteSpec;
use crate::scene::units::Units;
use crate::scene::Scene;

use materials::MaterialDef;
use objects::ObjectDef;
pub use primitives::{box_faces, cylinder_faces, sphere_faces};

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
    #[serde(default)]
    luminaire: Vec<LuminaireDef>,
    #[serde(default)]
    units: Units,
    site: Option<SiteSpec>,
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

    let material_ids = materials::add_materials(&mut scene, &def.materials, dir, &at, &mut errors);
    objects::add_objects(
        &mut scene,
        &def.objects,
        &material_ids,
        dir,
        &at,
        &mut errors,
    );
    scene.set_units(def.units);
    if let Some(site) = &def.site {
        // The table's line, for a value out of range.
        let line = text
            .lines()
            .position(|l| l.trim_start().starts_with("[site]"))
            .map(|i| Location::line(path, i + 1))
            .unwrap_or_else(|| at.clone());
        match site.validate(crate::base::math::Vec3::Y) {
            Ok(()) => scene.set_site(Some(*site)),
            Err(problem) => errors.push(Error::invalid(line, problem)),
        }
    }
    match luminaires_from_defs(&def.luminaire, dir, def.units, &at) {
        Ok(ls) => {
            for l in ls {
                scene.lights_mut().push(l);
            }
        }
        Err(e) => errors.push(e),
    }
    match lights_from_defs(def.sky.as_ref(), def.sun.as_ref(), &def.light, def.units) {
        Ok(lights) => match lights.validate(&at) {
            // The file's lights join those its glTF objects brought; its
            // sky replaces theirs.
            Ok(()) => {
                scene.lights_mut().extend(lights);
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
    // The scene's own checks know no file: name this one.
    scene
        .validate()
        .map_err(|e| Error::invalid(at.clone(), e.to_string().replace("<input>: ", "")))?;
    Ok(SceneFile {
        scene,
        camera: def.camera,
        settings,
        path: path.to_path_buf(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::math::polygon_normal;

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
    fn site_tables_are_read_and_checked() {
        let f = parse(
            &format!("{GOOD}\n[site]\nlatitude = 41.98\nlongitude = -87.92\ntimezone = -6\n"),
            Path::new("s.toml"),
        )
        .unwrap();
        let site = f.scene.site().unwrap().site().unwrap();
        assert_eq!(
            (site.latitude, site.longitude, site.timezone),
            (41.98, -87.92, -6.0)
        );
        let e = parse(
            &format!("{GOOD}\n[site]\nlatitude = 141.98\nlongitude = 0\ntimezone = 0\n"),
            Path::new("s.toml"),
        )
        .unwrap_err()
        .to_string();
        let line = GOOD.lines().count() + 2;
        assert!(
            e.contains(&format!("s.toml:{line}")) && e.contains("latitude"),
            "{e}"
        );
        let e = parse(
            &format!("{GOOD}\n[site]\nlatitud = 41.98\n"),
            Path::new("s.toml"),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("latitud"), "{e}");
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
