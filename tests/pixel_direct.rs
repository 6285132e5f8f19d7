//! Direct light at the pixel (issue 19) against closed forms, in both
//! preprocesses, on meshes far too coarse for interpolated direct light
//! (one element a plane; each test also shows the interpolated render
//! misses the closed form, so it can fail):
//!
//! - a point light of intensity I at height h over a plane of reflectance
//!   rho: L = rho I cos^3 theta / (pi h^2) at every pixel;
//! - an emitting square of radiance L_e above a plane: L = rho L_e F, F the
//!   point-to-rectangle factor by the closed form for a point below a
//!   corner of a parallel rectangle, summed over the four rectangles the
//!   point's foot cuts it into (Howell's catalogue, C-11);
//! - a sun of 0.53 degrees behind a straight edge at height d: the shadow
//!   edge at its geometric place and the penumbra the visible share of the
//!   disc (a circular segment), d tan 0.53 degrees wide;
//! - no double counting: a closed furnace of emitting walls shows
//!   L_e / (1 - rho) with direct light at the pixel as without.

use std::f64::consts::PI;

use twopass::base::image::Image;
use twopass::base::progress::Silent;
use twopass::render::postprocess;
use twopass::scene::file;
use twopass::scene::settings::{DirectLighting, Method};
use twopass::Solution;

const METHODS: [Method; 2] = [Method::Hemicube, Method::Raycast];

/// Renders the scene `text` (its camera) with `method` and `direct`.
fn render(text: &str, method: Method, direct: DirectLighting) -> Image {
    let mut f = file::parse(text, std::path::Path::new("pixel_direct.toml")).expect("valid scene");
    f.settings.solver.method = method;
    f.settings.solver.threshold = 1e-6;
    f.settings.render.direct = direct;
    // Every sample carries an estimate, so a pixel is the mean of the
    // closed form over its sample grid ([`pixel_mean`]).
    f.settings.render.direct_samples = f.settings.render.spp;
    let sol = Solution::compute(&f.scene, &f.settings, &Silent).expect("solves");
    let camera = f.camera.expect("the scene has a camera");
    postprocess::render(&sol, &camera, &f.settings.render, &Silent)
        .expect("renders")
        .0
}

/// A camera at height `eye_h` over the origin looking straight down (+x
/// to the image's right, +z down the image), `w x w` pixels seeing the
/// square `[-half, half]^2` of the plane y = 0.
fn camera_down(eye_h: f32, half: f32, w: u32) -> String {
    let vfov = 2.0 * (half / eye_h).atan().to_degrees();
    format!(
        "[camera]\neye = [0, {eye_h}, 0]\ntarget = [0, 0, 0]\nup = [0, 0, -1]\nvfov_deg = {vfov}\nwidth = {w}\nheight = {w}\n"
    )
}

/// The point of the plane y = 0 pixel `(x, y)`'s centre sees, for
/// [`camera_down`].
fn ground(x: u32, y: u32, half: f32, w: u32) -> (f64, f64) {
    let u = ((x as f64 + 0.5) / w as f64 * 2.0 - 1.0) * half as f64;
    let v = ((y as f64 + 0.5) / w as f64 * 2.0 - 1.0) * half as f64;
    (u, v)
}

/// Samples per pixel side at the default 64 spp.
const GRID: u32 = 8;

/// The mean of `f` over the points of the plane pixel `(x, y)`'s `GRID x
/// GRID` samples see (their centres, as the postprocess places them).
fn pixel_mean(x: u32, y: u32, half: f32, w: u32, f: impl Fn(f64, f64) -> f64) -> f64 {
    let mut sum = 0.0;
    for j in 0..GRID {
        for i in 0..GRID {
            let (u, v) = ground(x * GRID + i, y * GRID + j, half, w * GRID);
            sum += f(u, v);
        }
    }
    sum / (GRID * GRID) as f64
}

/// A square plane `[-s, s]^2` at y = 0 facing up, one element.
fn plane(material: &str, s: f32) -> String {
    format!(
        "[[objects]]\nmaterial = \"{material}\"\npolygon = [[{m}, 0, {m}], [{m}, 0, {s}], [{s}, 0, {s}], [{s}, 0, {m}]]\n",
        m = -s
    )
}

