//! The sky, the sun and point lights in both preprocesses (hemi-cube and
//! ray-cast), against closed forms: a uniform sky gives an open floor
//! `rho pi L` and the floor of an open box `rho pi L F(floor -> opening)`;
//! the CIE overcast sky gives an open plane `rho 7/9 pi L_z`; a sun gives
//! a plane `rho E cos theta` and a box's shadow falls where geometry says;
//! a point light gives `rho I cos^3 / h^2`, a spot nothing outside its
//! cone; the energy bookkeeping closes with what they deliver.
//!
//! Scenes are TOML text through the library (`scene::file::parse`), so the
//! `[sky]`, `[sun]` and `[[light]]` tables are tested on the way.

mod common;

use std::f64::consts::PI;

use twopass::base::math::Vec3;
use twopass::base::progress::Silent;
use twopass::scene::file;
use twopass::scene::settings::Method;
use twopass::Solution;

const METHODS: [Method; 2] = [Method::Hemicube, Method::Raycast];

fn solve(text: &str, method: Method) -> Solution {
    let mut f = file::parse(text, std::path::Path::new("daylight.toml")).expect("valid scene");
    f.settings.solver.method = method;
    f.settings.solver.threshold = 1e-6;
    Solution::compute(&f.scene, &f.settings, &Silent).expect("solves")
}

/// A polygon object of material `m`.
fn polygon(m: &str, v: &[[f32; 3]]) -> String {
    let pts: Vec<String> = v
        .iter()
        .map(|p| format!("[{}, {}, {}]", p[0], p[1], p[2]))
        .collect();
    format!(
        "[[objects]]\nmaterial = \"{m}\"\npolygon = [{}]\n",
        pts.join(", ")
    )
}

/// A square floor `[lo, hi]^2` at y = 0 facing up.
fn floor(m: &str, lo: f32, hi: f32) -> String {
    polygon(
        m,
        &[[lo, 0.0, lo], [lo, 0.0, hi], [hi, 0.0, hi], [hi, 0.0, lo]],
    )
}

const MATERIALS: &str = "[materials]\nwhite = { kd = 0.5 }\nblack = { kd = 0.0 }\n";

/// The radiosity of every element or (ray-cast) every vertex, with the
/// point it belongs to: the preprocess's own receivers.
fn receivers(sol: &Solution) -> Vec<(Vec3, f32)> {
    let mesh = sol.mesh();
    if sol.report().raycast().is_some() {
        mesh.positions()
            .iter()
            .zip(sol.vertex_radiosity())
            .map(|(&p, b)| (p, b.r()))
            .collect()
    } else {
        mesh.elements()
            .iter()
            .zip(sol.element_radiosity())
            .map(|(el, b)| (el.centre, b.r()))
            .collect()
    }
}

/// input = absorbed + escaped + unshot, to rounding.
fn assert_balance(sol: &Solution) {
    let s = &sol.report().solve;
    let balance = s.input_power() - s.absorbed_power - s.escaped_power - s.unshot_power;
    assert!(balance.abs() < 1e-6 * s.input_power(), "{s:?}");
}

/// An open floor (one-sided, facing up) under a uniform sky L sees the
/// sky over its whole upper hemisphere: B = rho pi L at every receiver,
/// and the sky delivers pi L per unit area. Hemi-cube: exact but for the
/// delta table's rounding, ray-cast: every gather ray escapes (measured
/// below 2e-6 both); bound 1e-4.
#[test]
fn a_uniform_sky_lights_an_open_floor_with_rho_pi_l() {
    let text = format!(
        "{MATERIALS}[mesh]\nmax_element_size = 0.25\n[sky]\nradiance = 2.0\n{}",
        floor("white", 0.0, 1.0)
    );
    let want = 0.5 * PI * 2.0;
    for m in METHODS {
        let sol = solve(&text, m);
        for (p, b) in receivers(&sol) {
            assert!(
                (b as f64 - want).abs() < 1e-4 * want,
                "{m:?} at {p}: {b} vs {want}"
            );
        }
        let s = &sol.report().solve;
        assert!(
            (s.sky_power - 3.0 * PI * 2.0).abs() < 1e-4 * s.sky_power,
            "{s:?}"
        );
        assert_eq!(s.emitted_power, 0.0);
        assert_balance(&sol);
    }
}

