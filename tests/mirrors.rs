//! Specular-to-diffuse transfer through planar mirrors (the paper's 3.12,
//! Figure 3): a mirror is a window into the scene reflected in its plane.
//!
//! - Point factors through an ideal mirror equal the exact (Lambert) factor
//!   to the mirror image of the target, for a mirror larger than the view
//!   and for a finite mirror whose window clips the image (to 3e-3, the
//!   hemi-cube's pixel quantisation at resolution 256).
//! - A target seen both directly and in a mirror floor gets both factors,
//!   each the exact factor to its polygon or to its image (1e-4).
//! - A thin filter shows the world behind it unreflected, clipped to its
//!   window (2e-5), while what lies around it is seen directly (2e-3).
//! - A lamp facing a mirror lights the floor the mirror faces, by
//!   kd ks E F(to the lamp's image), within 0.1 % after the lamp's one shot;
//!   without the mechanism (mode diffuse) that floor stays black.
//! - Nested mirrors: the image of an image appears on the two-window chain
//!   only, within 1 % of its exact factor (resolution 512).
//! - A scene without mirrors is bitwise the same in modes diffuse and full.
//! - Mode direct is the closed-form first bounce kd pi L F(element ->
//!   lamp) on every element of a grey box, and mode full after the lamp's
//!   one shot adds kd pi L ks F(element -> the lamp's mirror image)
//!   (6e-3 of the peak).

use std::path::Path;
use std::sync::Arc;

use twopass::base::math::{Frame, Vec3};
use twopass::base::progress::Silent;
use twopass::radiosity::hemicube::{
    exact, mirror_chain, DeltaFormFactors, Hemicube, MirrorWindow, Occluder, Viewpoint, Windows,
};
use twopass::scene::file;
use twopass::scene::settings::{Mode, Settings};
use twopass::visibility::raster::NO_ITEM;
use twopass::Solution;

/// A hemi-cube's direct row and its rows through windows.
type Rows = (Vec<(u32, f32)>, Vec<(u32, u32, f32)>);

/// One hemi-cube (resolution 512) at `p` facing `n`: its direct row and its
/// rows through the windows, followed `depth` deep.
fn look(p: Vec3, n: Vec3, scene: &[Occluder], windows: &[MirrorWindow], depth: u32) -> Rows {
    let mut h = Hemicube::new(Arc::new(DeltaFormFactors::new(512)));
    let at = Viewpoint {
        origin: p,
        frame: Frame::from_normal(n),
        near: 1e-6,
    };
    let (mut row, mut through) = (Vec::new(), Vec::new());
    let w = Windows {
        list: windows,
        depth,
    };
    h.form_factors_through(&at, scene, &w, scene.len(), NO_ITEM, &mut row, &mut through);
    (row, through)
}

fn quad(corners: [Vec3; 4], item: u32) -> Occluder {
    let normal = twopass::base::math::polygon_normal(&corners).unwrap();
    Occluder {
        corners,
        n_corners: 4,
        normal,
        item,
        two_sided: false,
    }
}

/// A square in the plane z = `z`, [lo, hi]^2, facing `up` or down.
fn square(lo: f32, hi: f32, z: f32, up: bool) -> [Vec3; 4] {
    let mut c = [
        Vec3::new(lo, lo, z),
        Vec3::new(hi, lo, z),
        Vec3::new(hi, hi, z),
        Vec3::new(lo, hi, z),
    ];
    if !up {
        c.reverse();
    }
    c
}

