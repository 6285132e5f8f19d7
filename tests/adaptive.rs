//! Adaptive subdivision on the Cornell box, and the absence of cracks and
//! seams.
//!
//! - At (slightly fewer than) equal element count, the adaptively refined
//!   mesh is closer to the Mitsuba reference than the uniform one (measured
//!   2.13 % with 4280 elements against 2.77 % with 4420, both with 50 mm
//!   patches; the criterion is the interpolation error at each element's
//!   centre, relative 0.06, the refinement 2:1 balanced. Before the balance
//!   the threshold was 0.05: 2.48 % with 4244 elements, 2.39 % with 4172
//!   before the quarter points of doubly refined neighbours were pinned;
//!   balanced, 0.05 gives 2.15 % but 4733 elements, more than the uniform
//!   mesh).
//! - A closed, lit box refined twice renders with every pixel covered and
//!   finite: elements tile their polygons exactly.
//! - There, every vertex inside another element's edge (found by brute
//!   force) is a recorded T-vertex whose radiosity is that edge's linear
//!   interpolation at its parameter, and a rendered view of the floor has
//!   no step across a T-junction edge beyond the steps beside it.

mod common;

use std::path::Path;

use common::{cornell_scene, data};
use twopass::base::image::compare;
use twopass::base::math::Vec3;
use twopass::base::progress::Silent;
use twopass::scene::file;
use twopass::scene::settings::{DirectLighting, Settings};
use twopass::{Camera, Image, Solution};

fn cornell_error(settings: &Settings) -> (f64, usize) {
    let dir = data("cornell");
    let scene = cornell_scene();
    let camera = Camera::load(&dir.join("camera.json")).unwrap();
    let sol = Solution::compute(&scene, settings, &Silent).unwrap();
    // The solution's own interpolation is what adaptive subdivision
    // improves: direct light interpolated as the rest.
    let mut render = settings.render;
    render.direct = DirectLighting::Interpolated;
    let (img, _) = twopass::render::postprocess::render(&sol, &camera, &render, &Silent).unwrap();
    let reference = Image::read(&dir.join("reference.exr")).unwrap();
    (
        compare(&img, &reference, 0.00053)
            .unwrap()
            .rel_rmse_clamped_debiased,
        sol.mesh().elements().len(),
    )
}

#[test]
fn adaptive_subdivision_beats_uniform_at_equal_element_count() {
    let mut uniform = Settings::default();
    uniform.mesh.max_patch_size = Some(50.0);
    uniform.mesh.max_element_size = Some(24.0);
    let mut adaptive = uniform;
    adaptive.mesh.max_element_size = Some(42.0);
    adaptive.mesh.adaptive_passes = 3;
    adaptive.mesh.adaptive_threshold = 0.06;
    let (eu, nu) = cornell_error(&uniform);
    let (ea, na) = cornell_error(&adaptive);
    eprintln!("adaptive {ea:.4} ({na} elements), uniform {eu:.4} ({nu})");
    assert!(na <= nu, "adaptive {na} elements, uniform {nu}");
    assert!(
        ea < 0.95 * eu,
        "adaptive {ea:.4} ({na} elements) vs uniform {eu:.4} ({nu})"
    );
}

/// A closed, lit box (walls kd 0.6, a ceiling lamp, a block on the floor)
/// refined twice by the adaptive criterion.
const CLOSED: &str = r#"
[camera]
eye = [0.5, 0.5, 0.1]
target = [0.5, 0.45, 1.0]
up = [0, 1, 0]
vfov_deg = 100
width = 96
height = 96
[materials.wall]
kd = 0.6
[materials.lamp]
kd = 0
emission = 4
[materials.block]
kd = 0.5
[[objects]]
box = { min = [0, 0, 0], max = [1, 1, 1.2], inward = true }
material = "wall"
[[objects]]
quad = { corner = [0.4, 0.999, 0.4], u = [0.2, 0, 0], v = [0, 0, 0.2] }
material = "lamp"
[[objects]]
box = { min = [0.3, 0, 0.5], max = [0.6, 0.3, 0.8] }
material = "block"
"#;

