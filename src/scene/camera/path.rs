//! Camera paths: the views of an animation, one [`Camera`] a frame, for
//! `twopass render --camera-path path.json` (the solution is loaded once and
//! rendered from each). A path file is one of
//!
//! - `{"cameras": [camera, ...]}` (or a bare array of cameras): frame k is
//!   camera k, each exactly the fields of a camera JSON file;
//! - `{"keyframes": [{"frame": 0, "camera": {...}}, ...], "frames": N,
//!   "interpolation": "catmull-rom" | "linear"}`: N frames interpolated
//!   between the keyframes (docs/scene-format.md).
//!
//! Interpolation is in frame time. Eye and target follow a Catmull-Rom
//! spline (tangents by central differences over the neighbouring keyframes'
//! frame numbers, one-sided at the ends, so the path is C1 and two keyframes
//! give the straight segment at constant speed) or straight segments; the up
//! vector turns by spherical interpolation and the field of view changes
//! linearly within each segment. A keyframe's own frame is its camera,
//! copied bitwise, not recomputed: a path through a view renders exactly
//! that view's image. Its own module because it is a file format with its
//! own rules, apart from the single camera's.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::base::error::{Error, Location, Result};
use crate::scene::camera::Camera;

/// Most frames a path may have (a guard against absurd counts).
pub const MAX_FRAMES: u32 = 100_000;

/// How keyframes are joined.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Interpolation {
    /// A C1 spline through the keyframes' eyes and targets.
    #[default]
    CatmullRom,
    /// Straight segments at constant speed between keyframes.
    Linear,
}

/// A keyframe's camera: the camera JSON fields, where the image size may be
/// left out after the first keyframe (it is the first's; given, it must be
/// equal: one animation has one frame size).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KeyCamera {
    pub eye: [f32; 3],
    pub target: [f32; 3],
    pub up: [f32; 3],
    pub vfov_deg: f32,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub width: Option<u32>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height: Option<u32>,
}

