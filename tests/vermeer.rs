//! The paper's Figure 11 (`examples/vermeer`): 11a (`scene.toml`, the
//! marble floor an ideal diffuse reflector) against 11b (`polished.toml`,
//! the same floor polished: ks 0.25, spread 0.079 rad, frusta 10 x 10),
//! rendered from ONE radiosity solution, as the paper's two images are.
//!
//! - The two files describe the same diffuse system: the same elements in
//!   the same places, with the same reflectance and emission; only the
//!   floor's ks differs, and its spread is above `mirror_spread`, so the
//!   preprocess does not treat it as a mirror. The solution of 11a is
//!   therefore the solution of 11b, and 11b is rendered from 11a's element
//!   radiosities on 11b's mesh (the vertex radiosities come out equal,
//!   bitwise; checked).
//! - Where the polished floor reflects the windows (pixels whose floor
//!   point's mirror ray crosses the window wall inside an opening, 0.15 m
//!   clear of its edges: more than the frustum's half-angle over the
//!   distance), 11b exceeds 11a by at least half of ks times the dimmest
//!   sky seen there (the CIE overcast sky at the horizon, L_z / 3; the
//!   half allows for the leading and the frames): a closed-form margin.
//! - Elsewhere on the floor (mirror rays 0.5 m clear of every opening and
//!   of the mirror on the back wall) 11b - 11a is ks times what the floor
//!   reflects there, the room's own light: at least 0 and at most ks times
//!   the brightest room pixel of 11a (the sky seen through the windows and
//!   the mirror left out).
//! - Off the floor and the mirror (found by rendering 11a with each left
//!   out of the image), 11b equals 11a within 1e-6 relative: the diffuse
//!   part is the same.

use std::path::{Path, PathBuf};

use twopass::base::math::Vec3;
use twopass::base::progress::Silent;
use twopass::render::postprocess::Postprocess;
use twopass::scene::file::{self, SceneFile};
use twopass::scene::settings::RenderSettings;
use twopass::{Camera, Image, Mesh, Solution};

/// The window openings in the wall x = 5: (y0, y1, z0, z1).
const OPENINGS: [(f32, f32, f32, f32); 2] = [(0.95, 2.75, 1.5, 2.9), (0.95, 2.75, 3.7, 5.1)];
/// The mirror above the virginal, on the back wall z = 7: (x0, x1, y0, y1).
const MIRROR: (f32, f32, f32, f32) = (2.72, 3.48, 1.57, 2.23);
/// The floor: x in [0, 5], z in [0, 7] at y = 0.
const ROOM: (f32, f32) = (5.0, 7.0);

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples/vermeer")
        .join(name)
}

