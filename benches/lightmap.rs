//! Light-map bake time (`twopass bake`'s library call), texel count and
//! fill ratio: the Cornell box at 512 x 512 and Sibenik at 2048 x 2048
//! (issue 24's targets: Cornell <= 5 s, Sibenik <= 90 s including the
//! atlas, fill ratio >= 0.6), best of `N` bakes (default 2) of one
//! solution solved first at the scene's defaults (the solve is not
//! counted), with the atlas's own time apart.
//!
//!     cargo bench --bench lightmap              # both, best of 2
//!     cargo bench --bench lightmap -- cornell 3 # one scene, best of 3
//!     cargo bench --bench lightmap -- atlas     # the atlas alone, unsolved
//!
//! `atlas` builds only the mesh (as meshed before any refinement: the
//! charts are its surfaces, so the fill is the bake's) and the atlas, and
//! says where the page's texels go: covered (a sub-point on a surface),
//! the ring of padding around covered ones, the rest of the charts'
//! rectangles, and what lies outside every rectangle (packing gaps).

use std::path::Path;
use std::time::Instant;

use twopass::base::progress::Silent;
use twopass::output::lightmap::atlas::{Atlas, PADDING};
use twopass::output::lightmap::{self, texels, AtlasSize, LightmapOptions};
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
        if args.iter().any(|a| a == "atlas") {
            atlas_alone(name, &f, side);
            continue;
        }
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

/// The atlas alone at `side` (module docs), with where its texels go.
fn atlas_alone(name: &str, f: &twopass::scene::file::SceneFile, side: u32) {
    let mesh = twopass::mesh::Mesh::build(&f.scene, &f.settings.mesh).expect("it meshes");
    let t = Instant::now();
    let atlas = Atlas::build(&mesh, AtlasSize::Side(side)).expect("it packs");
    let secs = t.elapsed().as_secs_f64();
    let pages = texels::covered(&mesh, &atlas, 3);
    let (s, p) = (side as i64, PADDING as i64);
    let total = (atlas.n_pages as u64 * (side as u64).pow(2)) as f64;
    let (mut covered, mut ring, mut rect) = (0u64, 0u64, 0u64);
    for (g, page) in pages.iter().enumerate() {
        let mut in_rect = vec![false; page.len()];
        for c in atlas.charts.iter().filter(|c| c.page as usize == g) {
            for y in c.at[1]..c.at[1] + c.size[1] + 2 * PADDING {
                for x in c.at[0]..c.at[0] + c.size[0] + 2 * PADDING {
                    in_rect[(y * side + x) as usize] = true;
                }
            }
        }
        for y in 0..s {
            for x in 0..s {
                let i = (y * s + x) as usize;
                if page[i] {
                    covered += 1;
                    continue;
                }
                let near = (-p..=p).any(|dy| {
                    (-p..=p).any(|dx| {
                        let (nx, ny) = (x + dx, y + dy);
                        nx >= 0 && ny >= 0 && nx < s && ny < s && page[(ny * s + nx) as usize]
                    })
                });
                if near {
                    ring += 1;
                } else if in_rect[i] {
                    rect += 1;
                }
            }
        }
    }
    let gaps = total as u64 - covered - ring - rect;
    println!(
        "{name} {side} x {side} atlas alone: {secs:.2} s, {} charts, {} page(s), {:.3} texels per unit; \
         of the texels: covered {:.3} (the fill ratio), padding ring {:.3}, \
         rest of the charts' rectangles {:.3}, outside every rectangle {:.3}",
        atlas.charts.len(),
        atlas.n_pages,
        atlas.density,
        covered as f64 / total,
        ring as f64 / total,
        rect as f64 / total,
        gaps as f64 / total,
    );
}
