//! Form factors by the hemi-cube (Cohen & Greenberg 1985; the paper's 3.1).
//!
//! A unit hemi-cube around a point's normal: a top face of `R x R` pixels and
//! four half side faces of `R x R/2`. Each face is a frustum drawn by the
//! [`raster`] item buffer; every pixel carries a *delta form
//! factor* (precomputed, normalised so that the whole table sums to 1), and
//! the form factor from the point to an item is the sum of the delta form
//! factors of the pixels that see it.
//!
//! Invariants (tests here and in `tests/`): the delta table sums to 1 and has
//! the hemi-cube's symmetries; a point inside a closed enclosure sees form
//! factors that sum to 1; the factors agree with the exact point-to-polygon
//! factor ([`exact`]) with an error that falls as the resolution grows.
//!
//! One-sided polygons seen from behind occlude but contribute nothing (the
//! back of an opaque one-sided surface is black); their solid angle is
//! reported as [`RowSums::back`], a numerical symptom of open or
//! inconsistently oriented geometry. Two-sided polygons are meshed as two
//! opposite faces, so the back one of the pair is skipped.
//!
//! The parts: [`delta`] the delta table, [`windows`] the virtual worlds
//! through mirror and filter windows, `sky` the sky in the empty pixels,
//! [`exact`] the closed-form factor the tests compare with; this file
//! projects the scene onto the five faces and sums the factors per item.
//!
//! The hemi-cube preprocess around it, in this folder: [`form_factors`]
//! finds and stores every element's factors, `system` makes the solver's
//! system from the mesh and [`progressive`] solves it by shooting (with
//! `direct`, the first bounce of the lights that are not polygons),
//! `adaptive` picks the elements a refinement pass splits; [`solve`] runs
//! the stages.

mod adaptive;
pub mod delta;
mod direct;
pub mod exact;
pub mod form_factors;
pub mod progressive;
mod sky;
mod system;
pub mod windows;

pub use delta::DeltaFormFactors;
pub use form_factors::{occluders, FormFactors, BURIED_BACK_FRACTION};
pub use progressive::{solve_progressive, System};
pub use system::{solve_mesh, solve_sky_basis};
pub use windows::{decode_mirror_chain, mirror_chain, MirrorWindow, Windows};

use std::sync::Arc;
use std::time::Instant;

use crate::base::error::{Error, Result};
use crate::base::math::{Frame, Vec3};
use crate::base::progress::Progress;
use crate::mesh::Mesh;
use crate::radiosity::report::{HemicubeReport, MethodReport, PreprocessReport, Preprocessed};
use crate::radiosity::vertex::vertex_radiosity;
use crate::scene::light::patches::SkyPatches;
use crate::scene::light::Sky;
use crate::scene::settings::Settings;
use crate::visibility::raster::{self, ItemBuffer, Window, NO_ITEM};
use sky::{add_sky_side, add_sky_top, add_uniform_sky, varying_sky, EmptyPixels, SkyBins};
use windows::FaceTable;

/// Item id drawn for the back of a one-sided polygon.
pub const BACK_ITEM: u32 = u32::MAX - 1;

/// A polygon the hemi-cube can see: up to four corners, its front normal, the
/// item id it reports, and whether it has a twin facing the other way.
#[derive(Debug, Clone, Copy)]
pub struct Occluder {
    pub corners: [Vec3; 4],
    pub n_corners: u8,
    pub normal: Vec3,
    pub item: u32,
    /// Part of a two-sided pair: the back is skipped, the twin is drawn.
    pub two_sided: bool,
}

/// Where a hemi-cube stands: a point, a frame whose normal is the hemi-cube's
/// axis, and the near-plane distance (geometry closer than that is not seen).
#[derive(Debug, Clone, Copy)]
pub struct Viewpoint {
    pub origin: Vec3,
    pub frame: Frame,
    pub near: f32,
}

/// What one hemi-cube saw, besides the per-item factors.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RowSums {
    /// Sum of the factors to items (closure: 1 in a closed enclosure).
    pub items: f64,
    /// Solid angle (as a form factor) covered by the backs of one-sided
    /// polygons.
    pub back: f64,
    /// The factor to the pixels that see nothing (the sky, where there is
    /// one).
    pub empty: f64,
    /// Irradiance from the sky set by [`Hemicube::set_sky`], W m^-2 per
    /// band: the sum over empty pixels of `deltaF pi L_sky(direction)`
    /// (zero without a sky).
    pub sky: [f64; 3],
}