/// The factor between directly opposed parallel unit squares a distance
/// `c` apart (Howell's catalogue, C-11).
fn parallel_squares(c: f64) -> f64 {
    let x = 1.0 / c;
    let (x2, q) = (x * x, (1.0 + x * x).sqrt());
    2.0 / (PI * x2)
        * (((1.0 + x2) * (1.0 + x2) / (1.0 + 2.0 * x2)).sqrt().ln() + 2.0 * x * q * (x / q).atan()
            - 2.0 * x * x.atan())
}

/// The floor of an open-topped unit box with black walls (no
/// inter-reflection) under a uniform sky: its mean radiosity is rho pi L
/// F(floor -> opening), F = 0.19982 for a cube. Measured: hemi-cube
/// 0.02 %, ray-cast 0.1 % (noise of 1024 gather rays a vertex); bound 1 %.
#[test]
fn the_floor_of_an_open_box_sees_the_sky_through_its_opening() {
    let mut text = format!(
        "{MATERIALS}[mesh]\nmax_element_size = 0.05\n[raycast]\ngather_rays = 1024\n[sky]\nradiance = [1.0, 1.0, 1.0]\n"
    );
    text += &floor("white", 0.0, 1.0);
    text += &black_box_walls();
    let f = parallel_squares(1.0);
    assert!((f - 0.199_824_895_698_387_46).abs() < 1e-12, "{f}");
    let want = 0.5 * PI * f;
    for m in METHODS {
        let sol = solve(&text, m);
        let b = sol.object_mean_radiosity("objects[0]").unwrap().r() as f64;
        assert!((b - want).abs() < 0.01 * want, "{m:?}: {b} vs {want}");
        assert_balance(&sol);
    }
}

/// The CIE overcast sky gives an open horizontal plane 7/9 pi L_z.
/// Hemi-cube: per-pixel radiance, measured 0.002 %; ray-cast: 256
/// stratified cosine rays, measured 0.3 %; bound 1 %.
#[test]
fn the_cie_overcast_sky_gives_an_open_plane_seven_ninths_pi_lz() {
    let text = format!(
        "{MATERIALS}[mesh]\nmax_element_size = 0.25\n[sky]\nmodel = \"cie-overcast\"\nzenith_radiance = 3.0\n{}",
        floor("white", 0.0, 1.0)
    );
    let want = 0.5 * 7.0 / 9.0 * PI * 3.0;
    for m in METHODS {
        let sol = solve(&text, m);
        for (p, b) in receivers(&sol) {
            assert!(
                (b as f64 - want).abs() < 0.01 * want,
                "{m:?} at {p}: {b} vs {want}"
            );
        }
        assert_balance(&sol);
    }
}

/// A unit plane tilted by theta from a sun overhead has radiosity
/// rho E cos theta everywhere (one shadow ray is exact; measured 5e-7);
/// bound 1e-4.
#[test]
fn a_plane_at_theta_to_the_sun_has_rho_e_cos_theta() {
    for deg in [0.0f32, 30.0, 60.0, 80.0] {
        let t = deg.to_radians();
        // The floor square turned about z by theta: its normal is
        // (-sin t, cos t, 0).
        let (c, s) = (t.cos(), t.sin());
        let r = |x: f32, z: f32| [x * c, x * s, z];
        let text = format!(
            "{MATERIALS}[mesh]\nmax_element_size = 0.25\n[sun]\ndirection = [0, 3, 0]\nirradiance = [4, 4, 4]\n{}",
            polygon("white", &[r(0.0, 0.0), r(0.0, 1.0), r(1.0, 1.0), r(1.0, 0.0)])
        );
        let want = 0.5 * 4.0 * (deg as f64).to_radians().cos();
        for m in METHODS {
            let sol = solve(&text, m);
            for (p, b) in receivers(&sol) {
                assert!(
                    (b as f64 - want).abs() < 1e-4 * want,
                    "{m:?} theta {deg}, at {p}: {b} vs {want}"
                );
            }
            let power = sol.report().solve.source_power;
            assert!((power - 3.0 * 2.0 * want).abs() < 1e-4 * power, "{power}");
            assert_balance(&sol);
        }
    }
}