/// One element per polygon, whatever its size.
const COARSE: &str =
    "[mesh]\nmax_patch_size = 1000\nmax_element_size = 1000\nadaptive_passes = 0\n";

/// The largest relative error of `img` against `want(x, y)` over pixels
/// where `want` is above `floor`.
fn worst(img: &Image, want: impl Fn(u32, u32) -> f64, floor: f64) -> f64 {
    let mut worst: f64 = 0.0;
    for y in 0..img.height() {
        for x in 0..img.width() {
            let w = want(x, y);
            if w > floor {
                let got = img.get(x, y).r() as f64;
                worst = worst.max((got - w).abs() / w);
            }
        }
    }
    worst
}

#[test]
fn a_point_light_over_a_plane_gives_rho_i_cos3_over_pi_h2_at_every_pixel() {
    let (h, intensity, rho, half, w) = (2.0f64, 40.0f64, 0.5f64, 3.0f32, 48u32);
    let text = format!(
        "{}[materials]\nwhite = {{ kd = {rho} }}\n{}{COARSE}[[light]]\nposition = [0, {h}, 0]\nintensity = {intensity}\n",
        camera_down(6.0, half, w),
        plane("white", 20.0)
    );
    let want = |x, y| {
        pixel_mean(x, y, half, w, |u, v| {
            let cos = h / (h * h + u * u + v * v).sqrt();
            rho * intensity * cos.powi(3) / (PI * h * h)
        })
    };
    for method in METHODS {
        let pixel = worst(&render(&text, method, DirectLighting::Pixel), want, 0.0);
        assert!(pixel < 3e-3, "{method:?}: per-pixel direct off by {pixel}");
        let interpolated = worst(
            &render(&text, method, DirectLighting::Interpolated),
            want,
            0.0,
        );
        assert!(
            interpolated > 0.2,
            "{method:?}: the interpolated render should miss the falloff, {interpolated}"
        );
    }
}

/// The factor from a point to a parallel rectangle `a x b` at height `h`
/// whose corner is straight above it (Howell C-11).
fn corner_factor(a: f64, b: f64, h: f64) -> f64 {
    let (x, y) = (a / h, b / h);
    let (sx, sy) = ((1.0 + x * x).sqrt(), (1.0 + y * y).sqrt());
    (x / sx * (y / sx).atan() + y / sy * (x / sy).atan()) / (2.0 * PI)
}

/// The factor from the point `(u, v)` of the plane to the rectangle
/// `[x0, x1] x [z0, z1]` at height `h` facing down: signed sums of corner
/// rectangles.
fn rectangle_factor(u: f64, v: f64, (x0, x1, z0, z1): (f64, f64, f64, f64), h: f64) -> f64 {
    let part = |dx: f64, dz: f64| dx.signum() * dz.signum() * corner_factor(dx.abs(), dz.abs(), h);
    part(x1 - u, z1 - v) - part(x0 - u, z1 - v) - part(x1 - u, z0 - v) + part(x0 - u, z0 - v)
}

#[test]
fn an_emitting_square_lights_each_pixel_by_its_exact_factor() {
    let (h, le, rho, half, w) = (1.0f64, 3.0f64, 0.6f64, 2.5f32, 48u32);
    let rect = (-0.5, 0.5, -0.3, 0.3);
    // Radiance le: emission is given as radiance in the scene format.
    let text = format!(
        "{}[materials]\nwhite = {{ kd = {rho} }}\nlamp = {{ kd = 0, emission = {le} }}\n{}{COARSE}[[objects]]\nmaterial = \"lamp\"\npolygon = [[{x0}, {h}, {z0}], [{x1}, {h}, {z0}], [{x1}, {h}, {z1}], [{x0}, {h}, {z1}]]\n",
        camera_down(0.9, half, w),
        plane("white", 20.0),
        x0 = rect.0,
        x1 = rect.1,
        z0 = rect.2,
        z1 = rect.3,
    );
    let want = |x, y| {
        pixel_mean(x, y, half, w, |u, v| {
            rho * le * rectangle_factor(u, v, rect, h)
        })
    };
    for method in METHODS {
        let img = render(&text, method, DirectLighting::Pixel);
        let pixel = worst(&img, want, 1e-3);
        assert!(pixel < 5e-3, "{method:?}: per-pixel direct off by {pixel}");
        let interpolated = worst(
            &render(&text, method, DirectLighting::Interpolated),
            want,
            1e-3,
        );
        assert!(interpolated > 0.1, "{method:?}: {interpolated}");
    }
}

