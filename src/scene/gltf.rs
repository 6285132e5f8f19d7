//! glTF 2.0 input: `.gltf` (buffers and images embedded as data URIs or in
//! files beside it) and `.glb`, through the `gltf` crate.
//!
//! The default scene's node tree is walked with its transforms (a matrix or
//! TRS; normals by the inverse transpose; a node of negative determinant
//! flips the winding), so a mesh used by several nodes becomes one object
//! per node. Every triangle becomes a [`Polygon`] whose location names the
//! file, mesh, primitive and triangle (`scene.glb: mesh `Chair` primitive 0
//! triangle 12`); `NORMAL` is kept as per-corner shading normals and
//! `TEXCOORD_0` as UVs (glTF's convention is [`crate::scene::texture`]'s),
//! `TEXCOORD_1` as light-map UVs (`twopass bake` keeps them as its atlas).
//!
//! | glTF                        | twopass                                  |
//! |-----------------------------|------------------------------------------|
//! | TRIANGLES, _STRIP, _FAN     | triangles (u8, u16, u32 or no indices)   |
//! | POINTS, LINES, ...          | skipped, one warning                     |
//! | material                    | [`material`]'s rule (docs/scene-format.md) |
//! | first perspective camera    | the default view; 512 px on the long side |
//! | orthographic camera         | skipped with a warning                   |
//! | KHR_lights_punctual         | suns and point/spot lights, value / 683  |
//! | skins, morph targets        | an error                                 |
//! | unknown extensionsRequired  | an error                                 |
//! | unknown extensionsUsed      | one warning each                         |
//!
//! Photometric units: glTF gives point and spot lights in candela and
//! directional ones in lux; dividing by 683 lm/W gives W sr^-1 and W m^-2
//! (so a P-watt Blender point lamp, exported in its standard mode as
//! P 683 / (4 pi) cd, becomes P / (4 pi) W sr^-1). `range` is ignored
//! (the falloff stays physical), with a warning.
//!
//! Imperfect triangles are repaired as the OBJ loader's faces are
//! ([`super::repair`]): zero-area ones skipped, bad normals replaced by the
//! face normal, one counted warning per kind. What cannot be repaired is an
//! error naming the file: a missing buffer or image file, an accessor or
//! index out of range, a required feature twopass lacks.

mod data;
pub mod material;

use std::collections::{BTreeMap, HashMap, HashSet};
use std::path::{Path, PathBuf};

use ::gltf::accessor::{DataType, Dimensions};
use ::gltf::camera::Projection;
use ::gltf::khr_lights_punctual::Kind;
use ::gltf::mesh::Mode;
use ::gltf::{Document, Semantic};
use glam::{Mat3, Mat4};

use crate::base::color::Rgb;
use crate::base::error::{Error, Location, Result};
use crate::base::math::Vec3;
use crate::scene::camera::Camera;
use crate::scene::light::{PointLight, Spot, Sun};
use crate::scene::repair::{Corner, Tally};
use crate::scene::texture::{TextureMap, Vec2};
use crate::scene::{MaterialId, Object, ObjectId, ObjectMeshing, Scene};

/// Lumens per watt: photometric glTF light values over this are
/// radiometric (the one efficacy of `scene::units`).
pub const LUMENS_PER_WATT: f32 = crate::scene::units::LUMENS_PER_WATT as f32;

/// The long side of the image of a glTF camera, when no size is given.
pub const DEFAULT_LONG_SIDE: u32 = 512;

/// The extensions twopass reads; a file requiring any other is refused.
pub const SUPPORTED_EXTENSIONS: [&str; 4] = [
    "KHR_lights_punctual",
    "KHR_materials_emissive_strength",
    "KHR_materials_transmission",
    "KHR_materials_ior",
];

/// Deepest node hierarchy followed (deeper is taken as a cycle).
const MAX_DEPTH: usize = 1024;

/// The glTF loader of [`Scene`], here with the format it reads (so the
/// scene module does not reach back into its loaders).
impl Scene {
    /// Loads a glTF 2.0 file (`.gltf` or `.glb`, see [`crate::scene::gltf`]):
    /// its default scene, with its first perspective camera when it has one.
    pub fn load_gltf(path: &Path) -> Result<(Scene, Option<Camera>)> {
        let (scene, camera) = load(path)?;
        scene.validate()?;
        Ok((scene, camera))
    }
}