/// A camera pinned to a frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Keyframe {
    pub frame: u32,
    pub camera: KeyCamera,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CamerasFile {
    cameras: Vec<Camera>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct KeyframesFile {
    keyframes: Vec<Keyframe>,
    frames: Option<u32>,
    #[serde(default)]
    interpolation: Interpolation,
}

/// The cameras of every frame of an animation, validated.
#[derive(Debug, Clone, PartialEq)]
pub struct CameraPath {
    cameras: Vec<Camera>,
}

impl CameraPath {
    /// Reads a path file; every problem is an error naming it.
    pub fn load(path: &Path) -> Result<CameraPath> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        CameraPath::parse(&text, path)
    }

    /// Parses path JSON text; `path` names it in errors.
    pub fn parse(text: &str, path: &Path) -> Result<CameraPath> {
        let syntax = |e: serde_json::Error| {
            Error::parse(Location::line(path, e.line()), format!("camera path: {e}"))
        };
        // Which of the three forms, from the top level; then the text again
        // as that form, so errors keep their line numbers.
        let value: serde_json::Value = serde_json::from_str(text).map_err(syntax)?;
        let at = Location::file(path);
        match &value {
            serde_json::Value::Array(_) => {
                let cameras: Vec<Camera> = serde_json::from_str(text).map_err(syntax)?;
                CameraPath::from_cameras(cameras, &at)
            }
            serde_json::Value::Object(o) if o.contains_key("cameras") => {
                let f: CamerasFile = serde_json::from_str(text).map_err(syntax)?;
                CameraPath::from_cameras(f.cameras, &at)
            }
            serde_json::Value::Object(o) if o.contains_key("keyframes") => {
                let f: KeyframesFile = serde_json::from_str(text).map_err(syntax)?;
                let frames = match (f.frames, f.keyframes.last()) {
                    (Some(n), _) => n,
                    (None, Some(k)) => k.frame.saturating_add(1),
                    (None, None) => 0,
                };
                CameraPath::from_keyframes(&f.keyframes, frames, f.interpolation, &at)
            }
            _ => Err(Error::parse(
                Location::line(path, 1),
                "camera path: expected {\"cameras\": [camera, ...]}, {\"keyframes\": \
                 [{\"frame\": 0, \"camera\": {...}}, ...], \"frames\": N} or an array of cameras",
            )),
        }
    }

    /// A path of these cameras, one a frame, each validated.
    pub fn from_cameras(cameras: Vec<Camera>, at: &Location) -> Result<CameraPath> {
        check_count(cameras.len() as u64, "cameras", at)?;
        for (k, c) in cameras.iter().enumerate() {
            c.validate(at)
                .map_err(|e| prefix(e, &format!("cameras[{k}]")))?;
        }
        Ok(CameraPath { cameras })
    }

    /// `frames` frames through the keyframes (at least two, frame numbers
    /// increasing from 0, all below `frames`; frames after the last keyframe
    /// hold it). Each interpolated camera is validated too (an up vector
    /// along the interpolated view is refused, naming the frame).
    pub fn from_keyframes(
        keys: &[Keyframe],
        frames: u32,
        interpolation: Interpolation,
        at: &Location,
    ) -> Result<CameraPath> {
        let bad = |m: String| Err(Error::invalid(at.clone(), format!("camera path: {m}")));
        if keys.len() < 2 {
            return bad(format!(
                "{} keyframe(s): give at least two (or a list of \"cameras\")",
                keys.len()
            ));
        }
        check_count(frames as u64, "frames", at)?;
        if keys[0].frame != 0 {
            return bad(format!(
                "the first keyframe is at frame {}; it must be at frame 0",
                keys[0].frame
            ));
        }
        for (k, w) in keys.windows(2).enumerate() {
            if w[1].frame <= w[0].frame {
                return bad(format!(
                    "keyframes[{}] is at frame {} after frame {}: frames must increase",
                    k + 1,
                    w[1].frame,
                    w[0].frame
                ));
            }
        }
        let last = keys[keys.len() - 1].frame;
        if last >= frames {
            return bad(format!(
                "the last keyframe is at frame {last}, but the path has {frames} frames (0..={})",
                frames - 1
            ));
        }
        let cams = key_cameras(keys, at)?;
        for (k, w) in cams.windows(2).enumerate() {
            let (a, b) = (unit(w[0].up), unit(w[1].up));
            if dot(a, b) < -0.9999 {
                return bad(format!(
                    "keyframes[{k}] and [{}] have opposite up vectors: the turn between them is undefined; add a keyframe between",
                    k + 1
                ));
            }
        }
        let times: Vec<f64> = keys.iter().map(|k| k.frame as f64).collect();
        let mut cameras = Vec::with_capacity(frames as usize);
        let mut seg = 0;
        for f in 0..frames {
            while seg + 1 < keys.len() && keys[seg + 1].frame <= f {
                seg += 1;
            }
            let c = if keys[seg].frame == f || seg + 1 == keys.len() {
                // On a keyframe (or holding the last): its camera, bitwise.
                cams[seg].clone()
            } else {
                interpolate(&cams, &times, seg, f as f64, interpolation)
            };
            c.validate(at)
                .map_err(|e| prefix(e, &format!("frame {f} (interpolated)")))?;
            cameras.push(c);
        }
        Ok(CameraPath { cameras })
    }

    /// The number of frames.
    pub fn len(&self) -> usize {
        self.cameras.len()
    }

    /// Never true for a path that was built (it has a frame at least).
    pub fn is_empty(&self) -> bool {
        self.cameras.is_empty()
    }

    /// The camera of every frame, in order.
    pub fn cameras(&self) -> &[Camera] {
        &self.cameras
    }

    /// Sets every frame's image size from `--width`/`--height`
    /// ([`Camera::resize`]).
    pub fn resize(&mut self, width: Option<u32>, height: Option<u32>) {
        for c in &mut self.cameras {
            c.resize(width, height);
        }
    }
}

/// Refuses 0 or more than [`MAX_FRAMES`] frames.
fn check_count(n: u64, what: &str, at: &Location) -> Result<()> {
    if n == 0 || n > MAX_FRAMES as u64 {
        return Err(Error::invalid(
            at.clone(),
            format!("camera path: {n} {what}: a path has 1..={MAX_FRAMES} frames"),
        ));
    }
    Ok(())
}

/// `e` with `what` put in front of its message (which camera or frame).
fn prefix(e: Error, what: &str) -> Error {
    match e {
        Error::Invalid { at, message } => Error::invalid(at, format!("{what}: {message}")),
        other => other,
    }
}

/// The keyframes as full cameras: the size from the first keyframe, each
/// validated.
fn key_cameras(keys: &[Keyframe], at: &Location) -> Result<Vec<Camera>> {
    let first = &keys[0].camera;
    let (Some(width), Some(height)) = (first.width, first.height) else {
        return Err(Error::invalid(
            at.clone(),
            "camera path: keyframes[0]: the first keyframe's camera needs width and height",
        ));
    };
    let mut cams = Vec::with_capacity(keys.len());
    for (k, key) in keys.iter().enumerate() {
        let c = &key.camera;
        for (name, given, want) in [("width", c.width, width), ("height", c.height, height)] {
            if given.is_some_and(|v| v != want) {
                return Err(Error::invalid(
                    at.clone(),
                    format!(
                        "camera path: keyframes[{k}]: {name} {} differs from the first keyframe's {want} (one size for all frames; --width/--height resize them all)",
                        given.unwrap_or(0)
                    ),
                ));
            }
        }
        let cam = Camera {
            eye: c.eye,
            target: c.target,
            up: c.up,
            vfov_deg: c.vfov_deg,
            width,
            height,
        };
        cam.validate(at)
            .map_err(|e| prefix(e, &format!("camera path: keyframes[{k}]")))?;
        cams.push(cam);
    }
    Ok(cams)
}

