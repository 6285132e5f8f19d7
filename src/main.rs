//! The `twopass` command line: the arguments (clap) and the dispatch; each
//! command lives in [`cli`] (`render`/`solve` in `cli::render`, `export` in
//! `cli::export`, `radiation` in `cli::radiation`, the
//! inspection tools in `cli::tools`), the shared plumbing (progress bars,
//! scene loading, flags onto settings, the summary) in `cli` itself.

mod cli;

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Mutex;

use clap::{Args, Parser, Subcommand, ValueEnum};

use twopass::base::progress::Progress;
use twopass::scene::settings::{HemicubeFlags, MeshFlags, RaycastFlags, RenderFlags, SolverFlags};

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
    /// Render a scene (a TOML scene file, a glTF 2.0 .gltf/.glb, OBJ files with --camera, or a saved .tpsol solution) to EXR, PNG or PFM.
    Render(RenderArgs),
    /// Run the view-independent preprocess only and save the solution (.tpsol) for rendering any number of views.
    Solve(SolveArgs),
    /// Bake a saved solution (.tpsol) into glTF 2.0 (.glb, or .gltf with an embedded buffer) or binary PLY: per-vertex diffuse radiance in COLOR_0 (scaled by the exposure, clamped) and _RADIANCE (unscaled), unlit materials; see docs/export.md.
    Export(ExportArgs),
    /// Bake a scene (solved first) or a saved solution into a light-mapped GLB: a UV atlas (TEXCOORD_1), the lighting per texel (direct light by shadow rays, no leaks), unlit materials showing base colour x light, the light map as EXR and PNG beside; see docs/export.md.
    Bake(BakeArgs),
    /// Compute the surface-to-surface view-factor matrix between an OBJ's (or a glTF's) named objects.
    Viewfactors(ViewFactorArgs),
    /// Radiative heat exchange between the model's grey, diffuse surfaces by the net radiation method: each surface's net heat flux and the unknown temperatures, from emissivities and temperatures or imposed fluxes (--surfaces FILE.toml).
    Radiation(RadiationArgs),
    /// Describe a scene and its mesh: objects, materials, patches, elements, vertices.
    Info(InfoArgs),
    /// Compare a linear image (EXR or PFM) with a reference: RMSE, relative and clamped RMSE, means, a difference picture.
    Compare(CompareArgs),
    /// Illuminance (lux) at sensor points from a scene (solved first) or a saved .tpsol: CSV `x,y,z,dx,dy,dz,lux` in input order or JSON with the summary (E min, mean, max, U0 = E min / E mean), the summary on stderr.
    Illuminance(IlluminanceArgs),
    /// The year's hourly illuminance at sensors and the LM-83 metrics by daylight coefficients: DIR/illuminance.csv (one row per sensor, one column per hour, lux), DIR/metrics.json and metrics.csv (DA300, UDI100_2000, direct_sun_hours per sensor; sDA300_50, ASE1000_250), occupied 08:00-18:00 local standard time, blinds not modelled.
    Annual(AnnualArgs),
    /// Walk through a solution in the browser: serves a WebGL 2 viewer of the baked mesh (127.0.0.1 unless --bind) that fetches the full two-pass image from /refine (sides up to 2048) when the camera rests.
    View(ViewArgs),
}

#[derive(Args)]
struct ViewArgs {
    /// A saved .tpsol solution, or a scene (.toml, .gltf/.glb, .obj files) to solve first.
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    /// TCP port; 0 picks a free one (the URL printed on stdout names it).
    #[arg(long, default_value_t = 8417)]
    port: u16,
    /// Address to listen on. Anything but loopback exposes the viewer (no authentication; each /refine is a render) and prints a warning.
    #[arg(long, default_value = "127.0.0.1")]
    bind: std::net::IpAddr,
    /// Exposure in stops, of the WebGL frame and the refined PNGs alike [default: 0].
    #[arg(long)]
    exposure: Option<f32>,
    /// Samples per pixel of the refinements (a perfect square) [default: 64].
    #[arg(long)]
    spp: Option<u32>,
    /// Samples per pixel on emitter outlines in the refinements; 0 = off [default: 256].
    #[arg(long)]
    edge_spp: Option<u32>,
    /// Specular bounces of the refinements [default: 2].
    #[arg(long)]
    specular_depth: Option<u32>,
    #[command(flatten)]
    pass: PassArgs,
}

