//! PLY writing: binary little-endian, one vertex list and one face list for
//! the whole scene (objects one after another, each named in a `comment
//! object NAME vertices FIRST COUNT faces FIRST COUNT` header line, since
//! PLY has no groups).
//!
//! Vertex: `float x y z nx ny nz`, `uchar red green blue` (the radiance
//! times 2^exposure, sRGB-encoded as `twopass render`'s PNG output is:
//! `Image::to_srgb8`), and `float radiance_r radiance_g radiance_b` (the
//! unscaled radiance L = B / pi); an illuminance export has the colours of
//! each vertex's lux on the false-colour scale (sRGB, as the ramp is) and
//! `float illuminance` (lux) after them. Face: `list uchar int vertex_indices`,
//! triangles wound counter-clockwise about their surface's normal.

use super::bake::Baked;
use super::ExportOptions;
use crate::output::falsecolor::{ramp, Scale};

/// The PLY bytes of `baked` (baked untextured); with `lux`, an
/// illuminance export on that scale.
pub(super) fn encode(baked: &Baked, options: &ExportOptions, lux: Option<Scale>) -> Vec<u8> {
    let scale = options.scale();
    let (nv, nf) = (baked.n_vertices(), baked.n_triangles());
    let mut header = String::from("ply\nformat binary_little_endian 1.0\n");
    header += &format!("comment twopass {} export\n", env!("CARGO_PKG_VERSION"));
    header += &format!(
        "comment red green blue: sRGB of radiance x {scale} (exposure {} stops); radiance_*: W sr^-1 m^-2\n",
        options.exposure
    );
    let (mut v0, mut f0) = (0, 0);
    for o in &baked.objects {
        let v: usize = o.primitives.iter().map(|p| p.positions.len()).sum();
        let f: usize = o.primitives.iter().map(|p| p.indices.len()).sum();
        // A comment is one line: keep names on it.
        let name = o.name.replace(['\n', '\r'], " ");
        header += &format!("comment object {name} vertices {v0} {v} faces {f0} {f}\n");
        v0 += v;
        f0 += f;
    }
    header += &format!("element vertex {nv}\n");
    for p in ["x", "y", "z", "nx", "ny", "nz"] {
        header += &format!("property float {p}\n");
    }
    for p in ["red", "green", "blue"] {
        header += &format!("property uchar {p}\n");
    }
    for p in ["radiance_r", "radiance_g", "radiance_b"] {
        header += &format!("property float {p}\n");
    }
    if let Some(s) = &lux {
        header = header.replace(
            "comment red green blue: sRGB of radiance",
            &format!(
                "comment red green blue: viridis of illuminance (lux) on a scale to {} lux{}, not sRGB of radiance",
                s.max(),
                s.decades().map_or(String::new(), |d| format!(" over {d} decades"))
            ),
        );
        header += "property float illuminance\n";
    }
    header += &format!("element face {nf}\nproperty list uchar int vertex_indices\nend_header\n");
    let mut out = header.into_bytes();
    out.reserve(nv * 39 + nf * 13);
    for p in baked.primitives() {
        for i in 0..p.positions.len() {
            for c in p.positions[i].iter().chain(&p.normals[i]) {
                out.extend_from_slice(&c.to_le_bytes());
            }
            match &lux {
                Some(s) => out.extend(ramp(s.fraction(p.illuminance[i] as f64))),
                None => {
                    for c in p.radiance[i] {
                        out.push((crate::base::color::srgb_encode(c * scale) * 255.0 + 0.5) as u8);
                    }
                }
            }
            for c in p.radiance[i] {
                out.extend_from_slice(&c.to_le_bytes());
            }
            if lux.is_some() {
                out.extend_from_slice(&p.illuminance[i].to_le_bytes());
            }
        }
    }
    let mut base = 0u32;
    for p in baked.primitives() {
        for t in &p.indices {
            out.push(3);
            for &i in t {
                out.extend_from_slice(&((base + i) as i32).to_le_bytes());
            }
        }
        base += p.positions.len() as u32;
    }
    out
}