/// The item an occluder shows to a viewer on the side `facing` (the normal
/// dotted with the direction to the viewer): its own id from the front,
/// [`BACK_ITEM`] from behind if one-sided, nothing if two-sided (its twin
/// shows) or seen edge-on.
fn seen_as(o: &Occluder, facing: f32) -> Option<u32> {
    if facing > 0.0 {
        Some(o.item)
    } else if o.two_sided || facing == 0.0 {
        None
    } else {
        Some(BACK_ITEM)
    }
}

/// An occluder in the hemi-cube's local frame (normal = +z).
#[derive(Debug, Clone, Copy)]
struct LocalPolygon {
    corners: [Vec3; 4],
    n: u8,
    item: u32,
    /// Bit f: the polygon may be seen by face f (0 top, 1..=4 sides).
    faces: u8,
}

/// Which frustum planes a view-space point `(h, u, d)` (horizontal, up,
/// depth) is outside of; `up_z` is the height above the tangent plane, which
/// bounds the side faces from below.
#[inline]
fn plane_bits(h: f32, u: f32, d: f32, up_z: f32, near: f32) -> u8 {
    ((d < near) as u8)
        | (((h > d) as u8) << 1)
        | (((h < -d) as u8) << 2)
        | (((u > d) as u8) << 3)
        | (((up_z < 0.0) as u8 | (u < -d) as u8) << 4)
}

impl LocalPolygon {
    fn corners(&self) -> &[Vec3] {
        &self.corners[..self.n as usize]
    }
}

/// A reusable hemi-cube: its delta table and item buffers. One per thread.
#[derive(Debug)]
pub struct Hemicube {
    delta: Arc<DeltaFormFactors>,
    top: ItemBuffer,
    side: ItemBuffer,
    local: Vec<LocalPolygon>,
    accum: Vec<f64>,
    touched: Vec<u32>,
    /// Factors on paths through windows: (chain, item) -> factor.
    mirror_accum: std::collections::HashMap<(u32, u32), f64>,
    /// The factor to empty pixels beyond windows, by chain (the last
    /// call's; see [`Hemicube::sky_through_windows`]).
    sky_through: Vec<(u32, f64)>,
    /// The sky the empty pixels see.
    sky: Option<Sky>,
    /// The empty pixels' factors by sky patch, if asked for
    /// ([`Hemicube::set_sky_patches`]).
    bins: Option<SkyBins>,
}

impl Hemicube {
    pub fn new(delta: Arc<DeltaFormFactors>) -> Hemicube {
        let r = delta.resolution();
        Hemicube {
            top: ItemBuffer::new(r, r),
            side: ItemBuffer::new(r, r / 2),
            delta,
            local: Vec::new(),
            accum: Vec::new(),
            touched: Vec::new(),
            mirror_accum: std::collections::HashMap::new(),
            sky_through: Vec::new(),
            sky: None,
            bins: None,
        }
    }

    /// Bins the empty pixels' delta form factors by the sky patch of
    /// their direction (daylight coefficients), read after each hemi-cube
    /// by [`take_sky_patch_factors`](Self::take_sky_patch_factors); `None`
    /// stops it. Costs a patch lookup per empty pixel.
    pub fn set_sky_patches(&mut self, patches: Option<Arc<SkyPatches>>) {
        self.bins = patches.map(SkyBins::new);
    }

    /// After [`form_factors_through`](Self::form_factors_through) with
    /// sky patches set: the factor to each sky patch seen in the empty
    /// pixels, `(bin, F)` sorted by bin (bin 0 the ground; not through
    /// windows), summing to [`RowSums::empty`]; empty without patches.
    pub fn take_sky_patch_factors(&mut self) -> Vec<(u32, f32)> {
        self.bins.as_mut().map(SkyBins::drain).unwrap_or_default()
    }

    /// The sky its empty pixels see, reported as [`RowSums::sky`]: a
    /// uniform sky costs nothing (`pi L` times [`RowSums::empty`]), another
    /// one a radiance lookup per empty pixel.
    pub fn set_sky(&mut self, sky: Option<Sky>) {
        self.sky = sky;
    }

