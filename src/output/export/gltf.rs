//! glTF 2.0 writing: a [`Baked`] solution as a JSON document and one binary
//! buffer, packed as GLB or as a `.gltf` with the buffer in a base64 data
//! URI (one self-contained file either way, so the write is atomic).
//!
//! Layout: one node per scene object (named with the object's name, in the
//! mesh's object order; an object without elements is a node without a
//! mesh), then, when asked for and the solution has one, a node holding the
//! scene's camera. Each object's mesh has one primitive per material of
//! [`super::bake`]. Attributes are tightly packed float arrays, each in a
//! buffer view of its own: `POSITION`, `NORMAL`, `COLOR_0` (the exposed,
//! clamped radiance), `_RADIANCE` (unscaled) and, on textured primitives,
//! `TEXCOORD_0`; an illuminance export (`Quantity::Illuminance`) has
//! `COLOR_0` the false colour of each vertex's lux and `_ILLUMINANCE`
//! (float SCALAR) the lux, with the scale in `asset.extras.twopass`
//! (`illuminance`) for a viewer's legend; indices are unsigned 32-bit. Textures are embedded as PNG
//! (re-encoded from the decoded texels, sRGB as glTF wants), sampled
//! bilinearly without mipmaps, as the renderer samples them.

use serde_json::{json, Value};

use super::bake::{Baked, BakedMaterial, BakedPrimitive, BakedTexture};
use super::ExportOptions;
use crate::base::error::{Error, Location, Result};
use crate::output::falsecolor::{ramp, Scale};
use crate::scene::texture::Wrap;
use crate::Solution;
use glam::{Mat3, Quat, Vec3};

/// glTF enums.
const FLOAT: u32 = 5126;
const UNSIGNED_INT: u32 = 5125;
const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;
const LINEAR: u32 = 9729;

/// The glTF JSON document and its binary buffer (padded to 4 bytes), before
/// packing; `document` has no `uri` on its buffer yet.
#[derive(Debug)]
pub struct Document {
    pub json: Value,
    pub bin: Vec<u8>,
}

/// Collects buffer views and accessors into one buffer.
#[derive(Default)]
struct Buffers {
    bin: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

impl Buffers {
    /// Appends `bytes` as a buffer view (4-byte aligned), returning its index.
    fn view(&mut self, bytes: &[u8], target: Option<u32>) -> usize {
        while self.bin.len() % 4 != 0 {
            self.bin.push(0);
        }
        let mut v = json!({
            "buffer": 0,
            "byteOffset": self.bin.len(),
            "byteLength": bytes.len(),
        });
        if let Some(t) = target {
            v["target"] = json!(t);
        }
        self.bin.extend_from_slice(bytes);
        self.views.push(v);
        self.views.len() - 1
    }

    /// A float accessor of `N` components per element (`kind` VEC2/VEC3),
    /// with min and max when `bounds`.
    fn floats<const N: usize>(&mut self, data: &[[f32; N]], kind: &str, bounds: bool) -> usize {
        let bytes: Vec<u8> = data
            .iter()
            .flat_map(|v| v.iter().flat_map(|c| c.to_le_bytes()))
            .collect();
        let view = self.view(&bytes, Some(ARRAY_BUFFER));
        let mut a = json!({
            "bufferView": view,
            "componentType": FLOAT,
            "count": data.len(),
            "type": kind,
        });
        if bounds {
            let mut lo = [f32::INFINITY; N];
            let mut hi = [f32::NEG_INFINITY; N];
            for v in data {
                for c in 0..N {
                    lo[c] = lo[c].min(v[c]);
                    hi[c] = hi[c].max(v[c]);
                }
            }
            a["min"] = json!(lo.to_vec());
            a["max"] = json!(hi.to_vec());
        }
        self.accessors.push(a);
        self.accessors.len() - 1
    }