fn load(name: &str) -> SceneFile {
    file::load(&example(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// What the floor point seen through pixel (x, y) reflects: the point where
/// its mirror ray meets the window wall x = 5 (None: the pixel does not see
/// the floor plane inside the room, or the mirror ray goes away from that
/// wall) and the point where it meets the back wall z = 7.
fn reflected(cam: &Camera, x: u32, y: u32) -> Option<(Option<Vec3>, Option<Vec3>)> {
    let view = cam.view();
    let d = view.direction(x as f32 + 0.5, y as f32 + 0.5);
    if d.y >= 0.0 {
        return None;
    }
    let p = view.eye + d * (-view.eye.y / d.y);
    if !(0.0..=ROOM.0).contains(&p.x) || !(0.0..=ROOM.1).contains(&p.z) {
        return None;
    }
    let r = Vec3::new(d.x, -d.y, d.z);
    let at = |t: f32| (t > 0.0).then(|| p + r * t);
    let wall = if r.x > 0.0 {
        at((ROOM.0 - p.x) / r.x)
    } else {
        None
    };
    let back = if r.z > 0.0 {
        at((ROOM.1 - p.z) / r.z)
    } else {
        None
    };
    Some((wall, back))
}

/// Whether `q` on the window wall lies in an opening grown by `margin`
/// (negative: shrunk), below the ceiling.
fn in_opening(q: Vec3, margin: f32) -> bool {
    OPENINGS.iter().any(|&(y0, y1, z0, z1)| {
        q.y > y0 - margin && q.y < y1 + margin && q.z > z0 - margin && q.z < z1 + margin
    })
}

fn in_mirror(q: Vec3, margin: f32) -> bool {
    let (x0, x1, y0, y1) = MIRROR;
    q.x > x0 - margin && q.x < x1 + margin && q.y > y0 - margin && q.y < y1 + margin
}

fn red(img: &Image, x: u32, y: u32) -> f64 {
    img.get(x, y).0[0] as f64
}

/// Pixels that change when `object` is left out of the image: where it is
/// seen (directly, or in part of the pixel).
fn seen(solution: &Solution, render: &RenderSettings, cam: &Camera, object: &str) -> Vec<bool> {
    let full = Postprocess::new(solution, render)
        .unwrap()
        .render(cam, &Silent)
        .unwrap()
        .0;
    let mut pp = Postprocess::new(solution, render).unwrap();
    pp.hide_objects(&[object]).unwrap();
    let cut = pp.render(cam, &Silent).unwrap().0;
    let mut out = Vec::new();
    for y in 0..cam.height {
        for x in 0..cam.width {
            out.push(full.get(x, y) != cut.get(x, y));
        }
    }
    out
}

#[test]
fn polished_floor_brightens_where_it_reflects_the_windows_and_nothing_else() {
    let (a, b) = (load("scene.toml"), load("polished.toml"));
    // Same settings but the frustum resolution.
    assert_eq!(a.settings.mesh, b.settings.mesh);
    assert_eq!(a.settings.hemicube, b.settings.hemicube);
    assert_eq!(a.settings.solver, b.settings.solver);
    assert_eq!(a.settings.hemicube.resolution, 50, "the paper's hemi-cube");
    assert_eq!(b.settings.render.frustum, [10, 10], "the paper's frustum");
    assert_eq!(a.camera, b.camera);

    let solution = Solution::compute(&a.scene, &a.settings, &Silent).unwrap();
    let (mesh_a, mesh_b) = (
        solution.mesh(),
        Mesh::build(&b.scene, &b.settings.mesh).unwrap(),
    );
    let floor = mesh_a.object_names().iter().position(|n| n == "floor");
    let floor = floor.expect("an object named floor") as u32;
    let ks = 0.25;
    assert_eq!(mesh_a.elements().len(), mesh_b.elements().len());
    for e in 0..mesh_a.elements().len() {
        assert_eq!(mesh_a.elements()[e].centre, mesh_b.elements()[e].centre);
        assert_eq!(mesh_a.reflectance(e), mesh_b.reflectance(e), "element {e}");
        assert_eq!(mesh_a.emitted_radiosity(e), mesh_b.emitted_radiosity(e));
        let (ma, mb) = (mesh_a.material_of(e), mesh_b.material_of(e));
        if mesh_a.surface_of(e).object.0 == floor {
            assert_eq!((ma.ks.0, mb.ks.0), ([0.0; 3], [ks; 3]));
            assert!(mb.spread > b.settings.hemicube.mirror_spread);
            assert_eq!(mb.spread, 0.079, "the paper's frustum size");
        } else {
            assert_eq!((ma.ks, ma.spread), (mb.ks, mb.spread), "element {e}");
        }
    }
    // One solution, rendered with each file's materials and settings.
    let radiosity = solution.element_radiosity().to_vec();
    let report = solution.report().clone();
    let sol_a = Solution::new(mesh_a.clone(), radiosity.clone(), &[], report.clone());
    let sol_b = Solution::new(mesh_b, radiosity, &[], report);
    assert_eq!(sol_a.vertex_radiosity(), sol_b.vertex_radiosity());

    let mut cam = a.camera.unwrap();
    cam.resize(Some(96), None);
    let small = |r: &RenderSettings| RenderSettings {
        spp: 4,
        edge_spp: 0,
        ..*r
    };
    let (ra, rb) = (small(&a.settings.render), small(&b.settings.render));
    let img_a = Postprocess::new(&sol_a, &ra)
        .unwrap()
        .render(&cam, &Silent)
        .unwrap()
        .0;
    let img_b = Postprocess::new(&sol_b, &rb)
        .unwrap()
        .render(&cam, &Silent)
        .unwrap()
        .0;
    if let Some(dir) = std::env::var_os("TWOPASS_TEST_OUT") {
        img_a
            .write(&Path::new(&dir).join("vermeer_11a.exr"), 0.0)
            .unwrap();
        img_b
            .write(&Path::new(&dir).join("vermeer_11b.exr"), 0.0)
            .unwrap();
    }
    let on_floor = seen(&sol_a, &ra, &cam, "floor");
    let on_mirror = seen(&sol_a, &ra, &cam, "mirror");

    // The brightest room pixel of 11a: the windows' sky and the mirror out.
    let mut room_max: f64 = 0.0;
    for y in 0..cam.height {
        for x in 0..cam.width {
            let d = cam.view().direction(x as f32 + 0.5, y as f32 + 0.5);
            let t = (ROOM.0 - cam.eye[0]) / d.x;
            let q = Vec3::from(cam.eye) + d * t;
            let window = d.x > 0.0 && q.z < ROOM.1 && in_opening(q, 0.1);
            if !window && !on_mirror[(y * cam.width + x) as usize] {
                room_max = room_max.max(red(&img_a, x, y));
            }
        }
    }

    let (mut window, mut elsewhere, mut rest) = ((0.0, 0.0, 0), (0.0, 0), 0);
    for y in 0..cam.height {
        for x in 0..cam.width {
            let i = (y * cam.width + x) as usize;
            let (va, vb) = (red(&img_a, x, y), red(&img_b, x, y));
            if !on_floor[i] && !on_mirror[i] {
                assert!(
                    (vb - va).abs() <= 1e-6 * va.max(1e-3),
                    "({x}, {y}): {va} {vb}"
                );
                rest += 1;
                continue;
            }
            let Some((wall, back)) = reflected(&cam, x, y).filter(|_| on_floor[i]) else {
                continue;
            };
            let hits_window = |m: f32| wall.is_some_and(|q| q.z < ROOM.1 && in_opening(q, m));
            let hits_mirror = back.is_some_and(|q| in_mirror(q, 0.5));
            if hits_window(-0.15) {
                window.0 += va;
                window.1 += vb;
                window.2 += 1;
            } else if !hits_window(0.5) && !hits_mirror {
                assert!(vb >= va * (1.0 - 1e-6), "({x}, {y}): {va} {vb}");
                assert!(vb - va <= ks as f64 * room_max, "({x}, {y}): {va} {vb}");
                elsewhere.0 += vb - va;
                elsewhere.1 += 1;
            }
        }
    }
    let n = window.2 as f64;
    let (mean_a, mean_b) = (window.0 / n, window.1 / n);
    let gain_elsewhere = elsewhere.0 / elsewhere.1 as f64;
    let zenith_red = 30.0;
    eprintln!(
        "window reflection: {} pixels, 11a {mean_a:.3}, 11b {mean_b:.3}; {} floor pixels \
         elsewhere, 11b - 11a {gain_elsewhere:.3}, room max {room_max:.3}; {rest} others equal",
        window.2, elsewhere.1
    );
    assert!(window.2 >= 20, "{} pixels reflect the windows", window.2);
    assert!(elsewhere.1 >= 200, "{} floor pixels elsewhere", elsewhere.1);
    assert!(rest >= 2000, "{rest} pixels off the floor and mirror");
    assert!(
        mean_b - mean_a > 0.5 * ks as f64 * zenith_red / 3.0,
        "window reflection: 11a {mean_a}, 11b {mean_b}"
    );
    // The window's sky against the room's own light, in the reflection.
    assert!(
        gain_elsewhere < 0.25 * (mean_b - mean_a),
        "11b - 11a: {gain_elsewhere} elsewhere, {} at the windows",
        mean_b - mean_a
    );
}