/// A black unit cube on a floor under a sun towards (1, 2, 0): its shadow
/// is the cube's top face projected along the sun, x in [-1, -0.5] beside
/// the cube (z in [-0.5, 0.5]). Receivers whose point lies in it, farther
/// than one element from its edge, are dark (0: nothing inter-reflects off
/// black); those farther than one element from the shadow and the cube are
/// lit at rho E cos = 0.5 x 2 x 2/sqrt(5).
#[test]
fn a_box_casts_its_shadow_where_geometry_says() {
    let mut text = format!(
        "{MATERIALS}[mesh]\nmax_element_size = 0.1\n[sun]\ndirection = [1, 2, 0]\nirradiance = 2.0\n"
    );
    text += &floor("white", -2.0, 2.0);
    text +=
        "[[objects]]\nmaterial = \"black\"\nbox = { min = [-0.5, 0, -0.5], max = [0.5, 1, 0.5] }\n";
    let lit = 0.5 * 2.0 * 2.0 / 5f32.sqrt();
    let band = 0.1 + 1e-3;
    for m in METHODS {
        let sol = solve(&text, m);
        let (mut dark, mut bright) = (0, 0);
        for (p, b) in receivers(&sol) {
            if p.y.abs() > 1e-4 {
                continue; // the cube's own faces
            }
            // Distance outside the shadow-and-cube footprint x in [-1, 0.5],
            // z in [-0.5, 0.5] (0 inside), and inside the shadow alone.
            let dx = (-1.0 - p.x).max(p.x - 0.5).max(0.0);
            let dz = (p.z.abs() - 0.5).max(0.0);
            let outside = (dx * dx + dz * dz).sqrt();
            let inside = (p.x + 1.0).min(-0.5 - p.x).min(0.5 - p.z.abs());
            if inside > band {
                assert!(b.abs() < 1e-6, "{m:?} at {p}: {b} in the shadow");
                dark += 1;
            } else if outside > band {
                assert!(
                    (b - lit).abs() < 1e-4 * lit,
                    "{m:?} at {p}: {b} vs lit {lit}"
                );
                bright += 1;
            }
        }
        assert!(
            dark >= 6 && bright > 1000,
            "{m:?}: {dark} dark, {bright} lit"
        );
        assert_balance(&sol);
    }
}

/// The mean of rho I cos^3 / h^2 over element `e` (a light at height `h`
/// over the origin).
fn point_light_mean(sol: &Solution, e: usize, rho: f64, i: f64, h: f64) -> f64 {
    common::element_mean(sol, e, |p| {
        let r2 = (p.x * p.x + p.z * p.z) as f64;
        rho * i * (h / (h * h + r2).sqrt()).powi(3) / (h * h)
    })
}

/// A point light of I = 10 W/sr at height 1 over a plane: rho I cos^3 /
/// h^2 (rho I / h^2 below it). Ray-cast vertices against the point value
/// (one shadow ray is exact; the receiver stands 2 eps off its vertex:
/// measured 1.7e-4, bound 1e-3); hemi-cube elements against the
/// element's mean by quadrature (a 4 x 4 midpoint rule of shadow points:
/// measured 0.04 %, bound 1 %). The power on the plane: measured 0.03 %,
/// bound 1 %.
#[test]
fn a_point_light_falls_off_as_cos_cubed() {
    let text = format!(
        "{MATERIALS}[mesh]\nmax_element_size = 0.2\n[[light]]\nname = \"bulb\"\nposition = [0, 1, 0]\nintensity = 10\n{}",
        floor("white", -2.0, 2.0)
    );
    let (rho, i, h) = (0.5, 10.0, 1.0);
    for m in METHODS {
        let sol = solve(&text, m);
        if m == Method::Raycast {
            // Interior vertices receive at the vertex itself (the mean of
            // their elements' centres), edge ones inset from it.
            let interior = |p: Vec3| p.x.abs().max(p.z.abs()) < 2.0 - 1e-3;
            for (p, b) in receivers(&sol).into_iter().filter(|&(p, _)| interior(p)) {
                let r2 = (p.x * p.x + p.z * p.z) as f64;
                let want = rho * i * (h / (h * h + r2).sqrt()).powi(3) / (h * h);
                assert!(
                    (b as f64 - want).abs() < 1e-3 * want,
                    "at {p}: {b} vs {want}"
                );
            }
            let below = sol
                .mesh()
                .positions()
                .iter()
                .position(|p| p.length() < 1e-4)
                .expect("a vertex below the light");
            let b = sol.vertex_radiosity()[below].r() as f64;
            assert!((b - rho * i / (h * h)).abs() < 1e-4 * b, "{b}");
        } else {
            for (e, b) in sol.element_radiosity().iter().enumerate() {
                let want = point_light_mean(&sol, e, rho, i, h);
                let b = b.r() as f64;
                assert!((b - want).abs() < 0.01 * want, "element {e}: {b} vs {want}");
            }
        }
        // The light's power on the plane: I times the solid angle of the
        // 4 x 4 square from 1 above its centre (a rectangle 2a x 2b at
        // height h subtends 4 asin(ab / sqrt((a^2+h^2)(b^2+h^2)))), per band.
        let omega = 4.0 * (4.0f64 / 5.0).asin();
        let power = sol.report().solve.source_power;
        let want = 3.0 * i * omega;
        assert!(
            (power - want).abs() < 0.01 * want,
            "{m:?}: {power} vs {want}"
        );
        assert_balance(&sol);
    }
}

