//! The viewer's HTTP server on `tiny_http` (four small crates, no TLS, no
//! async runtime: `cargo tree -p tiny_http`): tiny_http reads each
//! connection on its own thread and queues the parsed requests; a fixed
//! pool of [`WORKERS`] threads answers them, so at most that many requests
//! are being answered at once. Each answer is computed under
//! `catch_unwind`, so a request can cost at most a 500, never the server.

use std::io::Cursor;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Instant;

use serde::Serialize;

use crate::base::progress::Silent;
use crate::output::view::query::{parse_refine, MAX_REFINE_SIDE};
use crate::output::view::routes::{route, Route};
use crate::render::postprocess::Postprocess;
use crate::scene::camera::Camera;
use crate::scene::light::{Sky, SkyModel};

/// Threads answering requests.
pub const WORKERS: usize = 4;

/// An answer: status, content type, body and extra headers.
#[derive(Debug, Clone, PartialEq)]
pub struct Reply {
    pub status: u16,
    pub content_type: &'static str,
    pub body: Vec<u8>,
    pub headers: Vec<(&'static str, String)>,
}

impl Reply {
    fn text(status: u16, message: impl Into<String>) -> Reply {
        let mut body = message.into().into_bytes();
        body.push(b'\n');
        Reply {
            status,
            content_type: "text/plain; charset=utf-8",
            body,
            headers: Vec::new(),
        }
    }

    fn data(content_type: &'static str, body: Vec<u8>) -> Reply {
        Reply {
            status: 200,
            content_type,
            body,
            headers: Vec::new(),
        }
    }
}

/// What `/config` tells the page.
#[derive(Debug, Serialize)]
struct Config {
    /// Exposure in stops, as `twopass render --exposure`: the shader scales
    /// `_RADIANCE` by 2^exposure before the sRGB curve, as the PNG does.
    exposure: f32,
    max_side: u32,
    /// The sky the diffuse-only render shows where a pixel's ray leaves
    /// the scene ([`crate::scene::light::Sky::radiance`]); `null` without one
    /// (the page clears to black, as the render's sky is black then).
    sky: Option<SkyConfig>,
}

/// The sky as the page evaluates it per pixel: `model` is `"uniform"`
/// (`radiance` from every direction) or `"cie_overcast"` (`radiance` the
/// zenith radiance L_z, `L_z (1 + 2 cos theta) / 3` above the horizon of
/// `up`, black below). Radiances unscaled, W sr^-1 m^-2. The sun's disc is
/// not part of it: the diffuse-only render does not draw it either.
/// A Perez sky is approximated (the page has no Perez shader): sent as
/// the CIE overcast sky of the same horizontal irradiance, so the backdrop
/// has the right level and gradation but no circumsolar brightening and
/// black below the horizon; the mesh's radiances are the Perez solution's.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SkyConfig {
    pub model: &'static str,
    pub radiance: [f32; 3],
    pub up: [f32; 3],
}

impl SkyConfig {
    pub fn of(sky: &Sky) -> SkyConfig {
        let (model, radiance) = match sky.model {
            SkyModel::Uniform { radiance } => ("uniform", radiance),
            SkyModel::CieOvercast { zenith } => ("cie_overcast", zenith),
            SkyModel::Perez { horizontal, .. } => (
                "cie_overcast",
                crate::base::color::Rgb::splat(horizontal / (7.0 / 9.0 * std::f32::consts::PI)),
            ),
        };
        SkyConfig {
            model,
            radiance: radiance.0,
            up: sky.up.to_array(),
        }
    }
}

/// Everything the server answers from, built once at startup: the
/// postprocess (BVH and frustum tables) is reused by every `/refine`.
pub struct Viewer {
    post: Postprocess<'static>,
    camera: Camera,
    glb: Vec<u8>,
    exposure: f32,
    sky: Option<SkyConfig>,
    /// One refinement at a time.
    render_lock: Mutex<()>,
    /// The ticket of the newest `/refine` that arrived: one still waiting
    /// for the lock when a newer one has come is dropped (409) unrendered.
    newest: AtomicU64,
}

impl std::fmt::Debug for Viewer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Viewer")
            .field("camera", &self.camera)
            .field("glb_bytes", &self.glb.len())
            .finish()
    }
}

impl Viewer {
    /// `post` renders the refinements (its settings are those of `twopass
    /// render`), `camera` is the start view, `glb` the baked scene,
    /// `exposure` in stops (the PNGs' and the shader's), `sky` the scene's
    /// (`solution.mesh().lights().sky`), drawn behind the mesh.
    pub fn new(
        post: Postprocess<'static>,
        camera: Camera,
        glb: Vec<u8>,
        exposure: f32,
        sky: Option<&Sky>,
    ) -> Viewer {
        Viewer {
            post,
            camera,
            glb,
            exposure,
            sky: sky.map(SkyConfig::of),
            render_lock: Mutex::new(()),
            newest: AtomicU64::new(0),
        }
    }

    /// The answer to one request; never panics out (a panic is a 500).
    pub fn answer(&self, method: &str, url: &str) -> Reply {
        catch_unwind(AssertUnwindSafe(|| self.answer_inner(method, url)))
            .unwrap_or_else(|_| Reply::text(500, "internal error while answering this request"))
    }