#[test]
fn point_factors_through_a_mirror_equal_the_factor_to_the_mirror_image() {
    // The point looks down at a mirror (z = 0, facing up); the target is a
    // square above the point (z = 1.5, facing down), invisible directly.
    let p = Vec3::new(0.5, 0.5, 1.0);
    let n = -Vec3::Z;
    let target = square(-3.0, 4.0, 1.5, false);
    let mut h = Hemicube::new(Arc::new(DeltaFormFactors::new(256)));
    let at = Viewpoint {
        origin: p,
        frame: Frame::from_normal(n),
        near: 1e-6,
    };
    for (mirror, image) in [
        // Larger than the view: the whole image of the target.
        (
            square(-100.0, 100.0, 0.0, true),
            square(-3.0, 4.0, -1.5, true),
        ),
        // The unit window, seen from 1 above, shows the image through a cone:
        // at depth 2.5 it spans [0.5 - 1.25, 0.5 + 1.25]^2.
        (square(0.0, 1.0, 0.0, true), square(-0.75, 1.75, -1.5, true)),
    ] {
        let scene = [quad(mirror, 0), quad(target, 1)];
        let windows = [MirrorWindow {
            point: Vec3::ZERO,
            normal: Vec3::Z,
            items: 0..1,
            reflect: true,
        }];
        let mut row = Vec::new();
        let mut through = Vec::new();
        h.form_factors_through(
            &at,
            &scene,
            &Windows {
                list: &windows,
                depth: 1,
            },
            2,
            NO_ITEM,
            &mut row,
            &mut through,
        );
        // Directly: only the mirror (the target is behind the point).
        assert!(row.iter().all(|&(i, _)| i == 0));
        let got: f64 = through
            .iter()
            .filter(|t| t.1 == 1)
            .map(|t| t.2 as f64)
            .sum();
        assert!(through.iter().all(|t| t.0 == mirror_chain(0, None, 1)));
        let want = exact::point_to_polygon(p, n, &image);
        // Measured 7.9e-7 (the large mirror: the image's edges fall on
        // pixel boundaries) and 1.9e-3 (the clipped window).
        assert!(
            (got - want).abs() < 3e-3,
            "through the mirror {got}, image {want}"
        );
        // With the mechanism off nothing comes through.
        let mut none = Vec::new();
        h.form_factors_through(
            &at,
            &scene,
            &Windows {
                list: &windows,
                depth: 0,
            },
            2,
            NO_ITEM,
            &mut row,
            &mut none,
        );
        assert!(none.is_empty());
    }
}

const ROOM: &str = r#"
[materials.black]
kd = 0
[materials.floor]
kd = 0.5
[materials.lamp]
kd = 0
emission = 1.0
[materials.mirror]
kd = 0
ks = 0.9
spread = 0

[[objects]]
name = "walls"
box = { min = [0, 0, 0], max = [2, 1, 1], inward = true }
material = "black"
[[objects]]
name = "floor"
quad = { corner = [0, 0.0005, 0], u = [0, 0, 1], v = [2, 0, 0] }
material = "floor"
[[objects]]
name = "lamp"
quad = { corner = [0.2, 0.001, 0.3], u = [0, 0, 0.4], v = [0.4, 0, 0] }
material = "lamp"
max_patch_size = 1.0
[[objects]]
name = "mirror"
quad = { corner = [0, 0.9995, 0], u = [2, 0, 0], v = [0, 0, 1] }
material = "mirror"
"#;

fn solve(text: &str, mode: Mode, shots: u64) -> Solution {
    let f = file::parse(text, Path::new("room.toml")).unwrap();
    let mut s = Settings::default();
    s.mesh.max_element_size = Some(0.1);
    s.mesh.max_patch_size = Some(0.25);
    s.hemicube.resolution = 256;
    s.solver.mode = mode;
    s.solver.max_shots = shots;
    Solution::compute(&f.scene, &s, &Silent).unwrap()
}

#[test]
fn a_lamp_facing_a_mirror_lights_what_the_mirror_faces() {
    // The lamp (y = 0.001, facing up) is one patch: the first shot is all
    // of its light, before any of it bounces.
    let full = solve(ROOM, Mode::Full, 1);
    let off = solve(ROOM, Mode::Diffuse, 1);
    let mesh = full.mesh();
    let lamp_image = [
        Vec3::new(0.2, 1.998, 0.3),
        Vec3::new(0.6, 1.998, 0.3),
        Vec3::new(0.6, 1.998, 0.7),
        Vec3::new(0.2, 1.998, 0.7),
    ];
    let (mut got, mut want, mut area) = (0.0, 0.0, 0.0);
    for (e, el) in mesh.elements().iter().enumerate() {
        let name = &mesh.object_names()[mesh.surface_of(e).object.0 as usize];
        if name != "floor" || el.centre.x < 1.0 {
            continue; // far from the lamp: the floor the mirror lights
        }
        assert_eq!(
            off.element_radiosity()[e].g(),
            0.0,
            "no light without the mirror"
        );
        let e_lamp = std::f64::consts::PI; // E = pi L_e
        got += full.element_radiosity()[e].g() as f64 * el.area;
        want +=
            0.5 * 0.9 * e_lamp * exact::point_to_polygon(el.centre, Vec3::Y, &lamp_image) * el.area;
        area += el.area;
    }
    assert!(area > 0.5);
    assert!(want > 0.0);
    // Measured 1.6e-4 relative.
    assert!(
        (got - want).abs() < 1e-3 * want,
        "floor via the mirror {} vs {}",
        got / area,
        want / area
    );
}

