//! Lights that are not polygons, behind one interface.
//!
//! Two kinds of thing light a scene besides emitting polygons:
//! - the **sky** ([`Sky`]): what a ray that leaves the scene sees. The
//!   preprocesses find it in the hemi-cube's empty pixels and in rays that
//!   escape; the renderers where a ray leaves. [`Lights::escaped_radiance`]
//!   is that radiance.
//! - **sources** reached by shadow rays: suns ([`Sun`]), point and spot
//!   lights ([`PointLight`]), and any type that implements [`Light`].
//!   Every consumer (both preprocesses at elements, clusters and vertices,
//!   the postprocess's glints, the path tracer's next-event estimation)
//!   goes through [`Light::sample`] and never names a type, so a new light
//!   is its type, its loader and nothing else (`tests/light_interface.rs`
//!   shows it with a type the tests define).
//!
//! Units follow SPEC: the sky is a radiance (W sr^-1 m^-2) per direction,
//! the sun an irradiance (W m^-2) on a plane facing it, a point light an
//! intensity (W sr^-1). Sources are serialised with their type's tag
//! (`typetag`), so a saved solution keeps them.

mod luminaire;
pub mod patches;
pub mod perez;
mod point;
mod sky;
mod sun;

use std::any::Any;
use std::fmt::Debug;
use std::sync::Arc;

use serde::{Deserialize, Serialize};

use crate::base::color::Rgb;
use crate::base::error::{Error, Location, Result};
use crate::base::math::Vec3;

pub use luminaire::{Luminaire, Mounting};
pub use patches::{Horizon, PatchSky, SkyPatches};
pub use point::{PointLight, Spot};
pub use sky::{Sky, SkyModel};
pub use sun::{Sun, SUN_ANGULAR_DIAMETER};

/// What a point receives from one light along one direction: where to
/// cast the shadow ray, and the irradiance it brings if nothing is in the
/// way.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LightSample {
    /// Unit direction from the point towards the light.
    pub direction: Vec3,
    /// How far along `direction` the shadow ray must find nothing:
    /// infinite for a distant light, just short of a point light.
    pub distance: f32,
    /// The irradiance on a plane facing `direction` (no cosine, no
    /// occlusion), W m^-2: exact for a delta light, the estimate
    /// `L / pdf` for an extended one, so a mean over samples converges.
    pub irradiance: Rgb,
    /// The density of `direction` per unit solid angle, `None` for a
    /// delta light (a point, or a sun sampled as its own disc: neither can
    /// be hit by a ray, so there is nothing to weigh it against).
    pub pdf: Option<f32>,
}

/// A light reached by shadow rays. Implementations are plain data; every
/// method is a closed form or a sample.
#[typetag::serde(tag = "type")]
pub trait Light: Debug + Send + Sync + Any {
    /// The light's name, for reports and `twopass info`.
    fn name(&self) -> &str;

    /// A direction towards the light from `p` and what arrives along it
    /// (before occlusion). `uv` gives uniform pairs in [0, 1)^2 and is
    /// called only by lights that need them (once by a disc sun, never by
    /// a point light), so estimators stay seeded by sample. `None` where
    /// the light sends nothing towards `p` (outside a spot's cone, at the
    /// light itself).
    fn sample(&self, p: Vec3, uv: &mut dyn FnMut() -> (f32, f32)) -> Option<LightSample>;

    /// Whether the light can only be reached by [`Light::sample`]: rays
    /// never hit it (every built-in light; an area light would say no,
    /// and the preprocesses, whose escaping rays see only the sky, would
    /// then have to ask [`Lights::escaped_radiance`] too).
    fn is_delta(&self) -> bool {
        true
    }

    /// Whether samples from one point differ (a disc sun's penumbrae), so
    /// that more than one shadow ray per point pays.
    fn is_extended(&self) -> bool {
        false
    }

    /// The radiance a ray leaving the scene along unit `d` sees of this
    /// light (black for every delta light).
    fn escaped_radiance(&self, _d: Vec3) -> Rgb {
        Rgb::BLACK
    }

    /// The power the light sends into a scene whose bounding sphere has
    /// radius `scene_radius` (W): `4 pi I` for a point light, the
    /// irradiance over the sphere's disc `pi r^2 E` for a sun (pbrt-v4's
    /// `DistantLight::Phi`). For choosing lights by power and for reports.
    fn power(&self, scene_radius: f32) -> Rgb;

    /// A one-line description for `twopass info`.
    fn describe(&self) -> String;

    /// The problem with the light's values, if any (the message names the
    /// light; [`Lights::validate`] adds where it was given).
    fn validate(&self) -> std::result::Result<(), String>;

    /// The light as [`Any`], so loaders that replace or adjust lights of
    /// their own type (the CLI's `--sun-*` flags) can find them.
    fn as_any(&self) -> &dyn Any;
}