fn closed_solution() -> (Solution, Settings, Camera) {
    let f = file::parse(CLOSED, Path::new("closed.toml")).unwrap();
    let mut s = f.settings;
    s.mesh.max_element_size = Some(0.15);
    s.mesh.adaptive_passes = 2;
    s.mesh.adaptive_threshold = 0.05;
    let sol = Solution::compute(&f.scene, &s, &Silent).unwrap();
    (sol, s, f.camera.unwrap())
}

#[test]
fn refined_closed_scenes_have_no_cracks() {
    let (sol, s, camera) = closed_solution();
    assert!(
        !sol.mesh().hanging_vertices().is_empty(),
        "the mesh was refined"
    );
    let (img, _) = twopass::render::postprocess::render(&sol, &camera, &s.render, &Silent).unwrap();
    for y in 0..img.height() {
        for x in 0..img.width() {
            let v = img.get(x, y);
            assert!(
                v.is_finite() && v.min_component() > 0.0,
                "pixel {x},{y} = {v:?}: a crack"
            );
        }
    }
}

/// Every T-vertex (`Mesh::hanging_vertices`: `m` on the coarse edge
/// `a`-`b`) lies on its edge, and its displayed radiosity is the linear
/// interpolation of the edge's ends at its own edge parameter t (found here
/// from the positions: 1/2 for the midpoint splits the mesh makes), so the
/// coarse element's edge and the fine elements' edges carry the same
/// values. What the vertex would have without the pin, the area-weighted
/// mean of the elements about it (the finer side only), differs from that
/// by 7.6 % at the median T-vertex here (measured, 240 T-vertices, with
/// the 2:1 balanced refinement; 9.5 % before it): the pin is what
/// removes the seam, and the test's last assertion (median above 2 %)
/// shows the comparison is not idle. The T-vertices are also found
/// independently, as every vertex inside another element's edge of its
/// surface: before the mesh recorded the quarter points of doubly refined
/// neighbours, 53 of the 246 were missing and unpinned.
#[test]
fn t_vertices_carry_the_interpolation_of_their_coarse_edge() {
    let (sol, _, _) = closed_solution();
    let mesh = sol.mesh();
    let pos = mesh.positions();
    let v = sol.vertex_radiosity();
    let hanging = mesh.hanging_vertices();
    assert!(hanging.len() > 50, "{} T-vertices", hanging.len());
    // The unpinned value: the area-weighted mean of the elements using m.
    let mut sum = vec![0f64; pos.len()];
    let mut weight = vec![0f64; pos.len()];
    for (e, el) in mesh.elements().iter().enumerate() {
        for &k in el.vertex_ids() {
            sum[k as usize] += sol.element_radiosity()[e].g() as f64 * el.area;
            weight[k as usize] += el.area;
        }
    }
    // Found independently: every vertex of a surface that lies inside an
    // edge of another of that surface's elements (brute force over the
    // edges), with its parameter t along that, the coarsest, edge. Its
    // displayed value must be the edge's interpolation, whichever chain of
    // T-vertices the mesh records.
    let listed: std::collections::HashSet<u32> = hanging.iter().map(|h| h.0).collect();
    let mut on_surface: Vec<Vec<u32>> = vec![Vec::new(); mesh.surfaces().len()];
    let mut edges = Vec::new();
    for (e, el) in mesh.elements().iter().enumerate() {
        let surface = mesh.patch_of(e).surface as usize;
        let ids = el.vertex_ids();
        on_surface[surface].extend_from_slice(ids);
        for k in 0..ids.len() {
            edges.push((surface, ids[k], ids[(k + 1) % ids.len()]));
        }
    }
    on_surface.iter_mut().for_each(|v| {
        v.sort_unstable();
        v.dedup()
    });
    let mut on_edges = 0;
    for &(surface, a, b) in &edges {
        let (pa, pb) = (pos[a as usize], pos[b as usize]);
        let edge = pb - pa;
        for &m in &on_surface[surface] {
            let t = (pos[m as usize] - pa).dot(edge) / edge.length_squared();
            let off = (pa + edge * t - pos[m as usize]).length();
            if m == a || m == b || !(1e-4..=1.0 - 1e-4).contains(&t) || off > 1e-5 * edge.length() {
                continue;
            }
            on_edges += 1;
            assert!(
                listed.contains(&m),
                "vertex {m} on the edge {a}-{b} at t = {t} is not a T-vertex"
            );
            for c in 0..3 {
                let (va, vb, vm) = (v[a as usize][c], v[b as usize][c], v[m as usize][c]);
                let want = (1.0 - t) * va + t * vb;
                assert!(
                    (vm - want).abs() <= 1e-5 * want.abs().max(1e-5),
                    "vertex {m} at t = {t} on {a}-{b}, band {c}: {vm}, the edge gives {want}"
                );
            }
        }
    }
    eprintln!("{on_edges} vertices inside other elements' edges");
    assert!(on_edges >= hanging.len());
    let mut gaps = Vec::new();
    for &(m, a, b) in hanging {
        let (pm, pa, pb) = (pos[m as usize], pos[a as usize], pos[b as usize]);
        let edge = pb - pa;
        let t = (pm - pa).dot(edge) / edge.length_squared();
        let off = (pa + edge * t - pm).length();
        assert!(
            off < 1e-5 * edge.length(),
            "T-vertex {m} is {off} off its edge"
        );
        assert!((t - 0.5).abs() < 1e-5, "T-vertex {m} at t = {t}");
        for c in 0..3 {
            let (va, vb, vm) = (v[a as usize][c], v[b as usize][c], v[m as usize][c]);
            let want = (1.0 - t) * va + t * vb;
            assert!(
                (vm - want).abs() <= 1e-6 * want.abs().max(1e-6),
                "T-vertex {m} band {c}: {vm}, its edge {va} .. {vb} gives {want}"
            );
        }
        let pinned = v[m as usize].g() as f64;
        if weight[m as usize] > 0.0 && pinned > 0.0 {
            gaps.push((sum[m as usize] / weight[m as usize] - pinned).abs() / pinned);
        }
    }
    gaps.sort_by(f64::total_cmp);
    let q = |f: f64| gaps[((gaps.len() - 1) as f64 * f) as usize];
    let unpinned_gap = q(0.5);
    eprintln!(
        "{} T-vertices; the unpinned value would differ by {:.2} % (median), {:.2} % (90th percentile)",
        hanging.len(),
        q(0.5) * 100.0,
        q(0.9) * 100.0
    );
    // The pin is not idle: without it the vertex values would differ.
    assert!(unpinned_gap > 0.02, "{unpinned_gap}");
}