#[test]
fn without_mirrors_diffuse_and_full_are_identical() {
    let text = ROOM.replace("ks = 0.9", "ks = 0.0");
    let a = solve(&text, Mode::Full, 1000);
    let b = solve(&text, Mode::Diffuse, 1000);
    assert_eq!(a.element_radiosity(), b.element_radiosity());
}

/// A grey box (kd 0.5) with a ceiling lamp (L = 1, facing down) and a
/// mirror wall (ks 0.9, x = 2): closed forms for one bounce.
const LIT_BOX: &str = r#"
[materials.grey]
kd = 0.5
[materials.lamp]
kd = 0
emission = 1.0
[materials.mirror]
kd = 0
ks = 0.9
spread = 0

[[objects]]
name = "walls"
box = { min = [0, 0, 0], max = [2, 1, 1], inward = true }
material = "grey"
[[objects]]
name = "lamp"
quad = { corner = [0.2, 0.999, 0.3], u = [0.4, 0, 0], v = [0, 0, 0.4] }
material = "lamp"
max_patch_size = 1.0
[[objects]]
name = "mirror"
quad = { corner = [1.9995, 0, 0], u = [0, 0, 1], v = [0, 1, 0] }
material = "mirror"
"#;

/// (worst |B - B_exact| / max B_exact, mean |B - B_exact| / mean B_exact)
/// over the grey elements, B_exact = kd pi L (F(lamp) + ks F(image)) from
/// each element's centre; `ks` 0 leaves the image out.
fn one_bounce_error(s: &Solution, ks: f64) -> (f64, f64) {
    let quad_at = |x0: f32| {
        [
            Vec3::new(x0, 0.999, 0.3),
            Vec3::new(x0 + 0.4, 0.999, 0.3),
            Vec3::new(x0 + 0.4, 0.999, 0.7),
            Vec3::new(x0, 0.999, 0.7),
        ]
    };
    // The lamp, and its image in the plane x = 1.9995.
    let (lamp, image) = (quad_at(0.2), quad_at(2.0 * 1.9995 - 0.6));
    let mesh = s.mesh();
    let (mut worst, mut peak, mut sum_err, mut sum_want, mut n) = (0f64, 0f64, 0.0, 0.0, 0);
    for (e, el) in mesh.elements().iter().enumerate() {
        let surface = mesh.surface_of(e);
        if mesh.object_names()[surface.object.0 as usize] != "walls" || el.centre.x > 1.999 {
            continue; // the lamp, the mirror, and the wall behind it
        }
        let (c, nrm) = (el.centre, surface.normal);
        // The ceiling sees the lamp's back (and its image's): nothing.
        let f = if c.y > 0.999 {
            0.0
        } else {
            exact::point_to_polygon(c, nrm, &lamp) + ks * exact::point_to_polygon(c, nrm, &image)
        };
        let want = 0.5 * std::f64::consts::PI * f;
        let got = s.element_radiosity()[e].g() as f64;
        worst = worst.max((got - want).abs());
        peak = peak.max(want);
        sum_err += (got - want).abs();
        sum_want += want;
        n += 1;
    }
    assert!(n > 200, "{n} elements");
    (worst / peak, sum_err / sum_want)
}

/// Mode direct is the emitters' light and nothing else: every grey
/// element's radiosity is kd pi L F(element centre -> lamp), with the
/// exact (Lambert) factor, however many shots are allowed, and the mirror
/// passes nothing on. With the mechanism (mode full), after the lamp's one
/// shot, each element gets in addition ks times the factor to the lamp's
/// mirror image (the mirror spans the wall, so no element's view of the
/// image is clipped). Bounds: 6e-3 of the peak and 4e-3 on average, the
/// hemi-cube's quantisation at resolution 256 (measured: direct 3.1e-3
/// and 2.6e-3, full 3.4e-3 and 2.6e-3); the full solution against the
/// closed form without the image fails both bounds four times over
/// (measured 3.2e-2, 2.5e-2).
#[test]
fn direct_mode_is_the_closed_form_first_bounce_and_full_adds_the_image() {
    let direct = solve(LIT_BOX, Mode::Direct, 1000);
    let (worst, mean) = one_bounce_error(&direct, 0.0);
    eprintln!("direct: worst {worst:.2e} of the peak, mean {mean:.2e}");
    assert!(worst < 6e-3 && mean < 4e-3, "direct {worst} {mean}");
    let full = solve(LIT_BOX, Mode::Full, 1);
    let (worst, mean) = one_bounce_error(&full, 0.9);
    eprintln!("full, one shot: worst {worst:.2e} of the peak, mean {mean:.2e}");
    assert!(worst < 6e-3 && mean < 4e-3, "full {worst} {mean}");
    // Without the image the full solution is off by far more than that.
    let without = one_bounce_error(&full, 0.0);
    eprintln!(
        "full against the direct closed form: {:.2e}, {:.2e}",
        without.0, without.1
    );
    assert!(
        without.0 > 4.0 * 6e-3 && without.1 > 4.0 * 4e-3,
        "the mirror's share {without:?}"
    );
}