#[derive(Args)]
struct AnnualArgs {
    /// The scene (.toml, .gltf/.glb, .obj files); its [site] table gives north (and the location, else the weather file's).
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    /// The weather file: EPW, or Radiance's .wea.
    #[arg(long, required = true)]
    weather: PathBuf,
    /// Sensors, one a line: `x y z dx dy dz` (Radiance's .pts).
    #[arg(long, required = true)]
    points: PathBuf,
    /// The folder to write (made if missing).
    #[arg(long, short, required = true, value_name = "DIR")]
    output: PathBuf,
    /// Also draw DIR/sDA.png (each sensor's DA300) and DIR/ASE.png (its hours of direct sun) over the grid.
    #[arg(long)]
    plot: bool,
    /// The sky's patches: Reinhart MF 1 (Tregenza's 145 + ground), 2 or 4.
    #[arg(long, default_value_t = 1)]
    sky_subdivision: u32,
    /// Gather rays per sensor for its daylight coefficients.
    #[arg(long, default_value_t = 1024)]
    rays: u32,
    /// Seed of the sensors' rays.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    #[command(flatten)]
    pass: PassArgs,
}

#[derive(Args)]
struct IlluminanceArgs {
    /// A saved .tpsol solution, or a scene (.toml, .gltf/.glb, .obj files) to solve first.
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    /// Sensors, one a line: `x y z dx dy dz` (position and the direction faced; Radiance's .pts; `#` comments and blank lines ignored).
    #[arg(long, conflicts_with = "workplane")]
    points: Option<PathBuf>,
    /// The EN 12464-1 grid over the floor at this height (scene units), facing up: spacing 0.2 x 5^log10(d) m, a 0.5 m border.
    #[arg(long)]
    workplane: Option<f32>,
    /// The file to write: .csv or .json.
    #[arg(long, short, required = true)]
    output: PathBuf,
    /// Gather rays per sensor for the light from the solution.
    #[arg(long, default_value_t = 256)]
    rays: u32,
    /// Direct-light estimates per sensor (shadow rays to every source and emitter).
    #[arg(long, default_value_t = 16)]
    direct_estimates: u32,
    /// Seed of the sensors' rays.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Light the scene by a CIE overcast sky alone (every light source and emitting surface off) and add the column daylight_factor_percent = 100 E / E_h, E_h = 7 pi L_z / 9.
    #[arg(long)]
    daylight_factor: bool,
    /// Also draw the sensors seen from above as a .png: lux in false colour (viridis), isolux lines at the legend's ticks where the sensors form a regular grid, and the legend.
    #[arg(long, value_name = "PLAN.png")]
    plot: Option<PathBuf>,
    #[command(flatten)]
    scale: ScaleArgs,
    #[command(flatten)]
    pass: PassArgs,
}

#[derive(Args)]
struct ExportArgs {
    /// The saved solution (.tpsol, from `twopass solve`).
    input: PathBuf,
    /// The file to write: .glb (binary glTF), .gltf (glTF JSON, buffer embedded as a data URI) or .ply (binary PLY with vertex colours).
    #[arg(long, short, required = true)]
    output: PathBuf,
    /// Exposure in stops: COLOR_0 (PLY: red green blue) is the radiance times 2^exposure, clamped to 1 [default: 0, as for `render`].
    #[arg(long, allow_hyphen_values = true)]
    exposure: Option<f32>,
    /// Leave the scene's camera out of the glTF (by default a node after the objects' nodes holds it).
    #[arg(long)]
    no_camera: bool,
    /// What the vertex colours show: the diffuse radiance, or the illuminance (lux) on the surface, in false colour (viridis on --scale/--log; the scale in asset.extras.twopass.illuminance) with the lux in `_ILLUMINANCE` (PLY: `illuminance`).
    #[arg(long, value_enum, default_value_t = QuantityArg::Radiance)]
    quantity: QuantityArg,
    #[command(flatten)]
    scale: ScaleArgs,
}