/// The pixel `(x, y)` a world point projects to, if it is in the image.
fn pixel_of(view: &twopass::scene::camera::View, p: Vec3) -> Option<(u32, u32)> {
    let v = view.to_view(p);
    if v.z <= 0.0 {
        return None;
    }
    let x = (v.x / v.z / view.half_width + 1.0) * 0.5 * view.width as f32;
    let y = (1.0 - v.y / v.z / view.half_height) * 0.5 * view.height as f32;
    let inside = x >= 0.0 && y >= 0.0 && x < view.width as f32 && y < view.height as f32;
    inside.then_some((x as u32, y as u32))
}

/// The segment from `a` to `b` meets the box `[lo, hi]` (slab test).
fn segment_hits_box(a: Vec3, b: Vec3, lo: Vec3, hi: Vec3) -> bool {
    let (mut t0, mut t1) = (0f32, 1f32);
    for k in 0..3 {
        let (o, d) = (a[k], b[k] - a[k]);
        if d.abs() < 1e-12 {
            if o < lo[k] || o > hi[k] {
                return false;
            }
            continue;
        }
        let (u, v) = ((lo[k] - o) / d, (hi[k] - o) / d);
        t0 = t0.max(u.min(v));
        t1 = t1.min(u.max(v));
    }
    t0 <= t1
}

