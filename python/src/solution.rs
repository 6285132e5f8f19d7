//! Scenes and solutions: `load` a scene (TOML, OBJ, glTF: what
//! `twopass render` reads), `Scene.solve` it into a `Solution` (the
//! preprocess, GIL released, progress on stderr), save and load solutions,
//! and `Solution.render` an image as a float32 numpy array of linear
//! radiance, (height, width, 3): the CLI's EXR, bitwise.

use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use numpy::{PyArray1, PyArray2, PyArray3, PyArrayMethods, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use twopass::base::progress::{Bar, Silent};
use twopass::radiosity::raycast::{Gather, GatherValue};
use twopass::render::postprocess::Postprocess;
use twopass::scene::input::Input;
use twopass::scene::settings::Settings;

use crate::camera::Camera;
use crate::{settings, OrRaise};

/// A scene, its camera and its settings, as a scene file gives them (the
/// defaults for OBJ and glTF).
#[pyclass(module = "twopass", frozen)]
pub struct Scene {
    pub(crate) input: Input,
}

/// Loads a scene: a `.toml` scene file, a `.gltf`/`.glb` file, a
/// directory of OBJ files, or an `.obj` file (or a list of them).
#[pyfunction]
pub fn load(py: Python<'_>, path: &Bound<'_, PyAny>) -> PyResult<Scene> {
    let paths: Vec<PathBuf> = match path.extract::<PathBuf>() {
        Ok(p) => vec![p],
        Err(_) => path.extract()?,
    };
    let input = crate::run(py, || twopass::scene::input::load(&paths)).or_raise(py)?;
    Ok(Scene { input })
}

#[pymethods]
impl Scene {
    /// The settings the scene brings, as a dict of the scene file's tables.
    #[getter]
    fn settings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        settings::to_dict(py, &self.input.settings)
    }

    /// The scene's camera, if it has one.
    #[getter]
    fn camera(&self) -> Option<Camera> {
        self.input.camera.clone().map(|inner| Camera { inner })
    }

    /// Polygons of the scene.
    #[getter]
    fn polygons(&self) -> usize {
        self.input.scene.polygons().len()
    }

    /// The names of the scene's objects, in order.
    #[getter]
    fn objects(&self) -> Vec<String> {
        self.input
            .scene
            .objects()
            .iter()
            .map(|o| o.name.clone())
            .collect()
    }

    /// Runs the preprocess (GIL released; progress bars on stderr unless
    /// `quiet`) with the scene's settings and `settings` over them (keys of
    /// the scene file's tables: `method="raycast"`, `threshold=1e-4`,
    /// `raycast={"gather_rays": 512}`).
    ///
    /// `gather`, a callable `(receivers, rays) -> array (receivers, 4)`,
    /// shares out the ray-cast preprocess's final gather: it returns every
    /// receiver's indirect irradiance (RGB) and buried flag (0 or 1), in
    /// order, made by `Scene.gather_range` wherever it likes (what
    /// `twopass.dask.solve` does); the solution is bitwise the same.
    #[pyo3(signature = (quiet = false, gather = None, **settings))]
    fn solve(
        &self,
        py: Python<'_>,
        quiet: bool,
        gather: Option<Py<PyAny>>,
        settings: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Solution> {
        let s = settings::apply(&self.input.settings, settings, &[])?;
        let scene = &self.input.scene;
        if !quiet {
            twopass_warnings(scene);
        }
        // A Python exception raised by `gather` is kept and raised as it is.
        let raised: Mutex<Option<PyErr>> = Mutex::new(None);
        let share_out = |n: usize, rays: u32| -> twopass::Result<Vec<GatherValue>> {
            let callable = gather.as_ref().expect("only called with a gather");
            Python::attach(|py| {
                let values = callable
                    .bind(py)
                    .call1((n, rays))
                    .and_then(|a| gather_values(&a));
                values.map_err(|e| {
                    let message = e.to_string();
                    *raised.lock().unwrap_or_else(|p| p.into_inner()) = Some(e);
                    twopass::Error::setting("gather", "the Python callable", message)
                })
            })
        };
        let how = match gather {
            Some(_) => Gather::Elsewhere(&share_out),
            None => Gather::Here,
        };
        let result = crate::run(py, || {
            twopass::Solution::compute_with(scene, &s, &Bar::new(quiet), how)
        });
        if let Some(e) = raised.into_inner().unwrap_or_else(|p| p.into_inner()) {
            return Err(e);
        }
        let mut inner = result.or_raise(py)?;
        inner.set_camera(self.input.camera.clone());
        Ok(Solution {
            inner: Arc::new(inner),
            settings: s,
        })
    }

    /// The ray-cast preprocess's final gather at receivers `start..end`,
    /// `rays` each, of this scene solved with `settings` (the same as given
    /// to `solve`): one part of a shared-out gather, as an array (end -
    /// start, 4) of indirect irradiance (RGB) and buried flag. Runs the
    /// stages before the gather first; GIL released.
    #[pyo3(signature = (start, end, rays, **settings))]
    fn gather_range<'py>(
        &self,
        py: Python<'py>,
        start: usize,
        end: usize,
        rays: u32,
        settings: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let s = settings::apply(&self.input.settings, settings, &[])?;
        let scene = &self.input.scene;
        let values = crate::run(py, || {
            twopass::Solution::gather_range(scene, &s, start..end, rays, &Silent)
        })
        .or_raise(py)?;
        let n = values.len();
        let flat: Vec<f32> = values
            .iter()
            .flat_map(|(h, buried)| [h.0[0], h.0[1], h.0[2], *buried as u8 as f32])
            .collect();
        PyArray1::from_vec(py, flat).reshape([n, 4])
    }

    fn __repr__(&self) -> String {
        format!(
            "<twopass.Scene {}: {} polygons, {} objects>",
            self.input.stem,
            self.input.scene.polygons().len(),
            self.input.scene.objects().len()
        )
    }
}

