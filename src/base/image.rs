//! Images: linear float RGB in memory; EXR (linear, the `exr` crate), PFM
//! and display PNG (exposure, sRGB transfer) on disk; image metrics.
//!
//! Every write is atomic: the file is written to a temporary file in the
//! destination folder and renamed into place, so a failure leaves nothing
//! partial behind.

use std::io::{BufWriter, Write};
use std::path::Path;

use crate::base::color::{srgb_encode, Rgb};
use crate::base::error::{Error, Result};

/// A linear RGB image, row-major, row 0 at the top.
#[derive(Debug, Clone, PartialEq)]
pub struct Image {
    width: u32,
    height: u32,
    pixels: Vec<Rgb>,
}

/// Output formats, chosen by file extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// OpenEXR, linear float RGB radiance.
    Exr,
    /// Portable float map, linear.
    Pfm,
    /// 8-bit sRGB PNG for display.
    Png,
}

impl Format {
    pub fn from_path(path: &Path) -> Result<Format> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase());
        match ext.as_deref() {
            Some("exr") => Ok(Format::Exr),
            Some("pfm") => Ok(Format::Pfm),
            Some("png") => Ok(Format::Png),
            _ => Err(Error::Image {
                path: path.to_path_buf(),
                message: "unknown image format: use .exr (linear), .pfm (linear) or .png (display)"
                    .into(),
            }),
        }
    }
}

impl Image {
    pub fn new(width: u32, height: u32) -> Image {
        Image {
            width,
            height,
            pixels: vec![Rgb::BLACK; width as usize * height as usize],
        }
    }

    pub fn from_pixels(width: u32, height: u32, pixels: Vec<Rgb>) -> Image {
        assert_eq!(pixels.len(), width as usize * height as usize);
        Image {
            width,
            height,
            pixels,
        }
    }

    pub fn width(&self) -> u32 {
        self.width
    }
    pub fn height(&self) -> u32 {
        self.height
    }
    pub fn pixels(&self) -> &[Rgb] {
        &self.pixels
    }
    pub fn pixels_mut(&mut self) -> &mut [Rgb] {
        &mut self.pixels
    }
    pub fn get(&self, x: u32, y: u32) -> Rgb {
        self.pixels[y as usize * self.width as usize + x as usize]
    }
    pub fn set(&mut self, x: u32, y: u32, v: Rgb) {
        self.pixels[y as usize * self.width as usize + x as usize] = v;
    }

    /// Mean of each band.
    pub fn mean(&self) -> [f64; 3] {
        let mut s = [0f64; 3];
        for p in &self.pixels {
            for c in 0..3 {
                s[c] += p[c] as f64;
            }
        }
        s.map(|v| v / self.pixels.len().max(1) as f64)
    }

    /// Writes by the path's extension; `exposure` (stops) applies to PNG only.
    pub fn write(&self, path: &Path, exposure: f32) -> Result<()> {
        match Format::from_path(path)? {
            Format::Exr => atomic_write(path, |w| self.encode_exr(w, path)),
            Format::Pfm => atomic_write(path, |w| self.encode_pfm(w, path)),
            Format::Png => atomic_write(path, |w| self.encode_png(w, path, exposure)),
        }
    }

    fn encode_exr(&self, w: &mut std::fs::File, path: &Path) -> Result<()> {
        use exr::prelude::{Encoding, SpecificChannels, Vec2, WritableImage};
        let (width, pixels) = (self.width as usize, &self.pixels);
        let channels = SpecificChannels::rgb(|p: Vec2<usize>| {
            let v = pixels[p.y() * width + p.x()];
            (v.r(), v.g(), v.b())
        });
        let image = exr::image::Image::from_encoded_channels(
            (self.width as usize, self.height as usize),
            Encoding::FAST_LOSSLESS,
            channels,
        );
        image
            .write()
            .to_buffered(BufWriter::new(w))
            .map_err(|e| Error::Image {
                path: path.to_path_buf(),
                message: format!("EXR encoding failed: {e}"),
            })
    }

