//! `twopass annual`: the year's hourly illuminance at sensors and the
//! LM-83 metrics, by daylight coefficients (issue 21, item 4): the scene's
//! sky basis (`twopass::daylight`), each sensor's coefficients, the
//! weather file's year as sky vectors (`perez::sky_hours`, the sun
//! apart), their product with the sun's shadow rays
//! (`analysis::annual`), and the folder (`output::annual`).
//! The flags are checked before any work.

use std::time::Instant;

use anyhow::{bail, Context, Result};

use twopass::analysis::annual::{occupied_epw_hour, Annual, AnnualMetrics, SensorCoefficients};
use twopass::analysis::parse_points;
use twopass::base::math::Vec3;
use twopass::daylight::DaylightCoefficients;
use twopass::scene::light::patches::SkyPatches;
use twopass::scene::light::perez::sky_hours;

use super::{apply, load_inputs, warn_all, Bar};
use crate::AnnualArgs;

pub fn annual(a: &AnnualArgs, progress: &Bar, quiet: bool) -> Result<()> {
    let t0 = Instant::now();
    if !matches!(a.sky_subdivision, 1 | 2 | 4) {
        bail!(
            "--sky-subdivision {}: give 1 (Tregenza, 146 bins), 2 (578) or 4 (2306)",
            a.sky_subdivision
        );
    }
    if a.rays == 0 {
        bail!("--rays 0: the sensors need at least one gather ray");
    }
    if a.pass.lights.any() {
        bail!(
            "the sky and sun flags do not apply: the weather file gives every hour's sky and sun"
        );
    }
    if a.output.is_file() {
        bail!(
            "{}: -o names the folder to write, not a file",
            a.output.display()
        );
    }
    let text = std::fs::read_to_string(&a.points)
        .with_context(|| format!("cannot read {}", a.points.display()))?;
    let sensors = parse_points(&text, &a.points)?;
    if sensors.is_empty() {
        bail!("{}: no sensors", a.points.display());
    }
    let weather = twopass::scene::weather::load(&a.weather)?;
    let (scene, _, mut settings, _) = load_inputs(&a.inputs)?;
    warn_all(&scene, quiet);
    apply(&a.pass, &mut settings);
    settings.validate()?;
    let l = &weather.location;
    let spec = scene.site().copied().unwrap_or_default();
    let up = Vec3::Y;
    let site = spec
        .resolve(Some((l.latitude, l.longitude, l.timezone, l.elevation)))
        .context("the scene's [site] and the weather file give no location")?;
    site.validate(up)
        .map_err(|e| anyhow::anyhow!("{}: [site]: {e}", a.inputs[0].display()))?;
    let horizon = site.horizon(up).with_context(|| {
        format!(
            "{}: [site] north is along the zenith",
            a.inputs[0].display()
        )
    })?;
    let patches = SkyPatches::reinhart(a.sky_subdivision, horizon)
        .map_err(|e| anyhow::anyhow!("--sky-subdivision: {e}"))?;
    let t = Instant::now();
    let hours = sky_hours(&weather, &site, &patches);
    let t_skies = t.elapsed().as_secs_f64();

    let dc = DaylightCoefficients::compute(&scene, &settings, patches, progress)?;
    let basis = *dc.report();
    if basis.sky_through_windows > 0.0 && !quiet {
        eprintln!(
            "warning: sky seen through mirror or filter windows (factor up to {:.3}) is left out of the daylight coefficients",
            basis.sky_through_windows
        );
    }
    let t = Instant::now();
    let coeffs = SensorCoefficients::compute(&dc, &sensors, a.rays, a.seed, progress)?;
    let t_sensors = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let year = Annual::compute(&dc, &coeffs, &sensors, &hours, progress)?;
    let occupied: Vec<bool> = hours
        .iter()
        .map(|(s, _)| occupied_epw_hour(s.hour))
        .collect();
    let metrics = AnnualMetrics::compute(&year, &occupied)?;
    let t_year = t.elapsed().as_secs_f64();
    let labels: Vec<String> = hours
        .iter()
        .map(|(s, _)| format!("{:02}-{:02} {:02}", s.month, s.day, s.hour))
        .collect();
    let extra = serde_json::json!({
        "scene": a.inputs[0].display().to_string(),
        "weather": a.weather.display().to_string(),
        "points": a.points.display().to_string(),
        "sky_subdivision": a.sky_subdivision,
        "sky_bins": basis.n_bins,
        "gather_rays": a.rays,
        "hours": hours.len(),
        "site": { "latitude": site.latitude, "longitude": site.longitude, "timezone": site.timezone },
        "sun_direct": "one shadow ray per sensor and sunny hour (no interreflection): direct_sun_hours and ASE",
        "sun_interreflected": "the sun's direct normal irradiance spread over the sky patch it is in",
        "basis": basis,
    });
    let t = Instant::now();
    let written = twopass::output::annual::write_dir(
        &a.output, &sensors, &year, &metrics, &labels, extra, a.plot,
    )?;
    let t_write = t.elapsed().as_secs_f64();
    if !quiet {
        eprintln!(
            "{} sensors x {} hours ({} occupied): sDA300/50 {:.1} %, ASE1000,250 {:.1} % (blinds not modelled)",
            sensors.len(),
            hours.len(),
            metrics.occupied_hours,
            metrics.sda300_50,
            metrics.ase1000_250
        );
        eprintln!(
            "sky vectors {:.2} s, basis {:.2} s ({} elements, {} bins), sensors {:.2} s ({} rays), year {:.2} s, files {:.2} s; total {:.2} s",
            t_skies,
            basis.seconds_mesh + basis.seconds_preprocess + basis.seconds_basis,
            basis.n_elements,
            basis.n_bins,
            t_sensors,
            a.rays,
            t_year,
            t_write,
            t0.elapsed().as_secs_f64()
        );
        for p in written {
            eprintln!("  {}", p.display());
        }
    }
    Ok(())
}