    /// After [`form_factors_through`](Self::form_factors_through): the
    /// factor to what is empty beyond each window chain, `(chain, F)`
    /// sorted by chain (the sky seen through mirrors and filters, to be
    /// weighted by the chain's attenuation; the sky's radiance is not
    /// looked up there, so it suits a uniform sky).
    pub fn sky_through_windows(&self) -> &[(u32, f64)] {
        &self.sky_through
    }

    pub fn resolution(&self) -> u32 {
        self.delta.resolution()
    }

    /// Form factors from the viewpoint `at` to the items of `scene`,
    /// skipping item `skip` (the point's own patch). Appends `(item, factor)`
    /// pairs sorted by item to `out`; items must be below `n_items`.
    pub fn form_factors(
        &mut self,
        at: &Viewpoint,
        scene: &[Occluder],
        n_items: usize,
        skip: u32,
        out: &mut Vec<(u32, f32)>,
    ) -> RowSums {
        let none = Windows {
            list: &[],
            depth: 0,
        };
        let mut unused = Vec::new();
        self.form_factors_through(at, scene, &none, n_items, skip, out, &mut unused)
    }

    /// As [`form_factors`](Self::form_factors), and also the factors on
    /// paths through mirror and filter windows (up to `windows.depth`
    /// windows deep), appended to `out_windows` as `(chain, item, factor)`
    /// sorted by chain then item; see [`mirror_chain`]. Each visible window
    /// costs one more render of the scene for the faces that see it.
    #[allow(clippy::too_many_arguments)]
    pub fn form_factors_through(
        &mut self,
        at: &Viewpoint,
        scene: &[Occluder],
        windows: &Windows,
        n_items: usize,
        skip: u32,
        out: &mut Vec<(u32, f32)>,
        out_windows: &mut Vec<(u32, u32, f32)>,
    ) -> RowSums {
        let r = self.resolution();
        self.top.reset(r, r);
        self.side.reset(r, r / 2);
        self.sky_through.clear();
        self.project(at, scene, skip);
        let (top_window, side_window) = face_windows(r, at.near);
        let look = Looking { at, scene, windows };
        for l in self.local.iter().filter(|l| l.faces & 1 != 0) {
            raster::draw_polygon(&top_window, &mut self.top, l.corners(), l.item);
        }
        if windows.depth > 0 && !windows.list.is_empty() {
            let seen = self.top.items().to_vec();
            self.through_windows(at, None, &top_window, scene, windows, &seen, FaceTable::Top);
        }
        let mut sums = RowSums::default();
        if self.accum.len() < n_items {
            self.accum.resize(n_items, 0.0);
        }
        self.add_top(&at.frame, &mut sums);
        // The four side faces: (horizontal, up, depth) in local coordinates.
        let maps: [fn(Vec3) -> Vec3; 4] = [
            |p| Vec3::new(p.y, p.z, p.x),
            |p| Vec3::new(-p.y, p.z, -p.x),
            |p| Vec3::new(-p.x, p.z, p.y),
            |p| Vec3::new(p.x, p.z, -p.y),
        ];
        for (f, map) in maps.iter().enumerate() {
            self.side_face(&look, f, *map, &side_window, &mut sums);
        }
        add_uniform_sky(self.sky, &mut sums);
        self.drain_factors(&mut sums, out);
        self.drain_window_factors(out_windows);
        sums
    }

    /// Adds the drawn top face's delta form factors to the items and, under
    /// a varying sky, its sky pixels.
    fn add_top(&mut self, frame: &Frame, sums: &mut RowSums) {
        let r = self.resolution();
        accumulate(
            self.top.items(),
            self.delta.top_prefix(),
            r as usize,
            &mut self.accum,
            &mut self.touched,
            sums,
        );
        if let Some(to) = empty_pixels(self.sky, self.bins.as_mut()) {
            add_sky_top(self.top.items(), self.delta.top(), r, to, frame, sums);
        }
    }

