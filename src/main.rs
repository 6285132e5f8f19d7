//! The `twopass` command line: render, view factors, scene info.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Mutex;
use std::time::Instant;

use anyhow::{bail, Context, Result};
use clap::{Args, Parser, Subcommand, ValueEnum};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use twopass::progress::Progress;
use twopass::scene::file::SceneFile;
use twopass::settings::{Method, Mode, Settings};
use twopass::viewfactors::ViewFactorSettings;
use twopass::{Camera, Scene, Solution};

/// A two-pass global-illumination renderer: hemi-cube radiosity preprocess and
/// view-dependent postprocess (Wallace, Cohen & Greenberg 1987).
#[derive(Parser)]
#[command(name = "twopass", version, about, long_about = None)]
struct Cli {
    /// Show no progress bars and no summary.
    #[arg(long, short, global = true)]
    quiet: bool,
    /// More log output (-v info, -vv debug).
    #[arg(long, short, global = true, action = clap::ArgAction::Count)]
    verbose: u8,
    /// Worker threads; 0 uses every core.
    #[arg(long, global = true, default_value_t = 0)]
    threads: usize,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene (a TOML scene file, OBJ files with --camera, or a saved .tpsol solution) to EXR, PNG or PFM.
    Render(RenderArgs),
    /// Run the view-independent preprocess only and save the solution (.tpsol) for rendering any number of views.
    Solve(SolveArgs),
    /// Compute the surface-to-surface view-factor matrix between an OBJ's named objects.
    Viewfactors(ViewFactorArgs),
    /// Describe a scene and its mesh: objects, materials, patches, elements, vertices.
    Info(InfoArgs),
    /// Compare a linear image (EXR or PFM) with a reference: RMSE, relative and clamped RMSE, means, a difference picture.
    Compare(CompareArgs),
}

