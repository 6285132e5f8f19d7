//! Real OBJ files load: the faces real exports get wrong (zero-area faces,
//! repeated corners, zero or non-finite vertex normals, non-planar n-gons)
//! are repaired with one warning per kind, giving the count and the first
//! file:line; what cannot be repaired is still an error (exit 1, file:line,
//! no output left).

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use common::data;
use twopass::base::math::{self, Vec3};
use twopass::Scene;

const MTL: &str = "newmtl white\nKd 0.7 0.7 0.7\nnewmtl light\nKd 0 0 0\nKe 5 5 5\n";

/// A valid floor quad facing +y (lines 1-7) and the vertices 5-7 of an
/// emitting triangle, with `usemtl light` (lines 8-11).
const BASE: &str = "mtllib m.mtl\nusemtl white\nv 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\nf 1 4 3 2\n\
                    usemtl light\nv 0 1 0\nv 0 1 1\nv 1 1 0\n";

/// Writes `m.mtl` and `name` (holding `text`) into `dir`; returns the OBJ path.
fn write_obj(dir: &Path, name: &str, text: &str) -> PathBuf {
    std::fs::write(dir.join("m.mtl"), MTL).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// `BASE`, the light triangle's face (line 12), `usemtl white` (13), then
/// `faces`: its lines start at 14, its vertices at index 8.
fn with_faces(faces: &str) -> String {
    format!("{BASE}f 5 6 7\nusemtl white\n{faces}")
}

fn load(text: &str) -> (tempfile::TempDir, Scene) {
    let dir = tempfile::tempdir().unwrap();
    let p = write_obj(dir.path(), "a.obj", text);
    let scene = Scene::load_obj_files(&[&p]).unwrap_or_else(|e| panic!("{e}"));
    // Repaired scenes mesh: no polygon the mesh would call degenerate.
    twopass::Mesh::build(&scene, &twopass::scene::settings::MeshSettings::default())
        .unwrap_or_else(|e| panic!("{e}"));
    (dir, scene)
}

/// The warnings that contain `needle`.
fn warnings_with<'a>(scene: &'a Scene, needle: &str) -> Vec<&'a str> {
    scene
        .warnings()
        .iter()
        .map(|w| w.as_str())
        .filter(|w| w.contains(needle))
        .collect()
}

/// Exactly one warning contains `needle`, and it ends `file:line: text`.
fn one_warning(scene: &Scene, needle: &str, line: usize, text: &str) {
    let ws = warnings_with(scene, needle);
    assert_eq!(ws.len(), 1, "{:?}", scene.warnings());
    let want = format!("a.obj:{line}: {text}");
    assert!(ws[0].ends_with(&want), "`{}` should end `{want}`", ws[0]);
}

#[test]
fn zero_area_faces_are_skipped_with_one_warning() {
    // Line 15 collinear, 16 a repeated index leaving 2 corners, 18 two
    // distinct indices at one place, 19 a valid triangle.
    let (_d, s) = load(&with_faces(
        "v 2 0 0\nf 1 2 8\nf 1 2 2\nv 1 0 0\nf 1 2 9\nf 1 2 3\n",
    ));
    one_warning(
        &s,
        "zero-area",
        15,
        "3 zero-area faces skipped (first here)",
    );
    assert_eq!(s.polygons().len(), 3);
    // The singular.
    let (_d, s) = load(&with_faces("f 1 1 2\n"));
    one_warning(&s, "zero-area", 14, "1 zero-area face skipped (first here)");
}

#[test]
fn sibenik_has_13_zero_area_triangles_and_its_thinnest_real_ones_are_kept() {
    let p = data("repair/sibenik_slivers.obj");
    let s = Scene::load_obj_files(&[&p]).unwrap_or_else(|e| panic!("{e}"));
    let ws = warnings_with(&s, "zero-area");
    assert_eq!(ws.len(), 1, "{:?}", s.warnings());
    assert!(
        ws[0].ends_with("sibenik_slivers.obj:13: 13 zero-area faces skipped (first here)"),
        "{}",
        ws[0]
    );
    assert_eq!(s.warnings().len(), 1, "{:?}", s.warnings());
    assert_eq!(s.polygons().len(), 4);
}