    /// Side face `f` (view coordinates by `map`): drawn, looked through its
    /// windows, and its delta form factors and sky added, as the top's.
    fn side_face(
        &mut self,
        look: &Looking,
        f: usize,
        map: fn(Vec3) -> Vec3,
        side_window: &Window,
        sums: &mut RowSums,
    ) {
        let r = self.resolution();
        self.draw_side(f, map, side_window);
        let windows = look.windows;
        if windows.depth > 0 && !windows.list.is_empty() {
            let seen = self.side.items().to_vec();
            self.through_windows(
                look.at,
                Some(map),
                side_window,
                look.scene,
                windows,
                &seen,
                FaceTable::Side,
            );
        }
        accumulate(
            self.side.items(),
            self.delta.side_prefix(),
            r as usize,
            &mut self.accum,
            &mut self.touched,
            sums,
        );
        if let Some(to) = empty_pixels(self.sky, self.bins.as_mut()) {
            let (items, delta) = (self.side.items(), self.delta.side());
            add_sky_side(f, items, delta, r, to, &look.at.frame, sums);
        }
    }

    /// Draws side face `f` (the polygons with bit `2 << f`), its view
    /// coordinates given by `map`, into a fresh side buffer.
    fn draw_side(&mut self, f: usize, map: fn(Vec3) -> Vec3, win: &Window) {
        let r = self.resolution();
        self.side.reset(r, r / 2);
        let mut v = [Vec3::ZERO; 4];
        for l in self.local.iter().filter(|l| l.faces & (2 << f) != 0) {
            let n = l.n as usize;
            for k in 0..n {
                v[k] = map(l.corners[k]);
            }
            raster::draw_polygon(win, &mut self.side, &v[..n], l.item);
        }
    }

    /// Fills `self.local` with the local coordinates of everything facing
    /// the point and above its tangent plane, each with the faces it may
    /// touch.
    fn project(&mut self, at: &Viewpoint, scene: &[Occluder], skip: u32) {
        let Viewpoint {
            origin,
            frame,
            near,
        } = *at;
        self.local.clear();
        for o in scene {
            if o.item == skip {
                continue;
            }
            let Some(item) = seen_as(o, o.normal.dot(origin - o.corners[0])) else {
                continue;
            };
            let mut l = LocalPolygon {
                corners: [Vec3::ZERO; 4],
                n: o.n_corners,
                item,
                faces: 0,
            };
            // Faces the polygon may touch: a face is skipped when every
            // corner is outside one of its frustum planes.
            let mut out = [0x1fu8; 5];
            for k in 0..o.n_corners as usize {
                let p = frame.to_local(o.corners[k] - origin);
                l.corners[k] = p;
                out[0] &= plane_bits(p.x, p.y, p.z, p.z, near);
                out[1] &= plane_bits(p.y, p.z, p.x, p.z, near);
                out[2] &= plane_bits(-p.y, p.z, -p.x, p.z, near);
                out[3] &= plane_bits(-p.x, p.z, p.y, p.z, near);
                out[4] &= plane_bits(p.x, p.z, -p.y, p.z, near);
            }
            l.faces = out
                .iter()
                .enumerate()
                .fold(0u8, |m, (f, &o)| m | (((o == 0) as u8) << f));
            if l.faces != 0 {
                self.local.push(l);
            }
        }
    }

    /// Moves the summed factors to `out`, `(item, factor)` sorted by item,
    /// adding them to `sums.items`, and clears the accumulator.
    fn drain_factors(&mut self, sums: &mut RowSums, out: &mut Vec<(u32, f32)>) {
        self.touched.sort_unstable();
        for &i in &self.touched {
            let f = self.accum[i as usize];
            sums.items += f;
            out.push((i, f as f32));
            self.accum[i as usize] = 0.0;
        }
        self.touched.clear();
    }
}

/// The empty pixels' readers for one face (a varying sky, the bins by sky
/// patch), `None` if there is nothing to read.
fn empty_pixels(sky: Option<Sky>, bins: Option<&mut SkyBins>) -> Option<EmptyPixels<'_>> {
    let sky = varying_sky(sky);
    (sky.is_some() || bins.is_some()).then_some(EmptyPixels { sky, bins })
}

/// What one hemi-cube's side faces are drawn from: the viewpoint, the
/// scene and the windows to look through (one argument, not three).
#[derive(Clone, Copy)]
struct Looking<'a> {
    at: &'a Viewpoint,
    scene: &'a [Occluder],
    windows: &'a Windows<'a>,
}