#[derive(Args)]
struct CompareArgs {
    /// The image to judge (.exr or .pfm).
    test: PathBuf,
    /// The reference (.exr or .pfm), same size.
    reference: PathBuf,
    /// Write a false-colour difference picture (red: brighter, blue: darker) here (.png).
    #[arg(long)]
    diff: Option<PathBuf>,
    /// Clamped difference shown at full colour in --diff [default: 0.1].
    #[arg(long, default_value_t = 0.1)]
    diff_scale: f32,
    /// The reference's own clamped RMSE against the truth, removed in quadrature (0.00053 for the shared Cornell reference).
    #[arg(long, default_value_t = 0.0)]
    noise: f64,
    /// Binary PGM mask: also report the masked region's mean over the reference's.
    #[arg(long)]
    mask: Option<PathBuf>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

/// Settings that override the scene file's (or the defaults).
#[derive(Args, Clone)]
struct PassArgs {
    /// Largest patch edge in scene units [default: scene diagonal / 10].
    #[arg(long)]
    patch_size: Option<f32>,
    /// Largest element edge in scene units [default: scene diagonal / 45].
    #[arg(long)]
    element_size: Option<f32>,
    /// Hemi-cube resolution, even, 4..=4096 [default: 100].
    #[arg(long)]
    hemicube_resolution: Option<u32>,
    /// Do not rotate each element's hemi-cube about its normal (rotation turns aliasing into noise).
    #[arg(long)]
    no_rotate: bool,
    /// Seed of all pseudo-random choices (hemi-cube and frustum rotations, path-tracer samples) [default: 0].
    #[arg(long)]
    seed: Option<u64>,
    /// Stop shooting when unshot power / emitted power falls below this [default: 1e-4].
    #[arg(long)]
    threshold: Option<f64>,
    /// Stop after this many shots at most [default: 10000000].
    #[arg(long)]
    max_shots: Option<u64>,
    /// Add the ambient term of Cohen et al. 1988 to a solution stopped early (previews).
    #[arg(long)]
    ambient: bool,
    /// Transfers to include: direct (light straight from emitters), diffuse (radiosity without specular-to-diffuse), full [default: full].
    #[arg(long, value_enum)]
    mode: Option<ModeArg>,
    /// Mirrors (and filters) followed by the preprocess, 0..=2 deep [default: 1].
    #[arg(long)]
    mirror_depth: Option<u32>,
    /// Passes of adaptive subdivision where the radiosity varies across an element, 0..=8 [default: 0].
    #[arg(long)]
    adaptive: Option<u32>,
    /// Relative difference between an element's radiosity and the value interpolated at its centre that splits it [default: 0.25].
    #[arg(long)]
    adaptive_threshold: Option<f32>,
    /// Preprocess: hemicube (the paper's; memory grows as elements x patches), raycast (clustered shooters, vertex receivers; memory linear in the scene), or auto (hemicube while its factors fit in 0.4 GB) [default: auto].
    #[arg(long, value_enum)]
    preprocess: Option<PreprocessArg>,
    /// Ray-cast preprocess: shooter clusters to aim for; 0 = one per 64 elements, 256..=4096 [default: 0].
    #[arg(long)]
    clusters: Option<u32>,
    /// Ray-cast preprocess: rays each cluster shoots to find its transport [default: 1024].
    #[arg(long)]
    transport_rays: Option<u32>,
    /// Ray-cast preprocess: shadow rays from each vertex to the emitters [default: 64].
    #[arg(long)]
    light_samples: Option<u32>,
    /// Ray-cast preprocess: final-gather rays from each vertex; 0 = a quick preview from the cluster solution [default: 256].
    #[arg(long)]
    gather_rays: Option<u32>,
    /// Seconds the preprocess may take: shooting stops (use --ambient to fill in) and the ray-cast final gather is thinned to fit. With --method pathtrace: stop after the pass that crosses this many seconds.
    #[arg(long)]
    time_limit: Option<f64>,
}

#[derive(Clone, Copy, ValueEnum)]
enum PreprocessArg {
    Auto,
    Hemicube,
    Raycast,
}

#[derive(Clone, Copy, PartialEq, ValueEnum)]
enum MethodArg {
    Twopass,
    Pathtrace,
}

#[derive(Clone, Copy, ValueEnum)]
enum ModeArg {
    Direct,
    Diffuse,
    Full,
}

#[derive(Args)]
struct RenderArgs {
    /// A .toml scene file, one or more .obj files, a folder of .obj files, or a saved .tpsol solution.
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    /// Output image: .exr (linear radiance), .png (display, sRGB) or .pfm [default: <scene>.png].
    #[arg(long, short)]
    output: Option<PathBuf>,
    /// Camera JSON (eye, target, up, vfov_deg, width, height); overrides the scene file's.
    #[arg(long)]
    camera: Option<PathBuf>,
    /// Image width in pixels (overrides the camera's).
    #[arg(long)]
    width: Option<u32>,
    /// Image height in pixels (overrides the camera's).
    #[arg(long)]
    height: Option<u32>,
    /// Samples per pixel, a perfect square [default: 64].
    #[arg(long)]
    spp: Option<u32>,
    /// Samples per pixel on pixels straddling an emitter's outline, a perfect square; 0 = off [default: 256].
    #[arg(long)]
    edge_spp: Option<u32>,
    /// Exposure in stops for PNG output [default: 0].
    #[arg(long)]
    exposure: Option<f32>,
    /// Rendering method: the two-pass method, or the reference path tracer.
    #[arg(long, value_enum, default_value_t = MethodArg::Twopass)]
    method: MethodArg,
    /// Specular bounces the postprocess follows; beyond them specular surfaces count as diffuse; 0 = diffuse only. Ideal mirrors and clear glass cost one ray a bounce, but each glossy bounce multiplies the cost by up to its frustum's pixel count [default: 2].
    #[arg(long)]
    specular_depth: Option<u32>,
    /// Frustum resolution on the first bounce and after it, e.g. `15,10` (one number: both) [default: 15,10].
    #[arg(long, value_delimiter = ',', num_args = 1..=2)]
    frustum: Option<Vec<u32>>,
    /// Frusta per image pixel on glossy surfaces [default: 1].
    #[arg(long)]
    frusta_per_pixel: Option<u32>,
    /// Do not rotate the frusta per pixel (shows the paper's Figure 6a plaid aliasing).
    #[arg(long)]
    no_frustum_rotation: bool,
    /// How frusta see: one BVH ray per pixel centre, or the paper's z-buffer of the culled scene (the same point sampling) [default: raycast].
    #[arg(long, value_enum)]
    frustum_visibility: Option<VisibilityArg>,
    /// Leave these objects out of the image (a cut-away view; they still light the scene and show in reflections).
    #[arg(long, value_delimiter = ',')]
    hide: Vec<String>,
    #[command(flatten)]
    pass: PassArgs,
}

#[derive(Clone, Copy, ValueEnum)]
enum VisibilityArg {
    Raycast,
    Zbuffer,
}

#[derive(Clone, Copy, ValueEnum)]
enum VfFormat {
    Json,
    Csv,
}

#[derive(Args)]
struct ViewFactorArgs {
    /// OBJ files; each named object or group is one surface.
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = VfFormat::Json)]
    format: VfFormat,
    /// Write to this file instead of standard output.
    #[arg(long, short)]
    output: Option<PathBuf>,
    /// Hemi-cube resolution (even, 4..=4096).
    #[arg(long, default_value_t = 256)]
    resolution: u32,
    /// Elements across each object's largest side (the emitter-side average).
    #[arg(long, default_value_t = 24)]
    subdivisions: u32,
    /// Seed of the hemi-cube rotations.
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