/// Loads a `.gltf` or `.glb` file: its default scene, and its first
/// perspective camera when it has one.
pub fn load(path: &Path) -> Result<(Scene, Option<Camera>)> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    parse(&bytes, path)
}

/// Parses glTF or GLB bytes; `path` names the file in messages and
/// resolves external buffers and images.
pub fn parse(bytes: &[u8], path: &Path) -> Result<(Scene, Option<Camera>)> {
    let at = Location::file(path);
    let raw = ::gltf::Gltf::from_slice_without_validation(bytes)
        .map_err(|e| Error::parse(at.clone(), format!("not a readable glTF file: {e}")))?;
    let mut scene = Scene::new();
    let json = raw.document.as_json();
    for ext in &json.extensions_required {
        if !SUPPORTED_EXTENSIONS.contains(&ext.as_str()) {
            return Err(Error::invalid(
                at,
                format!("requires the glTF extension `{ext}`, which twopass does not support"),
            ));
        }
    }
    for ext in &json.extensions_used {
        if !SUPPORTED_EXTENSIONS.contains(&ext.as_str()) {
            scene.warn(format!(
                "{at}: the optional glTF extension `{ext}` is not supported; ignored"
            ));
        }
    }
    // gltf-json 1.4.1's validation indexes a primitive's POSITION accessor
    // before checking it: check it here so that a bad index is an error.
    for (m, mesh) in json.meshes.iter().enumerate() {
        for (k, prim) in mesh.primitives.iter().enumerate() {
            for (semantic, acc) in &prim.attributes {
                if acc.value() >= json.accessors.len() {
                    return Err(Error::invalid(
                        at,
                        format!(
                            "mesh {m} primitive {k}: attribute {semantic:?} names accessor {}, but there are {}",
                            acc.value(),
                            json.accessors.len()
                        ),
                    ));
                }
            }
        }
    }
    // gltf 1.4.1's `Image::source` unwraps these without validation.
    for (i, img) in json.images.iter().enumerate() {
        let problem = match (&img.buffer_view, &img.mime_type, &img.uri) {
            (Some(_), None, _) => Some("has a bufferView but no mimeType"),
            (None, _, None) => Some("has neither a uri nor a bufferView"),
            _ => None,
        };
        if let Some(p) = problem {
            return Err(Error::invalid(at, format!("image {i} {p}")));
        }
    }
    let blob = raw.blob;
    let doc = Document::from_json(raw.document.into_json())
        .map_err(|e| Error::invalid(at.clone(), format!("invalid glTF: {e}")))?;
    if doc.skins().next().is_some() {
        return Err(Error::invalid(
            at,
            "has skins (skeletal animation), which twopass does not support",
        ));
    }
    if doc.animations().next().is_some() {
        scene.warn(format!(
            "{at}: animations are ignored (the scene is taken at rest)"
        ));
    }
    let buffers = data::load_buffers(&doc, blob, path)?;
    let mut loader = Loader {
        path: path.to_path_buf(),
        file: path
            .file_name()
            .map(|f| f.to_string_lossy().into_owned())
            .unwrap_or_else(|| path.display().to_string()),
        buffers,
        scene,
        materials: HashMap::new(),
        textures: HashMap::new(),
        tally: Tally::default(),
        notes: BTreeMap::new(),
        camera: None,
        names: HashSet::new(),
    };
    let root = doc
        .default_scene()
        .or_else(|| doc.scenes().next())
        .ok_or_else(|| Error::invalid(at.clone(), "has no scene"))?;
    loader.walk(root)?;
    loader.finish()
}

/// The loader's state while it walks one file.
struct Loader {
    path: PathBuf,
    /// The file's name, for locations.
    file: String,
    buffers: Vec<Vec<u8>>,
    scene: Scene,
    /// glTF material index (None: the default material) -> ours.
    materials: HashMap<Option<usize>, MaterialId>,
    /// glTF texture index -> the loaded map.
    textures: HashMap<usize, TextureMap>,
    tally: Tally,
    /// One warning per kind: how many times, and the first place.
    notes: BTreeMap<&'static str, (usize, String)>,
    camera: Option<Camera>,
    names: HashSet<String>,
}

/// A triangle's corners as read: indices into the primitive's vertices.
type Triangle = [usize; 3];

impl Loader {
    /// Records one occurrence of a kind of warning at `at`.
    fn note(&mut self, kind: &'static str, at: impl Into<String>) {
        let e = self.notes.entry(kind).or_insert_with(|| (0, at.into()));
        e.0 += 1;
    }

