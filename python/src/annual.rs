//! The annual daylight simulation (`twopass annual`, issue 21 item 4)
//! from Python: `annual(scene, weather, points)` runs the CLI's steps (the
//! scene's sky basis, each sensor's coefficients, the weather file's year
//! as sky vectors, their product with the sun's shadow rays, the LM-83
//! metrics) with the GIL released, and gives the year as numpy arrays
//! moved from the library's buffers.
//!
//! The same steps in shares, for `twopass.dask.annual` (issue 23):
//! `annual_basis(scene, weather)` is the part every share needs (the sky
//! basis and the sky vectors), `AnnualBasis.sensors(points, start=, end=)` the
//! year at a run of sensors (each seeded by its index in the whole grid,
//! so any split gives the whole grid's rows bitwise), and
//! `AnnualResult.from_year` the metrics of the rows put together.

use std::path::PathBuf;

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use twopass::analysis::annual::{occupied_epw_hour, Annual, AnnualMetrics, SensorCoefficients};
use twopass::analysis::{parse_points, Sensor};
use twopass::base::error::Location;
use twopass::base::math::Vec3;
use twopass::base::progress::Bar;
use twopass::daylight::BasisReport;
use twopass::daylight::DaylightCoefficients;
use twopass::scene::light::patches::PatchSky;
use twopass::scene::light::patches::SkyPatches;
use twopass::scene::light::perez::sky_hours;
use twopass::scene::weather::RecordStamp;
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

    /// The result of a grid's year put together from shares
    /// (`AnnualBasis.sensors`, rows in sensor order): `hours` and `basis`
    /// as `AnnualBasis` gives them; the metrics over the occupied hours
    /// (LM-83: the records ending 09:00 through 18:00).
    #[staticmethod]
    fn from_year(
        py: Python<'_>,
        illuminance: &Bound<'_, PyAny>,
        direct_sun: &Bound<'_, PyAny>,
        hours: Vec<String>,
        basis: &Bound<'_, PyAny>,
    ) -> PyResult<AnnualResult> {
        let nh = hours.len();
        let (ns, lux) = matrix_of(illuminance, "illuminance", nh)?;
        let (nd, sun) = matrix_of(direct_sun, "direct_sun", nh)?;
        if ns != nd || ns == 0 {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "illuminance ({ns} sensors) and direct_sun ({nd}) must be the same sensors, at least one"
            )));
        }
        let occupied = hours
            .iter()
            .map(|label| {
                let hour = label.rsplit(' ').next().and_then(|h| h.parse().ok());
                hour.map(occupied_epw_hour).ok_or_else(|| {
                    pyo3::exceptions::PyValueError::new_err(format!(
                        "hour {label:?}: give \"MM-DD HH\" as AnnualBasis.hours has them"
                    ))
                })
            })
            .collect::<PyResult<Vec<bool>>>()?;
        let year = Annual::from_matrices(ns, nh, lux, sun).or_raise(py)?;
        result_of(py, year, &occupied, hours, basis.clone().unbind())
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

/// The part of the annual simulation every share of sensors needs: the
/// scene's sky basis (`DaylightCoefficients`, its report) and the weather
/// file's year as sky vectors, with the hours' labels and occupancy.
#[pyclass(module = "twopass", frozen)]
pub struct AnnualBasis {
    dc: DaylightCoefficients,
    hours: Vec<(RecordStamp, PatchSky)>,
    labels: Vec<String>,
    occupied: Vec<bool>,
    report: BasisReport,
}

fn check_sky_subdivision(py: Python<'_>, sky_subdivision: u32) -> PyResult<()> {
    if matches!(sky_subdivision, 1 | 2 | 4) {
        return Ok(());
    }
    Err(crate::raise(
        py,
        Error::setting(
            "sky_subdivision",
            sky_subdivision,
            "give 1 (Tregenza, 146 bins), 2 (578) or 4 (2306)",
        ),
    ))
}