#[derive(Args)]
struct SolveArgs {
    /// A .toml scene file, or one or more .obj files.
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    /// The solution file to write (.tpsol).
    #[arg(long, short, required = true)]
    output: PathBuf,
    #[command(flatten)]
    pass: PassArgs,
}

#[derive(Args)]
struct InfoArgs {
    /// A .toml scene file, or one or more .obj files.
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    #[command(flatten)]
    pass: PassArgs,
}

/// Progress on stderr through indicatif; nothing when quiet.
struct Bar {
    quiet: bool,
    bar: Mutex<Option<ProgressBar>>,
}

impl Progress for Bar {
    fn start(&self, stage: &str, total: u64) {
        if self.quiet {
            return;
        }
        let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
        bar.set_style(
            ProgressStyle::with_template(
                "{msg:>14} [{bar:40}] {percent:>3}% {elapsed_precise} eta {eta}",
            )
            .expect("valid template")
            .progress_chars("=> "),
        );
        bar.set_message(stage.to_string());
        *self.bar.lock().expect("progress lock") = Some(bar);
    }
    fn advance(&self, n: u64) {
        if let Some(b) = self.bar.lock().expect("progress lock").as_ref() {
            b.inc(n);
        }
    }
    fn finish(&self) {
        if let Some(b) = self.bar.lock().expect("progress lock").take() {
            b.finish_and_clear();
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let level = match cli.verbose {
        0 => "warn",
        1 => "info",
        _ => "debug",
    };
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or(level)).init();
    if cli.threads > 0 {
        if let Err(e) = rayon::ThreadPoolBuilder::new()
            .num_threads(cli.threads)
            .build_global()
        {
            eprintln!("error: cannot set up {} threads: {e}", cli.threads);
            return ExitCode::FAILURE;
        }
    }
    let progress = Bar {
        quiet: cli.quiet,
        bar: Mutex::new(None),
    };
    let result = match &cli.command {
        Command::Render(a) => render(a, &progress, cli.quiet),
        Command::Viewfactors(a) => viewfactors(a, &progress),
        Command::Info(a) => info(a),
        Command::Solve(a) => solve(a, &progress, cli.quiet),
        Command::Compare(a) => compare(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            progress.finish();
            eprintln!("error: {e}");
            for cause in e.chain().skip(1) {
                eprintln!("  caused by: {cause}");
            }
            ExitCode::FAILURE
        }
    }
}

fn is_solution(p: &Path) -> bool {
    p.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("tpsol"))
}

