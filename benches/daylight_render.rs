//! What daylight costs the renderers: the Cornell box (examples/cornell-box)
//! and its polished-floor variant (examples/glossy-cornell), 256 x 256,
//! rendered without lights other than the lamp, then with a uniform sky
//! (escaping primary samples and frustum rays see it, outline refinement
//! of the sky's edges) and with a sky and a sun (plus the glint's shadow
//! ray per specular shading). The postprocess alone is timed, on the same
//! solution for every variant (the preprocess's daylight is not what is
//! measured here), best of 3; the path tracer at 16 spp, best of 2.
//!
//!     cargo bench --bench daylight_render
//!
//! Figures go to BENCHMARKS.md ("Daylight in the renderers").

use std::path::Path;
use std::time::Instant;

use twopass::light::{Sky, Sun};
use twopass::math::Vec3;
use twopass::pathtrace::{self, PathSettings};
use twopass::postprocess::Postprocess;
use twopass::progress::Silent;
use twopass::scene::file;
use twopass::{Rgb, Solution};

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    println!(
        "{:<16} {:<10} {:>9} {:>8} {:>9} {:>12}",
        "scene", "lights", "post s", "refined", "PT 16 s", "vs none"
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
                l.suns.push(Sun {
                    direction: Vec3::new(0.2, 0.4, -1.0).normalize(),
                    irradiance: Rgb::splat(10.0),
                    angular_diameter: 0.0,
                });
            }
            let sol = Solution::compute(&scene, &f.settings, &Silent).unwrap();
            let post = Postprocess::new(&sol, &f.settings.render).unwrap();
            let mut best = f64::INFINITY;
            let mut refined = 0;
            for _ in 0..3 {
                let t0 = Instant::now();
                let (_, rep) = post.render(&cam, &Silent).unwrap();
                best = best.min(t0.elapsed().as_secs_f64());
                refined = rep.refined_pixels;
            }
            let s = PathSettings {
                spp: 16,
                ..Default::default()
            };
            let mut pt = f64::INFINITY;
            for _ in 0..2 {
                let t0 = Instant::now();
                pathtrace::render(&scene, &cam, &s, &Silent).unwrap();
                pt = pt.min(t0.elapsed().as_secs_f64());
            }
            let (b_post, b_pt) = *base.get_or_insert((best, pt));
            println!(
                "{:<16} {:<10} {:>9.3} {:>8} {:>9.3} {:>+5.1}% {:>+5.1}%",
                name,
                lights,
                best,
                refined,
                pt,
                100.0 * (best / b_post - 1.0),
                100.0 * (pt / b_pt - 1.0)
            );
        }
    }
}