    fn encode_pfm(&self, w: &mut std::fs::File, path: &Path) -> Result<()> {
        let mut out = BufWriter::new(w);
        let io = |e| Error::io(path, e);
        write!(out, "PF\n{} {}\n-1.0\n", self.width, self.height).map_err(io)?;
        // PFM rows run bottom to top.
        for y in (0..self.height).rev() {
            for x in 0..self.width {
                for c in self.get(x, y).0 {
                    out.write_all(&c.to_le_bytes()).map_err(io)?;
                }
            }
        }
        out.flush().map_err(io)
    }

    /// The 8-bit sRGB display image, after `exposure` stops.
    pub fn to_srgb8(&self, exposure: f32) -> Vec<u8> {
        use rayon::prelude::*;
        // In parallel blocks of rows' worth of pixels: a `powf` a channel is
        // a fifth of a diffuse-only preview frame's time on one thread; the
        // bytes are the same whatever the split.
        const BLOCK: usize = 4096;
        let scale = 2f32.powf(exposure);
        let mut out = vec![0u8; 3 * self.pixels.len()];
        out.par_chunks_mut(3 * BLOCK)
            .zip(self.pixels.par_chunks(BLOCK))
            .for_each(|(o, px)| {
                for (o, p) in o.chunks_exact_mut(3).zip(px) {
                    for c in 0..3 {
                        o[c] = (srgb_encode(p.0[c] * scale) * 255.0 + 0.5) as u8;
                    }
                }
            });
        out
    }

    /// The PNG that [`Image::write`] writes, in memory (the viewer's
    /// `/refine` answers with it: the same bytes as `twopass render`).
    pub fn to_png(&self, exposure: f32) -> Result<Vec<u8>> {
        let mut out = Vec::new();
        self.encode_png(&mut out, Path::new("<memory>"), exposure)?;
        Ok(out)
    }

    fn encode_png(&self, w: impl Write, path: &Path, exposure: f32) -> Result<()> {
        let bytes = self.to_srgb8(exposure);
        encode_rgb8_png(BufWriter::new(w), &bytes, self.width, self.height, path)
    }

    /// Reads an EXR (RGB or RGBA, any sample type) or PFM file.
    pub fn read(path: &Path) -> Result<Image> {
        if !path.exists() {
            return Err(Error::io(
                path,
                std::io::Error::new(std::io::ErrorKind::NotFound, "no such file"),
            ));
        }
        match Format::from_path(path)? {
            Format::Exr => read_exr(path),
            Format::Pfm => read_pfm(path),
            Format::Png => Err(Error::Image {
                path: path.to_path_buf(),
                message: "PNG is a display format; read linear EXR or PFM".into(),
            }),
        }
    }
}

fn read_exr(path: &Path) -> Result<Image> {
    let img = exr::prelude::read_first_rgba_layer_from_file(
        path,
        |res, _| Image::new(res.width() as u32, res.height() as u32),
        |img: &mut Image, pos, (r, g, b, _a): (f32, f32, f32, f32)| {
            img.set(pos.x() as u32, pos.y() as u32, Rgb::new(r, g, b))
        },
    )
    .map_err(|e| Error::Image {
        path: path.to_path_buf(),
        message: format!("cannot read EXR: {e}"),
    })?;
    Ok(img.layer_data.channel_data.pixels)
}

/// The four whitespace-separated header fields of a PFM or PGM file (magic,
/// width, height, scale or maximum) and the offset of the pixel data, which
/// follows a single whitespace byte.
fn netpbm_header(data: &[u8]) -> (Vec<String>, usize) {
    let mut fields = Vec::new();
    let mut pos = 0;
    while fields.len() < 4 && pos < data.len() {
        while pos < data.len() && data[pos].is_ascii_whitespace() {
            pos += 1;
        }
        let start = pos;
        while pos < data.len() && !data[pos].is_ascii_whitespace() {
            pos += 1;
        }
        fields.push(String::from_utf8_lossy(&data[start..pos]).into_owned());
    }
    (fields, pos + 1)
}

