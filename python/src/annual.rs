//! The annual daylight simulation (`twopass annual`, issue 21 item 4)
//! from Python: `annual(scene, weather, points)` runs the CLI's steps (the
//! scene's sky basis, each sensor's coefficients, the weather file's year
//! as sky vectors, their product with the sun's shadow rays, the LM-83
//! metrics) with the GIL released, and gives the year as numpy arrays
//! moved from the library's buffers.

use std::path::PathBuf;

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use twopass::analysis::annual::{occupied_epw_hour, Annual, AnnualMetrics, SensorCoefficients};
use twopass::analysis::{parse_points, Sensor};
use twopass::base::error::Location;
use twopass::base::math::Vec3;
use twopass::base::progress::Bar;
use twopass::daylight::DaylightCoefficients;
use twopass::scene::light::patches::SkyPatches;
use twopass::scene::light::perez::sky_hours;
use twopass::Error;

use crate::solution::Scene;
use crate::{settings, OrRaise};

/// The year at the sensors: `illuminance` and its `direct_sun` part (lux,
/// float32, (sensors, hours)), the `hours` as "MM-DD HH" (the weather
/// file's hour ending), the `metrics` (the dict `metrics.json` has) and
/// the sky `basis` report.
#[pyclass(module = "twopass", frozen)]
pub struct AnnualResult {
    illuminance: Py<PyArray2<f32>>,
    direct_sun: Py<PyArray2<f32>>,
    hours: Vec<String>,
    metrics: Py<PyAny>,
    basis: Py<PyAny>,
}

#[pymethods]
impl AnnualResult {
    #[getter]
    fn illuminance<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f32>> {
        self.illuminance.bind(py).clone()
    }

    #[getter]
    fn direct_sun<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f32>> {
        self.direct_sun.bind(py).clone()
    }

    #[getter]
    fn hours(&self) -> Vec<String> {
        self.hours.clone()
    }

    #[getter]
    fn metrics<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        self.metrics.bind(py).clone()
    }

    #[getter]
    fn basis<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        self.basis.bind(py).clone()
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        let shape = self.illuminance.bind(py).shape().to_vec();
        format!(
            "<twopass.AnnualResult: {} sensors x {} hours>",
            shape[0], shape[1]
        )
    }
}

/// The sensors: a `.pts` file (`x y z dx dy dz` a line) or an (n, 6)
/// array.
fn sensors(py: Python<'_>, points: &Bound<'_, PyAny>) -> PyResult<Vec<Sensor>> {
    if let Ok(a) = points.extract::<PyReadonlyArray2<'_, f64>>() {
        let a = a.as_array();
        if a.ncols() != 6 {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "points must be (n, 6) (x y z dx dy dz), not {:?}",
                a.shape()
            )));
        }
        let mut out = Vec::with_capacity(a.nrows());
        for (i, r) in a.rows().into_iter().enumerate() {
            let position = Vec3::new(r[0] as f32, r[1] as f32, r[2] as f32);
            let direction = Vec3::new(r[3] as f32, r[4] as f32, r[5] as f32);
            let length = direction.length();
            if !(position.is_finite() && length.is_finite() && length > 1e-12) {
                return Err(crate::Error::new_err(format!(
                    "sensor {i}: a finite position and a non-zero finite direction, not {:?}",
                    r.to_vec()
                )));
            }
            out.push(Sensor {
                position,
                direction: direction / length,
            });
        }
        return Ok(out);
    }
    let path: PathBuf = points.extract()?;
    let text = std::fs::read_to_string(&path)
        .map_err(|e| Error::io(&path, e))
        .or_raise(py)?;
    parse_points(&text, &path).or_raise(py)
}