#[test]
fn nested_mirrors_show_the_image_of_an_image() {
    // The point faces +x toward mirror M1 (x = 1); mirror M2 (x = -1) is
    // behind it, and so is the target T (x = -0.1, facing -x, towards M2).
    // Seen in M1, T's image (x = 2.1) faces away, but in M1's image of M2
    // the doubly reflected T (x = 3.9, clear of the first image) faces the
    // point: its factor, and only on the chain M1 then M2, is the exact
    // factor to that polygon.
    let p = Vec3::ZERO;
    let n = Vec3::X;
    let big = 100.0;
    let m1 = [
        Vec3::new(1.0, -big, -big),
        Vec3::new(1.0, -big, big),
        Vec3::new(1.0, big, big),
        Vec3::new(1.0, big, -big),
    ];
    let m2 = [
        Vec3::new(-1.0, -big, -big),
        Vec3::new(-1.0, big, -big),
        Vec3::new(-1.0, big, big),
        Vec3::new(-1.0, -big, big),
    ];
    let t = |x: f32, facing_neg_x: bool| {
        let mut c = [
            Vec3::new(x, 0.6, -0.4),
            Vec3::new(x, 1.1, -0.4),
            Vec3::new(x, 1.1, 0.4),
            Vec3::new(x, 0.6, 0.4),
        ];
        if facing_neg_x {
            c.reverse();
        }
        c
    };
    let target = t(-0.1, true);
    assert!(twopass::base::math::polygon_normal(&target).unwrap().x < 0.0);
    let scene = [quad(m1, 0), quad(m2, 1), quad(target, 2)];
    let windows = [
        MirrorWindow {
            point: Vec3::new(1.0, 0.0, 0.0),
            normal: -Vec3::X,
            items: 0..1,
            reflect: true,
        },
        MirrorWindow {
            point: Vec3::new(-1.0, 0.0, 0.0),
            normal: Vec3::X,
            items: 1..2,
            reflect: true,
        },
    ];
    let (_, through) = look(p, n, &scene, &windows, 2);
    let on = |chain: u32| -> f64 {
        through
            .iter()
            .filter(|e| e.0 == chain && e.1 == 2)
            .map(|e| e.2 as f64)
            .sum()
    };
    let image = t(3.9, true);
    let want = exact::point_to_polygon(p, n, &image);
    assert!(want > 1e-3);
    assert_eq!(
        on(mirror_chain(0, None, 2)),
        0.0,
        "the single image faces away"
    );
    let got = on(mirror_chain(0, Some(1), 2));
    // Measured 3.3e-3 relative.
    assert!(
        (got - want).abs() < 0.01 * want,
        "doubly reflected {got} vs {want}"
    );
    // Depth 1 stops there.
    let (_, one) = look(p, n, &scene, &windows, 1);
    assert!(one.iter().all(|e| e.0 != mirror_chain(0, Some(1), 2)));
}

