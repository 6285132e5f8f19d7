//! Readers for tests/export.rs, independent of the writers in
//! `twopass::output::export`: glTF through the `gltf` crate, PLY parsed here by
//! hand from its header, and the expectations of the documented baking rule
//! computed straight from the solution's mesh.
#![allow(dead_code)]

use std::collections::{HashMap, HashSet};

use twopass::Solution;

/// One primitive as the `gltf` crate reads it.
pub struct Prim {
    pub positions: Vec<[f32; 3]>,
    pub normals: Vec<[f32; 3]>,
    pub colours: Vec<[f32; 3]>,
    pub radiance: Vec<[f32; 3]>,
    /// `_ILLUMINANCE` (float SCALAR, lux), when the export has it.
    pub illuminance: Option<Vec<f32>>,
    pub uvs: Option<Vec<[f32; 2]>>,
    pub triangles: Vec<[u32; 3]>,
    /// The material's base colour factor (RGB) and texture index, and
    /// whether it is unlit.
    pub base_colour: [f32; 3],
    pub texture: Option<usize>,
    pub unlit: bool,
}

/// One node: its name and its mesh's primitives.
pub struct Node {
    pub name: String,
    pub prims: Vec<Prim>,
}

/// Reads a GLB: the document, its binary chunk and its nodes.
pub fn read_glb(bytes: &[u8]) -> (gltf::Document, Vec<u8>, Vec<Node>) {
    let g = gltf::Gltf::from_slice(bytes).expect("the gltf crate reads the export");
    let blob = g.blob.clone().expect("a GLB with a BIN chunk");
    // The raw JSON chunk, for what the crate does not expose (unlit).
    let len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let raw: serde_json::Value = serde_json::from_slice(&bytes[20..20 + len]).unwrap();
    let nodes = g
        .document
        .nodes()
        .map(|n| Node {
            name: n.name().expect("named nodes").to_string(),
            prims: n
                .mesh()
                .map(|m| m.primitives().map(|p| read_prim(&p, &blob, &raw)).collect())
                .unwrap_or_default(),
        })
        .collect();
    (g.document, blob, nodes)
}

fn read_prim(p: &gltf::Primitive, blob: &[u8], raw: &serde_json::Value) -> Prim {
    assert_eq!(p.mode(), gltf::mesh::Mode::Triangles);
    let r = p.reader(|_| Some(blob));
    let radiance_acc = p
        .get(&gltf::Semantic::Extras("RADIANCE".into()))
        .expect("a _RADIANCE attribute");
    assert_eq!(radiance_acc.data_type(), gltf::accessor::DataType::F32);
    assert_eq!(radiance_acc.dimensions(), gltf::accessor::Dimensions::Vec3);
    let radiance: Vec<[f32; 3]> = gltf::accessor::Iter::new(radiance_acc, |_| Some(blob))
        .expect("readable")
        .collect();
    let illuminance = p
        .get(&gltf::Semantic::Extras("ILLUMINANCE".into()))
        .map(|a| {
            assert_eq!(a.data_type(), gltf::accessor::DataType::F32);
            assert_eq!(a.dimensions(), gltf::accessor::Dimensions::Scalar);
            gltf::accessor::Iter::<f32>::new(a, |_| Some(blob))
                .expect("readable")
                .collect()
        });
    let indices: Vec<u32> = r.read_indices().expect("indexed").into_u32().collect();
    assert_eq!(indices.len() % 3, 0);
    let m = p.material();
    let pbr = m.pbr_metallic_roughness();
    let f = pbr.base_color_factor();
    Prim {
        positions: r.read_positions().expect("POSITION").collect(),
        normals: r.read_normals().expect("NORMAL").collect(),
        colours: match r.read_colors(0).expect("COLOR_0") {
            gltf::mesh::util::ReadColors::RgbF32(c) => c.collect(),
            _ => panic!("COLOR_0 must be float VEC3"),
        },
        radiance,
        illuminance,
        uvs: r.read_tex_coords(0).map(|t| t.into_f32().collect()),
        triangles: indices.chunks(3).map(|t| [t[0], t[1], t[2]]).collect(),
        base_colour: [f[0], f[1], f[2]],
        texture: pbr.base_color_texture().map(|t| t.texture().index()),
        unlit: m
            .index()
            .is_some_and(|i| raw["materials"][i]["extensions"]["KHR_materials_unlit"].is_object()),
    }
}

