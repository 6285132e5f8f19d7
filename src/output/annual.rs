//! The annual simulation's files (issue 21, item 4), written into one
//! folder, each atomically (a temporary file renamed):
//!
//! - `illuminance.csv`: one row per sensor in input order (`sensor,x,y,z`
//!   then one column per hour of the year, lux), a header row naming the
//!   hours;
//! - `metrics.json`: per sensor in input order the arrays `DA300`,
//!   `UDI100_2000`, `direct_sun_hours`, for the grid `sDA300_50` and
//!   `ASE1000_250`, the occupied hours and their rule, and that blinds
//!   are not modelled;
//! - `metrics.csv`: the per-sensor metrics, one row per sensor;
//! - with `plot`, `sDA.png` (each sensor's DA300, 0-100 %, isolines at
//!   the ticks, 50 % among them: the sDA line) and `ASE.png` (each
//!   sensor's occupied hours of direct sun >= 1000 lx, h) over the grid,
//!   drawn as `illuminance --plot` draws lux (`output::falsecolor::plan`).
//!
//! Invariant (`tests/annual.rs`): the files hold what the matrices and
//! metrics say, a failed write leaves nothing.

use std::path::{Path, PathBuf};

use crate::analysis::annual::{illuminance_csv, Annual, AnnualMetrics};
use crate::analysis::Sensor;
use crate::base::error::{Error, Result};
use crate::base::image::atomic_write;
use crate::output::falsecolor::plan::{lattice, plan_picture};
use crate::output::falsecolor::scale::Scale;

/// Writes the annual files into `dir` (made if missing); `labels` name
/// the hours; `extra` is merged into `metrics.json` (the command's
/// settings, timings). Returns the paths written.
pub fn write_dir(
    dir: &Path,
    sensors: &[Sensor],
    annual: &Annual,
    metrics: &AnnualMetrics,
    labels: &[String],
    extra: serde_json::Value,
    plot: bool,
) -> Result<Vec<PathBuf>> {
    if labels.len() != annual.n_hours() || sensors.len() != annual.n_sensors() {
        return Err(Error::setting(
            "annual outputs",
            labels.len(),
            format!(
                "need one label per hour ({}) and one sensor per row ({})",
                annual.n_hours(),
                annual.n_sensors()
            ),
        ));
    }
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let mut written = Vec::new();
    let mut text = |name: &str, body: &str| -> Result<()> {
        let path = dir.join(name);
        atomic_write(&path, |f| {
            use std::io::Write;
            f.write_all(body.as_bytes())
                .map_err(|e| Error::io(&path, e))
        })?;
        written.push(path);
        Ok(())
    };
    text("illuminance.csv", &illuminance_csv(annual, sensors, labels))?;
    let mut json = serde_json::to_value(metrics).map_err(|e| {
        Error::setting("metrics", "json", format!("cannot be written as JSON: {e}"))
    })?;
    if let (Some(obj), serde_json::Value::Object(more)) = (json.as_object_mut(), extra) {
        obj.extend(more);
    }
    let mut body = serde_json::to_string_pretty(&json).unwrap_or_default();
    body.push('\n');
    text("metrics.json", &body)?;
    text("metrics.csv", &metrics.to_csv(sensors))?;
    if plot && !sensors.is_empty() {
        let positions: Vec<_> = sensors.iter().map(|s| s.position.as_dvec3()).collect();
        let normal = sensors[0].direction.as_dvec3();
        let hours: Vec<f64> = metrics.direct_sun_hours.iter().map(|&h| h as f64).collect();
        for (name, values, scale, unit) in [
            ("sDA.png", &metrics.da300, Scale::new(100.0, None)?, "%"),
            ("ASE.png", &hours, Scale::auto(&hours, None)?, "h"),
        ] {
            let grid = lattice(&positions, normal, values)?;
            let (pic, _) = plan_picture(&grid, &scale, unit);
            let path = dir.join(name);
            pic.write_png(&path)?;
            written.push(path);
        }
    }
    Ok(written)
}
