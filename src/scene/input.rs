//! One scene from what a user names: a TOML scene file, a glTF file (with
//! its camera), a directory of OBJ files, or OBJ files. The CLI's inputs
//! and the Python module's `twopass.load` both come through here, so they
//! accept the same things and refuse them with the same words.

use std::path::{Path, PathBuf};

use crate::base::error::{Error, Location, Result};
use crate::scene::camera::Camera;
use crate::scene::file::SceneFile;
use crate::scene::settings::Settings;
use crate::scene::Scene;

/// A loaded input: the scene, the camera and settings it brought (the
/// defaults where it brings none), and its name for default output files.
#[derive(Debug, Clone)]
pub struct Input {
    pub scene: Scene,
    pub camera: Option<Camera>,
    pub settings: Settings,
    /// The first input's file stem ("render" without one).
    pub stem: String,
}

fn has_extension(p: &Path, exts: &[&str]) -> bool {
    p.extension()
        .is_some_and(|e| exts.iter().any(|x| e.eq_ignore_ascii_case(x)))
}

/// A saved solution (`.tpsol`).
pub fn is_solution(p: &Path) -> bool {
    has_extension(p, &["tpsol"])
}

/// A `.gltf` or `.glb` file.
pub fn is_gltf(p: &Path) -> bool {
    has_extension(p, &["gltf", "glb"])
}

/// The scene of `inputs`: one TOML file, one glTF file, one directory of
/// OBJ files, or one or more OBJ files; anything else is an error naming
/// the first input that is none of these.
pub fn load(inputs: &[PathBuf]) -> Result<Input> {
    let Some(first) = inputs.first() else {
        return Err(Error::invalid(
            Location::file(""),
            "no input: give a .toml scene file, a .gltf or .glb file, or .obj files",
        ));
    };
    let stem = first
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "render".into());
    let defaults = |scene, camera| Input {
        scene,
        camera,
        settings: Settings::default(),
        stem: stem.clone(),
    };
    if inputs.len() == 1 && has_extension(first, &["toml"]) {
        let SceneFile {
            scene,
            camera,
            settings,
            ..
        } = crate::scene::file::load(first)?;
        return Ok(Input {
            scene,
            camera,
            settings,
            stem,
        });
    }
    if inputs.len() == 1 && is_gltf(first) {
        let (scene, camera) = Scene::load_gltf(first)?;
        return Ok(defaults(scene, camera));
    }
    if inputs.len() == 1 && first.is_dir() {
        return Ok(defaults(Scene::load_obj_dir(first)?, None));
    }
    if let Some(bad) = inputs.iter().find(|p| !has_extension(p, &["obj"])) {
        return Err(Error::invalid(
            Location::file(bad),
            "expected one .toml scene file, one .gltf or .glb file, or one or more .obj files",
        ));
    }
    Ok(defaults(Scene::load_obj_files(inputs)?, None))
}
