//! Translucency maps made ready to look up (the paper's etched glass,
//! Figure 9): grey levels from a PNG or a built-in pattern, mapped to a
//! transmission spread between the map's `black` and `white` spreads and
//! quantised to [`MAP_LEVELS`] + 1 levels (so a renderer can prepare one
//! weight table per level).

use super::{MapSource, Pattern, TranslucencyMap};
use crate::base::error::{Error, Location, Result};
use crate::base::math::{Frame, Vec3};

/// A translucency map's grey levels are quantised to this many steps.
pub const MAP_LEVELS: u32 = 32;

/// A translucency map's grey levels, ready to look up.
#[derive(Debug)]
enum Grey {
    Image {
        width: u32,
        height: u32,
        values: Vec<f32>,
    },
    Pattern(Pattern),
}

/// A loaded translucency map: the transmission spread at any point of a
/// surface, shared by the postprocess and the path tracer so both see the
/// same etched glass.
#[derive(Debug)]
pub struct SpreadMap {
    grey: Grey,
    black: f32,
    white: f32,
    tile: f32,
}

impl SpreadMap {
    /// Loads the map's image (errors name the file) or sets up its pattern.
    pub fn load(map: &TranslucencyMap) -> Result<SpreadMap> {
        let grey = match &map.source {
            MapSource::Pattern(p) => Grey::Pattern(*p),
            MapSource::File(path) => {
                let img = image::open(path).map_err(|e| {
                    Error::invalid(
                        Location::file(path),
                        format!("cannot read the translucency map: {e}"),
                    )
                })?;
                let luma = img.to_luma8();
                Grey::Image {
                    width: luma.width(),
                    height: luma.height(),
                    values: luma.pixels().map(|p| p.0[0] as f32 / 255.0).collect(),
                }
            }
        };
        Ok(SpreadMap {
            grey,
            black: map.black,
            white: map.white,
            tile: map.tile,
        })
    }

    /// Grey level at tile coordinates (u, v), wrapped; images are looked up
    /// bilinearly, row 0 at v = 1.
    fn value(&self, u: f32, v: f32) -> f32 {
        let (u, v) = (u.rem_euclid(1.0), v.rem_euclid(1.0));
        match &self.grey {
            Grey::Pattern(p) => p.value(u, v),
            Grey::Image {
                width,
                height,
                values,
            } => {
                let (w, h) = (*width as i64, *height as i64);
                let x = u * w as f32 - 0.5;
                let y = (1.0 - v) * h as f32 - 0.5;
                let (x0, y0) = (x.floor(), y.floor());
                let (fx, fy) = (x - x0, y - y0);
                let at = |i: i64, j: i64| values[(j.rem_euclid(h) * w + i.rem_euclid(w)) as usize];
                let (i, j) = (x0 as i64, y0 as i64);
                (at(i, j) * (1.0 - fx) + at(i + 1, j) * fx) * (1.0 - fy)
                    + (at(i, j + 1) * (1.0 - fx) + at(i + 1, j + 1) * fx) * fy
            }
        }
    }

    /// The spread of quantised level `level` (0..=MAP_LEVELS).
    fn level_spread(&self, level: u32) -> f32 {
        self.black + (self.white - self.black) * (level as f32 / MAP_LEVELS as f32)
    }

    /// Every spread [`SpreadMap::spread_at`] can return.
    pub fn levels(&self) -> impl Iterator<Item = f32> + '_ {
        (0..=MAP_LEVELS).map(|l| self.level_spread(l))
    }

    /// The spread at `p` on the polygon with first vertex `origin` and
    /// front normal `front`: the map lies in the polygon's plane, tiled from
    /// `origin`, the same way up on both faces.
    pub fn spread_at(&self, origin: Vec3, front: Vec3, p: Vec3) -> f32 {
        let frame = Frame::from_normal(front);
        let d = p - origin;
        let grey = self.value(d.dot(frame.t) / self.tile, d.dot(frame.b) / self.tile);
        self.level_spread((grey.clamp(0.0, 1.0) * MAP_LEVELS as f32).round() as u32)
    }
}