fn solve(a: &SolveArgs, progress: &Bar, quiet: bool) -> Result<()> {
    let t0 = Instant::now();
    if !is_solution(&a.output) {
        bail!("{}: a solution file must end in .tpsol", a.output.display());
    }
    let (scene, _, mut settings, _) = load_inputs(&a.inputs)?;
    warn_all(&scene, quiet);
    apply(&a.pass, &mut settings);
    settings.validate()?;
    let solution = Solution::compute(&scene, &settings, progress)?;
    solution
        .save(&a.output)
        .with_context(|| format!("cannot write {}", a.output.display()))?;
    if !quiet {
        let r = solution.report();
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

/// A scene from the inputs: one TOML file, or OBJ files.
fn load_inputs(inputs: &[PathBuf]) -> Result<(Scene, Option<Camera>, Settings, String)> {
    let is_toml = |p: &Path| {
        p.extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("toml"))
    };
    let is_obj = |p: &Path| p.extension().is_some_and(|e| e.eq_ignore_ascii_case("obj"));
    let stem = inputs[0]
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "render".into());
    if inputs.len() == 1 && is_toml(&inputs[0]) {
        let SceneFile {
            scene,
            camera,
            settings,
            ..
        } = twopass::scene::file::load(&inputs[0])?;
        return Ok((scene, camera, settings, stem));
    }
    if inputs.len() == 1 && inputs[0].is_dir() {
        let scene = Scene::load_obj_dir(&inputs[0])?;
        return Ok((scene, None, Settings::default(), stem));
    }
    if let Some(bad) = inputs.iter().find(|p| !is_obj(p)) {
        bail!(
            "{}: expected one .toml scene file or one or more .obj files",
            bad.display()
        );
    }
    let scene = Scene::load_obj_files(inputs)?;
    Ok((scene, None, Settings::default(), stem))
}

fn apply(pass: &PassArgs, s: &mut Settings) {
    if let Some(v) = pass.patch_size {
        s.mesh.max_patch_size = Some(v);
    }
    if let Some(v) = pass.element_size {
        s.mesh.max_element_size = Some(v);
    }
    if let Some(v) = pass.hemicube_resolution {
        s.hemicube.resolution = v;
    }
    if pass.no_rotate {
        s.hemicube.rotate = false;
    }
    if let Some(v) = pass.seed {
        s.hemicube.seed = v;
    }
    if let Some(v) = pass.threshold {
        s.solver.threshold = v;
    }
    if let Some(v) = pass.max_shots {
        s.solver.max_shots = v;
    }
    if pass.ambient {
        s.solver.ambient = true;
    }
    if let Some(m) = pass.mode {
        s.solver.mode = match m {
            ModeArg::Direct => Mode::Direct,
            ModeArg::Diffuse => Mode::Diffuse,
            ModeArg::Full => Mode::Full,
        };
    }
    if let Some(d) = pass.mirror_depth {
        s.hemicube.mirror_depth = d;
    }
    if let Some(n) = pass.adaptive {
        s.mesh.adaptive_passes = n;
    }
    if let Some(t) = pass.adaptive_threshold {
        s.mesh.adaptive_threshold = t;
    }
    if let Some(m) = pass.preprocess {
        s.solver.method = match m {
            PreprocessArg::Auto => Method::Auto,
            PreprocessArg::Hemicube => Method::Hemicube,
            PreprocessArg::Raycast => Method::Raycast,
        };
    }
    if let Some(v) = pass.clusters {
        s.raycast.clusters = v;
    }
    if let Some(v) = pass.transport_rays {
        s.raycast.transport_rays = v;
    }
    if let Some(v) = pass.light_samples {
        s.raycast.light_samples = v;
    }
    if let Some(v) = pass.gather_rays {
        s.raycast.gather_rays = v;
    }
    if let Some(t) = pass.time_limit {
        s.solver.time_limit = Some(t);
    }
}

