//! `twopass illuminance`: lux at sensor points (a `.pts` file or the
//! EN 12464-1 work-plane grid) from a scene, solved first, or a saved
//! solution; CSV (`x,y,z,dx,dy,dz,lux[,daylight_factor_percent]`, input
//! order) or JSON (the same plus the summary); the summary on stderr.

use std::io::Write;
use std::time::Instant;

use anyhow::{bail, Context, Result};

use twopass::analysis::{self, Sensor, SensorSettings, Summary};
use twopass::base::color::Rgb;
use twopass::base::image::atomic_write;
use twopass::scene::units::LUMENS_PER_WATT;
use twopass::Solution;

use super::{apply, apply_lights, is_solution, load_inputs, warn_all, Bar};
use crate::IlluminanceArgs;

/// The unobstructed horizontal illuminance of the daylight-factor sky,
/// lux: E_h = 7 pi L_z / 9 (CIE overcast), L_z chosen to make it 10 klx.
const DAYLIGHT_EH_LUX: f64 = 10_000.0;

pub fn illuminance(a: &IlluminanceArgs, progress: &Bar, quiet: bool) -> Result<()> {
    let t0 = Instant::now();
    let ext = a
        .output
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let json = match ext.as_deref() {
        Some("csv") => false,
        Some("json") => true,
        _ => bail!(
            "{}: the output must end in .csv or .json",
            a.output.display()
        ),
    };
    let plot = match &a.plot {
        Some(p) if !super::falsecolor::is_png(p) => bail!("{}: --plot writes a .png", p.display()),
        Some(p) => Some((p, super::falsecolor::scale_plan(&a.scale)?)),
        None if a.scale.max.is_some() || a.scale.decades.is_some() => {
            bail!("--scale and --log set the plan's false-colour scale: give them with --plot")
        }
        None => None,
    };
    let saved = a.inputs.len() == 1 && is_solution(&a.inputs[0]);
    let solution = if saved {
        if a.pass.lights.any() {
            bail!("the sky and sun flags change the preprocess; give them with the scene, not a saved solution");
        }
        let s = Solution::load(&a.inputs[0])?;
        if a.daylight_factor && !daylight_only(&s) {
            bail!("{}: --daylight-factor needs a solution lit by a CIE overcast sky alone (solve the scene with --daylight-factor here instead)", a.inputs[0].display());
        }
        s
    } else {
        let (mut scene, _, mut settings, _) = load_inputs(&a.inputs)?;
        apply_lights(&a.pass.lights, &mut scene)?;
        if a.daylight_factor {
            let lz = DAYLIGHT_EH_LUX / LUMENS_PER_WATT * 9.0 / (7.0 * std::f64::consts::PI);
            scene.daylight_only(Rgb::splat(lz as f32));
        }
        warn_all(&scene, quiet);
        apply(&a.pass, &mut settings);
        settings.validate()?;
        Solution::compute(&scene, &settings, progress)?
    };
    let t_solve = t0.elapsed().as_secs_f64();
    let sensors: Vec<Sensor> = match (&a.points, a.workplane) {
        (Some(p), None) => {
            let text = std::fs::read_to_string(p)
                .with_context(|| format!("cannot read {}", p.display()))?;
            analysis::parse_points(&text, p)?
        }
        (None, Some(h)) => analysis::workplane_grid(solution.mesh(), h)?,
        _ => bail!("give the sensors: --points FILE or --workplane HEIGHT"),
    };
    let s = SensorSettings {
        gather_rays: a.rays,
        direct_estimates: a.direct_estimates,
        seed: a.seed,
    };
    let t1 = Instant::now();
    let lux = analysis::illuminance(&solution, &sensors, &s)?;
    let t_sensors = t1.elapsed().as_secs_f64();
    // E_h of the sky actually in the solution (a saved one may have any L_z).
    let e_h = solution
        .mesh()
        .lights()
        .sky
        .map(|sky| twopass::scene::units::luminous(sky.horizontal_irradiance()));
    let df: Option<Vec<f64>> = match (a.daylight_factor, e_h) {
        (true, Some(eh)) if eh > 0.0 => Some(lux.iter().map(|e| 100.0 * e / eh).collect()),
        (true, _) => bail!("--daylight-factor needs a sky"),
        (false, _) => None,
    };
    let summary = Summary::of(&lux);
    let mut out = Vec::new();
    if json {
        write_json(
            &mut out,
            &sensors,
            &lux,
            df.as_deref(),
            &summary,
            solution.mesh(),
        )?;
    } else {
        write_csv(&mut out, &sensors, &lux, df.as_deref())?;
    }
    atomic_write(&a.output, |f| {
        f.write_all(&out)
            .map_err(|e| twopass::Error::io(&a.output, e))
    })?;
    if let Some((path, plan)) = plot {
        write_plot(path, plan, &sensors, &lux, quiet)?;
    }
    if !quiet {
        eprintln!("{summary}");
        if let Some(df) = &df {
            let s = Summary::of(df);
            eprintln!(
                "daylight factor: min {:.2} %, mean {:.2} %, max {:.2} % (E_h {:.0} lx)",
                s.e_min,
                s.e_mean,
                s.e_max,
                e_h.unwrap_or(0.0)
            );
        }
        eprintln!(
            "{}: solution {:.2} s, sensors {:.2} s ({} gather rays, {} direct estimates each)",
            a.output.display(),
            t_solve,
            t_sensors,
            a.rays,
            a.direct_estimates
        );
    }
    Ok(())
}

