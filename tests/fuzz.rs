//! Property-based fuzzing of every reader: the OBJ, MTL, TOML scene (with
//! its lights), camera JSON, glTF/GLB, `.tpsol`, IES LM-63, EULUMDAT,
//! sensor-point and weather (EPW, `.wea`) parsers. Each case is
//! random bytes or a valid file from the repository with random mutations
//! (truncation, deleted/duplicated/swapped lines and tokens, huge numbers,
//! NaN and infinities, deep nesting, byte flips). The property: the parser
//! returns within a time limit, without panicking, either a value or an
//! error that names the file.
//!
//! A short deterministic run is part of the test suite; a long one:
//!
//!     TWOPASS_FUZZ_CASES=100000 TWOPASS_FUZZ_SEED=7 cargo test --release --test fuzz -- --nocapture
//!
//! prints the cases tried per reader (figures in BENCHMARKS.md).

use std::path::Path;
use std::sync::mpsc;
use std::time::Duration;

use proptest::collection::vec;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use twopass::scene::{file, gltf, mtl, obj, photometry};
use twopass::{Camera, Solution};

/// Longest a single parse may take (generous: the test machines are shared).
const LIMIT: Duration = Duration::from_secs(20);

/// How the bytes of a seed file are damaged.
#[derive(Clone, Debug)]
enum Mutation {
    /// Keep this fraction (per mille) of the bytes.
    Truncate(u16),
    /// XOR one byte (position per mille) with a mask.
    Flip(u16, u8),
    DeleteLine(u16),
    DuplicateLine(u16, u8),
    SwapLines(u16, u16),
    DeleteToken(u16),
    SwapTokens(u16, u16),
    /// Replace the n-th number with an extreme one.
    Number(u16, usize),
    /// Open (and maybe close) a deep nesting of brackets at a position.
    Nest(u16, u32, bool),
    /// Insert random bytes at a position.
    Insert(u16, Vec<u8>),
}

const EXTREMES: [&str; 16] = [
    "1e300",
    "-1e300",
    "1e39",
    "NaN",
    "nan",
    "inf",
    "-inf",
    "0",
    "-0",
    "4294967296",
    "18446744073709551616",
    "99999999999999999999999999",
    "-1",
    "1e-320",
    "2147483647",
    "0.0000000000000000000000000000000000000000001",
];

fn mutation() -> impl Strategy<Value = Mutation> {
    let at = 0u16..1000;
    prop_oneof![
        at.clone().prop_map(Mutation::Truncate),
        (at.clone(), 1u8..=255).prop_map(|(a, m)| Mutation::Flip(a, m)),
        at.clone().prop_map(Mutation::DeleteLine),
        (at.clone(), 1u8..50).prop_map(|(a, n)| Mutation::DuplicateLine(a, n)),
        (at.clone(), at.clone()).prop_map(|(a, b)| Mutation::SwapLines(a, b)),
        at.clone().prop_map(Mutation::DeleteToken),
        (at.clone(), at.clone()).prop_map(|(a, b)| Mutation::SwapTokens(a, b)),
        (at.clone(), 0..EXTREMES.len()).prop_map(|(a, k)| Mutation::Number(a, k)),
        (at.clone(), 1u32..100_000, any::<bool>()).prop_map(|(a, d, c)| Mutation::Nest(a, d, c)),
        (at, vec(any::<u8>(), 1..16)).prop_map(|(a, b)| Mutation::Insert(a, b)),
    ]
}

/// `per_mille` of the way through `n` items (0 when there are none).
fn pick(per_mille: u16, n: usize) -> usize {
    (per_mille as usize * n) / 1000
}

/// Spans of maximal runs of bytes that `keep` accepts.
fn runs(b: &[u8], keep: impl Fn(u8) -> bool) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut start = None;
    for (i, &c) in b.iter().chain(std::iter::once(&b'\n')).enumerate() {
        match (start, i < b.len() && keep(c)) {
            (None, true) => start = Some(i),
            (Some(s), false) => {
                out.push((s, i));
                start = None;
            }
            _ => {}
        }
    }
    out
}