#[test]
fn bad_vertex_normals_fall_back_to_the_face_normal() {
    let (_d, s) = load(&with_faces(
        "vn 0 1 0\nvn 0 0 0\nvn nan nan nan\nf 1//1 4//2 3//1 2//1\nf 1//3 4//1 3//1\nf 1//1 4//1 3//1\n",
    ));
    one_warning(
        &s,
        "normal",
        17,
        "2 faces with a zero or non-finite vertex normal: the face normal used instead (first here)",
    );
    let ns: Vec<&Vec<Vec3>> = s
        .polygons()
        .iter()
        .filter_map(|p| p.normals.as_ref())
        .collect();
    assert_eq!(ns.len(), 3);
    // The floor faces +y; every corner normal is now +y.
    for n in ns.iter().flat_map(|ns| ns.iter()) {
        assert!((*n - Vec3::Y).length() < 1e-6, "{n}");
    }
}

#[test]
fn repeated_vertices_are_removed() {
    // 16: a consecutive repeat; 17: the last corner repeats the first;
    // 18: two triangles meeting at a corner (split into both).
    let (_d, s) = load(&with_faces(
        "v -1 0 0\nv -1 0 -1\nf 1 4 4 3\nf 1 4 3 2 1\nf 1 4 3 1 9 8\n",
    ));
    one_warning(
        &s,
        "repeated",
        16,
        "3 faces with repeated vertices: the repeats removed (first here)",
    );
    let ps = s.polygons();
    assert_eq!(ps.len(), 6);
    assert_eq!(ps[2].vertices.len(), 3);
    assert_eq!(ps[3].vertices.len(), 4);
    let area: f64 = ps[4..]
        .iter()
        .map(|p| math::polygon_area(&p.vertices))
        .sum();
    assert!((area - 1.0).abs() < 1e-6, "{area}");
    for p in &ps[4..] {
        assert_eq!(p.vertices.len(), 3);
        assert!(math::polygon_normal(&p.vertices).unwrap().dot(Vec3::Y) > 0.999);
    }
}

#[test]
fn non_planar_ngons_are_triangulated() {
    // 22: a quad with one corner lifted; 23: a hexagon with one corner
    // lifted; 24: a planar pentagon, kept whole.
    let (_d, s) = load(&with_faces(
        "v 1 0.3 1\n\
         v 3 0 0.5\nv 2.75 0 0.067\nv 2.25 0 0.067\nv 2 0.4 0.5\nv 2.25 0 0.933\nv 2.75 0 0.933\n\
         v 1.5 0 0.5\n\
         f 1 4 8 2\nf 9 10 11 12 13 14\nf 1 4 3 15 2\n",
    ));
    one_warning(
        &s,
        "non-planar",
        22,
        "2 non-planar faces triangulated (first here)",
    );
    let ps = s.polygons();
    // floor, light, 2 + 4 triangles, the pentagon.
    assert_eq!(ps.len(), 9, "{ps:#?}");
    for p in &ps[2..8] {
        assert_eq!(p.vertices.len(), 3);
        // Each piece keeps the face's orientation (front up).
        assert!(math::polygon_normal(&p.vertices).unwrap().y > 0.5);
    }
    assert_eq!(ps[8].vertices.len(), 5);
}