fn read_pfm(path: &Path) -> Result<Image> {
    let data = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let bad = |m: &str| Error::Image {
        path: path.to_path_buf(),
        message: format!("bad PFM: {m}"),
    };
    let (fields, pos) = netpbm_header(&data);
    if fields.len() < 4 {
        return Err(bad("truncated header"));
    }
    let channels = match fields[0].as_str() {
        "PF" => 3,
        "Pf" => 1,
        _ => return Err(bad("magic is not PF or Pf")),
    };
    let w: u32 = fields[1].parse().map_err(|_| bad("width"))?;
    let h: u32 = fields[2].parse().map_err(|_| bad("height"))?;
    let scale: f32 = fields[3].parse().map_err(|_| bad("scale"))?;
    if w == 0 || h == 0 || w > 65536 || h > 65536 {
        return Err(bad("absurd size"));
    }
    let n = w as usize * h as usize * channels;
    if data.len() < pos + 4 * n {
        return Err(bad("truncated pixel data"));
    }
    let mut img = Image::new(w, h);
    for y in 0..h {
        for x in 0..w {
            let k = ((h - 1 - y) as usize * w as usize + x as usize) * channels;
            let mut v = [0f32; 3];
            for c in 0..3 {
                let i = pos + 4 * (k + c.min(channels - 1));
                let b = [data[i], data[i + 1], data[i + 2], data[i + 3]];
                v[c] = if scale < 0.0 {
                    f32::from_le_bytes(b)
                } else {
                    f32::from_be_bytes(b)
                };
            }
            img.set(x, y, Rgb(v));
        }
    }
    Ok(img)
}

/// Encodes 8-bit RGB rows (`width x height x 3` bytes) as PNG into `w`;
/// errors name `path`. The one PNG encoder of renders and pictures.
pub fn encode_rgb8_png(
    w: impl Write,
    rgb: &[u8],
    width: u32,
    height: u32,
    path: &Path,
) -> Result<()> {
    use image::ImageEncoder;
    image::codecs::png::PngEncoder::new(w)
        .write_image(rgb, width, height, image::ExtendedColorType::Rgb8)
        .map_err(|e| Error::Image {
            path: path.to_path_buf(),
            message: format!("PNG encoding failed: {e}"),
        })
}

/// Writes a file atomically: `write` fills a temporary file in the same
/// folder, which is renamed to `path` only if it succeeds.
pub fn atomic_write(
    path: &Path,
    write: impl FnOnce(&mut std::fs::File) -> Result<()>,
) -> Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let mut tmp = tempfile::Builder::new()
        .prefix(".twopass-")
        .suffix(".tmp")
        .tempfile_in(dir)
        .map_err(|e| Error::io(dir, e))?;
    write(tmp.as_file_mut())?;
    tmp.as_file_mut()
        .sync_all()
        .map_err(|e| Error::io(path, e))?;
    // Temporary files are private (0600); the result is an ordinary file.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let perm = std::fs::Permissions::from_mode(0o644);
        tmp.as_file()
            .set_permissions(perm)
            .map_err(|e| Error::io(path, e))?;
    }
    tmp.persist(path).map_err(|e| Error::io(path, e.error))?;
    Ok(())
}

