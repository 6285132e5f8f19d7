//! Light-map bake time (`twopass bake`'s library call), texel count and
//! fill ratio: the Cornell box at 512 x 512 and Sibenik at 2048 x 2048
//! (issue 24's targets: Cornell <= 5 s, Sibenik <= 90 s including the
//! atlas, fill ratio >= 0.6), best of `N` bakes (default 2) of one
//! solution solved first at the scene's defaults (the solve is not
//! counted), with the atlas's own time apart.
//!
//!     cargo bench --bench lightmap              # both, best of 2
//!     cargo bench --bench lightmap -- cornell 3 # one scene, best of 3

use std::path::Path;
use std::time::Instant;

use twopass::base::progress::Silent;
use twopass::output::lightmap::{self, AtlasSize, LightmapOptions};
use twopass::Solution;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let runs: usize = args.iter().find_map(|a| a.parse().ok()).unwrap_or(2);
    let only: Option<&str> = args
        .iter()
        .map(String::as_str)
        .find(|a| ["cornell", "sibenik"].contains(a));
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for (name, side) in [("cornell", 512u32), ("sibenik", 2048)] {
        if only.is_some_and(|o| o != name) {
            continue;
        }
        let dir = if name == "cornell" {
            "cornell-box"
        } else {
            name
        };
        let f = twopass::scene::file::load(&root.join("examples").join(dir).join("scene.toml"))
            .expect("the example loads");
        let t = Instant::now();
        let s = Solution::compute(&f.scene, &f.settings, &Silent).expect("it solves");
        let solve = t.elapsed().as_secs_f64();
        let options = LightmapOptions {
            size: AtlasSize::Side(side),
            ..Default::default()
        };
        let mut best: Option<(f64, lightmap::LightMap)> = None;
        for _ in 0..runs {
            let t = Instant::now();
            let lm = lightmap::bake(&s, &options, &Silent).expect("it bakes");
            let glb = lightmap::glb(&s, &lm, &options.export).expect("it encodes");
            let secs = t.elapsed().as_secs_f64();
            std::hint::black_box(glb.len());
            if best.as_ref().is_none_or(|b| secs < b.0) {
                best = Some((secs, lm));
            }
        }
        let (secs, lm) = best.expect("at least one run");
        println!(
            "{name} {side} x {side}: bake {secs:.2} s (atlas {:.3} s, texels {:.2} s, GLB the rest), \
             {} charts, {} page(s), {} texels lit, fill ratio {:.3}; {} elements; solve {solve:.1} s; {} threads",
            lm.seconds_atlas,
            lm.seconds_texels,
            lm.atlas.charts.len(),
            lm.atlas.n_pages,
            lm.covered,
            lm.fill_ratio(),
            s.mesh().elements().len(),
            rayon::current_num_threads(),
        );
    }
}