fn warn_all(scene: &Scene, quiet: bool) {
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

fn render(a: &RenderArgs, progress: &Bar, quiet: bool) -> Result<()> {
    let t0 = Instant::now();
    // A saved solution renders without a preprocess.
    let saved = a.inputs.len() == 1 && is_solution(&a.inputs[0]);
    let (scene, file_camera, mut settings, stem) = if saved {
        let stem = a.inputs[0]
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        (Scene::new(), None, Settings::default(), stem)
    } else {
        load_inputs(&a.inputs)?
    };
    let t_scene = t0.elapsed().as_secs_f64();
    warn_all(&scene, quiet);
    apply(&a.pass, &mut settings);
    if let Some(v) = a.spp {
        settings.render.spp = v;
    }
    if let Some(v) = a.edge_spp {
        settings.render.edge_spp = v;
    }
    if let Some(v) = a.exposure {
        settings.render.exposure = v;
    }
    if let Some(v) = a.specular_depth {
        settings.render.specular_depth = v;
    }
    if let Some(v) = &a.frustum {
        settings.render.frustum = [v[0], *v.get(1).unwrap_or(&v[0])];
    }
    if let Some(v) = a.frusta_per_pixel {
        settings.render.frusta_per_pixel = v;
    }
    if a.no_frustum_rotation {
        settings.render.rotate_frusta = false;
    }
    if let Some(v) = a.frustum_visibility {
        settings.render.frustum_visibility = match v {
            VisibilityArg::Raycast => twopass::settings::FrustumVisibility::Raycast,
            VisibilityArg::Zbuffer => twopass::settings::FrustumVisibility::Zbuffer,
        };
    }
    if let Some(v) = a.pass.seed {
        settings.render.seed = v;
    }
    settings.validate()?;
    let mut camera = match (&a.camera, file_camera) {
        (Some(p), _) => Camera::load(p)?,
        (None, Some(c)) => c,
        (None, None) => {
            bail!("no camera: give --camera camera.json (or a [camera] table in a scene file)")
        }
    };
    if let Some(w) = a.width {
        camera.width = w;
    }
    if let Some(h) = a.height {
        camera.height = h;
    }
    camera
        .validate(&twopass::error::Location::file(
            a.camera.clone().unwrap_or_default(),
        ))
        .context("invalid camera")?;
    let output = a
        .output
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("{stem}.png")));
    // Refuse a bad extension before doing any work.
    twopass::image::Format::from_path(&output)?;
    if a.method == MethodArg::Pathtrace {
        if saved {
            bail!("the path tracer needs the scene, not a saved solution");
        }
        if let Some(t) = a.pass.time_limit {
            if !(t.is_finite() && t > 0.0) {
                bail!("--time-limit must be a positive number of seconds, got {t}");
            }
        }
        let ps = twopass::pathtrace::PathSettings {
            spp: a.spp.unwrap_or(64),
            seed: a.pass.seed.unwrap_or(0),
            time_limit: a.pass.time_limit,
            ..Default::default()
        };
        let (image, rep) = twopass::pathtrace::render(&scene, &camera, &ps, progress)?;
        image
            .write(&output, settings.render.exposure)
            .with_context(|| format!("cannot write {}", output.display()))?;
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
        return Ok(());
    }
    let solution = if saved {
        Solution::load(&a.inputs[0])?
    } else {
        Solution::compute(&scene, &settings, progress)?
    };
    // Loading: the scene files, or the saved solution.
    let t_load = if saved {
        t0.elapsed().as_secs_f64()
    } else {
        t_scene
    };
    let mut post = twopass::postprocess::Postprocess::new(&solution, &settings.render)?;
    let hidden: Vec<&str> = a.hide.iter().map(String::as_str).collect();
    post.hide_objects(&hidden)?;
    let (image, rr) = post.render(&camera, progress)?;
    let t_write = Instant::now();
    image
        .write(&output, settings.render.exposure)
        .with_context(|| format!("cannot write {}", output.display()))?;
    let t_write = t_write.elapsed().as_secs_f64();
    if !quiet {
        let r = solution.report();
        let s = &r.solve;
        let ff = &r.form_factors;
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
                "{} patches deliver more power than they shoot (max ratio {:.3}): hemi-cube aliasing; a finer mesh or resolution reduces it",
                s.patches_over_delivering,
                s.max_delivery_ratio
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
        eprintln!(
            "{}: {}x{}, {}; load {:.2} s, render {:.2} s ({} edge pixels{}), write {:.2} s; total {:.2} s, peak memory {}",
            output.display(),
            rr.width,
            rr.height,
            preprocess_summary(r),
            t_load,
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
            t0.elapsed().as_secs_f64(),
            peak_memory()
        );
    }
    Ok(())
}

