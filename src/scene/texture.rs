//! Textures: reflectance images looked up by UV (`map_Kd` in MTL,
//! `baseColorTexture` in glTF).
//!
//! Texels are kept as the file stores them (8-bit, sRGB-encoded for colour
//! maps, as both formats say) and decoded to linear on lookup through a
//! 256-entry table, so a scene of many 1k textures costs 3 bytes a texel.
//! A map is serialised as its source (a path, or the encoded bytes of an
//! image embedded in a glTF) and decoded again when a solution is read.
//!
//! UV conventions are OpenGL's and glTF's after the loaders have flipped
//! them: (0, 0) is the image's top-left texel, v grows downwards. The OBJ
//! loader turns `vt` (v up) into this by v -> 1 - v.

use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};

use serde::{Deserialize, Serialize};

use crate::base::color::Rgb;
use crate::base::error::{Error, Location, Result};

pub use glam::Vec2;

/// What happens to UVs outside [0, 1] (glTF sampler wrap modes).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Wrap {
    #[default]
    Repeat,
    Clamp,
    Mirror,
}

impl Wrap {
    /// Folds an integer texel coordinate into `0..n`.
    #[inline]
    fn fold(self, i: i64, n: u32) -> u32 {
        if (0..n as i64).contains(&i) {
            return i as u32;
        }
        let n = n as i64;
        (match self {
            Wrap::Repeat => i.rem_euclid(n),
            Wrap::Clamp => i.clamp(0, n - 1),
            Wrap::Mirror => {
                let p = i.rem_euclid(2 * n);
                if p < n {
                    p
                } else {
                    2 * n - 1 - p
                }
            }
        }) as u32
    }
}

/// `p` made absolute where it exists, so a saved solution still finds the
/// image (a texture's or a translucency map's) from another working
/// directory.
pub(crate) fn absolute(p: &Path) -> PathBuf {
    std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf())
}

/// Where a texture's image comes from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum TextureSource {
    /// An image file (PNG or JPEG).
    File(PathBuf),
    /// An encoded image held in memory (a glTF's buffer view or data URI);
    /// `name` says where it came from, for messages.
    Embedded { name: String, bytes: Arc<Vec<u8>> },
}

impl TextureSource {
    /// A name for messages: the path, or the embedded image's name.
    pub fn name(&self) -> String {
        match self {
            TextureSource::File(p) => p.display().to_string(),
            TextureSource::Embedded { name, .. } => name.clone(),
        }
    }
}

/// A decoded image: 8-bit RGB texels, row by row from the top.
#[derive(Debug)]
pub struct Texture {
    source: TextureSource,
    width: u32,
    height: u32,
    texels: Vec<[u8; 3]>,
    /// The texels are sRGB-encoded (colour maps); otherwise linear.
    srgb: bool,
}

/// sRGB 8-bit code -> linear value.
fn srgb_table() -> &'static [f32; 256] {
    static TABLE: OnceLock<[f32; 256]> = OnceLock::new();
    TABLE.get_or_init(|| {
        let mut t = [0.0; 256];
        for (i, v) in t.iter_mut().enumerate() {
            *v = crate::base::color::srgb_to_linear(i as f32 / 255.0);
        }
        t
    })
}

impl Texture {
    /// Decodes a PNG or JPEG; errors name the file (or embedded image).
    pub fn load(source: TextureSource, srgb: bool) -> Result<Texture> {
        let decoded = match &source {
            TextureSource::File(path) => {
                let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
                image::load_from_memory(&bytes)
            }
            TextureSource::Embedded { bytes, .. } => image::load_from_memory(bytes),
        }
        .map_err(|e| {
            Error::invalid(
                Location::file(source.name()),
                format!("cannot read the texture: {e}"),
            )
        })?;
        let rgb = decoded.to_rgb8();
        let (width, height) = rgb.dimensions();
        if width == 0 || height == 0 {
            return Err(Error::invalid(
                Location::file(source.name()),
                "the texture has no texels",
            ));
        }
        Ok(Texture {
            source,
            width,
            height,
            texels: rgb.pixels().map(|p| p.0).collect(),
            srgb,
        })
    }