#[derive(Clone, Copy, PartialEq, ValueEnum)]
enum QuantityArg {
    Radiance,
    Illuminance,
}

#[derive(Args)]
struct BakeArgs {
    /// A saved .tpsol solution, or a scene (.toml, .gltf/.glb, .obj files) to solve first.
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    /// The GLB to write; OUT.lightmap.exr and OUT.lightmap.png go beside it.
    #[arg(long, short, required = true)]
    output: PathBuf,
    /// Light-map side in texels (one page; the texel density is fitted to fill it). With --texel-density: the side of each page [default there: 2048].
    #[arg(long)]
    lightmap: Option<u32>,
    /// Texels per unit length of the scene (pages of --lightmap, as many as needed).
    #[arg(long, allow_hyphen_values = true)]
    texel_density: Option<f32>,
    /// Sub-points on a side of each texel (1..=8) [default: 3].
    #[arg(long, default_value_t = 3)]
    samples: u32,
    /// Exposure in stops of the PNG images and COLOR_0 [default: 0, as for `render`].
    #[arg(long, allow_hyphen_values = true)]
    exposure: Option<f32>,
    /// Leave the scene's camera out of the glTF.
    #[arg(long)]
    no_camera: bool,
    /// Chart the surfaces anew even where the input (glTF) has its own light-map UVs (TEXCOORD_1), which are otherwise kept as the atlas.
    #[arg(long)]
    rechart: bool,
    #[command(flatten)]
    pass: PassArgs,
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

/// Settings that override the scene file's (or the defaults): the
/// preprocess's groups, declared with their settings in `twopass::scene::settings`.
#[derive(Args, Clone)]
struct PassArgs {
    #[command(flatten)]
    mesh: MeshFlags,
    #[command(flatten)]
    hemicube: HemicubeFlags,
    #[command(flatten)]
    solver: SolverFlags,
    #[command(flatten)]
    raycast: RaycastFlags,
    #[command(flatten)]
    lights: LightArgs,
}

/// The sky and the sun, added to (or replacing) the scene's own.
#[derive(Args, Clone)]
struct LightArgs {
    /// A uniform sky of this radiance (W sr^-1 m^-2), grey or R,G,B, from every direction no surface covers; with --sky-model cie-overcast, the zenith radiance. Replaces the scene's sky.
    #[arg(long, value_delimiter = ',', num_args = 1, allow_hyphen_values = true)]
    sky_radiance: Option<Vec<f32>>,
    /// How the sky's radiance varies: uniform (the whole sphere) or cie-overcast (L_z (1 + 2 cos theta) / 3 above the horizon, +Y up) [default: uniform].
    #[arg(long, value_enum)]
    sky_model: Option<SkyModelArg>,
    /// A sun in this direction (X,Y,Z towards the sun; normalised); needs --sun-irradiance. Replaces the scene's suns.
    #[arg(long, value_delimiter = ',', num_args = 1, allow_hyphen_values = true)]
    sun_direction: Option<Vec<f32>>,
    /// The sun's irradiance (W m^-2 on a plane facing it), grey or R,G,B.
    #[arg(long, value_delimiter = ',', num_args = 1, allow_hyphen_values = true)]
    sun_irradiance: Option<Vec<f32>>,
    /// Give the sun its 0.53 degree disc (soft shadows) instead of a point.
    #[arg(long)]
    sun_disc: bool,
    /// A weather file (EPW, or Radiance .wea): with --time, the scene's sky and suns are replaced by that hour's Perez sky and disc sun. The location is the scene's [site] if it gives one, else the file's; north is always the scene's.
    #[arg(long, value_name = "FILE")]
    weather: Option<std::path::PathBuf>,
    /// The local standard time "MM-DD HH:MM" of --weather: the record of the hour containing it (EPW hour ending ceil(HH:MM)), the sun exactly then.
    #[arg(long, value_name = "MM-DD HH:MM")]
    time: Option<String>,
}

impl LightArgs {
    fn any(&self) -> bool {
        self.sky_radiance.is_some()
            || self.sky_model.is_some()
            || self.sun_direction.is_some()
            || self.sun_irradiance.is_some()
            || self.sun_disc
            || self.weather.is_some()
            || self.time.is_some()
    }
}

#[derive(Clone, Copy, PartialEq, ValueEnum)]
enum SkyModelArg {
    Uniform,
    CieOvercast,
}

#[derive(Clone, Copy, PartialEq, ValueEnum)]
enum MethodArg {
    Twopass,
    Pathtrace,
}

#[derive(Args)]
struct RenderArgs {
    /// A .toml scene file, a .gltf or .glb file, one or more .obj files, a folder of .obj files, or a saved .tpsol solution.
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    /// Output image: .exr (linear radiance), .png (display, sRGB) or .pfm [default: <scene>.png].
    #[arg(long, short)]
    output: Option<PathBuf>,
    /// Camera JSON (eye, target, up, vfov_deg, width, height); overrides the scene file's.
    #[arg(long)]
    camera: Option<PathBuf>,
    /// Render every frame of a camera path (JSON: {"cameras": [...]} or {"keyframes": [...], "frames": N}; docs/scene-format.md); -o is then a pattern such as frames/%04d.png.
    #[arg(long, conflicts_with = "camera")]
    camera_path: Option<PathBuf>,
    /// The diffuse solution only, fast: one sample at each pixel centre, Gouraud-interpolated vertex radiosities, no outline refinement, no specular part (what the baked mesh shows in a rasteriser).
    #[arg(long, conflicts_with_all = ["spp", "edge_spp", "specular_depth", "frustum", "frusta_per_pixel", "rotate_frusta", "frustum_visibility"])]
    diffuse_only: bool,
    /// Image width in pixels (overrides the camera's).
    #[arg(long)]
    width: Option<u32>,
    /// Image height in pixels (overrides the camera's).
    #[arg(long)]
    height: Option<u32>,
    #[command(flatten)]
    render: RenderFlags,
    /// Rendering method: the two-pass method, or the reference path tracer.
    // Its id is not `method`, the preprocess's (`--preprocess`).
    #[arg(long, id = "renderer", value_name = "METHOD", value_enum, default_value_t = MethodArg::Twopass)]
    method: MethodArg,
    /// Leave these objects out of the image (a cut-away view; they still light the scene and show in reflections).
    #[arg(long, value_delimiter = ',')]
    hide: Vec<String>,
    /// Write a false-colour picture with a legend (viridis; a .png) instead of the display image: `luminance`, the image's cd/m2; `illuminance`, the lux falling on the surface seen at each pixel (as `rpict -i`; black where no surface is seen).
    #[arg(long, value_enum, value_name = "QUANTITY")]
    falsecolor: Option<FalseColorArg>,
    #[command(flatten)]
    scale: ScaleArgs,
    #[command(flatten)]
    pass: PassArgs,
}

#[derive(Clone, Copy, PartialEq, ValueEnum)]
enum FalseColorArg {
    Luminance,
    Illuminance,
}

/// The false-colour scale of `render --falsecolor` and `illuminance --plot`.
#[derive(Args, Clone, Copy)]
struct ScaleArgs {
    /// The false-colour scale's top (cd/m2 or lux) [default: the round number, 1, 2 or 5 x 10^k, at or above the 99th percentile].
    #[arg(long = "scale", value_name = "MAX", allow_hyphen_values = true)]
    max: Option<f64>,
    /// A logarithmic false-colour scale over this many decades below the top [default: linear from 0].
    #[arg(long = "log", value_name = "DECADES", allow_hyphen_values = true)]
    decades: Option<f64>,
}

#[derive(Clone, Copy, ValueEnum)]
enum VfFormat {
    Json,
    Csv,
}

#[derive(Args)]
struct ViewFactorArgs {
    /// OBJ files, or one .gltf/.glb file; each named object or group (glTF: each node's mesh) is one surface.
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = VfFormat::Json)]
    format: VfFormat,
    /// Write to this file instead of standard output.
    #[arg(long, short)]
    output: Option<PathBuf>,
    #[command(flatten)]
    factors: VfSettingsArgs,
}