/// The visible share of a uniform disc of angular radius `alpha` whose
/// centre stands `beta` (angle) past a straight edge on the lit side.
fn disc_share(beta: f64, alpha: f64) -> f64 {
    if beta <= -alpha {
        return 0.0;
    }
    if beta >= alpha {
        return 1.0;
    }
    0.5 + (beta * (alpha * alpha - beta * beta).sqrt() + alpha * alpha * (beta / alpha).asin())
        / (PI * alpha * alpha)
}

#[test]
fn a_suns_shadow_edge_and_penumbra_are_where_the_disc_puts_them() {
    // A black roof over x < 0 at height d; the sun overhead, 0.53 degrees.
    let (d, e_sun, rho, half, w) = (10.0f64, 100.0f64, 0.5f64, 0.08f32, 64u32);
    let alpha = (0.53f64 / 2.0).to_radians();
    let text = format!(
        "{}[materials]\nwhite = {{ kd = {rho} }}\nblack = {{ kd = 0 }}\n{}{COARSE}[[objects]]\nmaterial = \"black\"\npolygon = [[-50, {d}, -50], [0, {d}, -50], [0, {d}, 50], [-50, {d}, 50]]\n[sun]\ndirection = [0, 1, 0]\nirradiance = {e_sun}\nangular_diameter = 0.53\n",
        camera_down(0.5, half, w),
        plane("white", 20.0),
    );
    let full = rho * e_sun / PI;
    for method in METHODS {
        let img = render(&text, method, DirectLighting::Pixel);
        // Each column's mean over its rows (the edge runs down the image).
        let mut worst: f64 = 0.0;
        let mut half_way = None;
        for x in 0..w {
            let mean: f64 = (0..w).map(|y| img.get(x, y).r() as f64).sum::<f64>() / w as f64;
            let (u, _) = ground(x, 0, half, w);
            let want = disc_share((u / d).atan(), alpha);
            worst = worst.max((mean / full - want).abs());
            if half_way.is_none() && mean / full >= 0.5 {
                half_way = Some(u);
            }
        }
        // Penumbra d tan(0.53 deg) = 92.5 mm over 80 px of 2.5 mm.
        assert!(worst < 0.03, "{method:?}: profile off by {worst}");
        let edge = half_way.expect("the lit side is in view");
        assert!(edge.abs() < 0.004, "{method:?}: edge at {edge} m");
        let interpolated = render(&text, method, DirectLighting::Interpolated);
        let mid = interpolated.get(w / 2, w / 2).r() as f64 / full;
        let far = interpolated.get(w - 1, w / 2).r() as f64 / full;
        assert!(
            (far - 1.0).abs() > 0.05 || (mid - 0.5).abs() > 0.05,
            "{method:?}: interpolation over a 40 m element cannot place the edge ({mid}, {far})"
        );
    }
}

#[test]
fn a_furnace_shows_le_over_one_minus_rho_with_direct_light_at_the_pixel() {
    let (le, rho) = (1.0f64, 0.5f64);
    let text = format!(
        "[camera]\neye = [0.5, 0.5, 0.1]\ntarget = [0.5, 0.45, 1]\nup = [0, 1, 0]\nvfov_deg = 80\nwidth = 32\nheight = 32\n[materials]\nwall = {{ kd = {rho}, emission = {le} }}\n[[objects]]\nbox = {{ min = [0, 0, 0], max = [1, 1, 1], inward = true }}\nmaterial = \"wall\"\n[mesh]\nmax_element_size = 0.1\n"
    );
    let want = le / (1.0 - rho);
    for method in METHODS {
        for direct in [DirectLighting::Pixel, DirectLighting::Interpolated] {
            let img = render(&text, method, direct);
            let err = worst(&img, |_, _| want, 0.0);
            assert!(err < 0.01, "{method:?} {direct:?}: {err}");
        }
    }
}

