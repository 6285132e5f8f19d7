//! The scene file's `[materials]`: colours, the optional translucency and
//! diffuse-texture maps, and their conversion to [`Material`]s of the
//! scene. Its own file because materials are a table of their own that
//! objects only name, and their checks (maps found, patterns known) are
//! theirs alone.

use std::collections::BTreeMap;
use std::path::Path;

use serde::Deserialize;

use crate::base::color::Rgb;
use crate::base::error::{Error, Location, Result};
use crate::scene::material::{spread_from_ns, MapSource, Material, Pattern, TranslucencyMap};
use crate::scene::texture::{absolute, TextureMap, TextureSource, Wrap};
use crate::scene::{MaterialId, Scene};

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
pub(super) struct MaterialDef {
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

/// Adds the materials `defs` to `scene`, returning their ids by name; each
/// problem is pushed to `errors` (a material that cannot be built is left
/// out).
pub(super) fn add_materials(
    scene: &mut Scene,
    defs: &BTreeMap<String, MaterialDef>,
    dir: &Path,
    at: &Location,
    errors: &mut Vec<Error>,
) -> BTreeMap<String, MaterialId> {
    let mut material_ids = BTreeMap::new();
    for (name, m) in defs {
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
    material_ids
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