/// A shared-out gather's values from the (receivers, 4) float32 array of
/// `Scene.gather_range` parts: RGB irradiance and the buried flag.
fn gather_values(a: &Bound<'_, PyAny>) -> PyResult<Vec<GatherValue>> {
    let a: PyReadonlyArray2<f32> = a.extract()?;
    let a = a.as_array();
    if a.ncols() != 4 {
        return Err(pyo3::exceptions::PyValueError::new_err(format!(
            "a gather returns an array (receivers, 4), not {:?}",
            a.shape()
        )));
    }
    Ok(a.rows()
        .into_iter()
        .map(|r| (twopass::Rgb([r[0], r[1], r[2]]), r[3] != 0.0))
        .collect())
}

/// The scene's repair warnings on stderr, as the CLI prints them (the
/// first 20).
pub(crate) fn twopass_warnings(scene: &twopass::Scene) {
    for w in scene.warnings().iter().take(20) {
        eprintln!("warning: {w}");
    }
    if scene.warnings().len() > 20 {
        eprintln!("warning: ... and {} more", scene.warnings().len() - 20);
    }
}

/// A view-independent solution: the mesh and its radiosities, with the
/// settings it was solved with (its renders start from their `render`
/// table; a loaded file's from the defaults, as `twopass render x.tpsol`).
#[pyclass(module = "twopass", frozen)]
pub struct Solution {
    inner: Arc<twopass::Solution>,
    settings: Settings,
}

/// Reads a solution saved by `Solution.save` or `twopass solve`.
#[pyfunction]
pub fn load_solution(py: Python<'_>, path: PathBuf) -> PyResult<Solution> {
    let inner = crate::run(py, || twopass::Solution::load(&path)).or_raise(py)?;
    Ok(Solution {
        inner: Arc::new(inner),
        settings: Settings::default(),
    })
}

