//! `viewfactors --accuracy exact` on a 100-surface room: a 5 x 4 x 3 room
//! whose faces are split into 1 m squares (94 surfaces, inward) and a
//! 1 x 1 x 0.8 box 0.1 above the floor (6 surfaces, outward), so that
//! obstruction is exercised. Prints the time (all threads) and the worst
//! row closure (rows of a closed enclosure sum to 1).
//!
//!     cargo bench --bench viewfactors

use std::fmt::Write;
use std::time::Instant;

use twopass::base::progress::Silent;
use twopass::viewfactors::{self, Accuracy, ViewFactorSettings};
use twopass::Scene;

fn quad(obj: &mut String, n: &mut usize, name: &str, c: [[f64; 3]; 4]) {
    writeln!(obj, "o {name}").unwrap();
    for v in c {
        writeln!(obj, "v {} {} {}", v[0], v[1], v[2]).unwrap();
    }
    writeln!(obj, "f {} {} {} {}", *n + 1, *n + 2, *n + 3, *n + 4).unwrap();
    *n += 4;
}

/// A rectangle on the plane `axis = at`, spanning `[a0, a1] x [b0, b1]` on
/// the other two axes (in cyclic order), facing `+axis` when `up`.
fn face(axis: usize, at: f64, a: (f64, f64), b: (f64, f64), up: bool) -> [[f64; 3]; 4] {
    let p = |u: f64, v: f64| {
        let mut r = [0.0; 3];
        r[axis] = at;
        r[(axis + 1) % 3] = u;
        r[(axis + 2) % 3] = v;
        r
    };
    let c = [p(a.0, b.0), p(a.1, b.0), p(a.1, b.1), p(a.0, b.1)];
    if up {
        c
    } else {
        [c[3], c[2], c[1], c[0]]
    }
}

fn room() -> String {
    let mut obj = String::new();
    let mut n = 0;
    let size = [5.0, 4.0, 3.0];
    for axis in 0..3 {
        let (ua, va) = ((axis + 1) % 3, (axis + 2) % 3);
        for (side, at) in [(0, 0.0), (1, size[axis])] {
            for i in 0..size[ua] as usize {
                for j in 0..size[va] as usize {
                    let (u, v) = (i as f64, j as f64);
                    let c = face(axis, at, (u, u + 1.0), (v, v + 1.0), side == 0);
                    quad(&mut obj, &mut n, &format!("w{axis}{side}_{i}_{j}"), c);
                }
            }
        }
    }
    let (lo, hi) = ([2.0, 1.5, 0.1], [3.0, 2.5, 0.9]);
    for axis in 0..3 {
        let (ua, va) = ((axis + 1) % 3, (axis + 2) % 3);
        for (side, at, up) in [(0, lo[axis], false), (1, hi[axis], true)] {
            let c = face(axis, at, (lo[ua], hi[ua]), (lo[va], hi[va]), up);
            quad(&mut obj, &mut n, &format!("box{axis}{side}"), c);
        }
    }
    obj
}

fn main() {
    let dir = std::env::temp_dir().join(format!("twopass-vf-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("room.obj");
    std::fs::write(&path, room()).unwrap();
    let scene = Scene::load_obj_files(&[path]).unwrap();
    std::fs::remove_dir_all(&dir).ok();
    let settings = ViewFactorSettings {
        accuracy: Accuracy::Exact,
        ..Default::default()
    };
    let t = Instant::now();
    let vf = viewfactors::compute(&scene, &settings, &Silent).unwrap();
    let secs = t.elapsed().as_secs_f64();
    let worst = vf
        .closure
        .iter()
        .map(|s| (s - 1.0).abs())
        .fold(0.0, f64::max);
    println!(
        "exact view factors: {} surfaces in {secs:.2} s ({} threads); worst |row sum - 1| {worst:.2e}",
        vf.surfaces.len(),
        rayon::current_num_threads()
    );
}
