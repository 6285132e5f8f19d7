//! Diffuse transmission (the paper's 3.11): a two-sided translucent sheet
//! splitting a closed 2 x 1 x 1 box, lit from one half.
//!
//! - The energy bookkeeping closes: emitted = absorbed + escaped + unshot,
//!   to 1e-6, with escaped below 0.5 % (a closed box loses only hemi-cube
//!   closure error).
//! - With Td > 0 the dark half is lit, by about the transmitted share.
//! - With Td = 0 the sheet is opaque: the far half stays black (to 1e-5 of
//!   what Td = 0.5 gives it). That the transmission path with Td = 0 is
//!   bitwise the opaque solver is tested in `radiosity::solution`.

use std::path::Path;

use twopass::progress::Silent;
use twopass::scene::file;
use twopass::settings::Settings;
use twopass::Solution;

/// The box with a sheet at x = 1 of material `sheet`; the floor of the left
/// half emits.
fn scene(sheet: &str) -> String {
    format!(
        r#"
[materials.wall]
kd = 0.6
[materials.lamp]
kd = 0.6
emission = 1.0
[materials.sheet]
{sheet}

[[objects]]
name = "room"
box = {{ min = [0, 0, 0], max = [2, 1, 1], inward = true }}
material = "wall"
[[objects]]
name = "lamp"
quad = {{ corner = [0.2, 0.001, 0.2], u = [0, 0, 0.6], v = [0.6, 0, 0] }}
material = "lamp"
[[objects]]
name = "sheet"
polygon = [[1, 0, 0], [1, 1, 0], [1, 1, 1], [1, 0, 1]]
material = "sheet"
"#
    )
}

fn solve(sheet: &str) -> Solution {
    let f = file::parse(&scene(sheet), Path::new("box.toml")).unwrap();
    let mut settings = Settings::default();
    settings.mesh.max_element_size = Some(0.1);
    settings.mesh.max_patch_size = Some(0.25);
    settings.solver.threshold = 1e-7;
    Solution::compute(&f.scene, &settings, &Silent).unwrap()
}

/// Area-weighted mean radiosity (green band) of the room's elements with
/// centres beyond x = 1 (the far half).
fn far_half(sol: &Solution) -> f64 {
    let mesh = sol.mesh();
    let (mut s, mut a) = (0.0, 0.0);
    for (e, el) in mesh.elements().iter().enumerate() {
        let obj = &mesh.object_names()[mesh.surface_of(e).object.0 as usize];
        if obj == "room" && el.centre.x > 1.0 {
            s += sol.element_radiosity()[e].g() as f64 * el.area;
            a += el.area;
        }
    }
    s / a
}

#[test]
fn a_translucent_sheet_passes_light_and_conserves_energy() {
    let sol = solve("kd = 0.3\ntd = 0.5");
    let r = sol.report().solve;
    let closing = r.emitted_power - r.absorbed_power - r.escaped_power - r.unshot_power;
    assert!(closing.abs() < 1e-6 * r.emitted_power, "{r:?}");
    assert!(r.escaped_power.abs() < 0.005 * r.emitted_power, "{r:?}");
    let lit = far_half(&sol);
    assert!(lit > 0.01, "the far half is lit through the sheet: {lit}");
    // The light reaching the far half is nearly proportional to Td (light
    // bouncing back through the sheet adds a little): halving Td halves it
    // to within 10 %.
    let half = far_half(&solve("kd = 0.3\ntd = 0.25"));
    let ratio = lit / half;
    assert!((ratio - 2.0).abs() < 0.2, "ratio {ratio}");
}

#[test]
fn an_opaque_sheet_transmits_nothing() {
    // With Td = 0 nothing passes the sheet; the far half only catches the
    // hemi-cube's pixel cracks at the T-junctions where the sheet's long
    // edges meet the walls' patch corners (measured 1e-7 of the near half).
    let sol = solve("kd = 0.3\ntd = 0.0\ntwo_sided = true");
    let lit = solve("kd = 0.3\ntd = 0.5");
    assert!(
        far_half(&sol) < 1e-5 * far_half(&lit),
        "{} vs {}",
        far_half(&sol),
        far_half(&lit)
    );
}