/// The `r x r` top face's view window and the `r x r/2` side faces' (the
/// upper half), clipped at `near`.
fn face_windows(r: u32, near: f32) -> (Window, Window) {
    let top = Window {
        left: -1.0,
        right: 1.0,
        bottom: -1.0,
        top: 1.0,
        near,
        width: r,
        height: r,
    };
    let side = Window {
        bottom: 0.0,
        height: r / 2,
        ..top
    };
    (top, side)
}

/// Adds each pixel's delta form factor to the item it sees, a run of equal
/// items at a time (row prefix sums), and the backs' to `sums.back`.
fn accumulate(
    items: &[u32],
    prefix: &[f64],
    width: usize,
    accum: &mut [f64],
    touched: &mut Vec<u32>,
    sums: &mut RowSums,
) {
    for (row, p) in items.chunks(width).zip(prefix.chunks(width + 1)) {
        let mut i = 0;
        while i < width {
            let item = row[i];
            let start = i;
            i += 1;
            while i < width && row[i] == item {
                i += 1;
            }
            let f = p[i] - p[start];
            if item == NO_ITEM {
                sums.empty += f;
                continue;
            }
            if item == BACK_ITEM {
                sums.back += f;
                continue;
            }
            let a = &mut accum[item as usize];
            if *a == 0.0 {
                touched.push(item);
            }
            *a += f;
        }
    }
}

/// Most element-to-patch pairs a mesh may have (each stored factor takes 8
/// bytes, twice during the solve): about 16 GB in the worst case.
pub const MAX_FORM_FACTORS: f64 = 1e9;

/// The hemi-cube preprocess (the paper's 3.1) on `mesh`, built in
/// `seconds_mesh`: form factors, progressive refinement, then the adaptive
/// passes.
pub fn solve(
    mesh: Mesh,
    settings: &Settings,
    seconds_mesh: f64,
    progress: &dyn Progress,
) -> Result<Preprocessed> {
    solve_keeping_factors(mesh, settings, seconds_mesh, None, progress).map(|(p, _)| p)
}