    /// A texture made in code (tests, generated maps): `texels` row by row
    /// from the top, sRGB-encoded when `srgb`.
    pub fn from_texels(
        name: &str,
        width: u32,
        height: u32,
        texels: Vec<[u8; 3]>,
        srgb: bool,
    ) -> Texture {
        assert_eq!(texels.len(), (width * height) as usize);
        Texture {
            source: TextureSource::Embedded {
                name: name.into(),
                bytes: Arc::new(Vec::new()),
            },
            width,
            height,
            texels,
            srgb,
        }
    }

    pub fn source(&self) -> &TextureSource {
        &self.source
    }
    pub fn width(&self) -> u32 {
        self.width
    }
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The linear value of texel `(x, y)`.
    pub fn texel(&self, x: u32, y: u32) -> Rgb {
        let t = self.texels[(y * self.width + x) as usize];
        if self.srgb {
            let lut = srgb_table();
            Rgb::new(lut[t[0] as usize], lut[t[1] as usize], lut[t[2] as usize])
        } else {
            Rgb::new(
                t[0] as f32 / 255.0,
                t[1] as f32 / 255.0,
                t[2] as f32 / 255.0,
            )
        }
    }

    /// The mean linear value of all texels.
    pub fn mean(&self) -> Rgb {
        let mut sum = [0.0f64; 3];
        for y in 0..self.height {
            for x in 0..self.width {
                let t = self.texel(x, y);
                for b in 0..3 {
                    sum[b] += t.0[b] as f64;
                }
            }
        }
        let n = (self.width * self.height) as f64;
        Rgb::new(
            (sum[0] / n) as f32,
            (sum[1] / n) as f32,
            (sum[2] / n) as f32,
        )
    }
}

/// A texture as a material uses it: the image and its wrap modes in u and v.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(try_from = "MapRecord", into = "MapRecord")]
pub struct TextureMap {
    pub texture: Arc<Texture>,
    pub wrap: [Wrap; 2],
}

impl PartialEq for TextureMap {
    fn eq(&self, other: &Self) -> bool {
        self.wrap == other.wrap
            && self.texture.srgb == other.texture.srgb
            && self.texture.source == other.texture.source
    }
}

impl TextureMap {
    /// Loads a colour (sRGB-encoded) map.
    pub fn load(source: TextureSource, wrap: [Wrap; 2]) -> Result<TextureMap> {
        Ok(TextureMap {
            texture: Arc::new(Texture::load(source, true)?),
            wrap,
        })
    }

    /// Bilinearly filtered linear value at `uv` (texel centres at half
    /// integers, as GPUs sample).
    pub fn sample(&self, uv: Vec2) -> Rgb {
        let t = &self.texture;
        let x = uv.x * t.width as f32 - 0.5;
        let y = uv.y * t.height as f32 - 0.5;
        if !x.is_finite() || !y.is_finite() {
            return t.texel(0, 0);
        }
        // floor() by truncation (f32::floor is a libm call without SSE4.1);
        // beyond i64's range the wrap is meaningless anyway.
        let floor = |v: f32| {
            let t = v as i64;
            t - ((t as f32) > v) as i64
        };
        let (x0, y0) = (floor(x), floor(y));
        let (fx, fy) = (x - x0 as f32, y - y0 as f32);
        let xs = [
            self.wrap[0].fold(x0, t.width),
            self.wrap[0].fold(x0 + 1, t.width),
        ];
        let ys = [
            self.wrap[1].fold(y0, t.height),
            self.wrap[1].fold(y0 + 1, t.height),
        ];
        // The four texels, decoded with one table look-up each (the
        // display calls this for every image sample).
        let w = t.width as usize;
        let rows = [ys[0] as usize * w, ys[1] as usize * w];
        let weights = [
            (1.0 - fx) * (1.0 - fy),
            fx * (1.0 - fy),
            (1.0 - fx) * fy,
            fx * fy,
        ];
        let at = [
            rows[0] + xs[0] as usize,
            rows[0] + xs[1] as usize,
            rows[1] + xs[0] as usize,
            rows[1] + xs[1] as usize,
        ];
        let mut sum = [0f32; 3];
        if t.srgb {
            let lut = srgb_table();
            for k in 0..4 {
                let p = t.texels[at[k]];
                for c in 0..3 {
                    sum[c] += lut[p[c] as usize] * weights[k];
                }
            }
        } else {
            for k in 0..4 {
                let p = t.texels[at[k]];
                for c in 0..3 {
                    sum[c] += p[c] as f32 * (weights[k] / 255.0);
                }
            }
        }
        Rgb(sum)
    }

