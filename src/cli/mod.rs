//! Plumbing shared by the commands: progress bars, loading the inputs,
//! flags onto settings, warnings and the summary line's pieces.

pub mod annual;
pub mod bake;
pub mod export;
pub mod falsecolor;
pub mod illuminance;
pub mod path;
pub mod radiation;
pub mod render;
pub mod tools;
pub mod view;

use std::path::PathBuf;

use anyhow::{bail, Result};

use twopass::radiosity::{MethodReport, PreprocessReport};
use twopass::scene::settings::{RenderFlags, RenderSettings, Settings};
use twopass::{Camera, Scene};

use crate::{LightArgs, PassArgs, SkyModelArg};

pub use twopass::base::progress::Bar;
pub use twopass::scene::input::{is_gltf, is_solution};

/// A scene from the inputs ([`twopass::scene::input::load`]).
fn load_inputs(inputs: &[PathBuf]) -> Result<(Scene, Option<Camera>, Settings, String)> {
    let i = twopass::scene::input::load(inputs)?;
    Ok((i.scene, i.camera, i.settings, i.stem))
}

/// The preprocess's flags onto the settings (each only where given).
pub fn apply(pass: &PassArgs, s: &mut Settings) {
    pass.mesh.apply(&mut s.mesh);
    pass.hemicube.apply(&mut s.hemicube);
    pass.solver.apply(&mut s.solver);
    pass.raycast.apply(&mut s.raycast);
}

/// The postprocess's flags onto its settings: `--seed`, declared with the
/// hemi-cube's seed, seeds the frustum rotations too.
pub fn apply_render(flags: &RenderFlags, pass: &PassArgs, r: &mut RenderSettings) {
    let flags = RenderFlags {
        seed: pass.hemicube.seed,
        ..flags.clone()
    };
    flags.apply(r);
}

/// The sky and sun flags onto the scene (also for OBJ and glTF input),
/// validated: a bad value is an error naming the flag.
pub fn apply_lights(a: &LightArgs, scene: &mut Scene) -> Result<()> {
    use twopass::scene::light::{Sky, SkyModel, Sun, SUN_ANGULAR_DIAMETER};
    let colour = |flag: &str, v: &[f32]| -> Result<twopass::base::color::Rgb> {
        match *v {
            [g] => Ok(twopass::base::color::Rgb::splat(g)),
            [r, g, b] => Ok(twopass::base::color::Rgb::new(r, g, b)),
            _ => bail!("--{flag}: give one grey value or R,G,B"),
        }
    };
    if let Some(path) = &a.weather {
        let Some(time) = &a.time else {
            bail!("--weather needs --time \"MM-DD HH:MM\" (local standard time)");
        };
        if a.sky_radiance.is_some() || a.sun_direction.is_some() || a.sun_irradiance.is_some() {
            bail!("--weather replaces the sky and the sun: give it without --sky-radiance, --sun-direction or --sun-irradiance");
        }
        let (month, day, hours) = twopass::scene::light::perez::parse_time(time)
            .map_err(|e| anyhow::anyhow!("--time: {e}"))?;
        let weather = twopass::scene::weather::load(path)?;
        let spec = scene.site().copied().unwrap_or_default();
        let (sky, sun, record) = twopass::scene::light::perez::weather_lights(
            &weather,
            &spec,
            twopass::base::math::Vec3::Y,
            month,
            day,
            hours,
        )
        .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
        let lights = scene.lights_mut();
        lights.sky = Some(sky);
        lights.retain(|l| l.as_any().downcast_ref::<Sun>().is_none());
        if let Some(sun) = sun {
            lights.push(sun);
        }
        let r = &weather.records[record];
        eprintln!(
            "weather: {} record {:02}-{:02} hour {} (DNI {} W/m2, DHI {} W/m2); {}",
            path.display(),
            r.stamp.month,
            r.stamp.day,
            r.stamp.hour,
            r.direct_normal,
            r.diffuse_horizontal,
            sky.describe()
        );
    } else if a.time.is_some() {
        bail!("--time needs --weather FILE");
    }
    let lights = scene.lights_mut();
    match (&a.sky_radiance, a.sky_model) {
        (Some(v), model) => {
            let c = colour("sky-radiance", v)?;
            let model = match model {
                Some(SkyModelArg::CieOvercast) => SkyModel::CieOvercast { zenith: c },
                _ => SkyModel::Uniform { radiance: c },
            };
            let up = lights.sky.map_or(twopass::base::math::Vec3::Y, |s| s.up);
            lights.sky = Some(Sky { model, up });
        }
        (None, Some(_)) => {
            bail!("--sky-model needs --sky-radiance (the zenith radiance for cie-overcast)")
        }
        (None, None) => {}
    }
    match (&a.sun_direction, &a.sun_irradiance) {
        (Some(d), Some(e)) => {
            let &[x, y, z] = d.as_slice() else {
                bail!("--sun-direction: give X,Y,Z (towards the sun)");
            };
            let d = twopass::base::math::Vec3::new(x, y, z);
            if !(d.is_finite() && d.length() > 0.0) {
                bail!("--sun-direction: {d} is not a direction");
            }
            lights.retain(|l| l.as_any().downcast_ref::<Sun>().is_none());
            lights.push(Sun {
                direction: d.normalize(),
                irradiance: colour("sun-irradiance", e)?,
                angular_diameter: if a.sun_disc {
                    SUN_ANGULAR_DIAMETER
                } else {
                    0.0
                },
            });
        }
        (Some(_), None) => bail!("--sun-direction needs --sun-irradiance"),
        (None, Some(_)) => bail!("--sun-irradiance needs --sun-direction"),
        (None, None) if a.sun_disc => {
            if lights.of_type::<Sun>().next().is_none() {
                bail!(
                    "--sun-disc needs a sun (--sun-direction and --sun-irradiance, or the scene's)"
                );
            }
            lights.map_sources(|l| {
                let s = l.as_any().downcast_ref::<Sun>()?;
                Some(std::sync::Arc::new(Sun {
                    angular_diameter: SUN_ANGULAR_DIAMETER,
                    ..*s
                }))
            });
        }
        (None, None) => {}
    }
    lights.validate(&twopass::base::error::Location::file("the command line"))?;
    Ok(())
}