/// All the non-polygon lights of a scene: the sky and the sources.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Lights {
    /// What a ray that leaves the scene sees; `None` is black.
    pub sky: Option<Sky>,
    /// The lights shadow rays aim at, in the order they were given.
    sources: Vec<Arc<dyn Light>>,
}

impl Lights {
    /// Neither a sky nor a source.
    pub fn is_empty(&self) -> bool {
        self.sky.is_none() && self.sources.is_empty()
    }

    /// The lights shadow rays aim at.
    pub fn sources(&self) -> &[Arc<dyn Light>] {
        &self.sources
    }

    /// Adds a source after the others.
    pub fn push(&mut self, light: impl Light) {
        self.sources.push(Arc::new(light));
    }

    /// Keeps the sources `keep` accepts (the CLI's `--sun-direction`
    /// replaces the scene's suns).
    pub fn retain(&mut self, keep: impl FnMut(&Arc<dyn Light>) -> bool) {
        self.sources.retain(keep);
    }

    /// Replaces each source `f` maps to a new one (the CLI's `--sun-disc`).
    pub fn map_sources(&mut self, mut f: impl FnMut(&dyn Light) -> Option<Arc<dyn Light>>) {
        for s in &mut self.sources {
            if let Some(new) = f(s.as_ref()) {
                *s = new;
            }
        }
    }

    /// The sources of type `T`.
    pub fn of_type<T: Light>(&self) -> impl Iterator<Item = &T> {
        self.sources
            .iter()
            .filter_map(|s| s.as_any().downcast_ref())
    }

    /// Adds `other`'s sources after these; its sky replaces this one's.
    pub fn extend(&mut self, other: Lights) {
        if other.sky.is_some() {
            self.sky = other.sky;
        }
        self.sources.extend(other.sources);
    }

    /// The radiance a ray leaving the scene along unit `d` sees: the sky's
    /// and any source's that rays can meet.
    pub fn escaped_radiance(&self, d: Vec3) -> Rgb {
        let mut l = self.sky.map_or(Rgb::BLACK, |s| s.radiance(d));
        for s in &self.sources {
            if !s.is_delta() {
                l += s.escaped_radiance(d);
            }
        }
        l
    }

    /// One sample of every source from `p` (`uv` as [`Light::sample`]),
    /// in order, leaving out those that send nothing there: what the
    /// shadow rays of every consumer aim at.
    pub fn sample_all<'a>(
        &'a self,
        p: Vec3,
        uv: &'a mut dyn FnMut() -> (f32, f32),
    ) -> impl Iterator<Item = LightSample> + 'a {
        self.sources.iter().filter_map(move |s| s.sample(p, uv))
    }

    /// Problems with the values, each naming the light (`at` is where the
    /// lights were given).
    pub fn validate(&self, at: &Location) -> Result<()> {
        let bad = |msg: String| Err(Error::invalid(at.clone(), msg));
        if let Some(s) = &self.sky {
            if let Err(m) = s.validate() {
                return bad(m);
            }
        }
        for s in &self.sources {
            if let Err(m) = s.validate() {
                return bad(m);
            }
        }
        Ok(())
    }
}

/// A colour is a valid light value: finite and not negative.
fn colour_ok(c: Rgb) -> bool {
    c.is_finite() && c.min_component() >= 0.0
}

/// A vector is a valid direction: finite and of unit length.
fn unit_ok(v: Vec3) -> bool {
    v.is_finite() && (v.length() - 1.0).abs() <= 1e-3
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_values_are_refused() {
        let at = Location::file("scene.toml");
        let mut l = Lights::default();
        l.push(Sun {
            direction: Vec3::new(0.0, 2.0, 0.0),
            irradiance: Rgb::splat(1.0),
            angular_diameter: 0.0,
        });
        let e = l.validate(&at).unwrap_err().to_string();
        assert!(e.contains("unit vector") && e.contains("scene.toml"), "{e}");
    }

    /// Sources round-trip through serde with their types, and order.
    #[test]
    fn sources_round_trip_through_serde() {
        let mut l = Lights::default();
        l.push(PointLight {
            name: "p".into(),
            position: Vec3::new(1.0, 2.0, 3.0),
            intensity: Rgb::splat(4.0),
            spot: None,
        });
        l.push(Sun {
            direction: Vec3::Y,
            irradiance: Rgb::splat(2.0),
            angular_diameter: SUN_ANGULAR_DIAMETER,
        });
        let json = serde_json::to_string(&l).unwrap();
        let back: Lights = serde_json::from_str(&json).unwrap();
        assert_eq!(serde_json::to_string(&back).unwrap(), json);
        assert_eq!(back.of_type::<Sun>().count(), 1);
        assert_eq!(back.of_type::<PointLight>().next().unwrap().name, "p");
        assert!(back.sources()[1].is_extended() && !back.sources()[0].is_extended());
    }
}