/// [`solve`], also returning the final mesh's form factors; with
/// `sky_patches`, every hemi-cube's empty pixels are binned by sky patch
/// as well ([`FormFactors::sky_patch_row`]), for daylight coefficients
/// (`crate::daylight`). The solve itself is under the mesh's own lights.
pub fn solve_keeping_factors(
    mesh: Mesh,
    settings: &Settings,
    seconds_mesh: f64,
    sky_patches: Option<&Arc<SkyPatches>>,
    progress: &dyn Progress,
) -> Result<(Preprocessed, FormFactors)> {
    // Each element stores a factor for every patch it sees: refuse
    // meshes whose worst case would not fit in memory.
    let worst = mesh.elements().len() as f64 * mesh.patches().len() as f64;
    if worst > MAX_FORM_FACTORS {
        return Err(Error::setting(
            "max_patch_size",
            format!("{:?}", settings.mesh.max_patch_size),
            format!(
                "{} elements x {} patches could need {:.0} GB of form factors for the hemi-cube preprocess; use --preprocess raycast (memory linear in the scene), or larger patches or elements",
                mesh.elements().len(),
                mesh.patches().len(),
                worst * 16.0 / 1e9
            ),
        ));
    }
    let t1 = Instant::now();
    let mode = settings.solver.mode;
    let mut ff =
        FormFactors::compute_with(&mesh, &settings.hemicube, mode, None, sky_patches, progress);
    let mut seconds_form_factors = t1.elapsed().as_secs_f64();
    let t2 = Instant::now();
    let (mut element_radiosity, mut solve, mut sources) =
        solve_mesh(&mesh, &ff, settings, progress);
    let mut seconds_solve = t2.elapsed().as_secs_f64();
    // Adaptive subdivision: split where the radiosity varies too much,
    // compute hemi-cubes for the new elements only, solve again.
    let mut mesh = mesh;
    let mut refinements = 0;
    let budget = match settings.mesh.adaptive_max_elements {
        0 => 4 * mesh.elements().len(),
        n => n,
    };
    for _ in 0..settings.mesh.adaptive_passes {
        let Some((fine, origin)) =
            adaptive::refined(&mesh, &ff, &element_radiosity, settings, budget)
        else {
            break;
        };
        let t = Instant::now();
        ff = FormFactors::compute_with(
            &fine,
            &settings.hemicube,
            mode,
            Some((&ff, &origin)),
            sky_patches,
            progress,
        );
        seconds_form_factors += t.elapsed().as_secs_f64();
        let t = Instant::now();
        (element_radiosity, solve, sources) = solve_mesh(&fine, &ff, settings, progress);
        seconds_solve += t.elapsed().as_secs_f64();
        mesh = fine;
        refinements += 1;
    }

    let report = PreprocessReport {
        n_surfaces: mesh.surfaces().len(),
        n_patches: mesh.patches().len(),
        n_elements: mesh.elements().len(),
        n_vertices: mesh.n_vertices(),
        solve,
        seconds_mesh,
        method: MethodReport::Hemicube(HemicubeReport {
            resolution: settings.hemicube.resolution,
            form_factors: *ff.stats(),
            n_form_factors: ff.n_entries(),
            n_window_factors: (0..mesh.elements().len())
                .map(|e| ff.through_row(e).len())
                .sum(),
            seconds_form_factors,
            seconds_solve,
            refinement_passes: refinements,
        }),
    };
    let buried: Vec<bool> = (0..mesh.elements().len())
        .map(|e| ff.is_buried(e))
        .collect();
    let vertex_radiosity = vertex_radiosity(&mesh, &element_radiosity, &buried);
    let direct_split = system::direct_split(&mesh, &ff, &element_radiosity, &sources, &buried);
    let p = Preprocessed {
        mesh,
        element_radiosity,
        vertex_radiosity,
        direct_split,
        report,
    };
    Ok((p, ff))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn closed_box_scene(lo: Vec3, hi: Vec3) -> Vec<Occluder> {
        crate::scene::file::box_faces(lo, hi)
            .into_iter()
            .enumerate()
            .map(|(i, mut f)| {
                f.reverse(); // faces point inwards
                let n = crate::base::math::polygon_normal(&f).unwrap();
                Occluder {
                    corners: [f[0], f[1], f[2], f[3]],
                    n_corners: 4,
                    normal: n,
                    item: i as u32,
                    two_sided: false,
                }
            })
            .collect()
    }

    #[test]
    fn a_point_inside_a_closed_box_sees_factors_summing_to_one() {
        let scene = closed_box_scene(Vec3::ZERO, Vec3::new(1.0, 2.0, 3.0));
        let delta = Arc::new(DeltaFormFactors::new(64));
        let mut h = Hemicube::new(delta);
        for (k, n) in [
            Vec3::X,
            Vec3::Y,
            -Vec3::Z,
            Vec3::new(1.0, 2.0, -0.5).normalize(),
        ]
        .iter()
        .enumerate()
        {
            let mut out = Vec::new();
            let p = Vec3::new(0.3, 0.7 + 0.1 * k as f32, 1.1);
            let s = h.form_factors(
                &Viewpoint {
                    origin: p,
                    frame: Frame::from_normal(*n),
                    near: 1e-4,
                },
                &scene,
                6,
                NO_ITEM,
                &mut out,
            );
            assert!((s.items - 1.0).abs() < 1e-5, "{s:?}");
            assert_eq!(s.back, 0.0);
            let sum: f64 = out.iter().map(|&(_, f)| f as f64).sum();
            assert!((sum - 1.0).abs() < 1e-5);
            assert!(out.windows(2).all(|w| w[0].0 < w[1].0));
        }
    }

    #[test]
    fn the_back_of_a_one_sided_polygon_occludes_and_is_reported() {
        // From outside the box, looking at it: the box's inward faces are
        // seen from behind.
        let scene = closed_box_scene(Vec3::new(-1.0, -1.0, 1.0), Vec3::new(1.0, 1.0, 3.0));
        let mut h = Hemicube::new(Arc::new(DeltaFormFactors::new(32)));
        let mut out = Vec::new();
        let s = h.form_factors(
            &Viewpoint {
                origin: Vec3::ZERO,
                frame: Frame::from_normal(Vec3::Z),
                near: 1e-4,
            },
            &scene,
            6,
            NO_ITEM,
            &mut out,
        );
        assert!(out.is_empty());
        assert!(s.back > 0.2, "{s:?}");
    }
}