/// The floor of the refined box seen from above (480 x 480, so that the
/// finest elements, 0.021 wide, span 5 pixels): along every edge on the
/// floor, the step between the two pixels either side of it (sample points
/// 0.75 pixel out, at five places along the edge) against the larger of
/// the steps of the pixel pairs beside it on the same line (1.25 to 2.75
/// pixels out, on each side: the local gradient over the same spacing).
/// Continuous Gouraud shading never steps across an edge by more than
/// beside it, give or take a kink; a seam (a T-vertex off its coarse
/// edge's interpolation) adds its jump to the straddling pair only. The
/// excess, relative to the pixel's value, is bounded by 5e-3 across
/// T-junction edges; measured at most 0 across them and across ordinary
/// edges shared by two elements (-9.3e-7 and -5.5e-7 with the 2:1 balanced
/// refinement), and 0.148 before the quarter points of doubly refined
/// neighbours were recorded as T-vertices. Pixels within two pixels of the
/// block's silhouette are left out (one floor edge lies at it since the
/// balance: 0.67 there, the block seen in part).
#[test]
fn shading_does_not_jump_across_t_junctions() {
    let (sol, mut s, _) = closed_solution();
    let camera = Camera {
        eye: [0.5, 0.95, 0.6],
        target: [0.5, 0.0, 0.6],
        up: [0.0, 0.0, 1.0],
        vfov_deg: 90.0,
        width: 480,
        height: 480,
    };
    s.render.spp = 4;
    // The seams are the interpolation's: direct light interpolated too.
    s.render.direct = DirectLighting::Interpolated;
    let (img, _) = twopass::render::postprocess::render(&sol, &camera, &s.render, &Silent).unwrap();
    let view = camera.view();
    let mesh = sol.mesh();
    let pos = mesh.positions();
    let pixel_world = 2.0 * 0.95 / 480.0; // at the floor, 0.95 below the eye
                                          // The block, grown by two pixels: a pixel whose samples straddle its
                                          // silhouette sees the block in part though its point does not.
    let margin = Vec3::splat(2.0 * pixel_world);
    let (block_lo, block_hi) = (
        Vec3::new(0.3, 0.0, 0.5) - margin,
        Vec3::new(0.6, 0.3, 0.8) + margin,
    );
    let value = |p: Vec3| -> Option<f64> {
        if segment_hits_box(view.eye, p + Vec3::Y * 1e-4, block_lo, block_hi) {
            return None; // hidden by the block, or under it
        }
        let (x, y) = pixel_of(&view, p)?;
        Some(img.get(x, y).g() as f64)
    };
    // (jump across - the larger step beside) / value along the floor edge a-b.
    let excess = |a: u32, b: u32, out: &mut Vec<f64>| {
        let (pa, pb) = (pos[a as usize], pos[b as usize]);
        if pa.y.abs() > 1e-6 || pb.y.abs() > 1e-6 {
            return; // not on the floor
        }
        let across = (pb - pa).cross(Vec3::Y).normalize() * pixel_world;
        for k in 1..=5 {
            let q = pa + (pb - pa) * (k as f32 / 6.0);
            let step = |o0: f32, o1: f32| -> Option<f64> {
                Some((value(q + across * o1)? - value(q + across * o0)?).abs())
            };
            if let (Some(jump), Some(left), Some(right), Some(level)) = (
                step(-0.75, 0.75),
                step(-2.75, -1.25),
                step(1.25, 2.75),
                value(q + across * 0.75),
            ) {
                out.push((jump - left.max(right)) / level);
            }
        }
    };
    let mut t_junctions = Vec::new();
    for &(_, a, b) in mesh.hanging_vertices() {
        excess(a, b, &mut t_junctions);
    }
    // Ordinary edges: those two elements share.
    let mut uses: std::collections::HashMap<(u32, u32), u32> = Default::default();
    for el in mesh.elements() {
        let ids = el.vertex_ids();
        for k in 0..ids.len() {
            let (a, b) = (ids[k], ids[(k + 1) % ids.len()]);
            *uses.entry((a.min(b), a.max(b))).or_insert(0) += 1;
        }
    }
    let mut ordinary = Vec::new();
    for (&(a, b), &count) in &uses {
        if count == 2 {
            excess(a, b, &mut ordinary);
        }
    }
    let max = |v: &[f64]| v.iter().cloned().fold(f64::MIN, f64::max);
    eprintln!(
        "excess step across {} T-junction pairs: max {:.2e}; across {} ordinary pairs: max {:.2e}",
        t_junctions.len(),
        max(&t_junctions),
        ordinary.len(),
        max(&ordinary)
    );
    assert!(t_junctions.len() > 300 && ordinary.len() > 1000);
    assert!(max(&t_junctions) < 5e-3, "a seam: {}", max(&t_junctions));
    assert!(max(&ordinary) < 5e-3, "{}", max(&ordinary));
}