/// The annual simulation of `twopass annual`: `scene` (a `Scene` or a
/// scene file) under every hour of `weather` (an EPW or WEA file) at the
/// sensors `points` (a `.pts` file or an (n, 6) array), `rays` gather rays
/// a sensor, a Reinhart sky of `sky_subdivision` 1, 2 or 4, the scene's
/// settings with `settings` over them. GIL released; progress on stderr
/// unless `quiet`.
#[pyfunction]
#[pyo3(signature = (scene, weather, points, *, rays = 1024, seed = 0, sky_subdivision = 1, quiet = false, **settings))]
#[allow(clippy::too_many_arguments)]
pub fn annual(
    py: Python<'_>,
    scene: &Bound<'_, PyAny>,
    weather: PathBuf,
    points: &Bound<'_, PyAny>,
    rays: u32,
    seed: u64,
    sky_subdivision: u32,
    quiet: bool,
    settings: Option<&Bound<'_, PyDict>>,
) -> PyResult<AnnualResult> {
    if !matches!(sky_subdivision, 1 | 2 | 4) {
        return Err(crate::raise(
            py,
            Error::setting(
                "sky_subdivision",
                sky_subdivision,
                "give 1 (Tregenza, 146 bins), 2 (578) or 4 (2306)",
            ),
        ));
    }
    if rays == 0 {
        return Err(crate::raise(
            py,
            Error::setting("rays", 0, "the sensors need at least one gather ray"),
        ));
    }
    let loaded;
    let input = match scene.cast::<Scene>() {
        Ok(s) => &s.get().input,
        Err(_) => {
            let path: PathBuf = scene.extract()?;
            loaded = crate::run(py, || twopass::scene::input::load(&[path])).or_raise(py)?;
            &loaded
        }
    };
    let sensors = sensors(py, points)?;
    if sensors.is_empty() {
        return Err(crate::Error::new_err("points: no sensors"));
    }
    let s = settings::apply(&input.settings, settings, &[])?;
    let scene = &input.scene;
    if !quiet {
        crate::solution::twopass_warnings(scene);
    }
    let work = || -> twopass::Result<_> {
        let weather_data = twopass::scene::weather::load(&weather)?;
        let l = &weather_data.location;
        let up = Vec3::Y;
        let site = scene
            .site()
            .copied()
            .unwrap_or_default()
            .resolve(Some((l.latitude, l.longitude, l.timezone, l.elevation)))
            .ok_or_else(|| {
                Error::invalid(
                    Location::file(&weather),
                    "the scene's [site] and the weather file give no location",
                )
            })?;
        site.validate(up)
            .map_err(|e| Error::setting("site", "[site]", e))?;
        let horizon = site
            .horizon(up)
            .ok_or_else(|| Error::setting("site", "[site]", "north is along the zenith"))?;
        let patches = SkyPatches::reinhart(sky_subdivision, horizon)
            .map_err(|e| Error::setting("sky_subdivision", sky_subdivision, e))?;
        let hours = sky_hours(&weather_data, &site, &patches);
        let progress = Bar::new(quiet);
        let dc = DaylightCoefficients::compute(scene, &s, patches, &progress)?;
        let basis = *dc.report();
        if basis.sky_through_windows > 0.0 && !quiet {
            eprintln!(
                "warning: sky seen through mirror or filter windows (factor up to {:.3}) is left out of the daylight coefficients",
                basis.sky_through_windows
            );
        }
        let coeffs = SensorCoefficients::compute(&dc, &sensors, rays, seed, &progress)?;
        let year = Annual::compute(&dc, &coeffs, &sensors, &hours, &progress)?;
        let occupied: Vec<bool> = hours
            .iter()
            .map(|(s, _)| occupied_epw_hour(s.hour))
            .collect();
        let metrics = AnnualMetrics::compute(&year, &occupied)?;
        let labels: Vec<String> = hours
            .iter()
            .map(|(s, _)| format!("{:02}-{:02} {:02}", s.month, s.day, s.hour))
            .collect();
        Ok((year, metrics, labels, basis))
    };
    let (year, metrics, hours, basis) = crate::run(py, work).or_raise(py)?;
    let json = |v: serde_json::Result<serde_json::Value>| {
        v.map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))
    };
    let metrics = settings::from_json(py, &json(serde_json::to_value(&metrics))?)?.unbind();
    let basis = settings::from_json(py, &json(serde_json::to_value(basis))?)?.unbind();
    let (ns, nh) = (year.n_sensors(), year.n_hours());
    let (lux, direct_sun) = year.into_matrices();
    let matrix = |v: Vec<f32>| -> PyResult<Py<PyArray2<f32>>> {
        Ok(PyArray1::from_vec(py, v).reshape([ns, nh])?.unbind())
    };
    Ok(AnnualResult {
        illuminance: matrix(lux)?,
        direct_sun: matrix(direct_sun)?,
        hours,
        metrics,
        basis,
    })
}