    /// The triangle index accessor.
    fn indices(&mut self, tris: &[[u32; 3]]) -> usize {
        let bytes: Vec<u8> = tris
            .iter()
            .flat_map(|t| t.iter().flat_map(|i| i.to_le_bytes()))
            .collect();
        let view = self.view(&bytes, Some(ELEMENT_ARRAY_BUFFER));
        self.accessors.push(json!({
            "bufferView": view,
            "componentType": UNSIGNED_INT,
            "count": tris.len() * 3,
            "type": "SCALAR",
        }));
        self.accessors.len() - 1
    }
}

/// One light-map page's images, PNG-encoded: the lit image (the base
/// colour times the baked light, what `KHR_materials_unlit` shows) and the
/// light map itself (what engines multiply by their albedo).
#[derive(Debug, Clone)]
pub struct PagePngs {
    pub lit: Vec<u8>,
    pub light_map: Vec<u8>,
}

/// The light-map pages' textures once in the document: per page the
/// material of its untextured primitives and the light map's texture.
struct PageMaterials {
    materials: Vec<usize>,
    light_maps: Vec<usize>,
}

/// The document of `baked` (from `solution`, for its camera) under
/// `options`; with `lux`, an illuminance export on that scale.
pub(super) fn document(
    solution: &Solution,
    baked: &Baked,
    options: &ExportOptions,
    lux: Option<Scale>,
) -> Result<Document> {
    document_all(solution, baked, options, &[], lux)
}

/// As [`document`], with light-map `pages` (empty: none): primitives with
/// `uv1` get `TEXCOORD_1`, untextured ones the page's lit image as their
/// unlit base colour (on `TEXCOORD_0`, which holds the same UVs there), and every light-mapped material names
/// its page's light map in `extras.twopass_light_map` (docs/export.md).
pub fn document_lit(
    solution: &Solution,
    baked: &Baked,
    options: &ExportOptions,
    pages: &[PagePngs],
) -> Result<Document> {
    document_all(solution, baked, options, pages, None)
}

fn document_all(
    solution: &Solution,
    baked: &Baked,
    options: &ExportOptions,
    pages: &[PagePngs],
    lux: Option<Scale>,
) -> Result<Document> {
    let scale = options.scale();
    let mut buf = Buffers::default();
    // Materials: 0 is the shared untextured one; textured ones follow.
    let mut materials = vec![unlit_material("twopass baked radiance", [1.0; 3], None)];
    let (mut images, mut textures, mut samplers) = texture_arrays(&baked.textures, &mut buf)?;
    let lit = page_arrays(
        pages,
        &mut buf,
        (&mut images, &mut textures, &mut samplers),
        &mut materials,
    );
    let mut meshes = Vec::new();
    let mut nodes = Vec::new();
    for obj in &baked.objects {
        let mut node = json!({ "name": obj.name });
        if !obj.primitives.is_empty() {
            let prims: Vec<Value> = obj
                .primitives
                .iter()
                .map(|p| primitive(p, (scale, lux), &mut buf, &mut materials, &lit))
                .collect();
            node["mesh"] = json!(meshes.len());
            meshes.push(json!({ "name": obj.name, "primitives": prims }));
        }
        nodes.push(node);
    }
    let mut cameras = Vec::new();
    if let (true, Some(c)) = (options.camera, solution.camera()) {
        let (node, camera) = camera_node(c, solution.mesh().diagonal());
        let mut node = node;
        node["camera"] = json!(0);
        nodes.push(node);
        cameras.push(camera);
    }
    while buf.bin.len() % 4 != 0 {
        buf.bin.push(0);
    }
    let mut json = json!({
        "asset": {
            "version": "2.0",
            "generator": concat!("twopass ", env!("CARGO_PKG_VERSION")),
            "extras": {
                "twopass": {
                    "exposure_stops": options.exposure,
                    "exposure_scale": scale,
                    "COLOR_0": "clamp(radiance * exposure_scale, 0, 1), linear",
                    "_RADIANCE": "outgoing diffuse radiance, unscaled, W sr^-1 m^-2 (textured primitives: the irradiance part, times baseColorFactor x texture)",
                },
            },
        },
        "extensionsUsed": ["KHR_materials_unlit"],
        "scene": 0,
        "scenes": [{ "name": "twopass solution", "nodes": (0..nodes.len()).collect::<Vec<_>>() }],
        "nodes": nodes,
        "materials": materials,
        "buffers": [{ "byteLength": buf.bin.len() }],
    });
    if let Some(s) = lux {
        json["asset"]["extras"]["twopass"]["illuminance"] = json!({
            "unit": "lux",
            "scale_max": s.max(),
            "scale_decades": s.decades(),
            "ramp": "viridis",
            "COLOR_0": "viridis(t) sRGB-decoded to linear, t = lux / scale_max (linear scale: scale_decades null) or 1 + log10(lux / scale_max) / scale_decades, clamped to [0, 1]",
            "_ILLUMINANCE": "illuminance on the surface at the vertex, lux (683 lm/W x BT.709 luminance of the irradiance)",
        });
    }
    let put = |json: &mut Value, key: &str, v: Vec<Value>| {
        if !v.is_empty() {
            json[key] = Value::Array(v);
        }
    };
    put(&mut json, "meshes", meshes);
    put(&mut json, "cameras", cameras);
    put(&mut json, "images", images);
    put(&mut json, "textures", textures);
    put(&mut json, "samplers", samplers);
    put(&mut json, "bufferViews", std::mem::take(&mut buf.views));
    put(&mut json, "accessors", std::mem::take(&mut buf.accessors));
    Ok(Document { json, bin: buf.bin })
}

/// An unlit material of base colour `kd`, with texture `texture` if any.
fn unlit_material(name: &str, kd: [f32; 3], texture: Option<usize>) -> Value {
    let mut pbr = json!({
        "baseColorFactor": [kd[0], kd[1], kd[2], 1.0],
        "metallicFactor": 0.0,
        "roughnessFactor": 1.0,
    });
    if let Some(t) = texture {
        pbr["baseColorTexture"] = json!({ "index": t });
    }
    json!({
        "name": name,
        "pbrMetallicRoughness": pbr,
        "extensions": { "KHR_materials_unlit": {} },
    })
}

/// One primitive's attributes and indices into `buf`, and its material
/// (added to `materials` if textured).
fn primitive(
    p: &BakedPrimitive,
    (scale, lux): (f32, Option<Scale>),
    buf: &mut Buffers,
    materials: &mut Vec<Value>,
    lit: &PageMaterials,
) -> Value {
    let colour: Vec<[f32; 3]> = match lux {
        Some(s) => p.illuminance.iter().map(|&e| false_colour(&s, e)).collect(),
        None => p
            .radiance
            .iter()
            .map(|l| l.map(|v| (v * scale).clamp(0.0, 1.0)))
            .collect(),
    };
    let mut attributes = json!({
        "POSITION": buf.floats(&p.positions, "VEC3", true),
        "NORMAL": buf.floats(&p.normals, "VEC3", false),
        "COLOR_0": buf.floats(&colour, "VEC3", false),
        "_RADIANCE": buf.floats(&p.radiance, "VEC3", false),
    });
    if lux.is_some() {
        let e: Vec<[f32; 1]> = p.illuminance.iter().map(|&e| [e]).collect();
        attributes["_ILLUMINANCE"] = json!(buf.floats(&e, "SCALAR", false));
    }
    let page = p.page.filter(|_| !p.uv1.is_empty()).map(|g| g as usize);
    if page.is_some() {
        attributes["TEXCOORD_1"] = json!(buf.floats(&p.uv1, "VEC2", false));
    }
    let material = match (&p.material, page) {
        (BakedMaterial::Untextured, Some(g)) => {
            // TEXCOORD_1 needs a TEXCOORD_0: untextured, it is the same
            // accessor, and the lit image reads it. No COLOR_0: glTF
            // multiplies the base colour by it, and the lit image already
            // holds the light (three.js's GLTFLoader showed L x L with it,
            // tests/lightmap_browser.rs).
            attributes["TEXCOORD_0"] = attributes["TEXCOORD_1"].clone();
            if let Some(a) = attributes.as_object_mut() {
                a.remove("COLOR_0");
            }
            lit.materials[g]
        }
        (BakedMaterial::Untextured, None) => 0,
        (BakedMaterial::Textured { name, kd, texture }, _) => {
            attributes["TEXCOORD_0"] = json!(buf.floats(&p.uvs, "VEC2", false));
            let kd = kd.0.map(|v| v.clamp(0.0, 1.0));
            let mut m = unlit_material(name, kd, Some(*texture));
            if let Some(g) = page {
                m["extras"] = light_map_extras(lit.light_maps[g]);
            }
            materials.push(m);
            materials.len() - 1
        }
    };
    json!({
        "attributes": attributes,
        "indices": buf.indices(&p.indices),
        "material": material,
        "mode": 4,
    })
}

/// The linear `COLOR_0` of `lux` on `scale`: the ramp's sRGB colour
/// decoded.
pub fn false_colour(scale: &Scale, lux: f32) -> [f32; 3] {
    ramp(scale.fraction(lux as f64)).map(|c| crate::base::color::srgb_to_linear(c as f32 / 255.0))
}

/// The light map's reference in a material's extras.
fn light_map_extras(texture: usize) -> Value {
    json!({ "twopass_light_map": {
        "index": texture,
        "texCoord": 1,
        "meaning": "irradiance / pi per unit albedo (L / kd), x exposure_scale, sRGB-encoded, clamped",
    }})
}

/// Each page's two images (buffer views), textures (one clamped linear
/// sampler) and the unlit material of its untextured primitives.
fn page_arrays(
    pages: &[PagePngs],
    buf: &mut Buffers,
    (images, textures, samplers): (&mut Vec<Value>, &mut Vec<Value>, &mut Vec<Value>),
    materials: &mut Vec<Value>,
) -> PageMaterials {
    let mut out = PageMaterials {
        materials: vec![],
        light_maps: vec![],
    };
    if pages.is_empty() {
        return out;
    }
    const CLAMP: u32 = 33071;
    let sampler = samplers.len();
    samplers.push(json!({
        "magFilter": LINEAR,
        "minFilter": LINEAR,
        "wrapS": CLAMP,
        "wrapT": CLAMP,
    }));
    for (g, page) in pages.iter().enumerate() {
        let mut texture = |png: &[u8], name: String| {
            let view = buf.view(png, None);
            images.push(json!({ "name": name, "bufferView": view, "mimeType": "image/png" }));
            textures.push(json!({ "sampler": sampler, "source": images.len() - 1 }));
            textures.len() - 1
        };
        let lit = texture(&page.lit, format!("twopass lit {g}"));
        let light_map = texture(&page.light_map, format!("twopass light map {g}"));
        let mut m = unlit_material(&format!("twopass light-mapped {g}"), [1.0; 3], None);
        m["pbrMetallicRoughness"]["baseColorTexture"] = json!({ "index": lit, "texCoord": 0 });
        m["extras"] = light_map_extras(light_map);
        materials.push(m);
        out.materials.push(materials.len() - 1);
        out.light_maps.push(light_map);
    }
    out
}

/// The node and the perspective camera of the scene's camera: glTF cameras
/// look down their local -Z with +Y up.
fn camera_node(c: &crate::Camera, diagonal: f32) -> (Value, Value) {
    let v = c.view();
    let basis = Mat3::from_cols(v.right, v.up, -v.forward);
    let q = Quat::from_mat3(&basis).normalize();
    let node = json!({
        "name": "twopass camera",
        "translation": Vec3::from(c.eye).to_array(),
        "rotation": q.to_array(),
    });
    let camera = json!({
        "name": "twopass camera",
        "type": "perspective",
        "perspective": {
            "yfov": c.vfov_deg.to_radians(),
            "aspectRatio": c.width as f32 / c.height as f32,
            "znear": (diagonal * 1e-4).max(1e-6),
        },
    });
    (node, camera)
}

/// The images (PNG in buffer views), textures and samplers.
fn texture_arrays(
    textures: &[BakedTexture],
    buf: &mut Buffers,
) -> Result<(Vec<Value>, Vec<Value>, Vec<Value>)> {
    let wrap = |w: Wrap| match w {
        Wrap::Repeat => 10497,
        Wrap::Clamp => 33071,
        Wrap::Mirror => 33648,
    };
    let (mut images, mut texs, mut samplers) = (vec![], vec![], vec![]);
    for (i, t) in textures.iter().enumerate() {
        let png = encode_png(t)?;
        let view = buf.view(&png, None);
        // The image's file name (not the solving machine's full path).
        let name = t.texture.source().name();
        let name = std::path::Path::new(&name)
            .file_name()
            .map_or(name.clone(), |f| f.to_string_lossy().into_owned());
        images.push(json!({ "name": name, "bufferView": view, "mimeType": "image/png" }));
        samplers.push(json!({
            "magFilter": LINEAR,
            "minFilter": LINEAR,
            "wrapS": wrap(t.wrap[0]),
            "wrapT": wrap(t.wrap[1]),
        }));
        texs.push(json!({ "sampler": i, "source": i }));
    }
    Ok((images, texs, samplers))
}

/// The texture's texels as an sRGB-encoded 8-bit PNG (exact for the sRGB
/// colour maps the loaders make: each code decodes and encodes back to
/// itself).
fn encode_png(t: &BakedTexture) -> Result<Vec<u8>> {
    use image::ImageEncoder;
    let tex = &t.texture;
    let (w, h) = (tex.width(), tex.height());
    let mut rgb = Vec::with_capacity(3 * (w * h) as usize);
    for y in 0..h {
        for x in 0..w {
            let l = tex.texel(x, y);
            rgb.extend(l.0.map(|v| (crate::base::color::srgb_encode(v) * 255.0 + 0.5) as u8));
        }
    }
    let mut out = Vec::new();
    image::codecs::png::PngEncoder::new(&mut out)
        .write_image(&rgb, w, h, image::ExtendedColorType::Rgb8)
        .map_err(|e| {
            Error::invalid(
                Location::file(tex.source().name()),
                format!("cannot encode the texture as PNG: {e}"),
            )
        })?;
    Ok(out)
}

/// Packs a document as GLB: header, JSON chunk (space-padded), BIN chunk;
/// an error past GLB's 4 GiB (32-bit lengths).
pub fn pack_glb(doc: &Document) -> Result<Vec<u8>> {
    let mut json = serde_json::to_vec(&doc.json).expect("a JSON value serialises");
    while json.len() % 4 != 0 {
        json.push(b' ');
    }
    let total = 12
        + 8
        + json.len()
        + if doc.bin.is_empty() {
            0
        } else {
            8 + doc.bin.len()
        };
    if total > u32::MAX as usize {
        return Err(Error::invalid(
            Location::file("the GLB"),
            format!(
                "{:.1} GB is beyond GLB's 4 GiB limit; use larger elements",
                total as f64 / 1e9
            ),
        ));
    }
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    if !doc.bin.is_empty() {
        out.extend_from_slice(&(doc.bin.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&doc.bin);
    }
    Ok(out)
}

/// The document as `.gltf` JSON with its buffer in a base64 data URI.
pub(super) fn pack_gltf(doc: &Document) -> Vec<u8> {
    let mut json = doc.json.clone();
    if doc.bin.is_empty() {
        json.as_object_mut().map(|o| o.remove("buffers"));
    } else {
        json["buffers"][0]["uri"] = json!(format!(
            "data:application/octet-stream;base64,{}",
            base64(&doc.bin)
        ));
    }
    serde_json::to_vec_pretty(&json).expect("a JSON value serialises")
}

/// Standard base64 (RFC 4648, with padding).
fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (b[0] as u32) << 16 | (b[1] as u32) << 8 | b[2] as u32;
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(ALPHABET[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// RFC 4648's test vectors.
    #[test]
    fn base64_matches_rfc_4648() {
        for (i, o) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(i.as_bytes()), o);
        }
    }
}
