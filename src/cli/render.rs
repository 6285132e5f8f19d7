//! `twopass render` and `twopass solve`: the two passes, or the first one
//! saved, and the summary line of what each stage took.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{bail, Context, Result};

use twopass::render::postprocess::Postprocess;
use twopass::scene::settings::Settings;
use twopass::{Camera, Scene, Solution};

use super::{
    apply, apply_lights, apply_render, is_solution, load_inputs, peak_memory, preprocess_summary,
    report_symptoms, warn_all, Bar, Clock,
};
use crate::{MethodArg, RenderArgs, SolveArgs};

pub fn solve(a: &SolveArgs, progress: &Bar, quiet: bool) -> Result<()> {
    let t0 = Instant::now();
    if !is_solution(&a.output) {
        bail!("{}: a solution file must end in .tpsol", a.output.display());
    }
    let (mut scene, camera, mut settings, _) = load_inputs(&a.inputs)?;
    // `--camera` as `render` takes it: checked before the preprocess.
    let camera = match &a.camera {
        Some(p) => Some(Camera::load(p)?),
        None => camera,
    };
    apply_lights(&a.pass.lights, &mut scene)?;
    warn_all(&scene, quiet);
    apply(&a.pass, &mut settings);
    settings.validate()?;
    let mut solution = Solution::compute(&scene, &settings, progress)?;
    solution.set_camera(camera);
    solution
        .save(&a.output)
        .with_context(|| format!("cannot write {}", a.output.display()))?;
    if !quiet {
        let r = solution.report();
        report_symptoms(r, &settings);
        let size = std::fs::metadata(&a.output).map_or(0, |m| m.len());
        eprintln!(
            "{}: {:.1} MB; {}; total {:.2} s, peak memory {}",
            a.output.display(),
            size as f64 / 1e6,
            preprocess_summary(r),
            t0.elapsed().as_secs_f64(),
            peak_memory()
        );
    }
    Ok(())
}

pub fn render(a: &RenderArgs, progress: &Bar, quiet: bool) -> Result<()> {
    let t0 = Instant::now();
    // A saved solution renders without a preprocess.
    let saved = a.inputs.len() == 1 && is_solution(&a.inputs[0]);
    let (mut scene, file_camera, mut settings, stem) = if saved {
        let stem = a.inputs[0]
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        (Scene::new(), None, Settings::default(), stem)
    } else {
        load_inputs(&a.inputs)?
    };
    if saved && a.pass.lights.any() {
        bail!("the sky and sun flags change the preprocess; give them to `twopass solve`, not with a saved solution");
    }
    if saved && a.method == MethodArg::Pathtrace {
        bail!("the path tracer needs the scene, not a saved solution");
    }
    if a.method == MethodArg::Pathtrace && (a.diffuse_only || a.camera_path.is_some()) {
        bail!("--diffuse-only and --camera-path render with the two-pass method, not --method pathtrace");
    }
    // A saved solution is read once, first: it carries the scene's camera.
    let loaded = if saved {
        Some(Solution::load(&a.inputs[0])?)
    } else {
        None
    };
    let file_camera = file_camera.or_else(|| loaded.as_ref().and_then(|s| s.camera().cloned()));
    apply_lights(&a.pass.lights, &mut scene)?;
    let t_scene = t0.elapsed().as_secs_f64();
    warn_all(&scene, quiet);
    apply(&a.pass, &mut settings);
    apply_render_flags(a, &mut settings);
    settings.validate()?;
    check_sizes(a)?;
    // A camera path: checked (and its output pattern) before any work.
    let frames = super::path::Frames::prepare(a, &stem)?;
    let camera = match frames {
        Some(_) => None,
        None => Some(view_camera(a, file_camera, &scene, saved, quiet)?),
    };
    let output = a
        .output
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("{stem}.png")));
    // Refuse a bad extension before doing any work.
    twopass::base::image::Format::from_path(&output)?;
    let falsecolor = super::falsecolor::prepare(a.falsecolor, &a.scale, &output)?;
    if falsecolor.is_some() && a.camera_path.is_some() {
        bail!("--falsecolor renders one view, not a --camera-path");
    }
    let pathtrace = a.method == MethodArg::Pathtrace;
    super::falsecolor::check_renderer(falsecolor, pathtrace, a.diffuse_only)?;
    if a.method == MethodArg::Pathtrace {
        let camera = camera.expect("a single view");
        let out = (output.as_path(), falsecolor);
        return path_trace(a, &scene, &camera, &settings, out, progress, quiet, t0);
    }
    let solution = if let Some(s) = loaded {
        s
    } else {
        Solution::compute(&scene, &settings, progress)?
    };
    // Loading: the scene files, or the saved solution.
    let t_load = if saved {
        t0.elapsed().as_secs_f64()
    } else {
        t_scene
    };
    let mut post = Postprocess::new(&solution, &settings.render)?;
    let hidden: Vec<&str> = a.hide.iter().map(String::as_str).collect();
    post.hide_objects(&hidden)?;
    let clock = Clock { t0, load: t_load };
    match (frames, camera) {
        (Some(frames), _) => frames.render(&post, a.diffuse_only, &settings.render, quiet, &clock),
        (None, Some(camera)) => {
            let out = (&output, &settings, falsecolor);
            render_view(a, &post, &camera, out, &solution, progress, quiet, &clock)
        }
        (None, None) => unreachable!("a camera path or one view"),
    }
}