    fn walk(&mut self, root: ::gltf::Scene) -> Result<()> {
        let mut stack: Vec<(::gltf::Node, Mat4, usize)> =
            root.nodes().map(|n| (n, Mat4::IDENTITY, 0)).collect();
        stack.reverse();
        while let Some((node, parent, depth)) = stack.pop() {
            if depth > MAX_DEPTH {
                return Err(Error::invalid(
                    Location::file(&self.path),
                    format!("the node hierarchy is deeper than {MAX_DEPTH} (a cycle?)"),
                ));
            }
            let world = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
            let label = match node.name() {
                Some(n) => format!("node {} `{n}`", node.index()),
                None => format!("node {}", node.index()),
            };
            if let Some(mesh) = node.mesh() {
                self.mesh(&node, mesh, &world)?;
            }
            if let Some(cam) = node.camera() {
                self.camera(cam, &world, &label)?;
            }
            if let Some(light) = node.light() {
                self.light(light, &world, &label);
            }
            let first = stack.len();
            stack.extend(node.children().map(|c| (c, world, depth + 1)));
            stack[first..].reverse();
        }
        Ok(())
    }

    /// One object for this use of `mesh`, its primitives' triangles in it.
    fn mesh(&mut self, node: &::gltf::Node, mesh: ::gltf::Mesh, world: &Mat4) -> Result<()> {
        let base = node
            .name()
            .or(mesh.name())
            .map(str::to_string)
            .unwrap_or_else(|| format!("node {}", node.index()));
        let mut name = base.clone();
        let mut k = 1;
        while !self.names.insert(name.clone()) {
            k += 1;
            name = format!("{base} ({k})");
        }
        let mesh_label = match mesh.name() {
            Some(n) => format!("mesh `{n}`"),
            None => format!("mesh {}", mesh.index()),
        };
        let object = self.scene.add_object(Object {
            name,
            meshing: ObjectMeshing::default(),
            source: Location::file(format!("{}: {mesh_label}", self.file)),
        });
        for (k, prim) in mesh.primitives().enumerate() {
            let label = format!("{}: {mesh_label} primitive {k}", self.file);
            self.primitive(&prim, &label, world, object)?;
        }
        Ok(())
    }

    fn primitive(
        &mut self,
        prim: &::gltf::Primitive,
        label: &str,
        world: &Mat4,
        object: ObjectId,
    ) -> Result<()> {
        let at = Location::file(label);
        let strip = match prim.mode() {
            Mode::Triangles => None,
            Mode::TriangleStrip => Some(false),
            Mode::TriangleFan => Some(true),
            Mode::Points | Mode::Lines | Mode::LineLoop | Mode::LineStrip => {
                self.note("primitives of points or lines skipped", label);
                return Ok(());
            }
        };
        if prim.morph_targets().next().is_some() {
            return Err(Error::invalid(
                at,
                "has morph targets, which twopass does not support",
            ));
        }
        let (positions, normals, uvs, light_uvs, indices) = self.read(prim, &at)?;
        let n = positions.len();
        if let Some(i) = indices.iter().find(|&&i| i as usize >= n) {
            return Err(Error::invalid(
                at,
                format!("index {i} is out of range ({n} vertices)"),
            ));
        }
        let corners: Vec<usize> = if indices.is_empty() {
            (0..n).collect()
        } else {
            indices.iter().map(|&i| i as usize).collect()
        };
        let triangles = triangles(&corners, strip);
        let material = self.material(prim.material(), label)?;
        let normal_matrix = Mat3::from_mat4(*world).inverse().transpose();
        let flip = world.determinant() < 0.0;
        for (t, tri) in triangles.into_iter().enumerate() {
            let tri = if flip { [tri[0], tri[2], tri[1]] } else { tri };
            let at = Location::file(format!("{label} triangle {t}"));
            let corners = tri
                .iter()
                .map(|&i| Corner {
                    position: world.transform_point3(positions[i]),
                    normal: normals
                        .as_ref()
                        .map(|ns| (normal_matrix * ns[i]).normalize_or_zero()),
                    uv: uvs.as_ref().map(|uv| uv[i]),
                    uv1: light_uvs.as_ref().map(|uv| uv[i]),
                })
                .collect();
            self.tally
                .add_face(&mut self.scene, corners, material, object, &at);
        }
        Ok(())
    }