fn apply(b: &mut Vec<u8>, m: &Mutation) {
    let lines = |b: &[u8]| runs(b, |c| c != b'\n');
    let tokens = |b: &[u8]| runs(b, |c| !c.is_ascii_whitespace());
    let swap = |b: &mut Vec<u8>, spans: Vec<(usize, usize)>, i: u16, j: u16| {
        if spans.is_empty() {
            return;
        }
        let (x, y) = (spans[pick(i, spans.len())], spans[pick(j, spans.len())]);
        let (x, y) = if x.0 <= y.0 { (x, y) } else { (y, x) };
        if x == y || x.1 > y.0 {
            return;
        }
        let mut out = b[..x.0].to_vec();
        out.extend_from_slice(&b[y.0..y.1]);
        out.extend_from_slice(&b[x.1..y.0]);
        out.extend_from_slice(&b[x.0..x.1]);
        out.extend_from_slice(&b[y.1..]);
        *b = out;
    };
    match m {
        Mutation::Truncate(k) => b.truncate(pick(*k, b.len())),
        Mutation::Flip(k, mask) if !b.is_empty() => {
            let i = pick(*k, b.len());
            b[i] ^= mask;
        }
        Mutation::DeleteLine(k) => {
            let l = lines(b);
            if !l.is_empty() {
                let (s, e) = l[pick(*k, l.len())];
                b.drain(s..e);
            }
        }
        Mutation::DuplicateLine(k, n) => {
            let l = lines(b);
            if !l.is_empty() {
                let (s, e) = l[pick(*k, l.len())];
                let mut line = b[s..e].to_vec();
                line.push(b'\n');
                let copies: Vec<u8> = line.repeat(*n as usize);
                b.splice(s..s, copies);
            }
        }
        Mutation::SwapLines(i, j) => swap(b, lines(b), *i, *j),
        Mutation::DeleteToken(k) => {
            let t = tokens(b);
            if !t.is_empty() {
                let (s, e) = t[pick(*k, t.len())];
                b.drain(s..e);
            }
        }
        Mutation::SwapTokens(i, j) => swap(b, tokens(b), *i, *j),
        Mutation::Number(k, which) => {
            let nums: Vec<_> = runs(b, |c| c.is_ascii_digit() || b".-+eE".contains(&c))
                .into_iter()
                .filter(|&(s, e)| b[s..e].iter().any(u8::is_ascii_digit))
                .collect();
            if !nums.is_empty() {
                let (s, e) = nums[pick(*k, nums.len())];
                b.splice(s..e, EXTREMES[*which].bytes());
            }
        }
        Mutation::Nest(k, depth, close) => {
            let i = pick(*k, b.len());
            let (open, shut) = if depth % 2 == 0 {
                (b'[', b']')
            } else {
                (b'{', b'}')
            };
            let mut ins = vec![open; *depth as usize];
            if *close {
                ins.extend(std::iter::repeat_n(shut, *depth as usize));
            }
            b.splice(i..i, ins);
        }
        Mutation::Insert(k, bytes) => {
            let i = pick(*k, b.len());
            b.splice(i..i, bytes.iter().copied());
        }
        Mutation::Flip(..) => {}
    }
}

/// A case: a seed (by index) with mutations, or random bytes.
fn input(n_seeds: usize) -> impl Strategy<Value = (Option<usize>, Vec<Mutation>, Vec<u8>)> {
    prop_oneof![
        4 => (0..n_seeds, vec(mutation(), 1..6)).prop_map(|(s, m)| (Some(s), m, Vec::new())),
        1 => vec(any::<u8>(), 0..512).prop_map(|b| (None, Vec::new(), b)),
    ]
}

