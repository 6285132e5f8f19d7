//! Sensor points: Radiance's and Honeybee's `.pts` lines `x y z dx dy dz`
//! (position, and the direction the sensor faces), `#` comments and
//! blank lines ignored, and the EN 12464-1 work-plane grid.

use std::path::Path;

use serde::Serialize;

use crate::base::error::{Error, Location, Result};
use crate::base::math::Vec3;
use crate::mesh::Mesh;

/// A sensor: where it is and the unit direction it faces.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Sensor {
    pub position: Vec3,
    pub direction: Vec3,
}

/// Parses a points file; every error names `path` and the line. A
/// direction is normalised; a zero or non-finite one is refused.
pub fn parse_points(text: &str, path: &Path) -> Result<Vec<Sensor>> {
    let mut out = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let at = || Location::line(path, i + 1);
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split_whitespace().collect();
        if fields.len() != 6 {
            return Err(Error::parse(
                at(),
                format!(
                    "a sensor is six numbers `x y z dx dy dz`, this line has {}",
                    fields.len()
                ),
            ));
        }
        let mut v = [0f32; 6];
        for (k, f) in fields.iter().enumerate() {
            match f.parse::<f32>() {
                Ok(x) if x.is_finite() => v[k] = x,
                _ => return Err(Error::parse(at(), format!("`{f}` is not a finite number"))),
            }
        }
        let d = Vec3::new(v[3], v[4], v[5]);
        let len = d.length();
        if !(len.is_finite() && len > 1e-12) {
            return Err(Error::invalid(
                at(),
                "the sensor's direction has zero length",
            ));
        }
        out.push(Sensor {
            position: Vec3::new(v[0], v[1], v[2]),
            direction: d / len,
        });
    }
    Ok(out)
}

/// The EN 12464-1 (Annex A, 2011; 2021 5.2.3) calculation grid over the
/// floor at `height` (scene units) above it, facing up: grid spacing
/// `p = 0.2 x 5^log10(d)` m, `d` the longer side of the area, cells at
/// most `p` wide with a sensor at each centre, inside a border of 0.5 m
/// from the walls (the standard's wall band; a quarter of the shorter
/// side where the room is smaller than 2 m). The floor is the mesh's
/// bounding box seen from above (+Y up), its lowest y the floor level;
/// lengths through the scene's `[units]`.
pub fn workplane_grid(mesh: &Mesh, height: f32) -> Result<Vec<Sensor>> {
    let ps = mesh.positions();
    if ps.is_empty() || !height.is_finite() {
        return Err(Error::setting(
            "workplane",
            height,
            "needs a finite height and a scene with surfaces",
        ));
    }
    let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    for &p in ps {
        lo = lo.min(p);
        hi = hi.max(p);
    }
    let m = mesh.units().length.metres();
    let size = [(hi.x - lo.x) as f64 * m, (hi.z - lo.z) as f64 * m];
    let border = 0.5f64.min(0.25 * size[0].min(size[1]));
    let area = [size[0] - 2.0 * border, size[1] - 2.0 * border];
    let d = area[0].max(area[1]);
    if d <= 0.0 {
        return Err(Error::setting("workplane", height, "the floor has no area"));
    }
    let p = 0.2 * 5f64.powf(d.log10());
    let n = [(area[0] / p).ceil().max(1.0), (area[1] / p).ceil().max(1.0)];
    let y = lo.y + height;
    let mut out = Vec::with_capacity((n[0] * n[1]) as usize);
    for j in 0..n[1] as usize {
        for i in 0..n[0] as usize {
            let x = border + (i as f64 + 0.5) * area[0] / n[0];
            let z = border + (j as f64 + 0.5) * area[1] / n[1];
            out.push(Sensor {
                position: Vec3::new(lo.x + (x / m) as f32, y, lo.z + (z / m) as f32),
                direction: Vec3::Y,
            });
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_with_comments_blank_lines_and_bad_lines() {
        let t = "# grid\n1 2 3 0 0 2\n\n4 5 6 0 1 0 # on the desk\n";
        let s = parse_points(t, Path::new("g.pts")).unwrap();
        assert_eq!(s.len(), 2);
        assert_eq!(s[0].direction, Vec3::Z);
        assert_eq!(s[1].position, Vec3::new(4.0, 5.0, 6.0));
        let cases = [
            ("1 2 3 0 0\n", "g.pts:1", "has 5"),
            ("\n1 2 3 0 0 0\n", "g.pts:2", "zero length"),
            ("1 2 x 0 0 1\n", "g.pts:1", "`x`"),
            ("1 2 3 0 0 nan\n", "g.pts:1", "nan"),
        ];
        for (t, at, why) in cases {
            let e = parse_points(t, Path::new("g.pts")).unwrap_err().to_string();
            assert!(e.contains(at) && e.contains(why), "{e}");
        }
    }
}
