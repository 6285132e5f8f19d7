//! The inspection commands: `viewfactors`, `info` and `compare` (and the
//! view factors `radiation` starts from).

use anyhow::{bail, Result};

use twopass::viewfactors::{Accuracy, ViewFactorSettings, ViewFactors};
use twopass::Scene;

use super::{apply, apply_lights, load_inputs, warn_all, Bar};
use crate::{CompareArgs, InfoArgs, VfAccuracy, VfFormat, VfSettingsArgs, ViewFactorArgs};

pub fn viewfactors(a: &ViewFactorArgs, progress: &Bar) -> Result<()> {
    let vf = compute_view_factors(&a.inputs, &a.factors, progress)?;
    let text = match a.format {
        VfFormat::Json => serde_json::to_string_pretty(&vf)? + "\n",
        VfFormat::Csv => vf.to_csv(),
    };
    super::write_text(a.output.as_deref(), &text)
}

/// Loads a model (OBJ files or one glTF) and computes its view factors,
/// with the summary on stderr: what `viewfactors` and `radiation` share.
pub fn compute_view_factors(
    inputs: &[std::path::PathBuf],
    a: &VfSettingsArgs,
    progress: &Bar,
) -> Result<ViewFactors> {
    let scene = match inputs {
        [one] if super::is_gltf(one) => Scene::load_gltf(one)?.0,
        _ => Scene::load_obj_files(inputs)?,
    };
    warn_all(&scene, progress.quiet);
    let settings = ViewFactorSettings {
        resolution: a.resolution,
        subdivisions: a.subdivisions,
        seed: a.seed,
        accuracy: match a.accuracy {
            VfAccuracy::Hemicube => Accuracy::Hemicube,
            VfAccuracy::Exact => Accuracy::Exact,
        },
    };
    let vf = twopass::viewfactors::compute(&scene, &settings, progress)?;
    if !progress.quiet {
        eprintln!("viewfactors: {}", vf.summary());
    }
    Ok(vf)
}

pub fn info(a: &InfoArgs) -> Result<()> {
    let (mut scene, camera, mut settings, _) = load_inputs(&a.inputs)?;
    apply_lights(&a.pass.lights, &mut scene)?;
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
        print_material(m);
    }
    print_textures(&scene, &mesh);
    print_lights(scene.lights());
    println!("surfaces   {}", mesh.surfaces().len());
    println!("patches    {}", mesh.patches().len());
    println!("elements   {}", mesh.elements().len());
    println!("vertices   {}", mesh.n_vertices());
    match camera {
        Some(c) => println!(
            "camera     eye {:?} target {:?} {}x{}",
            c.eye, c.target, c.width, c.height
        ),
        None => println!(
            "camera     none (render frames the whole scene; give --camera to choose the view)"
        ),
    }
    Ok(())
}

/// One material's line of `info`: kd and emission, then only what it has.
fn print_material(m: &twopass::Material) {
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
    if let Some(map) = &m.kd_map {
        let t = &map.texture;
        extra += &format!(
            " kd_map {} ({}x{}, {:?})",
            t.source().name(),
            t.width(),
            t.height(),
            map.wrap[0]
        );
    }
    println!(
        "  {:<24} kd {:?} emission {:?}{extra}{}",
        m.name,
        m.kd.0,
        m.emission.0,
        if m.two_sided { " two-sided" } else { "" }
    );
}

/// The `textures` line of `info` (none without textures).
fn print_textures(scene: &Scene, mesh: &twopass::Mesh) {
    // One line per texture file (each OBJ loading one MTL repeats its maps).
    let mut maps: Vec<_> = scene
        .materials()
        .iter()
        .filter_map(|m| m.kd_map.as_ref())
        .collect();
    maps.sort_by_key(|m| m.texture.source().name());
    maps.dedup_by_key(|m| m.texture.source().name());
    if !maps.is_empty() {
        let texels: u64 = maps
            .iter()
            .map(|m| m.texture.width() as u64 * m.texture.height() as u64)
            .sum();
        let textured = (0..mesh.elements().len())
            .filter(|&e| mesh.element_uvs(e).is_some())
            .count();
        println!(
            "textures   {} ({} texels; {textured} elements textured)",
            maps.len(),
            texels
        );
    }
}

/// The lights that are not polygons, for `info`.
fn print_lights(l: &twopass::scene::light::Lights) {
    match &l.sky {
        Some(s) => println!("sky        {}", s.describe()),
        None => println!("sky        none"),
    }
    println!("lights     {}", l.sources().len());
    for s in l.sources() {
        println!("  {}", s.describe());
    }
}

pub fn compare(a: &CompareArgs) -> Result<()> {
    // A deviation: its square is removed, so a negative one would act as
    // its absolute value and NaN would silently give 0.
    if !(a.noise.is_finite() && a.noise >= 0.0) {
        bail!("--noise must be a finite number >= 0, got {}", a.noise);
    }
    let test = twopass::Image::read(&a.test)?;
    let reference = twopass::Image::read(&a.reference)?;
    let Some(m) = twopass::base::image::compare(&test, &reference, a.noise) else {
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
            let (w, h, mask) = twopass::base::image::read_pgm_mask(p)?;
            if (w, h) != (test.width(), test.height()) {
                bail!(
                    "{}: the mask is {w}x{h}, the images {}x{}",
                    p.display(),
                    test.width(),
                    test.height()
                );
            }
            let (t, r) = (
                twopass::base::image::masked_mean(&test, &mask),
                twopass::base::image::masked_mean(&reference, &mask),
            );
            Some([t[0] / r[0], t[1] / r[1], t[2] / r[2]])
        }
        None => None,
    };
    if let Some(p) = &a.diff {
        let d = twopass::base::image::difference_image(&test, &reference, a.diff_scale)
            .expect("same size");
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
