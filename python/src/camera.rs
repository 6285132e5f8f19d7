//! Cameras: the library's pinhole camera (the fields of a camera JSON
//! file), and camera paths as lists of them.

use std::path::PathBuf;

use pyo3::prelude::*;

use crate::OrRaise;

/// A pinhole camera: eye, target, up (3 floats each), full vertical field
/// of view in degrees, image width and height. Validated when rendered.
#[pyclass(module = "twopass", frozen, eq)]
#[derive(Clone, PartialEq)]
pub struct Camera {
    pub(crate) inner: twopass::Camera,
}

#[pymethods]
impl Camera {
    #[new]
    #[pyo3(signature = (eye, target, up = [0.0, 1.0, 0.0], vfov_deg = 40.0, width = 512, height = 512))]
    fn new(
        eye: [f32; 3],
        target: [f32; 3],
        up: [f32; 3],
        vfov_deg: f32,
        width: u32,
        height: u32,
    ) -> Camera {
        Camera {
            inner: twopass::Camera {
                eye,
                target,
                up,
                vfov_deg,
                width,
                height,
            },
        }
    }

    #[getter]
    fn eye(&self) -> [f32; 3] {
        self.inner.eye
    }
    #[getter]
    fn target(&self) -> [f32; 3] {
        self.inner.target
    }
    #[getter]
    fn up(&self) -> [f32; 3] {
        self.inner.up
    }
    #[getter]
    fn vfov_deg(&self) -> f32 {
        self.inner.vfov_deg
    }
    #[getter]
    fn width(&self) -> u32 {
        self.inner.width
    }
    #[getter]
    fn height(&self) -> u32 {
        self.inner.height
    }

    /// The camera as the JSON of a camera file.
    fn to_json(&self) -> String {
        serde_json::to_string(&self.inner).expect("a camera serialises")
    }

    /// A camera from the JSON of a camera file.
    #[staticmethod]
    fn from_json(py: Python<'_>, text: &str) -> PyResult<Camera> {
        let inner = twopass::Camera::parse(text, std::path::Path::new("<json>")).or_raise(py)?;
        Ok(Camera { inner })
    }

    /// Pickling (Dask ships cameras to its workers): by the JSON.
    fn __reduce__(slf: &Bound<'_, Self>) -> PyResult<(Py<PyAny>, (String,))> {
        let from_json = slf.get_type().getattr("from_json")?;
        Ok((from_json.unbind(), (slf.get().to_json(),)))
    }

    fn __repr__(&self) -> String {
        let c = &self.inner;
        format!(
            "Camera(eye={:?}, target={:?}, up={:?}, vfov_deg={}, width={}, height={})",
            c.eye, c.target, c.up, c.vfov_deg, c.width, c.height
        )
    }
}

/// Reads a camera JSON file.
#[pyfunction]
pub fn load_camera(py: Python<'_>, path: PathBuf) -> PyResult<Camera> {
    let inner = twopass::Camera::load(&path).or_raise(py)?;
    Ok(Camera { inner })
}

/// The frames of a camera path file (listed cameras, or keyframes
/// interpolated), in order, as `twopass render --camera-path` renders them.
#[pyfunction]
pub fn load_camera_path(py: Python<'_>, path: PathBuf) -> PyResult<Vec<Camera>> {
    let p = twopass::scene::camera::path::CameraPath::load(&path).or_raise(py)?;
    Ok(p.cameras()
        .iter()
        .map(|c| Camera { inner: c.clone() })
        .collect())
}