fn cases() -> u32 {
    std::env::var("TWOPASS_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(256)
}

fn runner() -> TestRunner {
    let seed: u64 = std::env::var("TWOPASS_FUZZ_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(12);
    let mut bytes = [0u8; 16];
    bytes[..8].copy_from_slice(&seed.to_le_bytes());
    bytes[8..].copy_from_slice(&(!seed).to_le_bytes());
    let config = Config {
        cases: cases(),
        failure_persistence: None,
        max_shrink_iters: 200,
        ..Config::default()
    };
    TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::XorShift, &bytes))
}

/// Runs `parse` on `bytes` on its own thread: it must return within
/// [`LIMIT`], without panicking, and an error must name one of `names`.
fn guarded(
    names: &[&str],
    bytes: Vec<u8>,
    parse: fn(Vec<u8>) -> Result<(), String>,
) -> Result<(), TestCaseError> {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(parse(bytes));
    });
    match rx.recv_timeout(LIMIT) {
        Ok(Ok(())) => Ok(()),
        Ok(Err(msg)) if names.iter().any(|n| msg.contains(n)) => Ok(()),
        Ok(Err(msg)) => Err(TestCaseError::fail(format!(
            "error names none of {names:?}: {msg}"
        ))),
        Err(mpsc::RecvTimeoutError::Timeout) => {
            Err(TestCaseError::fail("hang: over the time limit"))
        }
        Err(mpsc::RecvTimeoutError::Disconnected) => Err(TestCaseError::fail("panicked")),
    }
}

/// Fuzzes one reader over its seeds; returns the cases tried.
fn fuzz(reader: &str, names: &[&str], seeds: &[Vec<u8>], parse: fn(Vec<u8>) -> Result<(), String>) {
    // Panics are caught as failures; keep their messages off the output.
    let mut runner = runner();
    let tried = std::sync::atomic::AtomicU64::new(0);
    let result = runner.run(&input(seeds.len()), |(seed, muts, random)| {
        tried.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let bytes = match seed {
            Some(s) => {
                let mut b = seeds[s].clone();
                for m in &muts {
                    apply(&mut b, m);
                }
                b
            }
            None => random,
        };
        guarded(names, bytes, parse)
    });
    println!("fuzz {reader}: {} cases tried", tried.into_inner());
    if let Err(e) = result {
        panic!("{reader}: {e}");
    }
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

const CORNELL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/cornell-box");

fn read_all(paths: &[&str]) -> Vec<Vec<u8>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    paths
        .iter()
        .map(|p| std::fs::read(root.join(p)).unwrap())
        .collect()
}

#[test]
fn obj_reader_survives_anything() {
    let seeds = read_all(&[
        "examples/cornell-box/tall_block_white.obj",
        "examples/cornell-box/light.obj",
        "examples/daylight-room/floor.obj",
        "tests/data/repair/sibenik_slivers.obj",
        "tests/data/texture/cornell/floor_ceiling_white.obj",
    ]);
    fuzz("OBJ", &["fuzz.obj"], &seeds, |b| {
        let mtl_text = std::fs::read_to_string(Path::new(CORNELL).join("materials.mtl")).unwrap();
        obj::parse(&text(&b), Path::new("fuzz.obj"), |n| {
            mtl::parse(&mtl_text, Path::new(n))
        })
        .map(drop)
        .map_err(|e| e.to_string())
    });
}

#[test]
fn mtl_reader_survives_anything() {
    let seeds = read_all(&[
        "examples/cornell-box/materials.mtl",
        "examples/sibenik/materials.mtl",
        "examples/daylight-room/floor.mtl",
        "tests/data/texture/cornell/materials.mtl",
    ]);
    fuzz("MTL", &["fuzz.mtl"], &seeds, |b| {
        mtl::parse(&text(&b), Path::new("fuzz.mtl"))
            .map(drop)
            .map_err(|e| e.to_string())
    });
}