    /// The mean value over the triangle `uv` of texture space: the
    /// reflectance a radiosity element of that footprint has. Sampled on a
    /// barycentric lattice fine enough to visit every texel the triangle
    /// covers (at least 4 x 4, at most 256 x 256 samples).
    pub fn mean_over_triangle(&self, uv: [Vec2; 3]) -> Rgb {
        let t = &self.texture;
        let scale = Vec2::new(t.width as f32, t.height as f32);
        let span = [
            (uv[1] - uv[0]) * scale,
            (uv[2] - uv[0]) * scale,
            (uv[2] - uv[1]) * scale,
        ]
        .iter()
        .map(|d| d.abs().max_element())
        .fold(0.0f32, f32::max);
        let n = if span.is_finite() {
            (span.ceil() as usize * 2).clamp(4, 256)
        } else {
            4
        };
        let mut sum = Rgb::BLACK;
        let mut count = 0u32;
        // Centres of the n^2 sub-triangles of a barycentric lattice.
        for i in 0..n {
            for j in 0..n - i {
                for (a, b) in [
                    (i as f32 + 1.0 / 3.0, j as f32 + 1.0 / 3.0),
                    (i as f32 + 2.0 / 3.0, j as f32 + 2.0 / 3.0),
                ] {
                    if a + b > n as f32 {
                        continue;
                    }
                    let (wa, wb) = (a / n as f32, b / n as f32);
                    let p = uv[0] + (uv[1] - uv[0]) * wa + (uv[2] - uv[0]) * wb;
                    sum += self.sample(p);
                    count += 1;
                }
            }
        }
        sum * (1.0 / count as f32)
    }
}

/// How a [`TextureMap`] is written to a solution file.
#[derive(Serialize, Deserialize)]
struct MapRecord {
    source: TextureSource,
    srgb: bool,
    wrap: [Wrap; 2],
}

impl From<TextureMap> for MapRecord {
    fn from(m: TextureMap) -> MapRecord {
        MapRecord {
            source: m.texture.source.clone(),
            srgb: m.texture.srgb,
            wrap: m.wrap,
        }
    }
}

impl TryFrom<MapRecord> for TextureMap {
    type Error = Error;
    fn try_from(r: MapRecord) -> Result<TextureMap> {
        Ok(TextureMap {
            texture: Arc::new(Texture::load(r.source, r.srgb)?),
            wrap: r.wrap,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn checker() -> TextureMap {
        // 2 x 2: black, white / white, black (sRGB 255 is linear 1).
        let t = Texture::from_texels("c", 2, 2, vec![[0; 3], [255; 3], [255; 3], [0; 3]], true);
        TextureMap {
            texture: Arc::new(t),
            wrap: [Wrap::Repeat; 2],
        }
    }

    #[test]
    fn texel_centres_are_exact_and_wraps_fold() {
        let m = checker();
        assert_eq!(m.sample(Vec2::new(0.25, 0.25)), Rgb::BLACK);
        assert_eq!(m.sample(Vec2::new(0.75, 0.25)), Rgb::splat(1.0));
        assert_eq!(m.sample(Vec2::new(1.25, 0.25)), Rgb::BLACK);
        assert_eq!(Wrap::Mirror.fold(-1, 4), 0);
        assert_eq!(Wrap::Mirror.fold(4, 4), 3);
        assert_eq!(Wrap::Clamp.fold(9, 4), 3);
        assert_eq!(Wrap::Repeat.fold(-1, 4), 3);
    }

    #[test]
    fn the_mean_over_the_whole_square_is_the_image_mean() {
        let m = checker();
        let a = m.mean_over_triangle([Vec2::ZERO, Vec2::new(1.0, 0.0), Vec2::new(0.0, 1.0)]);
        let b = m.mean_over_triangle([Vec2::new(1.0, 0.0), Vec2::ONE, Vec2::new(0.0, 1.0)]);
        let mean = (a + b) * 0.5;
        assert!((mean.0[0] - 0.5).abs() < 0.02, "{mean:?}");
        assert!((m.texture.mean().0[1] - 0.5).abs() < 1e-6);
    }
}