/// What the preprocess did, in one clause of the summary line.
fn preprocess_summary(r: &twopass::radiosity::PreprocessReport) -> String {
    let s = &r.solve;
    let refined = if r.refinement_passes > 0 {
        format!(", {} refinement passes", r.refinement_passes)
    } else {
        String::new()
    };
    match &r.raycast {
        Some(rc) => format!(
            "{} elements, {} vertices ({} buried), ray-cast preprocess: {} clusters, {} shots, residual {:.1e}; mesh {:.2} s, clusters {:.2} s, transport {:.2} s ({:.1} M rays), solve {:.2} s, direct light {:.2} s ({:.1} M rays), gather {:.2} s ({} rays a vertex)",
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
            r.seconds_solve - rc.seconds_direct - rc.seconds_gather,
            rc.seconds_direct,
            rc.shadow_rays as f64 * 1e-6,
            rc.seconds_gather,
            rc.gather_rays_per_vertex
        ),
        None => format!(
            "{} elements ({} buried{}), {} vertices, {} patches, {} shots, residual {:.1e}; mesh {:.2} s, form factors {:.2} s, solve {:.2} s",
            r.n_elements,
            r.form_factors.buried,
            refined,
            r.n_vertices,
            r.n_patches,
            s.shots,
            s.residual,
            r.seconds_mesh,
            r.seconds_form_factors,
            r.seconds_solve
        ),
    }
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

fn viewfactors(a: &ViewFactorArgs, progress: &Bar) -> Result<()> {
    let scene = Scene::load_obj_files(&a.inputs)?;
    warn_all(&scene, progress.quiet);
    let settings = ViewFactorSettings {
        resolution: a.resolution,
        subdivisions: a.subdivisions,
        seed: a.seed,
    };
    let vf = twopass::viewfactors::compute(&scene, &settings, progress)?;
    let text = match a.format {
        VfFormat::Json => serde_json::to_string_pretty(&vf)? + "\n",
        VfFormat::Csv => vf.to_csv(),
    };
    match &a.output {
        Some(p) => twopass::image::atomic_write(p, |f| {
            use std::io::Write;
            f.write_all(text.as_bytes())
                .map_err(|e| twopass::Error::io(p, e))
        })?,
        None => print!("{text}"),
    }
    Ok(())
}

fn info(a: &InfoArgs) -> Result<()> {
    let (scene, camera, mut settings, _) = load_inputs(&a.inputs)?;
    warn_all(&scene, false);
    apply(&a.pass, &mut settings);
    settings.validate()?;
    let mesh = twopass::Mesh::build(&scene, &settings.mesh)?;
    let (lo, hi) = scene.bounds();
    println!("polygons   {}", scene.polygons().len());
    println!("area       {:.6}", scene.total_area());
    println!("bounds     {lo} .. {hi} (diagonal {})", scene.diagonal());
    println!("objects    {}", scene.objects().len());
    for o in scene.objects() {
        let n = scene
            .polygons()
            .iter()
            .filter(|p| scene.object(p.object).name == o.name)
            .count();
        println!("  {:<24} {n} polygons", o.name);
    }
    println!("materials  {}", scene.materials().len());
    for m in scene.materials() {
        let mut extra = String::new();
        if !m.td.is_black() {
            extra += &format!(" td {:?}", m.td.0);
        }
        if !m.ks.is_black() {
            extra += &format!(" ks {:?} spread {}", m.ks.0, m.spread);
        }
        if !m.tf.is_black() {
            extra += &format!(" tf {:?} ior {} tspread {}", m.tf.0, m.ior, m.tspread);
            if m.tspread_map.is_some() {
                extra += " (translucency map)";
            }
        }
        if m.dielectric {
            extra += " dielectric";
        }
        if m.thin {
            extra += " thin";
        }
        println!(
            "  {:<24} kd {:?} emission {:?}{extra}{}",
            m.name,
            m.kd.0,
            m.emission.0,
            if m.two_sided { " two-sided" } else { "" }
        );
    }
    println!("surfaces   {}", mesh.surfaces().len());
    println!("patches    {}", mesh.patches().len());
    println!("elements   {}", mesh.elements().len());
    println!("vertices   {}", mesh.n_vertices());
    match camera {
        Some(c) => println!(
            "camera     eye {:?} target {:?} {}x{}",
            c.eye, c.target, c.width, c.height
        ),
        None => println!("camera     none (give --camera to render)"),
    }
    Ok(())
}

fn compare(a: &CompareArgs) -> Result<()> {
    let test = twopass::Image::read(&a.test)?;
    let reference = twopass::Image::read(&a.reference)?;
    let Some(m) = twopass::image::compare(&test, &reference, a.noise) else {
        bail!(
            "{} is {}x{} but {} is {}x{}",
            a.test.display(),
            test.width(),
            test.height(),
            a.reference.display(),
            reference.width(),
            reference.height()
        );
    };
    if !(a.diff_scale.is_finite() && a.diff_scale > 0.0) {
        bail!("--diff-scale must be positive, got {}", a.diff_scale);
    }
    let mask_ratio = match &a.mask {
        Some(p) => {
            let (w, h, mask) = twopass::image::read_pgm_mask(p)?;
            if (w, h) != (test.width(), test.height()) {
                bail!(
                    "{}: the mask is {w}x{h}, the images {}x{}",
                    p.display(),
                    test.width(),
                    test.height()
                );
            }
            let (t, r) = (
                twopass::image::masked_mean(&test, &mask),
                twopass::image::masked_mean(&reference, &mask),
            );
            Some([t[0] / r[0], t[1] / r[1], t[2] / r[2]])
        }
        None => None,
    };
    if let Some(p) = &a.diff {
        let d =
            twopass::image::difference_image(&test, &reference, a.diff_scale).expect("same size");
        d.write(p, 0.0)?;
    }
    if a.json {
        let mut v = serde_json::to_value(m)?;
        if let Some(r) = mask_ratio {
            v["mask_mean_ratio"] = serde_json::json!(r);
        }
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        println!("finite                     {}", m.finite);
        println!("rmse                       {:.6}", m.rmse);
        println!("relative rmse              {:.4} %", 100.0 * m.rel_rmse);
        println!("clamped rmse               {:.6}", m.rmse_clamped);
        println!(
            "clamped relative rmse      {:.4} %",
            100.0 * m.rel_rmse_clamped
        );
        if a.noise > 0.0 {
            println!(
                "  reference noise removed  {:.4} %",
                100.0 * m.rel_rmse_clamped_debiased
            );
        }
        println!(
            "mean test                  {:.6} {:.6} {:.6}",
            m.mean_test[0], m.mean_test[1], m.mean_test[2]
        );
        println!(
            "mean reference             {:.6} {:.6} {:.6}",
            m.mean_reference[0], m.mean_reference[1], m.mean_reference[2]
        );
        if let Some(r) = mask_ratio {
            println!(
                "masked mean ratio          {:.4} {:.4} {:.4}",
                r[0], r[1], r[2]
            );
        }
    }
    Ok(())
}