/// Whether the solution's only light is a CIE overcast sky.
fn daylight_only(s: &Solution) -> bool {
    let l = s.mesh().lights();
    let emits = s.mesh().materials().iter().any(|m| !m.emission.is_black());
    l.sources().is_empty()
        && !emits
        && matches!(
            l.sky.map(|s| s.model),
            Some(twopass::scene::light::SkyModel::CieOvercast { .. })
        )
}

fn write_csv(out: &mut Vec<u8>, sensors: &[Sensor], lux: &[f64], df: Option<&[f64]>) -> Result<()> {
    let mut head = "x,y,z,dx,dy,dz,lux".to_string();
    if df.is_some() {
        head += ",daylight_factor_percent";
    }
    writeln!(out, "{head}")?;
    for (i, (q, e)) in sensors.iter().zip(lux).enumerate() {
        let (p, d) = (q.position, q.direction);
        write!(
            out,
            "{},{},{},{},{},{},{:.3}",
            p.x, p.y, p.z, d.x, d.y, d.z, e
        )?;
        if let Some(df) = df {
            write!(out, ",{:.4}", df[i])?;
        }
        writeln!(out)?;
    }
    Ok(())
}

fn write_json(
    out: &mut Vec<u8>,
    sensors: &[Sensor],
    lux: &[f64],
    df: Option<&[f64]>,
    summary: &Summary,
    mesh: &twopass::Mesh,
) -> Result<()> {
    let rows: Vec<serde_json::Value> = sensors
        .iter()
        .zip(lux)
        .enumerate()
        .map(|(i, (q, e))| {
            let (p, d) = (q.position, q.direction);
            let mut v = serde_json::json!({
                "x": p.x, "y": p.y, "z": p.z, "dx": d.x, "dy": d.y, "dz": d.z, "lux": e,
            });
            if let Some(df) = df {
                v["daylight_factor_percent"] = df[i].into();
            }
            v
        })
        .collect();
    let doc = serde_json::json!({
        "length_unit": mesh.units().length,
        "sensors": rows,
        "summary": summary,
    });
    serde_json::to_writer_pretty(&mut *out, &doc)?;
    out.push(b'\n');
    Ok(())
}

/// The plan: the sensors seen against the first one's direction, lux in
/// false colour, isolux lines where they form a regular grid.
fn write_plot(
    path: &std::path::Path,
    plan: super::falsecolor::Plan,
    sensors: &[Sensor],
    lux: &[f64],
    quiet: bool,
) -> Result<()> {
    use twopass::output::falsecolor::{plan as fplan, Quantity};
    let scale = plan.scale(lux)?;
    let positions: Vec<_> = sensors.iter().map(|s| s.position.as_dvec3()).collect();
    let normal = sensors
        .first()
        .map_or(glam::DVec3::Y, |s| s.direction.as_dvec3());
    let grid = fplan::lattice(&positions, normal, lux)?;
    let (pic, _) = fplan::plan_picture(&grid, &scale, Quantity::Illuminance.unit());
    pic.write_png(path)
        .with_context(|| format!("cannot write {}", path.display()))?;
    if !quiet {
        eprintln!(
            "{}: {} x {} cells, 0..{} lux{}",
            path.display(),
            grid.nu,
            grid.nv,
            scale.max(),
            if grid.regular {
                ", isolux lines at the ticks"
            } else {
                " (not a regular grid: sensors splatted, no isolux lines)"
            }
        );
    }
    Ok(())
}