/// A PLY file as parsed here: vertices, faces, the header's object ranges.
pub struct Ply {
    pub positions: Vec<[f32; 3]>,
    pub normals: Vec<[f32; 3]>,
    pub rgb: Vec<[u8; 3]>,
    pub radiance: Vec<[f32; 3]>,
    pub faces: Vec<Vec<i32>>,
    /// (name, first vertex, vertex count, first face, face count).
    pub objects: Vec<(String, usize, usize, usize, usize)>,
}

/// Parses binary little-endian PLY with exactly the vertex layout the
/// export documents (checked against the header).
pub fn read_ply(bytes: &[u8]) -> Ply {
    let end = b"end_header\n";
    let at = bytes
        .windows(end.len())
        .position(|w| w == end)
        .expect("a header");
    let header = std::str::from_utf8(&bytes[..at]).unwrap();
    let mut lines = header.lines();
    assert_eq!(lines.next(), Some("ply"));
    assert_eq!(lines.next(), Some("format binary_little_endian 1.0"));
    let (mut nv, mut nf) = (0, 0);
    let mut props = Vec::new();
    let mut objects = Vec::new();
    for l in lines {
        let w: Vec<&str> = l.split_whitespace().collect();
        match w.as_slice() {
            ["element", "vertex", n] => nv = n.parse().unwrap(),
            ["element", "face", n] => nf = n.parse().unwrap(),
            ["property", "list", "uchar", "int", "vertex_indices"] => {}
            ["property", t, name] => props.push(format!("{t} {name}")),
            ["comment", "object", rest @ ..] => {
                let n = rest.len();
                assert_eq!(rest[n - 6], "vertices");
                assert_eq!(rest[n - 3], "faces");
                let num = |k: usize| rest[k].parse::<usize>().unwrap();
                objects.push((
                    rest[..n - 6].join(" "),
                    num(n - 5),
                    num(n - 4),
                    num(n - 2),
                    num(n - 1),
                ));
            }
            _ => {}
        }
    }
    let want: Vec<String> = [
        "float x",
        "float y",
        "float z",
        "float nx",
        "float ny",
        "float nz",
        "uchar red",
        "uchar green",
        "uchar blue",
        "float radiance_r",
        "float radiance_g",
        "float radiance_b",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    assert_eq!(props, want);
    let mut pos = at + end.len();
    let f32s = |bytes: &[u8], pos: &mut usize, n: usize| -> Vec<f32> {
        let v = (0..n)
            .map(|k| f32::from_le_bytes(bytes[*pos + 4 * k..*pos + 4 * k + 4].try_into().unwrap()))
            .collect();
        *pos += 4 * n;
        v
    };
    let mut ply = Ply {
        positions: vec![],
        normals: vec![],
        rgb: vec![],
        radiance: vec![],
        faces: vec![],
        objects,
    };
    for _ in 0..nv {
        let a = f32s(bytes, &mut pos, 6);
        ply.positions.push([a[0], a[1], a[2]]);
        ply.normals.push([a[3], a[4], a[5]]);
        ply.rgb.push([bytes[pos], bytes[pos + 1], bytes[pos + 2]]);
        pos += 3;
        let r = f32s(bytes, &mut pos, 3);
        ply.radiance.push([r[0], r[1], r[2]]);
    }
    for _ in 0..nf {
        let n = bytes[pos] as usize;
        pos += 1;
        let f = (0..n)
            .map(|k| i32::from_le_bytes(bytes[pos + 4 * k..pos + 4 * k + 4].try_into().unwrap()))
            .collect();
        pos += 4 * n;
        ply.faces.push(f);
    }
    assert_eq!(pos, bytes.len(), "nothing after the faces");
    ply
}

/// Whether element `e` is baked textured: it has UVs and is not the front
/// of an emitter (docs/export.md).
pub fn baked_textured(s: &Solution, e: usize) -> bool {
    let m = s.mesh();
    let front_emitter = m.material_of(e).is_emitter() && !m.surface_of(e).is_back;
    m.element_uvs(e).is_some() && !front_emitter
}

/// The documented counts: vertices are the distinct (object, textured,
/// mesh vertex, UV) over the elements' corners (UV only where textured),
/// triangles the sum of corners - 2.
pub fn expected_counts(s: &Solution, textures: bool) -> (usize, usize) {
    let m = s.mesh();
    let mut seen = HashSet::new();
    let mut tris = 0;
    for (e, el) in m.elements().iter().enumerate() {
        let obj = m.surface_of(e).object.0;
        let tex = textures && baked_textured(s, e);
        let key_mat = if tex {
            m.surface_of(e).material.0 as i64
        } else {
            -1
        };
        for (k, &v) in el.vertex_ids().iter().enumerate() {
            let uv = if tex {
                let u = m.element_uvs(e).unwrap()[k];
                [u.x.to_bits(), u.y.to_bits()]
            } else {
                [0, 0]
            };
            seen.insert((obj, key_mat, v, uv));
        }
        tris += el.n_vertices() - 2;
    }
    (seen.len(), tris)
}

/// The mesh's element corners by object and exact position: (surface
/// normal, element, corner, vertex) of each.
pub type Corners = HashMap<(u32, [u32; 3]), Vec<([f32; 3], usize, usize, u32)>>;

pub fn corners(s: &Solution) -> Corners {
    let m = s.mesh();
    let mut map: Corners = HashMap::new();
    for (e, el) in m.elements().iter().enumerate() {
        let surf = m.surface_of(e);
        for (k, &v) in el.vertex_ids().iter().enumerate() {
            let p = m.positions()[v as usize].to_array().map(f32::to_bits);
            map.entry((surf.object.0, p))
                .or_default()
                .push((surf.normal.to_array(), e, k, v));
        }
    }
    map
}

pub fn sub(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
pub fn cross(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
pub fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
pub fn unit(a: [f32; 3]) -> [f32; 3] {
    let l = dot(a, a).sqrt();
    [a[0] / l, a[1] / l, a[2] / l]
}

/// The triangle's geometric normal (right-hand rule on its winding).
pub fn facing(p: &[[f32; 3]], t: [u32; 3]) -> [f32; 3] {
    let (a, b, c) = (p[t[0] as usize], p[t[1] as usize], p[t[2] as usize]);
    unit(cross(sub(b, a), sub(c, a)))
}

/// Relative closeness (float precision).
pub fn close(a: f32, b: f32, rel: f32) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs()) + 1e-30
}

/// Finds the mesh corner of object `obj` at `p` on a surface facing `n`
/// (and, when given, with that UV): (element, corner, vertex).
pub fn corner_of(
    s: &Solution,
    map: &Corners,
    obj: u32,
    p: [f32; 3],
    n: [f32; 3],
    uv: Option<[f32; 2]>,
) -> Vec<(usize, usize, u32)> {
    map.get(&(obj, p.map(f32::to_bits)))
        .into_iter()
        .flatten()
        .filter(|c| dot(c.0, n) > 0.99)
        .filter(|c| {
            uv.is_none_or(|uv| {
                let u = s.mesh().element_uvs(c.1).unwrap()[c.2];
                u.x == uv[0] && u.y == uv[1]
            })
        })
        .map(|c| (c.1, c.2, c.3))
        .collect()
}

/// Standard base64 decoding (RFC 4648), for the .gltf's data URI.
pub fn decode_base64(s: &str) -> Vec<u8> {
    let val = |c: u8| match c {
        b'A'..=b'Z' => c - b'A',
        b'a'..=b'z' => c - b'a' + 26,
        b'0'..=b'9' => c - b'0' + 52,
        b'+' => 62,
        b'/' => 63,
        _ => panic!("not base64: {c}"),
    } as u32;
    let mut out = Vec::new();
    for q in s.as_bytes().chunks(4) {
        let pad = q.iter().filter(|&&c| c == b'=').count();
        let n = q
            .iter()
            .fold(0u32, |n, &c| n << 6 | if c == b'=' { 0 } else { val(c) });
        let bytes = [(n >> 16) as u8, (n >> 8) as u8, n as u8];
        out.extend_from_slice(&bytes[..3 - pad]);
    }
    out
}
