//! `twopass view`: loads a solution (or solves a scene), bakes it to GLB,
//! builds the postprocess once and serves the walkthrough viewer
//! ([`twopass::output::view`]: the routes, the query checks and the worker pool
//! live in the library, where they are unit-tested; this file only loads,
//! binds and prints the URL).

use std::net::{IpAddr, SocketAddr};
use std::sync::Arc;

use anyhow::{anyhow, bail, Context, Result};

use twopass::scene::settings::{RenderFlags, Settings};
use twopass::{Camera, Solution};

use super::{apply, apply_lights, apply_render, is_solution, load_inputs, warn_all, Bar};
use crate::ViewArgs;

pub fn view(a: &ViewArgs, progress: &Bar, quiet: bool) -> Result<()> {
    let saved = a.inputs.len() == 1 && is_solution(&a.inputs[0]);
    if saved && a.pass.lights.any() {
        bail!("the sky and sun flags change the preprocess; give them to `twopass solve`, not with a saved solution");
    }
    // The refinements use the settings `twopass render` would: a saved
    // solution's defaults, or the scene file's [render], then the flags.
    let (solution, file_camera, mut settings) = if saved {
        let s = Solution::load(&a.inputs[0])?;
        (s, None, Settings::default())
    } else {
        let (mut scene, camera, mut settings, _) = load_inputs(&a.inputs)?;
        apply_lights(&a.pass.lights, &mut scene)?;
        warn_all(&scene, quiet);
        apply(&a.pass, &mut settings);
        settings.validate()?;
        let mut s = Solution::compute(&scene, &settings, progress)?;
        s.set_camera(camera.clone());
        (s, camera, settings)
    };
    // `view`'s own four postprocess flags (their help is the viewer's).
    let flags = RenderFlags {
        spp: a.spp,
        edge_spp: a.edge_spp,
        exposure: a.exposure,
        specular_depth: a.specular_depth,
        ..RenderFlags::default()
    };
    apply_render(&flags, &a.pass, &mut settings.render);
    settings.validate()?;
    let camera = match file_camera.or_else(|| solution.camera().cloned()) {
        Some(c) => c,
        None => framing(&solution),
    };
    camera
        .validate(&twopass::base::error::Location::file(&a.inputs[0]))
        .context("invalid camera")?;
    let glb = bake(&solution, settings.render.exposure)?;
    // The solution lives as long as the server, which is the process.
    let solution: &'static Solution = Box::leak(Box::new(solution));
    let post = twopass::render::postprocess::Postprocess::new(solution, &settings.render)?;
    let viewer = Arc::new(twopass::output::view::Viewer::new(
        post,
        camera,
        glb,
        settings.render.exposure,
        solution.mesh().lights().sky.as_ref(),
    ));
    let addr = SocketAddr::new(a.bind, a.port);
    if !a.bind.is_loopback() {
        eprintln!(
            "warning: --bind {}: the viewer is reachable from other machines; it has no authentication and each /refine costs a render",
            a.bind
        );
    }
    let server =
        tiny_http::Server::http(addr).map_err(|e| anyhow!("cannot listen on {addr}: {e}"))?;
    let actual = server
        .server_addr()
        .to_ip()
        .ok_or_else(|| anyhow!("{addr}: not an IP address"))?;
    let host = match actual.ip() {
        IpAddr::V6(ip) => format!("[{ip}]"),
        ip => ip.to_string(),
    };
    // The one line on stdout: scripts and tests read the port from it.
    println!("twopass view: serving http://{host}:{}/", actual.port());
    use std::io::Write;
    let _ = std::io::stdout().flush();
    twopass::output::view::serve(server, viewer);
    Ok(())
}

/// A framing of the solution's vertices, for solutions saved without a
/// camera.
fn framing(solution: &Solution) -> Camera {
    let p = solution.mesh().positions();
    let lo = p
        .iter()
        .fold(twopass::base::math::Vec3::splat(f32::MAX), |a, &b| a.min(b));
    let hi = p
        .iter()
        .fold(twopass::base::math::Vec3::splat(f32::MIN), |a, &b| a.max(b));
    let up = solution
        .mesh()
        .lights()
        .sky
        .map_or(twopass::base::math::Vec3::Y, |s| s.up);
    Camera::framing(lo, hi, up, 640, 480)
}

/// The GLB the page draws (`twopass export`'s; the page reads `_RADIANCE`
/// and applies the exposure itself).
fn bake(solution: &Solution, exposure: f32) -> Result<Vec<u8>> {
    let options = twopass::output::export::ExportOptions {
        exposure,
        camera: false,
        seal: true,
        ..Default::default()
    };
    twopass::output::export::glb(solution, &options).context("baking the solution to GLB")
}
