//! `twopass._twopass`, the Python module: a thin layer over the Rust
//! library, which stays the one implementation. Python sees scenes,
//! solutions, cameras, view factors and the annual daylight simulation; settings go in as keyword
//! arguments named as the scene file's keys (`settings`); images and
//! matrices come out as numpy arrays made from the library's own buffers
//! (no copy); long work releases the GIL; errors are `twopass.Error` with
//! the file and line the library names.

mod annual;
mod camera;
mod settings;
mod solution;
mod viewfactors;

use pyo3::create_exception;
use pyo3::prelude::*;

create_exception!(
    _twopass,
    Error,
    pyo3::exceptions::PyException,
    "A twopass error: the message names the file and line where there are \
     some, also given as the attributes `path` (str or None) and `line` \
     (int or None)."
);

/// The library's error as a `twopass.Error` carrying `path` and `line`.
pub(crate) fn raise(py: Python<'_>, e: twopass::Error) -> PyErr {
    let err = Error::new_err(e.to_string());
    let value = err.value(py);
    let path = e.path().map(|p| p.display().to_string());
    // Setting attributes on a fresh exception instance cannot fail short
    // of memory exhaustion, which Python reports itself.
    let _ = value.setattr("path", path);
    let _ = value.setattr("line", e.line());
    err
}

/// Runs `f` with the GIL released on this process's thread pool.
///
/// Not rayon's global pool: its threads do not survive `fork()` (the child
/// has none of them and waits for them forever), and Python's
/// `multiprocessing` forks by default on Linux before 3.14, so a
/// `ProcessPoolExecutor` child of a process that had rendered would hang.
/// The pool is made per process id, afresh in a forked child.
pub(crate) fn run<T: Send>(py: Python<'_>, f: impl FnOnce() -> T + Send) -> T {
    use std::sync::{Arc, Mutex};
    static POOL: Mutex<Option<(u32, Arc<rayon::ThreadPool>)>> = Mutex::new(None);
    let pool = {
        let mut slot = POOL.lock().unwrap_or_else(|e| e.into_inner());
        let pid = std::process::id();
        match &*slot {
            Some((p, pool)) if *p == pid => pool.clone(),
            _ => {
                let pool = Arc::new(
                    rayon::ThreadPoolBuilder::new()
                        .build()
                        .expect("a thread pool can be made"),
                );
                *slot = Some((pid, pool.clone()));
                pool
            }
        }
    };
    py.detach(|| pool.install(f))
}

/// `Result<T, twopass::Error>` into a Python result.
pub(crate) trait OrRaise<T> {
    fn or_raise(self, py: Python<'_>) -> PyResult<T>;
}

impl<T> OrRaise<T> for twopass::Result<T> {
    fn or_raise(self, py: Python<'_>) -> PyResult<T> {
        self.map_err(|e| raise(py, e))
    }
}

#[pymodule]
fn _twopass(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let error = m.py().get_type::<Error>();
    // Errors raised without a file (and raised by Python code) have these.
    error.setattr("path", m.py().None())?;
    error.setattr("line", m.py().None())?;
    m.add("Error", error)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<solution::Scene>()?;
    m.add_class::<solution::Solution>()?;
    m.add_class::<camera::Camera>()?;
    m.add_class::<viewfactors::ViewFactors>()?;
    m.add_class::<annual::AnnualResult>()?;
    m.add_class::<annual::AnnualBasis>()?;
    m.add_function(wrap_pyfunction!(solution::load, m)?)?;
    m.add_function(wrap_pyfunction!(solution::load_solution, m)?)?;
    m.add_function(wrap_pyfunction!(camera::load_camera, m)?)?;
    m.add_function(wrap_pyfunction!(camera::load_camera_path, m)?)?;
    m.add_function(wrap_pyfunction!(viewfactors::view_factors, m)?)?;
    m.add_function(wrap_pyfunction!(viewfactors::view_factor_rows, m)?)?;
    m.add_function(wrap_pyfunction!(viewfactors::view_factor_surfaces, m)?)?;
    m.add_function(wrap_pyfunction!(viewfactors::view_factors_from_rows, m)?)?;
    m.add_function(wrap_pyfunction!(annual::annual, m)?)?;
    m.add_function(wrap_pyfunction!(annual::annual_basis, m)?)?;
    m.add_function(wrap_pyfunction!(annual::load_points, m)?)?;
    Ok(())
}