    /// The primitive's positions, normals, UVs, light-map UVs
    /// (`TEXCOORD_1`) and indices (empty when not indexed), each accessor
    /// checked to lie inside its buffer.
    #[allow(clippy::type_complexity)]
    fn read(
        &mut self,
        prim: &::gltf::Primitive,
        at: &Location,
    ) -> Result<(
        Vec<Vec3>,
        Option<Vec<Vec3>>,
        Option<Vec<Vec2>>,
        Option<Vec<Vec2>>,
        Vec<u32>,
    )> {
        let f32s = [DataType::F32];
        let Some(pos) = prim.get(&Semantic::Positions) else {
            return Err(Error::invalid(at.clone(), "has no POSITION attribute"));
        };
        data::check_accessor(&pos, "POSITION", Dimensions::Vec3, &f32s, at)?;
        let n = pos.count();
        let same_count = |acc: &::gltf::Accessor, what: &str| -> Result<()> {
            if acc.count() != n {
                return Err(Error::invalid(
                    at.clone(),
                    format!("{what} has {} elements but POSITION {n}", acc.count()),
                ));
            }
            Ok(())
        };
        let normals = prim.get(&Semantic::Normals);
        if let Some(acc) = &normals {
            data::check_accessor(acc, "NORMAL", Dimensions::Vec3, &f32s, at)?;
            same_count(acc, "NORMAL")?;
        }
        let uv = prim.get(&Semantic::TexCoords(0));
        let uv1 = prim.get(&Semantic::TexCoords(1));
        for (acc, name) in [(&uv, "TEXCOORD_0"), (&uv1, "TEXCOORD_1")] {
            if let Some(acc) = acc {
                let kinds = [DataType::F32, DataType::U8, DataType::U16];
                data::check_accessor(acc, name, Dimensions::Vec2, &kinds, at)?;
                same_count(acc, name)?;
            }
        }
        if let Some(acc) = prim.indices() {
            let kinds = [DataType::U8, DataType::U16, DataType::U32];
            data::check_accessor(&acc, "indices", Dimensions::Scalar, &kinds, at)?;
        }
        let buffers = &self.buffers;
        let reader = prim.reader(|b| buffers.get(b.index()).map(Vec::as_slice));
        let short = || Error::invalid(at.clone(), "an accessor lies outside its buffer");
        let positions: Vec<Vec3> = reader
            .read_positions()
            .ok_or_else(short)?
            .map(Vec3::from)
            .collect();
        let normals = match normals {
            Some(_) => Some(
                reader
                    .read_normals()
                    .ok_or_else(short)?
                    .map(Vec3::from)
                    .collect(),
            ),
            None => None,
        };
        let tex_coords = |set: u32| -> Result<Vec<Vec2>> {
            Ok(reader
                .read_tex_coords(set)
                .ok_or_else(short)?
                .into_f32()
                .map(Vec2::from)
                .collect())
        };
        let uvs = uv.map(|_| tex_coords(0)).transpose()?;
        let light_uvs = uv1.map(|_| tex_coords(1)).transpose()?;
        let indices = match prim.indices() {
            Some(_) => reader
                .read_indices()
                .ok_or_else(short)?
                .into_u32()
                .collect(),
            None => Vec::new(),
        };
        Ok((positions, normals, uvs, light_uvs, indices))
    }

    /// The first perspective camera becomes the default view.
    fn camera(&mut self, cam: ::gltf::Camera, world: &Mat4, label: &str) -> Result<()> {
        if self.camera.is_some() {
            return Ok(());
        }
        let at = format!("{}: {label}", self.file);
        let p = match cam.projection() {
            Projection::Orthographic(_) => {
                self.note(
                    "orthographic cameras skipped (twopass renders pinhole views)",
                    at,
                );
                return Ok(());
            }
            Projection::Perspective(p) => p,
        };
        let eye = world.transform_point3(Vec3::ZERO);
        let forward = world.transform_vector3(-Vec3::Z).normalize_or_zero();
        let up = world.transform_vector3(Vec3::Y).normalize_or_zero();
        let aspect = p
            .aspect_ratio()
            .filter(|a| a.is_finite() && *a > 0.0)
            .unwrap_or(1.0);
        let (width, height) = image_size(aspect);
        let target = eye + forward * eye.length().max(1.0);
        let camera = Camera {
            eye: eye.to_array(),
            target: target.to_array(),
            up: up.to_array(),
            vfov_deg: (p.yfov() as f64).to_degrees() as f32,
            width,
            height,
        };
        camera.validate(&Location::file(at))?;
        self.camera = Some(camera);
        Ok(())
    }