/// A spot pointing down (cones 20 and 30 degrees) at height 1: full
/// intensity inside the inner cone (rho I cos^3 / h^2), nothing outside
/// the outer one. Receivers more than one element from the cone edges
/// (measured 0.06 % inside; bound 1 %).
#[test]
fn a_spot_light_is_cut_off_outside_its_cone() {
    let text = format!(
        "{MATERIALS}[mesh]\nmax_element_size = 0.05\n[[light]]\nposition = [0, 1, 0]\nintensity = 10\ndirection = [0, -1, 0]\ninner_cone = 20\nouter_cone = 30\n{}",
        floor("white", -1.0, 1.0)
    );
    let (inner, outer) = (20f32.to_radians().tan(), 30f32.to_radians().tan());
    for m in METHODS {
        let sol = solve(&text, m);
        let (mut n_in, mut n_out) = (0, 0);
        for (p, b) in receivers(&sol) {
            let r = (p.x * p.x + p.z * p.z).sqrt();
            if r > outer + 0.08 {
                assert!(b.abs() < 1e-6, "{m:?} at {p}: {b} outside the cone");
                n_out += 1;
            } else if r < inner - 0.08 {
                let want = 0.5 * 10.0 * (1.0 / (1.0 + r * r).sqrt()).powi(3);
                assert!(
                    (b - want).abs() < 0.01 * want,
                    "{m:?} at {p}: {b} vs {want}"
                );
                n_in += 1;
            }
        }
        assert!(n_in > 10 && n_out > 100, "{m:?}: {n_in} in, {n_out} out");
    }
}

/// A closed room (inward faces, kd 0.5) with a hole in its ceiling, a sun
/// shining through it and a sky above: input (the sun and sky delivered)
/// = absorbed + escaped (out of the hole) + unshot, to rounding; and the
/// sun delivers what crosses the hole, E cos A_hole, all of it landing on
/// the floor (measured: hemi-cube 0.5 %, ray-cast 1.2 %, the noise of 64
/// shadow points a cluster; bound 3 %); the sky delivers what crosses the
/// hole, pi L A_hole (measured: hemi-cube 0.1 %, ray-cast 1.4 %, the
/// noise of the transport rays; bound 3 %).
#[test]
fn the_energy_bookkeeping_counts_what_the_sun_and_sky_deliver() {
    let mut text = String::from(
        "[materials]\nwall = { kd = 0.5 }\n[mesh]\nmax_element_size = 0.1\n[sun]\ndirection = [0.3, 1, 0.2]\nirradiance = 5\n[sky]\nradiance = 0.2\n"
    );
    let s = 2.0f32;
    text += &floor("wall", 0.0, s);
    for w in [
        [[0.0, 0.0, 0.0], [0.0, s, 0.0], [0.0, s, s], [0.0, 0.0, s]],
        [[s, 0.0, 0.0], [s, 0.0, s], [s, s, s], [s, s, 0.0]],
        [[0.0, 0.0, 0.0], [s, 0.0, 0.0], [s, s, 0.0], [0.0, s, 0.0]],
        [[0.0, 0.0, s], [0.0, s, s], [s, s, s], [s, 0.0, s]],
    ] {
        text += &polygon("wall", &w);
    }
    // The ceiling (facing down) around a hole [0.75, 1.25]^2.
    let (a, b) = (0.75f32, 1.25f32);
    for (x0, x1, z0, z1) in [
        (0.0, s, 0.0, a),
        (0.0, s, b, s),
        (0.0, a, a, b),
        (b, s, a, b),
    ] {
        text += &polygon(
            "wall",
            &[[x0, s, z0], [x1, s, z0], [x1, s, z1], [x0, s, z1]],
        );
    }
    let d = Vec3::new(0.3, 1.0, 0.2).normalize();
    let want = 3.0 * 5.0 * d.y as f64 * ((b - a) * (b - a)) as f64;
    for m in METHODS {
        let sol = solve(&text, m);
        let r = &sol.report().solve;
        assert!(
            (r.source_power - want).abs() < 0.03 * want,
            "{m:?}: {} vs {want}",
            r.source_power
        );
        // All the sky light crossing the hole lands inside: pi L A_hole
        // per band (a leak at the room's corners would add to it).
        let sky = 3.0 * PI * 0.2 * ((b - a) * (b - a)) as f64;
        assert!(
            (r.sky_power - sky).abs() < 0.03 * sky,
            "{m:?}: {} vs {sky}",
            r.sky_power
        );
        assert!(r.escaped_power > 0.0, "{r:?}");
        assert_balance(&sol);
    }
}