#[test]
fn a_patch_sees_a_target_directly_and_again_in_the_mirror() {
    // The point faces +x above an infinite mirror floor; the target square
    // (x = 2, facing -x, z in [0.5, 1.5]) is seen directly and, below the
    // floor, as its image (z in [-1.5, -0.5]): two factors, each the exact
    // factor to its polygon.
    let p = Vec3::new(0.0, 0.0, 1.0);
    let n = Vec3::X;
    let wall = |z0: f32, z1: f32| {
        [
            Vec3::new(2.0, -0.5, z0),
            Vec3::new(2.0, -0.5, z1),
            Vec3::new(2.0, 0.5, z1),
            Vec3::new(2.0, 0.5, z0),
        ]
    };
    let target = wall(0.5, 1.5);
    assert!(twopass::base::math::polygon_normal(&target).unwrap().x < 0.0);
    let floor = square(-100.0, 100.0, 0.0, true);
    let scene = [quad(floor, 0), quad(target, 1)];
    let windows = [MirrorWindow {
        point: Vec3::ZERO,
        normal: Vec3::Z,
        items: 0..1,
        reflect: true,
    }];
    let (row, through) = look(p, n, &scene, &windows, 1);
    let direct: f64 = row.iter().filter(|e| e.0 == 1).map(|e| e.1 as f64).sum();
    let mirrored: f64 = through
        .iter()
        .filter(|e| e.1 == 1)
        .map(|e| e.2 as f64)
        .sum();
    let want_direct = exact::point_to_polygon(p, n, &target);
    let want_image = exact::point_to_polygon(p, n, &wall(-1.5, -0.5));
    // Measured 1.7e-7 and 2.9e-5: the polygons' edges fall on or near
    // pixel boundaries of the hemi-cube's faces here, so the quantisation
    // that a general outline shows (up to 2e-3 at 512) hardly appears.
    assert!(
        (direct - want_direct).abs() < 1e-4,
        "direct {direct} vs {want_direct}"
    );
    assert!(
        (mirrored - want_image).abs() < 1e-4,
        "mirrored {mirrored} vs {want_image}"
    );
}

#[test]
fn a_filter_shows_the_world_behind_it_unreflected() {
    // A thin filter (two-sided, so it occludes from both faces) stands
    // between the point and a target; through it the target is seen as it
    // is, clipped to the filter's window: a 1 x 1 window at distance 1
    // shows, at distance 2, the part of the target within [-1, 1]^2.
    let p = Vec3::ZERO;
    let n = Vec3::Z;
    let mut filter = quad(square(-0.5, 0.5, 1.0, false), 0);
    filter.two_sided = true;
    let mut back = quad(square(-0.5, 0.5, 1.0, true), 1);
    back.two_sided = true;
    let target = quad(square(-3.0, 3.0, 2.0, false), 2);
    let scene = [filter, back, target];
    let windows = [MirrorWindow {
        point: Vec3::new(0.0, 0.0, 1.0),
        normal: -Vec3::Z,
        items: 0..1,
        reflect: false,
    }];
    let (row, through) = look(p, n, &scene, &windows, 1);
    let got: f64 = through
        .iter()
        .filter(|e| e.1 == 2)
        .map(|e| e.2 as f64)
        .sum();
    let want = exact::point_to_polygon(p, n, &square(-1.0, 1.0, 2.0, false));
    // Measured 2.0e-7: the window's edges, and the part of the target
    // they show, lie on pixel boundaries of the top face (tan 0.5 at
    // resolution 512), so only rounding is left; one pixel row along an
    // edge (256 pixels of 1.5e-5 / (pi 1.6) each) would be about 8e-4.
    assert!(
        (got - want).abs() < 2e-5,
        "through the filter {got} vs {want}"
    );
    let direct: f64 = row.iter().filter(|e| e.0 == 2).map(|e| e.1 as f64).sum();
    let outside = exact::point_to_polygon(p, n, &square(-3.0, 3.0, 2.0, false)) - want;
    // Measured 7.6e-4: the target's outer edges (tan 1.5) fall on the
    // side faces, off their pixel boundaries.
    assert!(
        (direct - outside).abs() < 2e-3,
        "around the filter {direct} vs {outside}"
    );
}

/// Only planar surfaces are windows: a mirror sphere's facets (curved
/// shading normals) would each reflect as a flat mirror, which the sphere
/// does not, and cost a virtual world apiece; a flat mirror quad is one.
#[test]
fn curved_mirrors_are_not_windows_in_the_preprocess() {
    let text = r#"
[materials.mirror]
kd = 0
ks = 0.9
spread = 0
[[objects]]
name = "ball"
sphere = { center = [0, 0, 0], radius = 1 }
material = "mirror"
[[objects]]
name = "flat"
quad = { corner = [2, -1, 0], u = [0, 2, 0], v = [0, 0, 2] }
material = "mirror"
"#;
    let f = twopass::scene::file::parse(text, std::path::Path::new("m.toml")).unwrap();
    let mesh = twopass::Mesh::build(&f.scene, &f.settings.mesh).unwrap();
    let windows = mesh.mirror_surfaces(0.0);
    assert_eq!(windows.len(), 1, "only the flat quad");
    let s = &mesh.surfaces()[windows[0].surface as usize];
    assert_eq!(mesh.object_names()[s.object.0 as usize], "flat");
}