    fn light(&mut self, light: ::gltf::khr_lights_punctual::Light, world: &Mat4, label: &str) {
        let at = format!("{}: {label}", self.file);
        let value = Rgb(light.color()) * (light.intensity() / LUMENS_PER_WATT);
        let name = light
            .name()
            .map(str::to_string)
            .unwrap_or_else(|| format!("light {}", light.index()));
        let position = world.transform_point3(Vec3::ZERO);
        // A light shines down its node's -z.
        let along = world.transform_vector3(-Vec3::Z).normalize_or_zero();
        if light.range().is_some() {
            self.note(
                "light `range` ignored (the falloff stays physical, 1 / d^2)",
                at.clone(),
            );
        }
        let lights = self.scene.lights_mut();
        match light.kind() {
            Kind::Directional => lights.push(Sun {
                direction: -along,
                irradiance: value,
                angular_diameter: 0.0,
            }),
            Kind::Point => lights.push(PointLight {
                name,
                position,
                intensity: value,
                spot: None,
            }),
            Kind::Spot {
                inner_cone_angle,
                outer_cone_angle,
            } => lights.push(PointLight {
                name,
                position,
                intensity: value,
                spot: Some(Spot {
                    direction: along,
                    inner_cone: inner_cone_angle,
                    outer_cone: outer_cone_angle,
                }),
            }),
        }
    }

    /// The scene, once the warnings are written and the result checked.
    fn finish(mut self) -> Result<(Scene, Option<Camera>)> {
        let at = Location::file(&self.path);
        if self.scene.polygons().is_empty() {
            return Err(Error::invalid(
                at,
                "the default scene has no triangles (none, or all degenerate)",
            ));
        }
        for w in self.tally.warnings() {
            self.scene.warn(w);
        }
        for (kind, (n, first)) in std::mem::take(&mut self.notes) {
            let times = if n == 1 {
                String::new()
            } else {
                format!(" ({n} times, first here)")
            };
            self.scene.warn(format!("{first}: {kind}{times}"));
        }
        self.scene.lights().validate(&at)?;
        Ok((self.scene, self.camera))
    }
}

/// Triangles of a TRIANGLES list (`strip` None), a strip (`Some(false)`)
/// or a fan (`Some(true)`), as glTF 2.0 section 3.7.2.1 orders them.
fn triangles(c: &[usize], strip: Option<bool>) -> Vec<Triangle> {
    match strip {
        None => c.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect(),
        Some(false) => (0..c.len().saturating_sub(2))
            .map(|i| {
                if i % 2 == 0 {
                    [c[i], c[i + 1], c[i + 2]]
                } else {
                    [c[i], c[i + 2], c[i + 1]]
                }
            })
            .collect(),
        Some(true) => (0..c.len().saturating_sub(2))
            .map(|i| [c[i + 1], c[i + 2], c[0]])
            .collect(),
    }
}

/// The image size of a camera of this aspect ratio (width / height):
/// [`DEFAULT_LONG_SIDE`] on the long side.
pub fn image_size(aspect: f32) -> (u32, u32) {
    let long = DEFAULT_LONG_SIDE as f32;
    if aspect >= 1.0 {
        (DEFAULT_LONG_SIDE, (long / aspect).round().max(1.0) as u32)
    } else {
        ((long * aspect).round().max(1.0) as u32, DEFAULT_LONG_SIDE)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strips_and_fans_keep_the_first_triangles_winding() {
        let c = [0, 1, 2, 3, 4];
        assert_eq!(triangles(&c, None), vec![[0, 1, 2]]);
        assert_eq!(
            triangles(&c, Some(false)),
            vec![[0, 1, 2], [1, 3, 2], [2, 3, 4]]
        );
        assert_eq!(
            triangles(&c, Some(true)),
            vec![[1, 2, 0], [2, 3, 0], [3, 4, 0]]
        );
        assert!(triangles(&[0, 1], Some(true)).is_empty());
    }

    #[test]
    fn the_long_side_is_512() {
        assert_eq!(image_size(1.0), (512, 512));
        assert_eq!(image_size(16.0 / 9.0), (512, 288));
        assert_eq!(image_size(0.5), (256, 512));
    }
}