/// An emitter wider than `PIXEL_EMITTER_SPACINGS` receiver spacings (a
/// 30 m ceiling over 1 m elements) stays in the solution: the per-pixel
/// render is the interpolated one, bit for bit, and lit (the direct light
/// is neither added twice nor lost).
#[test]
fn a_wide_emitter_stays_in_the_solution() {
    let text = format!(
        "{}[materials]\nwhite = {{ kd = 0.5 }}\nlamp = {{ kd = 0, emission = 1 }}\n{}[[objects]]\nmaterial = \"lamp\"\npolygon = [[-15, 3, -15], [15, 3, -15], [15, 3, 15], [-15, 3, 15]]\n[mesh]\nmax_patch_size = 4\nmax_element_size = 1\n",
        camera_down(2.5, 4.0, 24),
        plane("white", 20.0)
    );
    for method in METHODS {
        let pixel = render(&text, method, DirectLighting::Pixel);
        let interpolated = render(&text, method, DirectLighting::Interpolated);
        assert_eq!(pixel.pixels(), interpolated.pixels(), "{method:?}");
        let mean = pixel.pixels().iter().map(|p| p.r() as f64).sum::<f64>() / 576.0;
        // Under a 30 m square 3 m up, the floor's middle sees most of it:
        // L = rho L_e F with F near 0.9.
        assert!(mean > 0.35 && mean < 0.5, "{method:?}: mean {mean}");
    }
}

/// The same estimator at any point, for callers that want irradiance
/// rather than an image (sensors, light-map texels): at points of the
/// plane under an emitting square and a point light, the direct
/// irradiance is `pi L_e F + I cos / d^2`, exactly, where both are
/// wholly seen; without a split (interpolated direct light) there is none.
#[test]
fn the_direct_irradiance_at_a_point_is_the_closed_form() {
    let (h, le, intensity) = (1.0f64, 3.0f64, 5.0f64);
    let rect = (-0.5, 0.5, -0.3, 0.3);
    let lamp_at = (2.0f64, 1.5f64, 0.5f64);
    let text = format!(
        "{}[materials]\nwhite = {{ kd = 0.6 }}\nlamp = {{ kd = 0, emission = {le} }}\n{}{COARSE}[[objects]]\nmaterial = \"lamp\"\npolygon = [[{x0}, {h}, {z0}], [{x1}, {h}, {z0}], [{x1}, {h}, {z1}], [{x0}, {h}, {z1}]]\n[[light]]\nposition = [{lx}, {ly}, {lz}]\nintensity = {intensity}\n",
        camera_down(0.9, 2.0, 8),
        plane("white", 20.0),
        x0 = rect.0,
        x1 = rect.1,
        z0 = rect.2,
        z1 = rect.3,
        lx = lamp_at.0,
        ly = lamp_at.1,
        lz = lamp_at.2,
    );
    let f = file::parse(&text, std::path::Path::new("probe.toml")).expect("valid scene");
    let up = glam::Vec3::Y;
    for method in METHODS {
        let mut settings = f.settings;
        settings.solver.method = method;
        let sol = Solution::compute(&f.scene, &settings, &Silent).expect("solves");
        let post = postprocess::Postprocess::new(&sol, &settings.render).expect("prepares");
        for (u, v) in [(0.0, 0.0), (0.7, -0.2), (-1.3, 0.9), (2.5, 0.4)] {
            let p = glam::Vec3::new(u as f32, 0.0, v as f32);
            let got = post
                .direct_irradiance(p, up, up, 16, 7)
                .expect("the render computes direct light per pixel")
                .r() as f64;
            let (dx, dy, dz) = (lamp_at.0 - u, lamp_at.1, lamp_at.2 - v);
            let d2 = dx * dx + dy * dy + dz * dz;
            let want =
                PI * le * rectangle_factor(u, v, rect, h) + intensity * (dy / d2.sqrt()) / d2;
            let err = (got - want).abs() / want;
            assert!(err < 2e-3, "{method:?} at ({u}, {v}): {got} against {want}");
        }
        let mut interpolated = settings.render;
        interpolated.direct = DirectLighting::Interpolated;
        let post = postprocess::Postprocess::new(&sol, &interpolated).expect("prepares");
        assert!(post
            .direct_irradiance(glam::Vec3::ZERO, up, up, 16, 7)
            .is_none());
    }
}