/// One view, full or diffuse-only, written to `output` with the summary.
#[allow(clippy::too_many_arguments)]
fn render_view(
    a: &RenderArgs,
    post: &Postprocess,
    camera: &Camera,
    (output, settings, falsecolor): (&PathBuf, &Settings, Option<super::falsecolor::Plan>),
    solution: &Solution,
    progress: &Bar,
    quiet: bool,
    clock: &Clock,
) -> Result<()> {
    let (image, rr) = if a.diffuse_only {
        let t = Instant::now();
        let image = post.render_diffuse(camera)?;
        let rr = twopass::render::postprocess::RenderReport {
            width: camera.width,
            height: camera.height,
            spp: 1,
            seconds: t.elapsed().as_secs_f64(),
            ..Default::default()
        };
        (image, rr)
    } else {
        super::falsecolor::render(post, camera, falsecolor, progress)?
    };
    let t_write = Instant::now();
    super::falsecolor::write(&image, output, settings.render.exposure, falsecolor, quiet)?;
    let t_write = t_write.elapsed().as_secs_f64();
    if !quiet {
        let r = solution.report();
        report_symptoms(r, settings);
        eprintln!(
            "{}: {}x{}{}, {}; load {:.2} s, render {:.2} s ({} edge pixels{}), write {:.2} s; total {:.2} s, peak memory {}",
            output.display(),
            rr.width,
            rr.height,
            if a.diffuse_only { " diffuse only" } else { "" },
            preprocess_summary(r),
            clock.load,
            rr.seconds,
            rr.refined_pixels,
            if rr.frusta > 0 {
                format!(
                    ", {} frusta of {} rays, specular {:.2} s of thread time",
                    rr.frusta, rr.frustum_rays, rr.specular_seconds
                )
            } else {
                String::new()
            },
            t_write,
            clock.t0.elapsed().as_secs_f64(),
            peak_memory()
        );
    }
    Ok(())
}

/// The render flags onto the settings.
fn apply_render_flags(a: &RenderArgs, settings: &mut Settings) {
    let mut flags = a.render.clone();
    // The postprocess's spp (a perfect square); the path tracer takes any
    // count (below).
    if a.method == MethodArg::Pathtrace {
        flags.spp = None;
    }
    apply_render(&flags, &a.pass, &mut settings.render);
}

/// `--width` and `--height` within the image limits.
fn check_sizes(a: &RenderArgs) -> Result<()> {
    for (flag, v) in [("--width", a.width), ("--height", a.height)] {
        if let Some(v) = v {
            if v == 0 || v > twopass::scene::camera::MAX_IMAGE_SIDE {
                bail!(
                    "{flag} {v} is outside 1..={} (image height and width)",
                    twopass::scene::camera::MAX_IMAGE_SIDE
                );
            }
        }
    }
    Ok(())
}

/// The one view of a single render: `--camera`, else the scene's (or the
/// solution's), else one framing the whole scene; resized and validated.
fn view_camera(
    a: &RenderArgs,
    file_camera: Option<Camera>,
    scene: &Scene,
    saved: bool,
    quiet: bool,
) -> Result<Camera> {
    let mut camera = match (&a.camera, file_camera) {
        (Some(p), _) => Camera::load(p)?,
        (None, Some(c)) => c,
        (None, None) if saved => {
            bail!("no camera: this solution was saved without one; give --camera camera.json")
        }
        (None, None) => {
            let (lo, hi) = scene.bounds();
            let up = scene
                .lights()
                .sky
                .map_or(twopass::base::math::Vec3::Y, |s| s.up);
            let c = Camera::framing(lo, hi, up, 512, 512);
            if !quiet {
                eprintln!(
                    "warning: no camera given: framing the whole scene from eye {:?} (give --camera camera.json to choose the view)",
                    c.eye.map(|v| (v * 1000.0).round() / 1000.0)
                );
            }
            c
        }
    };
    camera.resize(a.width, a.height);
    camera
        .validate(&twopass::base::error::Location::file(
            a.camera.clone().unwrap_or_default(),
        ))
        .context("invalid camera")?;
    Ok(camera)
}

/// `--method pathtrace`: the reference path tracer's image of `camera`.
#[allow(clippy::too_many_arguments)]
fn path_trace(
    a: &RenderArgs,
    scene: &Scene,
    camera: &Camera,
    settings: &Settings,
    (output, falsecolor): (&std::path::Path, Option<super::falsecolor::Plan>),
    progress: &Bar,
    quiet: bool,
    t0: Instant,
) -> Result<()> {
    if let Some(t) = a.pass.solver.time_limit {
        if !(t.is_finite() && t > 0.0) {
            bail!("--time-limit must be a positive number of seconds, got {t}");
        }
    }
    let ps = twopass::render::pathtrace::PathSettings {
        spp: a.render.spp.unwrap_or(64),
        seed: a.pass.hemicube.seed.unwrap_or(0),
        time_limit: a.pass.solver.time_limit,
        ..Default::default()
    };
    let (image, rep) = twopass::render::pathtrace::render(scene, camera, &ps, progress)?;
    super::falsecolor::write(&image, output, settings.render.exposure, falsecolor, quiet)?;
    if !quiet {
        eprintln!(
            "{}: {}x{}, path traced at {} spp in {:.2} s ({:.2} M samples/s); total {:.2} s",
            output.display(),
            camera.width,
            camera.height,
            rep.spp,
            rep.seconds,
            (camera.width * camera.height) as f64 * rep.spp as f64 / rep.seconds / 1e6,
            t0.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
