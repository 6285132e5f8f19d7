//! View factors between the named objects of a model (what `twopass
//! viewfactors` reads: OBJ files or one glTF file), as numpy arrays; and
//! the same matrix in shares of rows (`view_factor_rows`, put together by
//! `view_factors_from_rows`) for `twopass.dask.viewfactors` (issue 23).

use std::path::PathBuf;

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use twopass::base::progress::Bar;
use twopass::viewfactors::{Accuracy, RowsPart, ViewFactorSettings};

use crate::OrRaise;

/// The view-factor matrix: `names` and `areas` of the surfaces in the
/// model's order, `matrix[i, j]` = F from i to j, each row's `closure`.
#[pyclass(module = "twopass", frozen)]
pub struct ViewFactors {
    inner: twopass::viewfactors::ViewFactors,
}

#[pymethods]
impl ViewFactors {
    #[getter]
    fn names(&self) -> Vec<String> {
        self.inner.surfaces.iter().map(|s| s.name.clone()).collect()
    }

    #[getter]
    fn areas<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let a: Vec<f64> = self.inner.surfaces.iter().map(|s| s.area).collect();
        PyArray1::from_vec(py, a)
    }

    #[getter]
    fn matrix<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.inner.surfaces.len();
        let flat: Vec<f64> = self.inner.f.iter().flatten().copied().collect();
        PyArray1::from_vec(py, flat).reshape([n, n])
    }

    #[getter]
    fn closure<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.closure.clone())
    }

    /// F from the surface named `from_` to the one named `to`.
    fn get(&self, from_: &str, to: &str) -> PyResult<f64> {
        self.inner
            .get(from_, to)
            .ok_or_else(|| PyValueError::new_err(format!("no surface named {from_} or {to}")))
    }

    /// The JSON `twopass viewfactors --format json` writes.
    fn to_json(&self) -> String {
        serde_json::to_string(&self.inner).expect("view factors serialise")
    }
}

/// The model's files: one path or a list of OBJ files.
fn model_paths(path: &Bound<'_, PyAny>) -> PyResult<Vec<PathBuf>> {
    match path.extract::<PathBuf>() {
        Ok(p) => Ok(vec![p]),
        Err(_) => path.extract(),
    }
}

/// The model of `paths` (one glTF file, or OBJ files).
fn load_model(paths: &[PathBuf]) -> twopass::Result<twopass::Scene> {
    match paths {
        [one] if twopass::scene::input::is_gltf(one) => Ok(twopass::Scene::load_gltf(one)?.0),
        _ => twopass::Scene::load_obj_files(paths),
    }
}

fn settings_of(
    accuracy: &str,
    resolution: u32,
    subdivisions: u32,
    seed: u64,
) -> PyResult<ViewFactorSettings> {
    let accuracy = match accuracy {
        "hemicube" => Accuracy::Hemicube,
        "exact" => Accuracy::Exact,
        other => {
            return Err(PyValueError::new_err(format!(
                "accuracy {other:?}: give \"hemicube\" or \"exact\""
            )))
        }
    };
    Ok(ViewFactorSettings {
        resolution,
        subdivisions,
        seed,
        accuracy,
    })
}

/// The view factors between the objects of `path` (an OBJ or glTF file,
/// or a list of OBJ files), by hemi-cubes (`accuracy="hemicube"`) or
/// exact contour integrals (`"exact"`); GIL released.
#[pyfunction]
#[pyo3(signature = (path, *, accuracy = "hemicube", resolution = 256, subdivisions = 24, seed = 0, quiet = true))]
pub fn view_factors(
    py: Python<'_>,
    path: &Bound<'_, PyAny>,
    accuracy: &str,
    resolution: u32,
    subdivisions: u32,
    seed: u64,
    quiet: bool,
) -> PyResult<ViewFactors> {
    let paths = model_paths(path)?;
    let settings = settings_of(accuracy, resolution, subdivisions, seed)?;
    let inner = crate::run(py, || {
        twopass::viewfactors::compute(&load_model(&paths)?, &settings, &Bar::new(quiet))
    })
    .or_raise(py)?;
    Ok(ViewFactors { inner })
}

/// A share of rows as Python sees it: `(areas, values)`.
type Share<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// The share of rows `start..end` (surfaces by index) of the view factors
/// of `path`, as `view_factors` with the same options would compute it:
/// `(areas, values)`, float64 arrays for `view_factors_from_rows` (what a
/// share holds: `twopass::viewfactors::RowsPart`); GIL released.
#[pyfunction]
#[pyo3(signature = (path, start, end, *, accuracy = "hemicube", resolution = 256, subdivisions = 24, seed = 0, quiet = true))]
#[allow(clippy::too_many_arguments)]
pub fn view_factor_rows<'py>(
    py: Python<'py>,
    path: &Bound<'py, PyAny>,
    start: usize,
    end: usize,
    accuracy: &str,
    resolution: u32,
    subdivisions: u32,
    seed: u64,
    quiet: bool,
) -> PyResult<Share<'py>> {
    let paths = model_paths(path)?;
    let settings = settings_of(accuracy, resolution, subdivisions, seed)?;
    let part = crate::run(py, || {
        twopass::viewfactors::compute_rows(
            &load_model(&paths)?,
            &settings,
            start..end,
            &Bar::new(quiet),
        )
    })
    .or_raise(py)?;
    Ok((
        PyArray1::from_vec(py, part.area),
        PyArray1::from_vec(py, part.values),
    ))
}

/// The view factors of `path` from shares of rows `(start, end, areas,
/// values)` (of `view_factor_rows`, same options) that cover every
/// surface once, in any order: bitwise `view_factors(path, ...)`.
#[pyfunction]
#[pyo3(signature = (path, parts, *, accuracy = "hemicube", resolution = 256, subdivisions = 24, seed = 0))]
#[allow(clippy::type_complexity)]
pub fn view_factors_from_rows(
    py: Python<'_>,
    path: &Bound<'_, PyAny>,
    parts: Vec<(
        usize,
        usize,
        PyReadonlyArray1<'_, f64>,
        PyReadonlyArray1<'_, f64>,
    )>,
    accuracy: &str,
    resolution: u32,
    subdivisions: u32,
    seed: u64,
) -> PyResult<ViewFactors> {
    let paths = model_paths(path)?;
    let settings = settings_of(accuracy, resolution, subdivisions, seed)?;
    let parts: Vec<RowsPart> = parts
        .iter()
        .map(|(a, b, area, values)| RowsPart {
            rows: *a..*b,
            area: area.as_array().to_vec(),
            values: values.as_array().to_vec(),
        })
        .collect();
    let inner = crate::run(py, || {
        twopass::viewfactors::assemble(&load_model(&paths)?, &settings, parts)
    })
    .or_raise(py)?;
    Ok(ViewFactors { inner })
}

/// The names of the surfaces (the matrix's rows) of `path`, in order.
#[pyfunction]
pub fn view_factor_surfaces(py: Python<'_>, path: &Bound<'_, PyAny>) -> PyResult<Vec<String>> {
    let paths = model_paths(path)?;
    let scene = crate::run(py, || load_model(&paths)).or_raise(py)?;
    Ok(scene.objects().iter().map(|o| o.name.clone()).collect())
}