#[pymethods]
impl Solution {
    /// Writes the solution (`.tpsol`), atomically.
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        if !twopass::scene::input::is_solution(&path) {
            return Err(crate::raise(
                py,
                twopass::Error::invalid(
                    twopass::base::error::Location::file(&path),
                    "a solution file must end in .tpsol",
                ),
            ));
        }
        let inner = &self.inner;
        crate::run(py, || inner.save(&path)).or_raise(py)
    }

    /// The camera saved with the solution (the scene's), if any.
    #[getter]
    fn camera(&self) -> Option<Camera> {
        self.inner.camera().cloned().map(|inner| Camera { inner })
    }

    /// The settings it was solved with (the defaults for a loaded file).
    #[getter]
    fn settings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        settings::to_dict(py, &self.settings)
    }

    /// How the preprocess went (`twopass info`'s report), as a dict.
    #[getter]
    fn report<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v = serde_json::to_value(self.inner.report())
            .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?;
        settings::from_json(py, &v)
    }

    /// Each mesh vertex's radiosity (W/m2, linear RGB), (vertices, 3).
    #[getter]
    fn vertex_radiosity<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let v: Vec<f32> = self
            .inner
            .vertex_radiosity()
            .iter()
            .flat_map(|c| c.0)
            .collect();
        let n = v.len() / 3;
        PyArray1::from_vec(py, v).reshape([n, 3])
    }

    /// Renders a view: `camera` (a `Camera` or a camera JSON file; the
    /// solution's own by default, else one framing the scene), resized to
    /// `width` x `height` where given, at `spp` samples a pixel (a
    /// perfect square) and any other `render` table keys; the diffuse-only
    /// frame (one sample a pixel, no specular part) with `diffuse_only`.
    /// Returns linear radiance, float32, (height, width, 3); GIL released.
    #[pyo3(signature = (camera = None, *, spp = None, width = None, height = None, diffuse_only = false, quiet = false, **render))]
    #[allow(clippy::too_many_arguments)]
    fn render<'py>(
        &self,
        py: Python<'py>,
        camera: Option<&Bound<'py, PyAny>>,
        spp: Option<u32>,
        width: Option<u32>,
        height: Option<u32>,
        diffuse_only: bool,
        quiet: bool,
        render: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyArray3<f32>>> {
        let mut s = settings::apply(&self.settings, render, &["render"])?;
        if let Some(spp) = spp {
            s.render.spp = spp;
            s.render.validate().or_raise(py)?;
        }
        let camera = self.view_camera(py, camera, width, height, quiet)?;
        let sol = &self.inner;
        let image = crate::run(py, || {
            let post = Postprocess::new(sol, &s.render)?;
            match diffuse_only {
                true => post.render_diffuse(&camera),
                false => post.render(&camera, &Bar::new(quiet)).map(|r| r.0),
            }
        })
        .or_raise(py)?;
        image_array(py, &image)
    }

    /// Illuminance in lux at sensors: `points` and the unit-or-not
    /// directions they face, `normals`, both (n, 3); direct light by
    /// shadow rays (`direct_estimates` a sensor), the rest gathered from
    /// the solution (`rays` a sensor), as `twopass illuminance`. `first`:
    /// the index of `points[0]` in a longer grid (its chunks then give the
    /// whole grid's values bitwise). Returns float64 (n,); GIL released.
    #[pyo3(signature = (points, normals, *, rays = 256, direct_estimates = 16, seed = 0, first = 0))]
    #[allow(clippy::too_many_arguments)]
    fn illuminance<'py>(
        &self,
        py: Python<'py>,
        points: PyReadonlyArray2<'py, f64>,
        normals: PyReadonlyArray2<'py, f64>,
        rays: u32,
        direct_estimates: u32,
        seed: u64,
        first: usize,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (p, n) = (points.as_array(), normals.as_array());
        if p.shape() != n.shape() || p.ncols() != 3 {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "points and normals must both be (n, 3), not {:?} and {:?}",
                p.shape(),
                n.shape()
            )));
        }
        let mut sensors = Vec::with_capacity(p.nrows());
        for (i, (a, d)) in p.rows().into_iter().zip(n.rows()).enumerate() {
            let position = twopass::base::math::Vec3::new(a[0] as f32, a[1] as f32, a[2] as f32);
            let direction = twopass::base::math::Vec3::new(d[0] as f32, d[1] as f32, d[2] as f32);
            let length = direction.length();
            if !(position.is_finite() && length.is_finite() && length > 0.0) {
                return Err(crate::Error::new_err(format!(
                    "sensor {i}: a finite position and a non-zero finite direction, not {:?} {:?}",
                    a.to_vec(),
                    d.to_vec()
                )));
            }
            sensors.push(twopass::analysis::Sensor {
                position,
                direction: direction / length,
            });
        }
        let settings = twopass::analysis::SensorSettings {
            gather_rays: rays,
            direct_estimates,
            seed,
        };
        let sol = &self.inner;
        let lux = crate::run(py, || {
            twopass::analysis::illuminance_from(sol, &sensors, &settings, first)
        })
        .or_raise(py)?;
        Ok(PyArray1::from_vec(py, lux))
    }

    fn __repr__(&self) -> String {
        let m = self.inner.mesh();
        format!(
            "<twopass.Solution: {} elements, {} vertices>",
            m.elements().len(),
            self.inner.vertex_radiosity().len()
        )
    }
}

impl Solution {
    /// The camera of a render, as `twopass render` picks it.
    fn view_camera(
        &self,
        py: Python<'_>,
        camera: Option<&Bound<'_, PyAny>>,
        width: Option<u32>,
        height: Option<u32>,
        quiet: bool,
    ) -> PyResult<twopass::Camera> {
        let mut c = match camera {
            Some(c) => match c.cast::<Camera>() {
                Ok(c) => c.get().inner.clone(),
                Err(_) => twopass::Camera::load(&c.extract::<PathBuf>()?).or_raise(py)?,
            },
            None => match self.inner.camera() {
                Some(c) => c.clone(),
                None => {
                    let ps = self.inner.mesh().positions();
                    let lo = ps.iter().fold(ps[0], |a, &b| a.min(b));
                    let hi = ps.iter().fold(ps[0], |a, &b| a.max(b));
                    let up = self
                        .inner
                        .mesh()
                        .lights()
                        .sky
                        .map_or(twopass::base::math::Vec3::Y, |s| s.up);
                    if !quiet {
                        eprintln!("warning: no camera given: framing the whole scene");
                    }
                    twopass::Camera::framing(lo, hi, up, 512, 512)
                }
            },
        };
        c.resize(width, height);
        c.validate(&twopass::base::error::Location::file("camera"))
            .or_raise(py)?;
        Ok(c)
    }
}

/// The image's pixels as a (height, width, 3) float32 array: one buffer,
/// moved into numpy, reshaped without a copy.
pub(crate) fn image_array<'py>(
    py: Python<'py>,
    image: &twopass::Image,
) -> PyResult<Bound<'py, PyArray3<f32>>> {
    let (w, h) = (image.width() as usize, image.height() as usize);
    let v: Vec<f32> = image.pixels().iter().flat_map(|c| c.0).collect();
    PyArray1::from_vec(py, v).reshape([h, w, 3])
}