/// How the view factors are computed (`viewfactors` and `radiation`).
#[derive(Args)]
struct VfSettingsArgs {
    /// Hemi-cube resolution (even, 4..=4096).
    #[arg(long, default_value_t = 256)]
    resolution: u32,
    /// Elements across each object's largest side (the emitter-side average).
    #[arg(long, default_value_t = 24)]
    subdivisions: u32,
    /// Seed of the hemi-cube rotations.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// hemicube: hemi-cubes at element centres, made reciprocal (fast);
    /// exact: exact contour integrals, adaptively area-integrated, with
    /// obstruction by the blockers' projections (each pair to 1e-4;
    /// --resolution and --subdivisions unused).
    #[arg(long, value_enum, default_value_t = VfAccuracy::Hemicube)]
    accuracy: VfAccuracy,
}

#[derive(Args)]
struct RadiationArgs {
    /// The model, as `viewfactors` reads it: OBJ files or one .gltf/.glb; each named object is one surface (lengths in metres).
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    /// The surfaces file (TOML): [surroundings] temperature, and per object [surface.NAME] with emissivity and temperature (K) or heat_flux (W/m2); docs/radiation.md.
    #[arg(long, required = true)]
    surfaces: PathBuf,
    /// Write to this file (.json or .csv) instead of standard output (JSON).
    #[arg(long, short)]
    output: Option<PathBuf>,
    /// Add the matrix of Gebhart factors (the fraction of what each surface emits that each surface, and the surroundings, absorb) to the JSON output.
    #[arg(long)]
    gebhart: bool,
    #[command(flatten)]
    factors: VfSettingsArgs,
}