    fn answer_inner(&self, method: &str, url: &str) -> Reply {
        match route(method, url) {
            Route::MethodNotAllowed => {
                let mut r = Reply::text(405, format!("{method}: only GET is served"));
                r.headers.push(("Allow", "GET".into()));
                r
            }
            Route::NotFound => Reply::text(404, format!("{url}: not found")),
            Route::Asset(a) => Reply::data(a.content_type, a.body.to_vec()),
            Route::Scene => Reply::data("model/gltf-binary", self.glb.clone()),
            Route::Camera => match serde_json::to_vec(&self.camera) {
                Ok(v) => Reply::data("application/json", v),
                Err(e) => Reply::text(500, format!("camera: {e}")),
            },
            Route::Config => {
                let c = Config {
                    exposure: self.exposure,
                    max_side: MAX_REFINE_SIDE,
                    sky: self.sky.clone(),
                };
                match serde_json::to_vec(&c) {
                    Ok(v) => Reply::data("application/json", v),
                    Err(e) => Reply::text(500, format!("config: {e}")),
                }
            }
            Route::Refine(q) => match parse_refine(q) {
                Err(m) => Reply::text(400, format!("/refine: {m}")),
                Ok(q) => self.refine(&q.camera, q.view),
            },
        }
    }

    /// Renders one view as PNG, the bytes `twopass render` writes.
    fn refine(&self, camera: &Camera, view: Option<u64>) -> Reply {
        let ticket = self.newest.fetch_add(1, Ordering::SeqCst) + 1;
        // A poisoned lock only means an earlier render panicked; the
        // postprocess holds no state across renders that it could break.
        let _guard = self.render_lock.lock().unwrap_or_else(|e| e.into_inner());
        let echo = |mut r: Reply| {
            if let Some(v) = view {
                r.headers.push(("X-View-Id", v.to_string()));
            }
            r
        };
        if self.newest.load(Ordering::SeqCst) != ticket {
            return echo(Reply::text(
                409,
                "superseded: a newer /refine arrived while this one waited",
            ));
        }
        let t0 = Instant::now();
        let image = match self.post.render(camera, &Silent) {
            Ok((image, _)) => image,
            Err(e) => return echo(Reply::text(500, format!("render: {e}"))),
        };
        let ms = t0.elapsed().as_secs_f64() * 1e3;
        match image.to_png(self.exposure).map_err(|e| e.to_string()) {
            Ok(png) => {
                let mut r = Reply::data("image/png", png);
                r.headers.push(("X-Render-Ms", format!("{ms:.1}")));
                echo(r)
            }
            Err(e) => echo(Reply::text(500, e)),
        }
    }
}

/// Answers requests on `server` with [`WORKERS`] threads until the process
/// ends.
pub fn serve(server: tiny_http::Server, viewer: Arc<Viewer>) {
    let server = Arc::new(server);
    let workers: Vec<_> = (0..WORKERS)
        .map(|_| {
            let (server, viewer) = (Arc::clone(&server), Arc::clone(&viewer));
            std::thread::spawn(move || loop {
                let request = match server.recv() {
                    Ok(r) => r,
                    Err(e) => {
                        log::warn!("viewer: receiving a request failed: {e}");
                        continue;
                    }
                };
                let reply = viewer.answer(request.method().as_str(), request.url());
                let length = reply.body.len();
                let mut response = tiny_http::Response::new(
                    tiny_http::StatusCode(reply.status),
                    Vec::new(),
                    Cursor::new(reply.body),
                    Some(length),
                    None,
                )
                // Always Content-Length, never chunked (simple clients).
                .with_chunked_threshold(usize::MAX);
                let headers = [
                    ("Content-Type", reply.content_type.to_string()),
                    ("Cache-Control", "no-store".to_string()),
                    ("X-Content-Type-Options", "nosniff".to_string()),
                ];
                for (k, v) in headers.into_iter().chain(reply.headers) {
                    if let Ok(h) = tiny_http::Header::from_bytes(k.as_bytes(), v.as_bytes()) {
                        response.add_header(h);
                    }
                }
                // A client that went away (an aborted refinement) is normal.
                let _ = request.respond(response);
            })
        })
        .collect();
    for w in workers {
        let _ = w.join();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::color::Rgb;
    use crate::base::math::Vec3;

    /// What `/config` gives the page for each sky model: the page's
    /// shader evaluates the same formula as `Sky::radiance` from these.
    #[test]
    fn the_sky_config_names_the_model_and_its_radiance() {
        let u = SkyConfig::of(&Sky::uniform(Rgb([1.0, 2.0, 3.0])));
        assert_eq!(
            serde_json::to_value(&u).unwrap(),
            serde_json::json!({"model": "uniform", "radiance": [1.0, 2.0, 3.0], "up": [0.0, 1.0, 0.0]})
        );
        let o = SkyConfig::of(&Sky {
            model: SkyModel::CieOvercast {
                zenith: Rgb([30.0, 36.0, 46.0]),
            },
            up: Vec3::Z,
        });
        assert_eq!(o.model, "cie_overcast");
        assert_eq!(o.radiance, [30.0, 36.0, 46.0]);
        assert_eq!(o.up, [0.0, 0.0, 1.0]);
    }
}