pub fn warn_all(scene: &Scene, quiet: bool) {
    if quiet {
        return;
    }
    for w in scene.warnings().iter().take(20) {
        eprintln!("warning: {w}");
    }
    if scene.warnings().len() > 20 {
        eprintln!("warning: ... and {} more", scene.warnings().len() - 20);
    }
}

/// What the preprocess did, in one clause of the summary line.
fn preprocess_summary(r: &PreprocessReport) -> String {
    let s = &r.solve;
    let daylight = if s.sky_power + s.source_power > 0.0 {
        format!(
            "; input {:.4} W (emitted {:.4}, sky {:.4}, light sources {:.4})",
            s.input_power(),
            s.emitted_power,
            s.sky_power,
            s.source_power
        )
    } else {
        String::new()
    };
    let stages = match &r.method {
        MethodReport::Raycast(rc) => format!(
            "{} elements, {} vertices ({} buried), ray-cast preprocess: {} clusters, {} shots, residual {:.1e}; mesh {:.2} s, clusters {:.2} s, transport {:.2} s ({:.1} M rays), solve {:.2} s, direct light {:.2} s ({:.1} M rays), refine {:.2} s ({} passes, +{} elements, +{} vertices, budget {} elements{}, {:.1} M rays), gather {:.2} s ({} rays a vertex)",
            r.n_elements,
            r.n_vertices,
            rc.buried_vertices,
            rc.clusters,
            s.shots,
            s.residual,
            r.seconds_mesh,
            rc.seconds_clusters,
            rc.seconds_transport,
            rc.transport_rays as f64 * 1e-6,
            rc.seconds_solve,
            rc.seconds_direct,
            rc.shadow_rays as f64 * 1e-6,
            rc.refine.seconds,
            rc.refine.passes,
            rc.refine.added_elements,
            rc.refine.added_vertices,
            rc.refine.max_elements,
            if rc.refine.budget_reached { " reached" } else { "" },
            rc.refine.shadow_rays as f64 * 1e-6,
            rc.seconds_gather,
            rc.gather_rays_per_vertex
        ),
        MethodReport::Hemicube(h) => format!(
            "{} elements ({} buried{}), {} vertices, {} patches, {} shots, residual {:.1e}; mesh {:.2} s, form factors {:.2} s, solve {:.2} s",
            r.n_elements,
            h.form_factors.buried,
            if h.refinement_passes > 0 {
                format!(", {} refinement passes", h.refinement_passes)
            } else {
                String::new()
            },
            r.n_vertices,
            r.n_patches,
            s.shots,
            s.residual,
            r.seconds_mesh,
            h.seconds_form_factors,
            h.seconds_solve
        ),
    };
    stages + &daylight
}

/// When the command started and the seconds its input took to load: what
/// the summary lines of a single render and of a camera path both start from.
pub struct Clock {
    pub t0: std::time::Instant,
    pub load: f64,
}

/// The process's peak resident memory (Linux `VmHWM`), for the summary.
fn peak_memory() -> String {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse::<f64>().ok())
        })
        .map_or_else(|| "unknown".into(), |kb| format!("{:.0} MB", kb / 1024.0))
}

/// Numerical symptoms of a preprocess, counted rather than corrected:
/// warnings where the result may be off, log lines where it is expected.
pub fn report_symptoms(r: &PreprocessReport, settings: &Settings) {
    let s = &r.solve;
    let ff = r.hemicube().map(|h| h.form_factors).unwrap_or_default();
    if ff.rows_seeing_backs > ff.buried {
        log::info!(
            "{} elements saw the back of one-sided surfaces (up to {:.0} % of their hemisphere); {} of them lie inside closed objects and are left out",
            ff.rows_seeing_backs,
            ff.max_back_fraction * 100.0,
            ff.buried
        );
    }
    if ff.rows_above_one > 0 {
        eprintln!(
            "warning: {} form-factor rows sum above 1 (max {:.4})",
            ff.rows_above_one, ff.max_row_sum
        );
    }
    if s.patches_over_delivering > 0 {
        log::info!(
            "{} patches deliver more power than they shoot (max ratio {:.3}): {}",
            s.patches_over_delivering,
            s.max_delivery_ratio,
            if r.raycast().is_some() {
                "Monte Carlo noise of the transport; more --transport-rays reduce it"
            } else {
                "hemi-cube aliasing; a finer mesh or resolution reduces it"
            }
        );
    }
    if !s.converged {
        eprintln!(
            "warning: stopped at the shot cap or time limit ({} shots) with residual {:.2e} > threshold {:.0e}{}",
            s.shots,
            s.residual,
            settings.solver.threshold,
            if settings.solver.ambient { " (ambient term added)" } else { "" }
        );
    }
}

/// A command's text output: to `output`, atomically, or to stdout.
pub fn write_text(output: Option<&std::path::Path>, text: &str) -> Result<()> {
    match output {
        Some(p) => twopass::base::image::atomic_write(p, |f| {
            use std::io::Write;
            f.write_all(text.as_bytes())
                .map_err(|e| twopass::Error::io(p, e))
        })?,
        None => print!("{text}"),
    }
    Ok(())
}
