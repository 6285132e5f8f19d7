//! The paper's Figure 10 (examples/vanity): the objects on the vanity top
//! are lit "primarily from light emitted by the lamp on the vanity and
//! subsequently reflected by the mirror".
//!
//! - The vanity top's mean radiosity rises from mode direct (10a) to
//!   diffuse (10b) to full (10c), and the jar, the bottle and the soap box
//!   on it get more than half again as much light in full as in diffuse.
//! - Full's extra light there (full - diffuse) equals what the mirror brings,
//!   computed independently of the mirror mechanism: the same room solved in
//!   mode diffuse with the mirror replaced by a hole in the back wall and,
//!   behind it, the lamp's mirror image (its opening reflected through the
//!   mirror's plane, emitting ks times the lamp's radiance). The two differ
//!   by what the reference leaves out: light of the other surfaces reflected
//!   by the mirror (the lamp-lit wall around the lamp, the top itself) and
//!   the mirror's own kd of 0.02; the bound is 10 % of the extra light (measured: 2.6 %).

use std::path::Path;

use twopass::base::progress::Silent;
use twopass::scene::file;
use twopass::scene::settings::Mode;
use twopass::Solution;

const SCENE: &str = include_str!("../examples/vanity/scene.toml");

/// The mirror's plane (z = 299.5) and the lamp's opening (z = 270.2,
/// facing +z, 30 x 30 from x = 70, y = 94) from examples/vanity.
const MIRROR_Z: f32 = 299.5;
const LAMP_Z: f32 = 270.2;
const KS: f32 = 0.9;

/// `text` solved in `mode` at a coarse test resolution.
fn solve(text: &str, mode: Mode) -> Solution {
    let f = file::parse(text, Path::new("examples/vanity/scene.toml")).unwrap();
    let mut s = f.settings;
    s.mesh.max_patch_size = Some(50.0);
    s.mesh.max_element_size = Some(25.0);
    s.hemicube.resolution = 100;
    s.solver.mode = mode;
    Solution::compute(&f.scene, &s, &Silent).unwrap()
}

/// The mean radiosity (green band) of the object `name`.
fn mean(sol: &Solution, name: &str) -> f32 {
    sol.object_mean_radiosity(name).unwrap().g()
}

/// The vanity top's mean radiosity of `text` solved in `mode`.
fn top(text: &str, mode: Mode) -> f32 {
    mean(&solve(text, mode), "vanity-top")
}

/// Removes the `[[objects]]` block named `name` from the scene text.
fn without(text: &str, name: &str) -> String {
    let key = format!("name = \"{name}\"");
    text.split("[[objects]]")
        .filter(|b| !b.contains(&key))
        .collect::<Vec<_>>()
        .join("[[objects]]")
}

/// The reference room: no mirror; the back wall with a hole where the
/// mirror was (x 60..240, y 86..186); behind it the lamp's image.
fn mirrored_lamp_room() -> String {
    let mut t = without(&without(SCENE, "mirror"), "back-wall");
    let image_z = 2.0 * MIRROR_Z - LAMP_Z;
    let e = [60.0 * KS, 52.0 * KS, 38.0 * KS];
    t.push_str(&format!(
        r#"
[materials.image-bulb]
kd = 0
emission = [{}, {}, {}]

[[objects]]
name = "image-lamp"
quad = {{ corner = [70, 94, {image_z}], u = [0, 30, 0], v = [30, 0, 0] }}
material = "image-bulb"
"#,
        e[0], e[1], e[2]
    ));
    // The back wall around the hole, facing -z (u x v).
    for (i, (corner, u, v)) in [
        ([0, 0, 300], [0, 86, 0], [300, 0, 0]),
        ([0, 186, 300], [0, 64, 0], [300, 0, 0]),
        ([0, 86, 300], [0, 100, 0], [60, 0, 0]),
        ([240, 86, 300], [0, 100, 0], [60, 0, 0]),
    ]
    .iter()
    .enumerate()
    {
        t.push_str(&format!(
            "\n[[objects]]\nname = \"back-wall-{i}\"\nquad = {{ corner = {corner:?}, u = {u:?}, v = {v:?} }}\nmaterial = \"wall\"\n"
        ));
    }
    t
}

#[test]
fn the_vanity_top_is_lit_through_the_mirror() {
    let direct = top(SCENE, Mode::Direct);
    let (b, c) = (solve(SCENE, Mode::Diffuse), solve(SCENE, Mode::Full));
    let (diffuse, full) = (mean(&b, "vanity-top"), mean(&c, "vanity-top"));
    // The objects on the top get most of their light through the mirror.
    for name in ["jar", "bottle", "soap-box"] {
        let (b, c) = (mean(&b, name), mean(&c, name));
        assert!(c > 1.5 * b, "{name}: full {c}, diffuse {b}");
    }
    assert!(
        direct < diffuse && diffuse < full,
        "direct {direct}, diffuse {diffuse}, full {full}"
    );
    let reference = top(&mirrored_lamp_room(), Mode::Diffuse);
    let extra = full - diffuse;
    let expected = reference - diffuse;
    println!("direct {direct} diffuse {diffuse} full {full} reference {reference}");
    assert!(
        expected > 0.5 * diffuse,
        "the mirror is the top's main light: {expected} vs {diffuse}"
    );
    assert!(
        (extra - expected).abs() < 0.10 * expected,
        "via the mirror {extra}, the mirrored lamp {expected}"
    );
}