fn twopass(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_twopass"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// The sky and sun flags light an unlit scene as the same `[sky]` and
/// `[sun]` tables do (identical solutions), and `info` lists them.
#[test]
fn the_command_line_flags_equal_the_scene_tables() {
    let dir = tempfile::tempdir().unwrap();
    let base = format!(
        "{MATERIALS}[mesh]\nmax_element_size = 0.25\n{}",
        floor("white", 0.0, 1.0)
    );
    let lit = format!(
        "[sky]\nradiance = 2\n[sun]\ndirection = [1, 3, 0]\nirradiance = [4, 3, 2]\n{base}"
    );
    let (plain, tables) = (dir.path().join("plain.toml"), dir.path().join("lit.toml"));
    std::fs::write(&plain, &base).unwrap();
    std::fs::write(&tables, &lit).unwrap();
    let (a, b) = (dir.path().join("a.tpsol"), dir.path().join("b.tpsol"));
    let s = |p: &std::path::Path| p.to_string_lossy().into_owned();
    let o = twopass(&["-q", "solve", &s(&tables), "-o", &s(&a)]);
    assert!(o.status.success(), "{o:?}");
    let flags = [
        "--sky-radiance",
        "2",
        "--sun-direction=1,3,0",
        "--sun-irradiance",
        "4,3,2",
    ];
    let mut args = vec!["-q", "solve"];
    let plain_s = s(&plain);
    let b_s = s(&b);
    args.extend([plain_s.as_str(), "-o", b_s.as_str()]);
    args.extend(flags);
    let o = twopass(&args);
    assert!(o.status.success(), "{o:?}");
    let (sa, sb) = (Solution::load(&a).unwrap(), Solution::load(&b).unwrap());
    assert_eq!(sa.element_radiosity(), sb.element_radiosity());
    assert!(sa.report().solve.source_power > 0.0 && sa.report().solve.sky_power > 0.0);
    let mut args = vec!["info", plain_s.as_str()];
    args.extend(flags);
    args.push("--sun-disc");
    let o = twopass(&args);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{o:?}");
    assert!(
        out.contains("sky        uniform, radiance [2.0, 2.0, 2.0]"),
        "{out}"
    );
    assert!(
        out.contains("irradiance [4.0, 3.0, 2.0] disc 0.530 deg"),
        "{out}"
    );
}

/// Bad light flags and tables exit with 1 and a message naming the flag
/// or the file.
#[test]
fn bad_lights_are_refused_with_a_clear_message() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("s.toml");
    let body = format!("{MATERIALS}{}", floor("white", 0.0, 1.0));
    std::fs::write(&scene, &body).unwrap();
    let scene_s = scene.to_string_lossy().into_owned();
    for (flags, needle) in [
        (&["--sky-radiance", "-1"][..], "radiance"),
        (&["--sky-radiance", "1,2"][..], "--sky-radiance"),
        (&["--sky-model", "cie-overcast"][..], "--sky-model needs"),
        (
            &["--sun-direction", "0,0,0", "--sun-irradiance", "1"][..],
            "--sun-direction",
        ),
        (
            &["--sun-direction", "0,1", "--sun-irradiance", "1"][..],
            "X,Y,Z",
        ),
        (&["--sun-direction", "0,1,0"][..], "needs --sun-irradiance"),
        (&["--sun-disc"][..], "--sun-disc needs a sun"),
    ] {
        let mut args = vec!["info", scene_s.as_str()];
        args.extend(flags);
        let o = twopass(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{flags:?}: {err}");
        assert!(err.contains(needle), "{flags:?}: {err}");
    }
    for (table, needle) in [
        ("[sky]\nradiance = 1\nbrightness = 2\n", "brightness"),
        ("[sky]\nmodel = \"clear\"\nradiance = 1\n", "unknown model `clear`"),
        ("[sky]\nmodel = \"cie-overcast\"\nradiance = 1\n", "zenith_radiance"),
        ("[sun]\ndirection = [0, 1, 0]\nirradiance = -5\n", "irradiance"),
        ("[sun]\ndirection = [0, 0, 0]\nirradiance = 5\n", "unit vector"),
        ("[sun]\ndirection = [0, 1, 0]\nirradiance = 5\ndisc = true\nangular_diameter = 1\n", "not both"),
        ("[[light]]\nposition = [0, 1, 0]\nintensity = 1\ninner_cone = 10\n", "direction"),
        ("[[light]]\nposition = [0, 1, 0]\nintensity = 1\ndirection = [0, -1, 0]\ninner_cone = 40\nouter_cone = 30\n", "spot cones"),
    ] {
        let path = dir.path().join("bad.toml");
        std::fs::write(&path, format!("{table}{body}")).unwrap();
        let o = twopass(&["info", &path.to_string_lossy()]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{table}: {err}");
        assert!(err.contains("bad.toml") && err.contains(needle), "{table}: {err}");
    }
}

/// The open-topped box of the sky test with a thin filter pane (tf 0.6,
/// black otherwise) across its top: the hemi-cube preprocess sees the sky
/// through it as a window (full mode), the ray-cast one follows its rays
/// through, so the floor gets 0.6 of the open box's sky light (measured:
/// hemi-cube 0.02 %, ray-cast 0.1 %; bound 2 %). Shadow rays pass it
/// too: a sun overhead gives the floor 0.6 rho E (one ray is exact).
#[test]
fn the_sky_and_the_sun_shine_through_a_filter_pane() {
    let mut text = String::from(
        "[materials]\nwhite = { kd = 0.5 }\nblack = { kd = 0.0 }\npane = { kd = 0.0, tf = 0.6, thin = true, two_sided = true }\n[mesh]\nmax_element_size = 0.05\n[raycast]\ngather_rays = 1024\n",
    );
    text += &floor("white", 0.0, 1.0);
    text += &black_box_walls();
    text += &polygon(
        "pane",
        &[
            [0.0, 1.0, 0.0],
            [1.0, 1.0, 0.0],
            [1.0, 1.0, 1.0],
            [0.0, 1.0, 1.0],
        ],
    );
    let sky = format!("[sky]\nradiance = 1.0\n{text}");
    let want = 0.6 * 0.5 * PI * parallel_squares(1.0);
    let sun = format!("[sun]\ndirection = [0, 1, 0]\nirradiance = 2.0\n{text}");
    for m in METHODS {
        let sol = solve(&sky, m);
        let b = sol.object_mean_radiosity("objects[0]").unwrap().r() as f64;
        assert!((b - want).abs() < 0.02 * want, "{m:?}: {b} vs {want}");
        assert_balance(&sol);
        let sol = solve(&sun, m);
        for (p, b) in receivers(&sol) {
            if p.y.abs() < 1e-4 && p.x.min(p.z) > 0.06 && p.x.max(p.z) < 0.94 {
                assert!((b - 0.6).abs() < 1e-4, "{m:?} sun at {p}: {b}");
            }
        }
    }
}

/// The four black walls of the unit box over the floor (inward, 1 high),
/// open at the top: what the floor sees of them reflects nothing.
fn black_box_walls() -> String {
    [
        [
            [0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 1.0, 1.0],
            [0.0, 0.0, 1.0],
        ],
        [
            [1.0, 0.0, 0.0],
            [1.0, 0.0, 1.0],
            [1.0, 1.0, 1.0],
            [1.0, 1.0, 0.0],
        ],
        [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ],
        [
            [0.0, 0.0, 1.0],
            [0.0, 1.0, 1.0],
            [1.0, 1.0, 1.0],
            [1.0, 0.0, 1.0],
        ],
    ]
    .iter()
    .map(|w| polygon("black", w))
    .collect()
}
