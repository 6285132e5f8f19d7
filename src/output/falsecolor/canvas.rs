//! An 8-bit sRGB picture (the false-colour image, the plan) and its
//! atomic PNG write.

use std::io::{BufWriter, Write};
use std::path::Path;

use crate::base::error::{Error, Result};
use crate::base::image::atomic_write;

/// Rows top to bottom, three bytes a pixel.
#[derive(Debug, Clone, PartialEq)]
pub struct Canvas {
    width: u32,
    height: u32,
    rgb: Vec<u8>,
}

impl Canvas {
    pub fn new(width: u32, height: u32, fill: [u8; 3]) -> Canvas {
        let n = width as usize * height as usize;
        Canvas {
            width,
            height,
            rgb: fill.repeat(n),
        }
    }

    pub fn width(&self) -> u32 {
        self.width
    }

    pub fn height(&self) -> u32 {
        self.height
    }

    pub fn get(&self, x: u32, y: u32) -> [u8; 3] {
        let i = 3 * (y as usize * self.width as usize + x as usize);
        [self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]]
    }

    /// Sets a pixel; outside the canvas nothing happens (clipping).
    pub fn set(&mut self, x: i64, y: i64, c: [u8; 3]) {
        if x < 0 || y < 0 || x >= self.width as i64 || y >= self.height as i64 {
            return;
        }
        let i = 3 * (y as usize * self.width as usize + x as usize);
        self.rgb[i..i + 3].copy_from_slice(&c);
    }

    /// The PNG bytes.
    pub fn to_png(&self) -> Result<Vec<u8>> {
        let mut out = Vec::new();
        self.encode(&mut out, Path::new("<memory>"))?;
        Ok(out)
    }

    /// Writes a PNG atomically (a temporary file renamed on success);
    /// refuses another extension.
    pub fn write_png(&self, path: &Path) -> Result<()> {
        let png = path
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| e.eq_ignore_ascii_case("png"));
        if !png {
            return Err(Error::Image {
                path: path.to_path_buf(),
                message: "a false-colour picture is written as .png".into(),
            });
        }
        atomic_write(path, |f| self.encode(BufWriter::new(f), path))
    }

    fn encode(&self, w: impl Write, path: &Path) -> Result<()> {
        crate::base::image::encode_rgb8_png(w, &self.rgb, self.width, self.height, path)
    }
}
