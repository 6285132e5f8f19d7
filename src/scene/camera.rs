//! The pinhole camera of SPEC: eye, target, up, full vertical field of view in
//! degrees, image width and height. Pixel (0, 0) is the top-left; image right
//! is `cross(forward, up)`, so a camera looking down +z with +y up has image
//! right along -x (the Cornell box convention).
//!
//! [`path`]: the cameras of an animation, listed or interpolated between
//! keyframes.

pub mod path;

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::base::error::{Error, Location, Result};
use crate::base::math::Vec3;

pub use path::CameraPath;

/// Largest image side accepted (a guard against absurd sizes).
pub const MAX_IMAGE_SIDE: u32 = 16384;

/// A pinhole camera, exactly the fields of `shared/scenes/*/camera.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Camera {
    pub eye: [f32; 3],
    pub target: [f32; 3],
    pub up: [f32; 3],
    /// Full vertical field of view, degrees, in (0, 180).
    pub vfov_deg: f32,
    pub width: u32,
    pub height: u32,
}

/// The camera's derived view: an orthonormal basis and the half extents of
/// the image window at unit distance along `forward`.
#[derive(Debug, Clone, Copy)]
pub struct View {
    pub eye: Vec3,
    pub forward: Vec3,
    pub right: Vec3,
    pub up: Vec3,
    /// tan(vfov / 2) * aspect.
    pub half_width: f32,
    /// tan(vfov / 2).
    pub half_height: f32,
    pub width: u32,
    pub height: u32,
}

impl Camera {
    /// Reads a camera JSON file; unknown or missing fields are errors.
    pub fn load(path: &Path) -> Result<Camera> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Camera::parse(&text, path)
    }

    /// Parses camera JSON text; `path` names it in errors.
    pub fn parse(text: &str, path: &Path) -> Result<Camera> {
        let cam: Camera = serde_json::from_str(text).map_err(|e| {
            Error::parse(Location::line(path, e.line()), format!("camera JSON: {e}"))
        })?;
        cam.validate(&Location::file(path))?;
        Ok(cam)
    }

    /// Checks that the camera describes a usable view.
    pub fn validate(&self, at: &Location) -> Result<()> {
        let bad = |m: String| Err(Error::invalid(at.clone(), format!("camera: {m}")));
        let all = self.eye.iter().chain(&self.target).chain(&self.up);
        if !all.clone().all(|v| v.is_finite()) {
            return bad("eye, target and up must be finite numbers".into());
        }
        let (eye, target, up) = (
            Vec3::from(self.eye),
            Vec3::from(self.target),
            Vec3::from(self.up),
        );
        let forward = target - eye;
        if forward.length() <= 1e-12 * eye.length().max(1.0) {
            return bad("eye and target coincide".into());
        }
        if up.length() == 0.0 || forward.normalize().cross(up.normalize()).length() < 1e-6 {
            return bad("up is zero or parallel to the viewing direction".into());
        }
        if !(self.vfov_deg > 0.0 && self.vfov_deg < 179.0) {
            return bad(format!(
                "vfov_deg = {} is outside (0, 179) degrees",
                self.vfov_deg
            ));
        }
        for (name, v) in [("width", self.width), ("height", self.height)] {
            if v == 0 || v > MAX_IMAGE_SIDE {
                return bad(format!("{name} = {v} is outside 1..={MAX_IMAGE_SIDE}"));
            }
        }
        Ok(())
    }

    /// A view of the whole box `lo..hi` for scenes that bring no camera (a
    /// glTF without one, OBJ files): from the front-right and a little
    /// above, `up` being the scene's up (+Y, as glTF), at the distance
    /// where the box's bounding sphere fills a 40-degree view.
    pub fn framing(lo: Vec3, hi: Vec3, up: Vec3, width: u32, height: u32) -> Camera {
        let centre = (lo + hi) * 0.5;
        let radius = ((hi - lo).length() * 0.5).max(1e-6);
        let vfov_deg: f32 = 40.0;
        let aspect = width as f32 / height as f32;
        // The narrower of the two fields of view must hold the sphere.
        let half = (vfov_deg.to_radians() * 0.5).tan() * aspect.min(1.0);
        let distance = radius * (1.0 + half * half).sqrt() / half;
        let side = if up.abs().dot(Vec3::Z) > 0.9 {
            Vec3::X
        } else {
            Vec3::Z
        };
        let across = up.cross(side).normalize();
        let dir = (side * 0.8 + across * 0.45 + up * 0.4).normalize();
        let eye = centre + dir * distance;
        Camera {
            eye: eye.into(),
            target: centre.into(),
            up: up.into(),
            vfov_deg,
            width,
            height,
        }
    }

    /// Sets the image size from `--width`/`--height`: both given, both
    /// taken; one given, the other follows the camera's aspect ratio.
    pub fn resize(&mut self, width: Option<u32>, height: Option<u32>) {
        let aspect = self.width as f64 / self.height.max(1) as f64;
        match (width, height) {
            (Some(w), Some(h)) => (self.width, self.height) = (w, h),
            (Some(w), None) => {
                self.width = w;
                self.height = ((w as f64 / aspect).round() as u32).max(1);
            }
            (None, Some(h)) => {
                self.height = h;
                self.width = ((h as f64 * aspect).round() as u32).max(1);
            }
            (None, None) => {}
        }
    }

    /// The derived view basis (call after `validate`).
    pub fn view(&self) -> View {
        let eye = Vec3::from(self.eye);
        let forward = (Vec3::from(self.target) - eye).normalize();
        let right = forward.cross(Vec3::from(self.up)).normalize();
        let up = right.cross(forward);
        let half_height = (self.vfov_deg.to_radians() * 0.5).tan();
        View {
            eye,
            forward,
            right,
            up,
            half_width: half_height * self.width as f32 / self.height as f32,
            half_height,
            width: self.width,
            height: self.height,
        }
    }
}