/// A binary mask from a PGM (P5, 8-bit): true where the value is above 127.
pub fn read_pgm_mask(path: &Path) -> Result<(u32, u32, Vec<bool>)> {
    let data = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let bad = |m: &str| Error::Image {
        path: path.to_path_buf(),
        message: format!("bad PGM: {m}"),
    };
    let (fields, pos) = netpbm_header(&data);
    if fields.len() < 4 || fields[0] != "P5" {
        return Err(bad("not a binary (P5) PGM"));
    }
    let w: u32 = fields[1].parse().map_err(|_| bad("width"))?;
    let h: u32 = fields[2].parse().map_err(|_| bad("height"))?;
    let n = w as usize * h as usize;
    if data.len() < pos + n {
        return Err(bad("truncated"));
    }
    Ok((w, h, data[pos..pos + n].iter().map(|&v| v > 127).collect()))
}

/// Image-comparison figures (the definitions of `shared/tools/metric.py`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Metrics {
    /// Every test pixel is finite (non-finite ones count as 1e3 below).
    pub finite: bool,
    /// RMSE over pixels and bands.
    pub rmse: f64,
    /// RMSE over pixels and bands / mean of the reference.
    pub rel_rmse: f64,
    /// RMSE of values clamped to [0, 1].
    pub rmse_clamped: f64,
    /// The same on values clamped to [0, 1].
    pub rel_rmse_clamped: f64,
    /// Clamped RMSE with the reference's own noise removed in quadrature.
    pub rel_rmse_clamped_debiased: f64,
    pub mean_test: [f64; 3],
    pub mean_reference: [f64; 3],
}

/// Compares `test` with `reference`; `reference_noise` is the reference's
/// own clamped RMSE against the truth (0 if unknown).
pub fn compare(test: &Image, reference: &Image, reference_noise: f64) -> Option<Metrics> {
    if (test.width, test.height) != (reference.width, reference.height) {
        return None;
    }
    let n = (test.pixels.len() * 3) as f64;
    let (mut se, mut se_c, mut ref_sum, mut ref_sum_c) = (0.0, 0.0, 0.0, 0.0);
    for (t, r) in test.pixels.iter().zip(&reference.pixels) {
        for c in 0..3 {
            let tv = if t[c].is_finite() { t[c] as f64 } else { 1e3 };
            let rv = r[c] as f64;
            se += (tv - rv).powi(2);
            let (tc, rc) = (tv.clamp(0.0, 1.0), rv.clamp(0.0, 1.0));
            se_c += (tc - rc).powi(2);
            ref_sum += rv;
            ref_sum_c += rc;
        }
    }
    let (mse, mse_c) = (se / n, se_c / n);
    let (mean, mean_c) = (ref_sum / n, ref_sum_c / n);
    Some(Metrics {
        finite: test.pixels.iter().all(|p| p.is_finite()),
        rmse: mse.sqrt(),
        rmse_clamped: mse_c.sqrt(),
        rel_rmse: mse.sqrt() / mean,
        rel_rmse_clamped: mse_c.sqrt() / mean_c,
        rel_rmse_clamped_debiased: (mse_c - reference_noise * reference_noise).max(0.0).sqrt()
            / mean_c,
        mean_test: test.mean(),
        mean_reference: reference.mean(),
    })
}

/// A false-colour picture of `test - reference` on values clamped to
/// [0, 1]: red where the test is brighter, blue where it is darker, full
/// intensity at a difference of `scale` (grey where the reference is, at a
/// quarter of its brightness, for orientation).
pub fn difference_image(test: &Image, reference: &Image, scale: f32) -> Option<Image> {
    if (test.width, test.height) != (reference.width, reference.height) {
        return None;
    }
    let pixels = test
        .pixels
        .iter()
        .zip(&reference.pixels)
        .map(|(t, r)| {
            let d: f32 = (0..3)
                .map(|c| t[c].clamp(0.0, 1.0) - r[c].clamp(0.0, 1.0))
                .sum::<f32>()
                / 3.0;
            let d = if t.is_finite() { d } else { 1.0 };
            let base = 0.25 * (r.0.iter().map(|v| v.clamp(0.0, 1.0)).sum::<f32>() / 3.0);
            let k = (d.abs() / scale).min(1.0);
            if d > 0.0 {
                Rgb::new(base + (1.0 - base) * k, base * (1.0 - k), base * (1.0 - k))
            } else {
                Rgb::new(base * (1.0 - k), base * (1.0 - k), base + (1.0 - base) * k)
            }
        })
        .collect();
    Some(Image::from_pixels(test.width, test.height, pixels))
}