type V3 = [f64; 3];

fn v3(a: [f32; 3]) -> V3 {
    a.map(f64::from)
}

fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn unit(a: [f32; 3]) -> V3 {
    let a = v3(a);
    let l = dot(a, a).sqrt();
    a.map(|x| x / l)
}

/// `sum_i w_i p_i`.
fn combine(terms: &[(f64, V3)]) -> V3 {
    let mut out = [0.0; 3];
    for &(w, p) in terms {
        for k in 0..3 {
            out[k] += w * p[k];
        }
    }
    out
}

/// The camera at frame time `t` strictly inside segment `seg` (between
/// keyframes `seg` and `seg + 1`).
fn interpolate(cams: &[Camera], times: &[f64], seg: usize, t: f64, how: Interpolation) -> Camera {
    let (t0, t1) = (times[seg], times[seg + 1]);
    let h = t1 - t0;
    let s = (t - t0) / h;
    let point = |get: fn(&Camera) -> [f32; 3]| -> [f32; 3] {
        let (p0, p1) = (v3(get(&cams[seg])), v3(get(&cams[seg + 1])));
        let p = match how {
            Interpolation::Linear => combine(&[(1.0 - s, p0), (s, p1)]),
            Interpolation::CatmullRom => {
                let m0 = tangent(cams, times, seg, get);
                let m1 = tangent(cams, times, seg + 1, get);
                // Cubic Hermite basis on the segment.
                let (s2, s3) = (s * s, s * s * s);
                let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
                let h10 = s3 - 2.0 * s2 + s;
                let h01 = -2.0 * s3 + 3.0 * s2;
                let h11 = s3 - s2;
                combine(&[(h00, p0), (h10 * h, m0), (h01, p1), (h11 * h, m1)])
            }
        };
        p.map(|x| x as f32)
    };
    let a = &cams[seg];
    let b = &cams[seg + 1];
    Camera {
        eye: point(|c| c.eye),
        target: point(|c| c.target),
        up: slerp(unit(a.up), unit(b.up), s).map(|x| x as f32),
        vfov_deg: ((1.0 - s) * a.vfov_deg as f64 + s * b.vfov_deg as f64) as f32,
        width: a.width,
        height: a.height,
    }
}

/// The spline's velocity (per frame) at keyframe `k`: the central
/// difference over its neighbours, one-sided at the ends.
fn tangent(cams: &[Camera], times: &[f64], k: usize, get: fn(&Camera) -> [f32; 3]) -> V3 {
    let (i, j) = (k.saturating_sub(1), (k + 1).min(cams.len() - 1));
    let (pi, pj) = (v3(get(&cams[i])), v3(get(&cams[j])));
    let dt = times[j] - times[i];
    combine(&[(1.0 / dt, pj), (-1.0 / dt, pi)])
}

/// Spherical interpolation between unit vectors `a` and `b` (not opposite).
fn slerp(a: V3, b: V3, s: f64) -> V3 {
    let c = dot(a, b).clamp(-1.0, 1.0);
    let theta = c.acos();
    if theta < 1e-6 {
        return combine(&[(1.0 - s, a), (s, b)]);
    }
    let sin = theta.sin();
    combine(&[
        (((1.0 - s) * theta).sin() / sin, a),
        ((s * theta).sin() / sin, b),
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_top_levels_name_the_file() {
        let p = Path::new("p.json");
        for text in ["3", "{\"views\": []}", "{", "[{\"eye\": 1}]"] {
            let e = CameraPath::parse(text, p).unwrap_err().to_string();
            assert!(e.starts_with("p.json"), "{text}: {e}");
        }
    }

    #[test]
    fn slerp_keeps_unit_length_and_ends() {
        let (a, b) = ([0.0, 1.0, 0.0], [1.0, 0.0, 0.0]);
        for i in 0..=10 {
            let v = slerp(a, b, i as f64 / 10.0);
            assert!((dot(v, v) - 1.0).abs() < 1e-12);
        }
        let m = slerp(a, b, 0.5);
        assert!((m[0] - m[1]).abs() < 1e-12 && (m[0] - 0.5f64.sqrt()).abs() < 1e-12);
    }
}