#[test]
fn toml_scene_reader_survives_anything() {
    let seeds = read_all(&[
        "examples/cornell-box/scene.toml",
        "examples/spheres/scene.toml",
        "examples/glass/etched.toml",
        "examples/glass-spheres/scene.toml",
        "examples/glossy-cornell/scene.toml",
        "examples/daylight-room/scene.toml",
        "tests/data/daylight/room.toml",
    ]);
    // In the Cornell folder, so that the OBJ files it names are found.
    // An error may name the scene or a file it names in that folder.
    fuzz("TOML scene", &["examples/cornell-box"], &seeds, |b| {
        file::parse(&text(&b), &Path::new(CORNELL).join("fuzz.toml"))
            .map(drop)
            .map_err(|e| e.to_string())
    });
}

#[test]
fn camera_reader_survives_anything() {
    let seeds = read_all(&["tests/data/texture/cornell/camera.json"]);
    fuzz("camera JSON", &["fuzz.json"], &seeds, |b| {
        Camera::parse(&text(&b), Path::new("fuzz.json"))
            .map(drop)
            .map_err(|e| e.to_string())
    });
}

#[test]
fn gltf_reader_survives_anything() {
    let seeds = read_all(&[
        "tests/data/gltf/cornell.gltf",
        "tests/data/gltf/features.gltf",
        "tests/data/gltf/instancing.gltf",
        "tests/data/gltf/cornell.glb",
        "tests/data/gltf/instancing.glb",
    ]);
    fuzz("glTF", &["fuzz.gltf", "tests/data/gltf"], &seeds, |b| {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/gltf");
        gltf::parse(&b, &dir.join("fuzz.gltf"))
            .map(drop)
            .map_err(|e| e.to_string())
    });
}

#[test]
fn ies_reader_survives_anything() {
    let seeds = read_all(&["tests/data/lighting/rab_dled6r8y_downlight.ies"]);
    let mut seeds = seeds;
    // A file with TILT=INCLUDE and four C planes, so those paths are fuzzed.
    seeds.push(
        b"IESNA:LM-63-1995\r\nTILT=INCLUDE\r\n1\r\n2\r\n0 90\r\n1 0.5\r\n1 1000 1 3 3 1 2 0 0 0\r\n1 1 10\r\n0 45 90\r\n0 45 90\r\n1 2 3\r\n4 5 6\r\n7 8 9\r\n"
            .to_vec(),
    );
    fuzz("IES", &["fuzz.ies"], &seeds, |b| {
        photometry::parse_ies(&b, Path::new("fuzz.ies"))
            .map(drop)
            .map_err(|e| e.to_string())
    });
}

#[test]
fn ldt_reader_survives_anything() {
    let seeds = read_all(&["tests/data/lighting/synthetic_bilateral.ldt"]);
    fuzz("LDT", &["fuzz.ldt"], &seeds, |b| {
        photometry::parse_ldt(&b, Path::new("fuzz.ldt"))
            .map(drop)
            .map_err(|e| e.to_string())
    });
}

#[test]
fn sensor_reader_survives_anything() {
    let seeds =
        vec![b"# grid\n0 0.8 0 0 1 0\n1.5 0.8 -2 0 1 0 # desk\n\n-1e3 2 3 0.1 0.9 0\n".to_vec()];
    fuzz("sensors", &["fuzz.pts"], &seeds, |b| {
        twopass::analysis::parse_points(&text(&b), Path::new("fuzz.pts"))
            .map(drop)
            .map_err(|e| e.to_string())
    });
}

/// A small solution of the Cornell box, saved, as bytes.
fn solution_bytes() -> Vec<u8> {
    let scene = file::load(&Path::new(CORNELL).join("scene.toml")).unwrap();
    let mut settings = scene.settings;
    settings.mesh.max_patch_size = Some(200.0);
    settings.mesh.max_element_size = Some(200.0);
    settings.hemicube.resolution = 16;
    let sol = Solution::compute(&scene.scene, &settings, &twopass::base::progress::Silent).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("s.tpsol");
    sol.save(&p).unwrap();
    std::fs::read(p).unwrap()
}