#[test]
fn each_kind_of_repair_warns_once_and_the_binary_exits_zero() {
    let dir = tempfile::tempdir().unwrap();
    let p = write_obj(
        dir.path(),
        "all.obj",
        &with_faces(
            "v 2 0 0\nv 1 0.3 1\nvn 0 0 0\nf 1 2 8\nf 1 2 8\nf 1 4 4 3\nf 1 4 9 2\nf 1 4 9 2\nf 1//1 2//1 3//1\n",
        ),
    );
    let o = twopass(&["info", p.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{err}");
    for (line, text) in [
        (17, "2 zero-area faces skipped (first here)"),
        (19, "1 face with repeated vertices: the repeats removed (first here)"),
        (20, "2 non-planar faces triangulated (first here)"),
        (
            22,
            "1 face with a zero or non-finite vertex normal: the face normal used instead (first here)",
        ),
    ] {
        let want = format!("warning: {}:{line}: {text}", p.display());
        assert_eq!(err.matches(&want).count(), 1, "`{want}` once in:\n{err}");
    }
    assert_eq!(err.matches("warning:").count(), 4, "{err}");
    let out = String::from_utf8_lossy(&o.stdout);
    // floor, light, repeats removed, 2 x 2 triangles, the normal face.
    assert!(out.contains("polygons   8"), "{out}");
}

#[test]
fn scene_files_load_obj_files_through_the_same_repairs() {
    let dir = tempfile::tempdir().unwrap();
    write_obj(dir.path(), "a.obj", &with_faces("f 1 1 2\n"));
    let t = dir.path().join("s.toml");
    std::fs::write(&t, "[[objects]]\nobj = \"a.obj\"\n").unwrap();
    let f = twopass::scene::file::load(&t).unwrap_or_else(|e| panic!("{e}"));
    let ws = warnings_with(&f.scene, "zero-area");
    assert_eq!(ws.len(), 1, "{:?}", f.scene.warnings());
    assert!(ws[0].ends_with("a.obj:14: 1 zero-area face skipped (first here)"));
    // A primitive the user wrote is not repaired: a flat polygon is an error.
    std::fs::write(
        &t,
        "[materials.w]\nkd = 0.5\n[[objects]]\nmaterial = \"w\"\npolygon = [[0, 0, 0], [1, 0, 0], [2, 0, 0]]\n",
    )
    .unwrap();
    let e = twopass::scene::file::load(&t).unwrap_err().to_string();
    assert!(e.contains("s.toml") && e.contains("degenerate"), "{e}");
}

fn twopass(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_twopass"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// `render` of `objs` fails with exit 1, a message holding every `needles`,
/// and leaves nothing in the output folder.
fn render_fails(objs: &[&Path], needles: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let cam = dir.path().join("cam.json");
    std::fs::write(
        &cam,
        r#"{"eye": [0.5, 0.5, 3], "target": [0.5, 0.5, 0], "up": [0, 1, 0], "vfov_deg": 40, "width": 8, "height": 8}"#,
    )
    .unwrap();
    let out_dir = dir.path().join("out");
    std::fs::create_dir(&out_dir).unwrap();
    let out = out_dir.join("image.exr");
    let mut args: Vec<&str> = vec!["render"];
    args.extend(objs.iter().map(|p| p.to_str().unwrap()));
    args.extend([
        "--camera",
        cam.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    let o = twopass(&args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{args:?}\n{err}");
    assert!(!err.contains("panicked"), "{err}");
    for n in needles {
        assert!(err.contains(n), "expected `{n}` in: {err}");
    }
    let left: Vec<_> = std::fs::read_dir(&out_dir).unwrap().collect();
    assert!(left.is_empty(), "left behind: {left:?}");
}

#[test]
fn what_cannot_be_repaired_is_still_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let good = write_obj(d, "good.obj", &with_faces(""));
    let cases = [
        // A non-finite coordinate on a face (and next to a repairable face).
        (
            "nan.obj",
            with_faces("f 1 1 2\nv nan 0 0\nf 1 2 8\n"),
            "nan.obj:16",
            "finite",
        ),
        (
            "huge.obj",
            with_faces("v 1e30 0 0\nf 1 2 8\n"),
            "huge.obj:15",
            "absurd",
        ),
        (
            "inf.obj",
            with_faces("v 1e39 0 0\nf 1 2 8\n"),
            "inf.obj:15",
            "finite",
        ),
        // Broken syntax, an index out of range.
        (
            "syntax.obj",
            with_faces("v 1 0 x\n"),
            "syntax.obj:14",
            "not a number",
        ),
        (
            "range.obj",
            with_faces("f 1 2 99\n"),
            "range.obj:14",
            "out of range",
        ),
        (
            "normal.obj",
            with_faces("f 1//4 2//4 3//4\n"),
            "normal.obj:14",
            "out of range",
        ),
        // Every face skipped.
        (
            "flat.obj",
            "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\nf 1 1 2\n".to_string(),
            "flat.obj:4",
            "no valid face",
        ),
        // The only light's only face is flat.
        (
            "dark.obj",
            format!("{BASE}v 0 1 2\nf 5 6 8\n"),
            "dark.obj:13",
            "emitter material `light` has no valid face",
        ),
    ];
    for (name, text, at, what) in &cases {
        let p = write_obj(d, name, text);
        render_fails(&[&good, &p], &[at, what]);
    }
    // A missing file.
    render_fails(&[&good, &d.join("nowhere.obj")], &["nowhere.obj"]);
    // The one-face case of `tests/cli.rs` still names the line and the cause.
    let p = write_obj(d, "one.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n");
    render_fails(&[&p], &["one.obj:4", "degenerate", "only face"]);
}
