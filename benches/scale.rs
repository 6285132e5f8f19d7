//! Growth of the preprocess with scene size: one scene family (a 12 x 4 x 8
//! hall with 8 pillars and a lamp under its ceiling, every face cut into
//! n x n cells of two triangles) at about 10k, 100k and 1M triangles,
//! rendered at the defaults through the CLI (each size its own process, so
//! its peak memory is its own). Prints each run's summary line: time of
//! every stage and peak memory.
//!
//!     cargo bench --bench scale            # 10k, 100k, 1M
//!     cargo bench --bench scale -- 10 100  # thousands of triangles

use std::fmt::Write as _;
use std::process::Command;
use std::time::Instant;

/// Quads of the hall: walls, floor and ceiling facing in, pillars facing
/// out, the lamp facing down; `(corners, material)`.
fn hall() -> Vec<([[f32; 3]; 4], &'static str)> {
    let (x, y, z) = (12.0, 4.0, 8.0);
    let mut q = vec![
        (
            [[0., 0., 0.], [0., 0., z], [x, 0., z], [x, 0., 0.]],
            "white",
        ),
        ([[0., y, 0.], [x, y, 0.], [x, y, z], [0., y, z]], "white"),
        ([[0., 0., 0.], [0., y, 0.], [0., y, z], [0., 0., z]], "red"),
        ([[x, 0., 0.], [x, 0., z], [x, y, z], [x, y, 0.]], "green"),
        (
            [[0., 0., 0.], [x, 0., 0.], [x, y, 0.], [0., y, 0.]],
            "white",
        ),
        ([[0., 0., z], [0., y, z], [x, y, z], [x, 0., z]], "white"),
        (
            [
                [5., 3.99, 3.],
                [7., 3.99, 3.],
                [7., 3.99, 5.],
                [5., 3.99, 5.],
            ],
            "lamp",
        ),
    ];
    for i in 0..4 {
        for j in 0..2 {
            let (cx, cz) = (2.0 + 2.7 * i as f32, 2.0 + 4.0 * j as f32);
            let (a, b) = (cx - 0.3, cx + 0.3);
            let (c, d) = (cz - 0.3, cz + 0.3);
            // Four sides facing out (no top or bottom: they touch).
            q.push(([[a, 0., c], [a, y, c], [b, y, c], [b, 0., c]], "white"));
            q.push(([[b, 0., d], [b, y, d], [a, y, d], [a, 0., d]], "white"));
            q.push(([[a, 0., d], [a, y, d], [a, y, c], [a, 0., c]], "white"));
            q.push(([[b, 0., c], [b, y, c], [b, y, d], [b, 0., d]], "white"));
        }
    }
    q
}

fn write_scene(dir: &std::path::Path, n: usize) -> usize {
    let mut text = String::from("mtllib m.mtl\n");
    let mut nv = 0;
    let mut tris = 0;
    let mut last = "";
    for (c, m) in hall() {
        if m != last {
            writeln!(text, "usemtl {m}").unwrap();
            last = m;
        }
        let at = |i: usize, j: usize| -> [f32; 3] {
            let (u, w) = (i as f32 / n as f32, j as f32 / n as f32);
            let mut p = [0f32; 3];
            for k in 0..3 {
                p[k] = (c[0][k] * (1.0 - u) + c[1][k] * u) * (1.0 - w)
                    + (c[3][k] * (1.0 - u) + c[2][k] * u) * w;
            }
            p
        };
        for j in 0..=n {
            for i in 0..=n {
                let p = at(i, j);
                writeln!(text, "v {} {} {}", p[0], p[1], p[2]).unwrap();
            }
        }
        let id = |i: usize, j: usize| nv + j * (n + 1) + i + 1;
        for j in 0..n {
            for i in 0..n {
                let (a, b, c2, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
                writeln!(text, "f {a} {b} {c2}\nf {a} {c2} {d}").unwrap();
                tris += 2;
            }
        }
        nv += (n + 1) * (n + 1);
    }
    std::fs::write(dir.join("hall.obj"), text).unwrap();
    std::fs::write(
        dir.join("m.mtl"),
        "newmtl white\nKd 0.7 0.7 0.7\nnewmtl red\nKd 0.6 0.1 0.1\nnewmtl green\nKd 0.1 0.5 0.1\nnewmtl lamp\nKd 0 0 0\nKe 30 30 30\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("camera.json"),
        r#"{"eye": [0.5, 1.7, 4], "target": [12, 1.5, 4], "up": [0, 1, 0], "vfov_deg": 60, "width": 256, "height": 256}"#,
    )
    .unwrap();
    tris
}

fn main() {
    let sizes: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let sizes = if sizes.is_empty() {
        vec![10, 100, 1000]
    } else {
        sizes
    };
    let faces = hall().len();
    for k in sizes {
        let n = ((k as f64 * 1000.0 / (2.0 * faces as f64)).sqrt().round() as usize).max(1);
        let dir = tempfile::tempdir().unwrap();
        let tris = write_scene(dir.path(), n);
        let t = Instant::now();
        let out = Command::new(env!("CARGO_BIN_EXE_twopass"))
            .arg("render")
            .arg(dir.path().join("hall.obj"))
            .arg("--camera")
            .arg(dir.path().join("camera.json"))
            .arg("-o")
            .arg(dir.path().join("hall.exr"))
            .output()
            .expect("the twopass binary runs");
        let summary = String::from_utf8_lossy(&out.stderr);
        let line = summary
            .lines()
            .last()
            .unwrap_or("")
            .split(": ")
            .skip(1)
            .collect::<Vec<_>>()
            .join(": ");
        println!(
            "{tris} triangles ({n} x {n} cells a face), {:.1} s wall: {line}",
            t.elapsed().as_secs_f64()
        );
    }
}