/// Mean of each band over the pixels where `mask` is true.
pub fn masked_mean(img: &Image, mask: &[bool]) -> [f64; 3] {
    let mut s = [0f64; 3];
    let mut n = 0usize;
    for (p, &m) in img.pixels.iter().zip(mask) {
        if m {
            for c in 0..3 {
                s[c] += p[c] as f64;
            }
            n += 1;
        }
    }
    s.map(|v| v / n.max(1) as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gradient() -> Image {
        let mut img = Image::new(7, 5);
        for y in 0..5 {
            for x in 0..7 {
                img.set(
                    x,
                    y,
                    Rgb::new(x as f32 * 0.5, y as f32 * 0.25, (x + y) as f32 * 3.0),
                );
            }
        }
        img
    }

    #[test]
    fn exr_and_pfm_round_trip_exactly() {
        let dir = tempfile::tempdir().unwrap();
        let img = gradient();
        for name in ["a.exr", "a.pfm"] {
            let p = dir.path().join(name);
            img.write(&p, 0.0).unwrap();
            assert_eq!(Image::read(&p).unwrap(), img, "{name}");
        }
        // Only the finished file is left.
        let n = std::fs::read_dir(dir.path()).unwrap().count();
        assert_eq!(n, 2);
    }

    #[test]
    fn failed_writes_leave_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("out.exr");
        let r = atomic_write(&p, |_| {
            Err(Error::Image {
                path: p.clone(),
                message: "boom".into(),
            })
        });
        assert!(r.is_err());
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
        assert!(gradient().write(&dir.path().join("x.jpg"), 0.0).is_err());
        assert!(gradient()
            .write(&dir.path().join("no/such/dir/x.exr"), 0.0)
            .is_err());
    }

    #[test]
    fn png_applies_exposure_and_the_srgb_curve() {
        let img = Image::from_pixels(2, 1, vec![Rgb::splat(0.18), Rgb::splat(0.09)]);
        let a = img.to_srgb8(0.0);
        let b = img.to_srgb8(1.0);
        assert_eq!(a[0], (0.4614f32 * 255.0 + 0.5) as u8);
        assert_eq!(b[3], a[0], "one stop doubles the radiance");
    }

    #[test]
    fn metrics_match_hand_computed_values() {
        let r = Image::from_pixels(2, 1, vec![Rgb::splat(0.5), Rgb::splat(2.0)]);
        let t = Image::from_pixels(2, 1, vec![Rgb::splat(0.6), Rgb::splat(3.0)]);
        let m = compare(&t, &r, 0.0).unwrap();
        assert!(m.finite);
        assert!((m.rmse_clamped - (0.01f64 / 2.0).sqrt()).abs() < 1e-6);
        // Clamped: errors 0.1 and 0; clamped reference mean 0.75.
        let expect = (0.01f64 / 2.0).sqrt() / 0.75;
        assert!((m.rel_rmse_clamped - expect).abs() < 1e-6);
        let expect = ((0.01 + 1.0) / 2.0f64).sqrt() / 1.25;
        assert!((m.rel_rmse - expect).abs() < 1e-6);
        assert_eq!(compare(&r, &r, 0.0).unwrap().rel_rmse, 0.0);
        let d = difference_image(&t, &r, 0.1).unwrap();
        assert!(
            d.get(0, 0).r() > 0.99 && d.get(0, 0).b() < 0.01,
            "brighter is red"
        );
        assert!(compare(&t, &Image::new(3, 1), 0.0).is_none());
    }
}