fn check_rays(py: Python<'_>, rays: u32) -> PyResult<()> {
    if rays > 0 {
        return Ok(());
    }
    Err(crate::raise(
        py,
        Error::setting("rays", 0, "the sensors need at least one gather ray"),
    ))
}

/// The sky basis of `scene` (a `Scene` or a scene file) under the year of
/// `weather`, as `annual` makes it.
fn basis(
    py: Python<'_>,
    scene: &Bound<'_, PyAny>,
    weather: PathBuf,
    sky_subdivision: u32,
    quiet: bool,
    settings: Option<&Bound<'_, PyDict>>,
) -> PyResult<AnnualBasis> {
    check_sky_subdivision(py, sky_subdivision)?;
    let loaded;
    let input = match scene.cast::<Scene>() {
        Ok(s) => &s.get().input,
        Err(_) => {
            let path: PathBuf = scene.extract()?;
            loaded = crate::run(py, || twopass::scene::input::load(&[path])).or_raise(py)?;
            &loaded
        }
    };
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
        let dc = DaylightCoefficients::compute(scene, &s, patches, &Bar::new(quiet))?;
        let report = *dc.report();
        if report.sky_through_windows > 0.0 && !quiet {
            eprintln!(
                "warning: sky seen through mirror or filter windows (factor up to {:.3}) is left out of the daylight coefficients",
                report.sky_through_windows
            );
        }
        let occupied = hours
            .iter()
            .map(|(s, _)| occupied_epw_hour(s.hour))
            .collect();
        let labels = hours
            .iter()
            .map(|(s, _)| format!("{:02}-{:02} {:02}", s.month, s.day, s.hour))
            .collect();
        Ok(AnnualBasis {
            dc,
            hours,
            labels,
            occupied,
            report,
        })
    };
    crate::run(py, work).or_raise(py)
}

impl AnnualBasis {
    /// The year at `sensors`, the run of the whole grid that starts at
    /// sensor `first` (GIL released).
    fn year(
        &self,
        py: Python<'_>,
        sensors: &[Sensor],
        first: usize,
        rays: u32,
        seed: u64,
        quiet: bool,
    ) -> PyResult<Annual> {
        check_rays(py, rays)?;
        let work = || {
            let progress = Bar::new(quiet);
            let c =
                SensorCoefficients::compute_from(&self.dc, sensors, first, rays, seed, &progress)?;
            Annual::compute(&self.dc, &c, sensors, &self.hours, &progress)
        };
        crate::run(py, work).or_raise(py)
    }

    /// The result of a whole grid's year.
    fn finish(&self, py: Python<'_>, year: Annual) -> PyResult<AnnualResult> {
        let basis = self.basis(py)?.unbind();
        result_of(py, year, &self.occupied, self.labels.clone(), basis)
    }
}

