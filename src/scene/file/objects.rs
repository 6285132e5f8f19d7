//! The scene file's `[[objects]]`: each is an imported file (OBJ or glTF)
//! or one built-in primitive ([`super::primitives`]) with a material of
//! `[materials]`, and its own meshing sizes. Its own file because turning
//! an object table into the scene's objects and polygons (checks, imports,
//! material overrides) is a step of its own between materials and lights.

use std::collections::BTreeMap;
use std::path::Path;

use serde::Deserialize;

use crate::base::error::{Error, Location};
use crate::base::math::Vec3;
use crate::scene::{obj, MaterialId, Object, ObjectId, ObjectMeshing, Polygon, Scene};

use super::primitives::{BoxDef, CylinderDef, Faces, QuadDef, SphereDef};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct ObjectDef {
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

/// Adds the objects `defs` to `scene`, their materials looked up in
/// `material_ids`, their files relative to `dir`; each problem is pushed to
/// `errors` (a faulty object is left out, or added without polygons).
pub(super) fn add_objects(
    scene: &mut Scene,
    defs: &[ObjectDef],
    material_ids: &BTreeMap<String, MaterialId>,
    dir: &Path,
    at: &Location,
    errors: &mut Vec<Error>,
) {
    for (k, o) in defs.iter().enumerate() {
        add_object(scene, k, o, material_ids, dir, at, errors);
    }
}

/// Adds object `k` of the file, `o` (as [`add_objects`]).
fn add_object(
    scene: &mut Scene,
    k: usize,
    o: &ObjectDef,
    material_ids: &BTreeMap<String, MaterialId>,
    dir: &Path,
    at: &Location,
    errors: &mut Vec<Error>,
) {
    let label = o.name.clone().unwrap_or_else(|| format!("objects[{k}]"));
    let meshing = ObjectMeshing {
        max_patch_size: o.max_patch_size,
        max_element_size: o.max_element_size,
    };
    size_problems(o, &label, at, errors);
    let material = match &o.material {
        Some(name) => match material_ids.get(name) {
            Some(&id) => Some(id),
            None => {
                errors.push(Error::invalid(
                    at.clone(),
                    format!("object `{label}`: material `{name}` is not defined in [materials]"),
                ));
                return;
            }
        },
        None => None,
    };
    if shape_count(o) != 1 {
        errors.push(Error::invalid(
            at.clone(),
            format!(
                "object `{label}` must have exactly one of `obj`, `polygon`, `quad`, `box`, `sphere`, `cylinder`"
            ),
        ));
        return;
    }
    if let Some(file) = &o.obj {
        import(scene, &dir.join(file), material, meshing, errors);
        return;
    }
    let Some(mid) = material else {
        errors.push(Error::invalid(
            at.clone(),
            format!("object `{label}`: primitives need a `material`"),
        ));
        return;
    };
    add_primitive(scene, o, label, meshing, mid, at, errors);
}

/// A bad `max_patch_size` or `max_element_size` of object `label`, pushed
/// to `errors` (the object is still added, so its other problems show too).
fn size_problems(o: &ObjectDef, label: &str, at: &Location, errors: &mut Vec<Error>) {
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
}

/// How many of the shapes (a file or a primitive) `o` gives: exactly one is
/// valid.
fn shape_count(o: &ObjectDef) -> usize {
    [
        o.obj.is_some(),
        o.polygon.is_some(),
        o.quad.is_some(),
        o.cuboid.is_some(),
        o.sphere.is_some(),
        o.cylinder.is_some(),
    ]
    .iter()
    .filter(|&&b| b)
    .count()
}

/// Adds the primitive object `o` named `label`, its faces in material `mid`;
/// a primitive that cannot be made is an error, its object left empty.
fn add_primitive(
    scene: &mut Scene,
    o: &ObjectDef,
    label: String,
    meshing: ObjectMeshing,
    mid: MaterialId,
    at: &Location,
    errors: &mut Vec<Error>,
) {
    let oid = scene.add_object(Object {
        name: label.clone(),
        meshing,
        source: at.clone(),
    });
    match primitive_faces(o, &label) {
        Ok(faces) => {
            for (vs, normals) in faces {
                scene.add_polygon(Polygon {
                    vertices: vs,
                    normals,
                    uvs: None,
                    light_uvs: None,
                    material: mid,
                    object: oid,
                    source: at.clone(),
                });
            }
        }
        Err(problem) => errors.push(Error::invalid(at.clone(), problem)),
    }
}

/// The faces of the one primitive `o` holds (object `label`), or why they
/// cannot be made.
fn primitive_faces(o: &ObjectDef, label: &str) -> Result<Faces, String> {
    if let Some(sp) = &o.sphere {
        sp.faces(label)
    } else if let Some(cy) = &o.cylinder {
        cy.faces(label)
    } else if let Some(vs) = &o.polygon {
        Ok(vec![(vs.iter().map(|v| Vec3::from(*v)).collect(), None)])
    } else if let Some(q) = &o.quad {
        Ok(q.faces())
    } else if let Some(b) = &o.cuboid {
        b.faces(label)
    } else {
        Ok(Vec::new())
    }
}

/// Merges the OBJ or glTF file `path` into `scene`, all its objects meshed
/// by `meshing` and, with `material`, all in that material.
fn import(
    scene: &mut Scene,
    path: &Path,
    material: Option<MaterialId>,
    meshing: ObjectMeshing,
    errors: &mut Vec<Error>,
) {
    let is_gltf = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("gltf") || e.eq_ignore_ascii_case("glb"));
    let loaded = if is_gltf {
        // Its geometry, materials and lights; the scene file's
        // [camera] is the view.
        crate::scene::gltf::load(path).map(|(s, _)| s)
    } else {
        obj::load(path)
    };
    match loaded {
        Ok(mut sub) => {
            for i in 0..sub.objects().len() {
                sub.object_mut(ObjectId(i as u32)).meshing = meshing;
            }
            if let Some(mid) = material {
                sub.use_only_material(scene.material(mid).clone());
            }
            scene.merge(sub);
        }
        Err(e) => errors.push(e),
    }
}
