//! Every setting has its TOML key and its command-line flag (issue 18): the
//! keys are walked from `Settings::default()` serialised; each must be known
//! to the scene-file parser and have a flag in its group's clap arguments
//! and in `twopass render --help` (the preprocess's in `solve --help` too),
//! bar the exceptions listed here.

use std::process::Command as Process;

use clap::{Args, Command, FromArgMatches};
use twopass::scene::settings::{
    HemicubeFlags, MeshFlags, RaycastFlags, RenderFlags, RenderSettings, Settings, SolverFlags,
};

/// Settings without a flag of their own, and why.
const NO_FLAG: &[(&str, &str)] = &[
    ("mesh.adaptive_min_size", "scene file only"),
    ("mesh.adaptive_max_elements", "scene file only"),
    ("hemicube.mirror_spread", "scene file only"),
    ("render.seed", "set by --seed, the hemi-cube seed's flag"),
];

/// A section's flags group as a clap command.
fn group(section: &str) -> Command {
    let c = Command::new("flags");
    match section {
        "mesh" => MeshFlags::augment_args(c),
        "hemicube" => HemicubeFlags::augment_args(c),
        "solver" => SolverFlags::augment_args(c),
        "raycast" => RaycastFlags::augment_args(c),
        "render" => RenderFlags::augment_args(c),
        _ => panic!("section [{section}] has no flags group"),
    }
}

/// `(section, key, default)` of every setting.
fn keys() -> Vec<(String, String, serde_json::Value)> {
    let v = serde_json::to_value(Settings::default()).unwrap();
    let mut out = Vec::new();
    for (section, table) in v.as_object().unwrap() {
        for (key, value) in table.as_object().expect("a section is a table") {
            out.push((section.clone(), key.clone(), value.clone()));
        }
    }
    assert!(out.len() > 20, "{out:?}");
    out
}

fn help(sub: &str) -> String {
    let o = Process::new(env!("CARGO_BIN_EXE_twopass"))
        .args([sub, "--help"])
        .output()
        .unwrap();
    assert!(o.status.success());
    String::from_utf8(o.stdout).unwrap()
}

#[test]
fn every_setting_has_a_toml_key() {
    for (section, key, value) in keys() {
        // An unset Option serialises as null; any value will do to see
        // whether the key is known (a wrong type is another error).
        let value = if value.is_null() {
            "1".to_string()
        } else {
            value.to_string()
        };
        let text = format!("[{section}]\n{key} = {value}\n");
        let result = twopass::scene::file::parse(&text, "t.toml".as_ref());
        if let Err(e) = result {
            let e = e.to_string();
            assert!(!e.contains("unknown"), "[{section}] {key}: {e}");
        }
    }
}

#[test]
fn every_setting_has_a_flag_in_render_and_the_preprocess_in_solve() {
    let (render, solve) = (help("render"), help("solve"));
    for (section, key, _) in keys() {
        let name = format!("{section}.{key}");
        let arg = group(&section)
            .get_arguments()
            .find(|a| a.get_id() == key.as_str())
            .cloned();
        if NO_FLAG.iter().any(|(k, _)| *k == name) {
            assert!(arg.is_none(), "{name} has a flag: take it off NO_FLAG");
            continue;
        }
        let arg = arg.unwrap_or_else(|| panic!("{name} has no command-line flag"));
        let long = format!("--{}", arg.get_long().expect("a long flag"));
        let shown = |h: &str| h.contains(&format!("{long} ")) || h.contains(&format!("{long}\n"));
        assert!(shown(&render), "{long} ({name}) missing from render --help");
        if section != "render" {
            assert!(shown(&solve), "{long} ({name}) missing from solve --help");
        }
    }
    let all: Vec<String> = keys().iter().map(|(s, k, _)| format!("{s}.{k}")).collect();
    for (k, _) in NO_FLAG {
        assert!(all.iter().any(|a| a == k), "NO_FLAG names no setting {k}");
    }
}

/// The flags given onto the defaults, through clap as the CLI parses them.
fn render_with(args: &[&str]) -> RenderSettings {
    let m = group("render")
        .no_binary_name(true)
        .try_get_matches_from(args)
        .unwrap();
    let mut r = RenderSettings::default();
    RenderFlags::from_arg_matches(&m).unwrap().apply(&mut r);
    r
}

#[test]
fn absent_flags_leave_settings_alone_and_special_flags_parse() {
    assert_eq!(render_with(&[]), RenderSettings::default());
    let r = render_with(&["--frustum", "7", "--no-frustum-rotation", "--spp", "16"]);
    assert_eq!((r.frustum, r.rotate_frusta, r.spp), ([7, 7], false, 16));
    assert_eq!(render_with(&["--frustum", "15,3"]).frustum, [15, 3]);
    assert!(group("render")
        .no_binary_name(true)
        .try_get_matches_from(["--no-frustum-rotation=false"])
        .is_err());
    let m = group("solver")
        .no_binary_name(true)
        .try_get_matches_from(["--preprocess", "raycast", "--ambient"])
        .unwrap();
    let mut s = Settings::default().solver;
    SolverFlags::from_arg_matches(&m).unwrap().apply(&mut s);
    assert!(s.ambient && s.method == twopass::scene::settings::Method::Raycast);
}
