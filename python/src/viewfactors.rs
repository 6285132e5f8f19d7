//! View factors between the named objects of a model (what `twopass
//! viewfactors` reads: OBJ files or one glTF file), as numpy arrays.

use std::path::PathBuf;

use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use twopass::base::progress::Bar;
use twopass::viewfactors::{Accuracy, ViewFactorSettings};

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
    let paths: Vec<PathBuf> = match path.extract::<PathBuf>() {
        Ok(p) => vec![p],
        Err(_) => path.extract()?,
    };
    let accuracy = match accuracy {
        "hemicube" => Accuracy::Hemicube,
        "exact" => Accuracy::Exact,
        other => {
            return Err(PyValueError::new_err(format!(
                "accuracy {other:?}: give \"hemicube\" or \"exact\""
            )))
        }
    };
    let settings = ViewFactorSettings {
        resolution,
        subdivisions,
        seed,
        accuracy,
    };
    let inner = crate::run(py, || {
        let scene = match paths.as_slice() {
            [one] if twopass::scene::input::is_gltf(one) => twopass::Scene::load_gltf(one)?.0,
            _ => twopass::Scene::load_obj_files(&paths)?,
        };
        twopass::viewfactors::compute(&scene, &settings, &Bar::new(quiet))
    })
    .or_raise(py)?;
    Ok(ViewFactors { inner })
}