/// Re-signs a mutated body, so that the JSON reader behind the checksum is
/// fuzzed too.
fn resign(b: Vec<u8>) -> Vec<u8> {
    let Some(nl) = b.iter().position(|&c| c == b'\n') else {
        return b;
    };
    let body = &b[nl + 1..];
    let mut out = format!(
        "twopass-solution 3 {} fnv1a64={:016x}\n",
        body.len(),
        twopass::solution::fnv1a64(body)
    )
    .into_bytes();
    out.extend_from_slice(body);
    out
}

#[test]
fn solution_reader_survives_anything() {
    let seeds = vec![solution_bytes()];
    fuzz("tpsol", &["fuzz.tpsol"], &seeds, |b| {
        Solution::parse(&b, Path::new("fuzz.tpsol"))
            .map(drop)
            .map_err(|e| e.to_string())
    });
    // Behind the checksum: the header recomputed after each mutation.
    fuzz("tpsol (re-signed)", &["fuzz.tpsol"], &seeds, |b| {
        Solution::parse(&resign(b), Path::new("fuzz.tpsol"))
            .map(drop)
            .map_err(|e| e.to_string())
    });
}

/// Found by the fuzzer: a scene file whose objects were all deleted was
/// refused with `<input>: the scene has no polygons`, naming no file.
#[test]
fn an_empty_scene_is_refused_naming_its_file() {
    let e = file::parse("", &Path::new(CORNELL).join("empty.toml")).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("empty.toml") && !msg.contains("<input>"),
        "{msg}"
    );
}

/// Found by the fuzzer (after 103 262 cases): an image with neither a
/// `uri` nor a `bufferView`, or a `bufferView` without a `mimeType`,
/// panicked inside the gltf crate (`Image::source` unwraps them).
#[test]
fn a_gltf_image_without_a_source_is_refused() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/gltf");
    let text = std::fs::read_to_string(root.join("features.gltf")).unwrap();
    let uri = text
        .lines()
        .find(|l| l.contains("\"uri\": \"data:image"))
        .unwrap();
    let cases = [
        (text.replace(uri, ""), "neither a uri nor a bufferView"),
        (text.replace(uri, "\"bufferView\": 0"), "no mimeType"),
    ];
    for (t, why) in cases {
        let e = gltf::parse(t.as_bytes(), &root.join("fuzz.gltf")).unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("fuzz.gltf") && msg.contains(why), "{msg}");
    }
}

#[test]
fn weather_readers_survive_anything() {
    // The Chicago EPW's header and first two days (a whole year is too
    // slow to mutate thousands of times; the record checks are the same),
    // and a .wea file.
    let epw = read_all(&["tests/data/daylight/chicago_ohare_tmy3.epw"]).remove(0);
    let head: Vec<u8> = text(&epw)
        .lines()
        .take(8 + 48)
        .flat_map(|l| format!("{l}\n").into_bytes())
        .collect();
    fuzz("EPW", &["fuzz.epw"], &[head], |b| {
        twopass::scene::weather::parse_epw(&b, Path::new("fuzz.epw"))
            .map(drop)
            .map_err(|e| e.to_string())
    });
    let wea = b"place Chicago\nlatitude 41.98\nlongitude 87.92\ntime_zone 90\nsite_elevation 201.0\nweather_data_file_units 1\n3 15 11.5 942 89\n3 15 12.5 900 95\n12 31 23.5 0 0\n".to_vec();
    fuzz("wea", &["fuzz.wea"], &[wea], |b| {
        twopass::scene::weather::parse_wea(&b, Path::new("fuzz.wea"))
            .map(drop)
            .map_err(|e| e.to_string())
    });
}
