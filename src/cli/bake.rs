//! `twopass bake`: a scene (solved first) or a saved solution baked into a
//! light-mapped GLB ([`twopass::output::lightmap`]), with the HDR light map
//! as EXR (and PNG) beside it, a bar over the texels and a summary.

use std::time::Instant;

use anyhow::{bail, Context, Result};

use twopass::output::export::ExportOptions;
use twopass::output::lightmap::{self, AtlasSize, LightmapOptions};
use twopass::scene::settings::Settings;
use twopass::Solution;

use super::{apply, apply_lights, is_solution, load_inputs, warn_all, Bar};
use crate::BakeArgs;

pub fn bake(a: &BakeArgs, progress: &Bar, quiet: bool) -> Result<()> {
    let t0 = Instant::now();
    if !a
        .output
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("glb"))
    {
        bail!("{}: the output must end in .glb", a.output.display());
    }
    let size = match (a.lightmap, a.texel_density) {
        (Some(side), None) => AtlasSize::Side(side),
        (side, Some(density)) => AtlasSize::Density {
            density,
            side: side.unwrap_or(2048),
        },
        (None, None) => bail!(
            "give --lightmap SIZE (texels on a side) or --texel-density D (texels per unit length)"
        ),
    };
    let saved = a.inputs.len() == 1 && is_solution(&a.inputs[0]);
    if saved && a.pass.lights.any() {
        bail!("the sky and sun flags change the preprocess; give them to `twopass solve`, not with a saved solution");
    }
    let solution = if saved {
        Solution::load(&a.inputs[0])?
    } else {
        let (mut scene, camera, mut settings, _): (_, _, Settings, _) = load_inputs(&a.inputs)?;
        apply_lights(&a.pass.lights, &mut scene)?;
        warn_all(&scene, quiet);
        apply(&a.pass, &mut settings);
        settings.validate()?;
        let mut s = Solution::compute(&scene, &settings, progress)?;
        s.set_camera(camera);
        s
    };
    let t_load = t0.elapsed().as_secs_f64();
    let options = LightmapOptions {
        size,
        samples: a.samples,
        export: ExportOptions {
            exposure: a.exposure.unwrap_or(ExportOptions::default().exposure),
            camera: !a.no_camera,
            seal: true,
            ..Default::default()
        },
        seed: 0,
        rechart: a.rechart,
    };
    options.export.validate().context("--exposure")?;
    let lm = lightmap::bake(&solution, &options, progress)
        .with_context(|| format!("cannot bake the light map of {}", a.inputs[0].display()))?;
    let written = lightmap::write(&a.output, &solution, &lm, &options.export)
        .with_context(|| format!("cannot write {}", a.output.display()))?;
    if !quiet {
        let at = &lm.atlas;
        eprintln!(
            "{}: {:.2} MB, {} vertices, {} triangles; light map {} page(s) of {} x {} at {:.4} texels per unit: {} texels lit, {} charts, fill ratio {:.3}",
            a.output.display(),
            written.files[0].1 as f64 / 1e6,
            lm.baked.n_vertices(),
            lm.baked.n_triangles(),
            at.n_pages,
            at.size,
            at.size,
            at.density,
            lm.covered,
            at.charts.len(),
            lm.fill_ratio(),
        );
        match &at.input {
            Some(_) => eprintln!(
                "  atlas: the input's own TEXCOORD_1 ({} islands), scaled to {} x {} (--rechart to chart anew)",
                at.charts.len(),
                at.size,
                at.size
            ),
            None => eprintln!("  atlas: charted and packed"),
        }
        if at.overlapping_texels > 0 {
            eprintln!(
                "warning: {}: the input's TEXCOORD_1 overlaps itself at {} texel centres (two surfaces share them; each shows their mean): give --rechart for an atlas without overlaps",
                a.inputs[0].display(),
                at.overlapping_texels
            );
        }
        for (p, bytes) in &written.files[1..] {
            eprintln!("  {}: {:.2} MB", p.display(), *bytes as f64 / 1e6);
        }
        eprintln!(
            "total {:.2} s: load/solve {:.2} s, atlas {:.2} s, texels {:.2} s",
            t0.elapsed().as_secs_f64(),
            t_load,
            lm.seconds_atlas,
            lm.seconds_texels
        );
    }
    Ok(())
}