impl View {
    /// World-space direction (not normalised) through image point `(x, y)` in
    /// pixel units, `(0, 0)` the top-left corner of the image.
    pub fn direction(&self, x: f32, y: f32) -> Vec3 {
        let sx = (2.0 * x / self.width as f32 - 1.0) * self.half_width;
        let sy = (1.0 - 2.0 * y / self.height as f32) * self.half_height;
        self.forward + self.right * sx + self.up * sy
    }

    /// A world point in the camera's view coordinates: x right, y up, z
    /// forward (depth).
    pub fn to_view(&self, p: Vec3) -> Vec3 {
        let d = p - self.eye;
        Vec3::new(d.dot(self.right), d.dot(self.up), d.dot(self.forward))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cornell() -> Camera {
        Camera {
            eye: [278.0, 273.0, -800.0],
            target: [278.0, 273.0, 0.0],
            up: [0.0, 1.0, 0.0],
            vfov_deg: 39.3077,
            width: 256,
            height: 256,
        }
    }

    #[test]
    fn image_right_is_cross_of_forward_and_up() {
        let v = cornell().view();
        assert!((v.right - Vec3::new(-1.0, 0.0, 0.0)).length() < 1e-6);
        // The left edge of the image looks towards +x (the red wall).
        assert!(v.direction(0.0, 128.0).x > 0.0);
        // The top of the image looks up.
        assert!(v.direction(128.0, 0.0).y > 0.0);
        let d = v.direction(128.0, 128.0).normalize();
        assert!((d - Vec3::Z).length() < 1e-6);
    }

    #[test]
    fn bad_cameras_are_rejected_with_a_reason() {
        let at = Location::file("cam.json");
        let mut c = cornell();
        c.target = c.eye;
        assert!(c
            .validate(&at)
            .unwrap_err()
            .to_string()
            .contains("coincide"));
        let mut c = cornell();
        c.up = [0.0, 0.0, 1.0];
        assert!(c.validate(&at).is_err());
        let mut c = cornell();
        c.vfov_deg = 0.0;
        assert!(c.validate(&at).is_err());
        let mut c = cornell();
        c.width = 0;
        assert!(c.validate(&at).unwrap_err().to_string().contains("width"));
        let mut c = cornell();
        c.eye[1] = f32::NAN;
        assert!(c.validate(&at).is_err());
        assert!(cornell().validate(&at).is_ok());
    }

    #[test]
    fn framing_sees_the_whole_box_and_resizing_keeps_the_aspect() {
        let (lo, hi) = (Vec3::new(-1.0, 0.0, -2.0), Vec3::new(3.0, 2.0, 1.0));
        let mut c = Camera::framing(lo, hi, Vec3::Y, 320, 200);
        assert!(c.validate(&Location::file("")).is_ok());
        let v = c.view();
        for i in 0..8 {
            let p = Vec3::new(
                if i & 1 == 0 { lo.x } else { hi.x },
                if i & 2 == 0 { lo.y } else { hi.y },
                if i & 4 == 0 { lo.z } else { hi.z },
            );
            let q = v.to_view(p);
            assert!(q.z > 0.0, "corner {p} behind the camera");
            assert!((q.x / q.z).abs() < v.half_width && (q.y / q.z).abs() < v.half_height);
        }
        c.resize(Some(640), None);
        assert_eq!((c.width, c.height), (640, 400));
        c.resize(None, Some(100));
        assert_eq!((c.width, c.height), (160, 100));
        c.resize(Some(7), Some(9));
        assert_eq!((c.width, c.height), (7, 9));
    }

    #[test]
    fn unknown_json_fields_are_errors() {
        let text = r#"{"eye":[0,0,0],"target":[0,0,1],"up":[0,1,0],"vfov_deg":40,"width":8,"height":8,"fov":3}"#;
        assert!(serde_json::from_str::<Camera>(text).is_err());
    }
}
