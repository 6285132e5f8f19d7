//! What daylight costs the renderers: the Cornell box (examples/cornell-box)
//! and its polished-floor variant (examples/glossy-cornell), 256 x 256,
//! rendered without lights other than the lamp, then with a uniform sky
//! (escaping primary samples and frustum rays see it, outline refinement
//! of the sky's edges) and with a sky and a sun (plus the glint's shadow
//! ray per specular shading). The postprocess alone is measured (the
//! preprocess's daylight is not what is measured here), at the scene's
//! settings and with the outline refinement off (`edge_spp` 0: the lookups
//! alone); the path tracer at 16 spp. The figure is the process's CPU
//! seconds (user + system, all threads, from /proc/self/stat) per render,
//! averaged over 7 renders (path tracer: 4): the work done, which a machine
//! shared with other jobs disturbs far less than the wall time.
//!
//!     cargo bench --bench daylight_render
//!
//! Figures go to BENCHMARKS.md ("Daylight in the renderers").

use std::path::Path;

use twopass::base::math::Vec3;
use twopass::base::progress::Silent;
use twopass::render::pathtrace::{self, PathSettings};
use twopass::render::postprocess::Postprocess;
use twopass::scene::file;
use twopass::scene::light::{Sky, Sun};
use twopass::{Rgb, Solution};

/// CPU seconds (user + system) this process has used so far (Linux).
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap();
    // Fields after the command name (which may hold spaces) in brackets.
    let rest = &stat[stat.rfind(')').unwrap() + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    // utime and stime are fields 14 and 15 of the whole line.
    let ticks: f64 = f[11].parse::<f64>().unwrap() + f[12].parse::<f64>().unwrap();
    ticks / 100.0
}

/// Mean CPU seconds of `n` runs of `f`.
fn cpu_mean(n: u32, mut f: impl FnMut()) -> f64 {
    let c0 = cpu_seconds();
    for _ in 0..n {
        f();
    }
    (cpu_seconds() - c0) / n as f64
}

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    println!(
        "{:<16} {:<8} {:>7} {:>8} {:>9} {:>8} {:>7} {:>7} {:>7}",
        "scene", "lights", "post cpu", "refined", "no-edge", "PT 16", "post", "no-edge", "PT"
    );
    for name in ["cornell-box", "glossy-cornell"] {
        let f = file::load(&root.join("examples").join(name).join("scene.toml")).unwrap();
        let cam = f.camera.clone().unwrap();
        let mut base = None;
        for lights in ["none", "sky", "sky+sun"] {
            let mut scene = f.scene.clone();
            let l = scene.lights_mut();
            if lights != "none" {
                l.sky = Some(Sky::uniform(Rgb::new(0.5, 0.6, 0.8)));
            }
            if lights == "sky+sun" {
                l.push(Sun {
                    direction: Vec3::new(0.2, 0.4, -1.0).normalize(),
                    irradiance: Rgb::splat(10.0),
                    angular_diameter: 0.0,
                });
            }
            let sol = Solution::compute(&scene, &f.settings, &Silent).unwrap();
            let time = |edge_spp: u32| {
                let mut settings = f.settings.render;
                settings.edge_spp = edge_spp;
                let post = Postprocess::new(&sol, &settings).unwrap();
                let mut refined = 0;
                let cpu = cpu_mean(7, || {
                    refined = post.render(&cam, &Silent).unwrap().1.refined_pixels;
                });
                (cpu, refined)
            };
            let (best, refined) = time(f.settings.render.edge_spp);
            let (no_edge, _) = time(0);
            let s = PathSettings {
                spp: 16,
                ..Default::default()
            };
            let pt = cpu_mean(4, || {
                pathtrace::render(&scene, &cam, &s, &Silent).unwrap();
            });
            let (b_post, b_edge, b_pt) = *base.get_or_insert((best, no_edge, pt));
            let pct = |a: f64, b: f64| format!("{:+.1}%", 100.0 * (a / b - 1.0));
            println!(
                "{:<16} {:<8} {:>7.3} {:>8} {:>9.3} {:>8.3} {:>7} {:>7} {:>7}",
                name,
                lights,
                best,
                refined,
                no_edge,
                pt,
                pct(best, b_post),
                pct(no_edge, b_edge),
                pct(pt, b_pt)
            );
        }
    }
}