/// The result of a grid's year: its metrics over the `occupied` hours,
/// the matrices moved into numpy.
fn result_of(
    py: Python<'_>,
    year: Annual,
    occupied: &[bool],
    hours: Vec<String>,
    basis: Py<PyAny>,
) -> PyResult<AnnualResult> {
    let metrics = AnnualMetrics::compute(&year, occupied).or_raise(py)?;
    let metrics = serde_json::to_value(&metrics)
        .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?;
    let metrics = settings::from_json(py, &metrics)?.unbind();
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

/// A (sensors, hours) float32 matrix as the library's sensor-major vector.
fn matrix_of(a: &Bound<'_, PyAny>, name: &str, n_hours: usize) -> PyResult<(usize, Vec<f32>)> {
    let a: PyReadonlyArray2<'_, f32> = a.extract()?;
    let a = a.as_array();
    if a.ncols() != n_hours {
        return Err(pyo3::exceptions::PyValueError::new_err(format!(
            "{name} must be (sensors, {n_hours}) float32, not {:?}",
            a.shape()
        )));
    }
    Ok((a.nrows(), a.iter().copied().collect()))
}

#[pymethods]
impl AnnualBasis {
    /// The hours as "MM-DD HH" (the weather file's hour ending).
    #[getter]
    fn hours(&self) -> Vec<String> {
        self.labels.clone()
    }

    /// The sky basis report (as `AnnualResult.basis`).
    #[getter]
    fn basis<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v = serde_json::to_value(self.report)
            .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?;
        settings::from_json(py, &v)
    }

    /// The year at sensors `start..end` (default: all) of the grid
    /// `points` (a `.pts` file or an (n, 6) array): `(illuminance,
    /// direct_sun)`, float32 (end - start, hours), bitwise those rows of
    /// `annual` over the whole grid with the same `rays` and `seed` (each
    /// sensor is seeded by its index in the grid).
    #[pyo3(signature = (points, *, start = 0, end = None, rays = 1024, seed = 0, quiet = true))]
    #[allow(clippy::type_complexity, clippy::too_many_arguments)]
    fn sensors<'py>(
        &self,
        py: Python<'py>,
        points: &Bound<'py, PyAny>,
        start: usize,
        end: Option<usize>,
        rays: u32,
        seed: u64,
        quiet: bool,
    ) -> PyResult<(Bound<'py, PyArray2<f32>>, Bound<'py, PyArray2<f32>>)> {
        let grid = sensors(py, points)?;
        let end = end.unwrap_or(grid.len());
        if start > end || end > grid.len() {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "sensors {start}..{end}: the grid has {}",
                grid.len()
            )));
        }
        let year = self.year(py, &grid[start..end], start, rays, seed, quiet)?;
        let (ns, nh) = (year.n_sensors(), year.n_hours());
        let (lux, direct_sun) = year.into_matrices();
        Ok((
            PyArray1::from_vec(py, lux).reshape([ns, nh])?,
            PyArray1::from_vec(py, direct_sun).reshape([ns, nh])?,
        ))
    }

    fn __repr__(&self) -> String {
        format!(
            "<twopass.AnnualBasis: {} sky bins x {} hours, {} elements>",
            self.report.n_bins,
            self.hours.len(),
            self.report.n_elements
        )
    }
}

/// The part every share of sensors needs: `scene`'s sky basis under the
/// year of `weather` (as `annual` makes it), for `AnnualBasis.sensors`.
#[pyfunction]
#[pyo3(signature = (scene, weather, *, sky_subdivision = 1, quiet = false, **settings))]
pub fn annual_basis(
    py: Python<'_>,
    scene: &Bound<'_, PyAny>,
    weather: PathBuf,
    sky_subdivision: u32,
    quiet: bool,
    settings: Option<&Bound<'_, PyDict>>,
) -> PyResult<AnnualBasis> {
    basis(py, scene, weather, sky_subdivision, quiet, settings)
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
    check_sky_subdivision(py, sky_subdivision)?;
    check_rays(py, rays)?;
    let sensors = sensors(py, points)?;
    if sensors.is_empty() {
        return Err(crate::Error::new_err("points: no sensors"));
    }
    let b = basis(py, scene, weather, sky_subdivision, quiet, settings)?;
    let year = b.year(py, &sensors, 0, rays, seed, quiet)?;
    b.finish(py, year)
}

/// The sensors of a `.pts` file (`x y z dx dy dz` a line, `#` comments)
/// as an (n, 6) float64 array, the directions made unit as `annual` reads
/// them; errors name the file and line.
#[pyfunction]
pub fn load_points<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let grid = sensors(py, &path.into_pyobject(py)?.into_any())?;
    let flat: Vec<f64> = grid
        .iter()
        .flat_map(|s| {
            let (p, d) = (s.position, s.direction);
            [p.x, p.y, p.z, d.x, d.y, d.z].map(f64::from)
        })
        .collect();
    PyArray1::from_vec(py, flat).reshape([grid.len(), 6])
}