#[derive(Clone, Copy, ValueEnum)]
enum VfAccuracy {
    Hemicube,
    Exact,
}

#[derive(Args)]
struct SolveArgs {
    /// A .toml scene file, a .gltf or .glb file, or one or more .obj files.
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    /// The solution file to write (.tpsol).
    #[arg(long, short, required = true)]
    output: PathBuf,
    /// Camera JSON (eye, target, up, vfov_deg, width, height) saved with the solution as its default view (what `render x.tpsol` and `view` start from); overrides the scene file's. OBJ inputs have no camera otherwise.
    #[arg(long)]
    camera: Option<PathBuf>,
    #[command(flatten)]
    pass: PassArgs,
}

#[derive(Args)]
struct InfoArgs {
    /// A .toml scene file, a .gltf or .glb file, or one or more .obj files.
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    #[command(flatten)]
    pass: PassArgs,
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
    let progress = cli::Bar {
        quiet: cli.quiet,
        bar: Mutex::new(None),
    };
    let result = match &cli.command {
        Command::Render(a) => cli::render::render(a, &progress, cli.quiet),
        Command::Viewfactors(a) => cli::tools::viewfactors(a, &progress),
        Command::Radiation(a) => cli::radiation::radiation(a, &progress),
        Command::Info(a) => cli::tools::info(a),
        Command::Solve(a) => cli::render::solve(a, &progress, cli.quiet),
        Command::Compare(a) => cli::tools::compare(a),
        Command::View(a) => cli::view::view(a, &progress, cli.quiet),
        Command::Export(a) => cli::export::export(a, cli.quiet),
        Command::Illuminance(a) => cli::illuminance::illuminance(a, &progress, cli.quiet),
        Command::Annual(a) => cli::annual::annual(a, &progress, cli.quiet),
        Command::Bake(a) => cli::bake::bake(a, &progress, cli.quiet),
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
