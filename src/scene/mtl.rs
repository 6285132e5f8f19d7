//! MTL materials, with SPEC's extension statements (`Td`, `Tf`, `spread`,
//! `tspread`, `thin`).
//!
//! Parsed by hand, line by line, so that every error names the file and line
//! and every unknown statement is reported as a warning.
//!
//! | statement | meaning |
//! |---|---|
//! | `Kd r g b` | diffuse reflectance |
//! | `Ks r g b` | specular reflectance |
//! | `Ke r g b` | emitted radiance, front face only |
//! | `Ns n` | Phong exponent; gives the spread unless `spread` is given |
//! | `spread rad` | reflection frustum's full apex angle (0: ideal mirror) |
//! | `Td r g b` | diffuse transmittance: a two-sided translucent sheet |
//! | `Tf r g b` | specular transmittance |
//! | `Ni n` | index of refraction |
//! | `tspread rad` | transmission spread |
//! | `thin 0/1` | a thin sheet (window pane), two-sided |
//! | `illum n` | 4, 6, 7 with `Ni`: a dielectric (Fresnel) |
//! | `map_Kd [-clamp on\|off] file` | diffuse texture (PNG, JPEG; sRGB), times `Kd`; relative to the MTL; other options warn, ignored |
//! | `Ka`, `d`, `Tr`, other `map_*`, ... | accepted, ignored (other `map_*` warn) |

use std::path::Path;

use crate::base::color::Rgb;
use crate::base::error::{Error, Location, Result};
use crate::scene::material::{spread_from_ns, MapSource, Material, Pattern, TranslucencyMap};
use crate::scene::texture::{absolute, TextureMap, TextureSource, Wrap};

/// Materials of one MTL file, in file order, and warnings.
#[derive(Debug)]
pub struct MtlFile {
    pub materials: Vec<(Material, Location)>,
    pub warnings: Vec<String>,
}

pub fn load(path: &Path) -> Result<MtlFile> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    parse(&text, path)
}

/// A material being read: what its statements gave so far (spread,
/// dielectric and sidedness are resolved at its end, from several of them).
struct Pending {
    m: Material,
    at: Location,
    ns: Option<f32>,
    spread: Option<f32>,
    illum: Option<u32>,
    has_ni: bool,
}

impl Pending {
    /// A new material `name` (diffuse 0.8 until its statements say more).
    fn new(name: String, at: Location) -> Pending {
        Pending {
            m: Material {
                name,
                kd: Rgb::splat(0.8),
                ..Material::default()
            },
            at,
            ns: None,
            spread: None,
            illum: None,
            has_ni: false,
        }
    }

    /// One statement of this material (`path`: the MTL file, which map files
    /// are relative to); what is ignored is said in `warnings`.
    fn statement(
        &mut self,
        key: &str,
        args: &[&str],
        at: &Location,
        path: &Path,
        warnings: &mut Vec<String>,
    ) -> Result<()> {
        match key {
            "Kd" => self.m.kd = rgb(args, at, key)?,
            "Ks" => self.m.ks = rgb(args, at, key)?,
            "Ke" => self.m.emission = rgb(args, at, key)?,
            "Td" => self.m.td = rgb(args, at, key)?,
            "Tf" => self.m.tf = rgb(args, at, key)?,
            "Ns" => self.ns = Some(scalar(args, at, key)?),
            "spread" => self.spread = Some(scalar(args, at, key)?),
            "tspread" => self.m.tspread = scalar(args, at, key)?,
            "Ni" => {
                self.m.ior = scalar(args, at, key)?;
                self.has_ni = true;
            }
            "thin" => self.m.thin = scalar(args, at, key)? != 0.0,
            "tspread_map" => self.m.tspread_map = Some(translucency_map(args, at, path)?),
            "illum" => self.illum = Some(scalar(args, at, key)? as u32),
            "map_Kd" => {
                let (map, warning) = kd_map(args, at, path)?;
                self.m.kd_map = Some(map);
                warnings.extend(warning);
            }
            "Ka" | "d" | "Tr" | "Pr" | "Pm" | "Ps" | "Pc" | "Pcr" | "aniso" | "anisor" => {}
            k if k.starts_with("map_") || k == "bump" || k == "disp" || k == "refl" => {
                warnings.push(format!(
                    "{at}: `{k}` (texture maps) is not supported; ignored"
                ));
            }
            k => warnings.push(format!("{at}: unknown MTL statement `{k}`; ignored")),
        }
        Ok(())
    }

    /// The material, once its last statement is read.
    fn finish(self) -> (Material, Location) {
        let mut m = self.m;
        m.spread = self.spread.or(self.ns.map(spread_from_ns)).unwrap_or(0.0);
        m.dielectric = self.has_ni && matches!(self.illum, Some(4 | 6 | 7));
        m.two_sided = m.two_sided || m.thin || m.td.max_component() > 0.0;
        (m, self.at)
    }
}

/// Parses MTL text; `path` is only used in messages.
pub fn parse(text: &str, path: &Path) -> Result<MtlFile> {
    let mut out = MtlFile {
        materials: Vec::new(),
        warnings: Vec::new(),
    };
    let mut cur: Option<Pending> = None;
    let mut errors = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let at = Location::line(path, i + 1);
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let mut words = line.split_whitespace();
        let key = words.next().unwrap_or("");
        let args: Vec<&str> = words.collect();
        if key == "newmtl" {
            if let Some(p) = cur.take() {
                out.materials.push(p.finish());
            }
            let name = args.join(" ");
            if name.is_empty() {
                errors.push(Error::parse(at, "`newmtl` needs a name"));
                continue;
            }
            cur = Some(Pending::new(name, at));
            continue;
        }
        let Some(p) = cur.as_mut() else {
            errors.push(Error::parse(at, format!("`{key}` before any `newmtl`")));
            continue;
        };
        if let Err(e) = p.statement(key, &args, &at, path, &mut out.warnings) {
            errors.push(e);
        }
    }
    if let Some(p) = cur.take() {
        out.materials.push(p.finish());
    }
    for (m, at) in &out.materials {
        for problem in m.problems() {
            errors.push(Error::invalid(at.clone(), problem));
        }
    }
    match Error::collect(errors) {
        Some(e) => Err(e),
        None => Ok(out),
    }
}

/// Options of `map_Kd` other than `-clamp`, with how many arguments each
/// takes at most (numbers, or one word): accepted and ignored.
const IGNORED_MAP_OPTIONS: [(&str, usize); 11] = [
    ("-blendu", 1),
    ("-blendv", 1),
    ("-bm", 1),
    ("-boost", 1),
    ("-cc", 1),
    ("-imfchan", 1),
    ("-mm", 2),
    ("-o", 3),
    ("-s", 3),
    ("-t", 3),
    ("-texres", 1),
];

/// `map_Kd [options] file`: the texture loaded (the file relative to the
/// MTL file; a missing or unreadable one is an error naming it and this
/// line), and a warning if options were ignored.
fn kd_map(args: &[&str], at: &Location, path: &Path) -> Result<(TextureMap, Option<String>)> {
    let mut wrap = Wrap::Repeat;
    let mut ignored = Vec::new();
    let mut i = 0;
    while i < args.len() && args[i].starts_with('-') && i + 1 < args.len() {
        let opt = args[i];
        if opt == "-clamp" {
            wrap = match args[i + 1] {
                "on" => Wrap::Clamp,
                "off" => Wrap::Repeat,
                v => {
                    return Err(Error::parse(
                        at.clone(),
                        format!("`map_Kd -clamp` takes on or off, got `{v}`"),
                    ))
                }
            };
            i += 2;
            continue;
        }
        let Some(&(_, max)) = IGNORED_MAP_OPTIONS.iter().find(|(o, _)| *o == opt) else {
            return Err(Error::parse(
                at.clone(),
                format!("unknown `map_Kd` option `{opt}`"),
            ));
        };
        ignored.push(opt);
        i += 1;
        let mut taken = 0;
        // Take its arguments; numbers only after the first (the last word
        // is the file name).
        while taken < max && i + 1 < args.len() && (taken == 0 || args[i].parse::<f32>().is_ok()) {
            i += 1;
            taken += 1;
        }
    }
    if i >= args.len() {
        return Err(Error::parse(at.clone(), "`map_Kd` needs a file name"));
    }
    let file = args[i..].join(" ");
    let full = absolute(&path.parent().unwrap_or(Path::new("")).join(&file));
    let map = TextureMap::load(TextureSource::File(full.clone()), [wrap; 2]).map_err(|e| {
        let why = match e {
            Error::Io { source, .. } => source.to_string(),
            Error::Invalid { message, .. } => message,
            other => other.to_string(),
        };
        Error::invalid(
            at.clone(),
            format!(
                "`map_Kd`: cannot read the texture {}: {why}",
                full.display()
            ),
        )
    })?;
    let warning = (!ignored.is_empty()).then(|| {
        format!(
            "{at}: `map_Kd` option(s) {} not supported; ignored",
            ignored.join(", ")
        )
    });
    Ok((map, warning))
}

/// `tspread_map <file | pattern:NAME> <spread at black> <spread at white>
/// [tile size]`; a file is relative to the MTL file.
fn translucency_map(args: &[&str], at: &Location, path: &Path) -> Result<TranslucencyMap> {
    if !(3..=4).contains(&args.len()) {
        return Err(Error::parse(
            at.clone(),
            "`tspread_map` needs <file.png | pattern:rings | pattern:checker> <black spread> <white spread> [tile size]",
        ));
    }
    let source = match args[0].strip_prefix("pattern:") {
        Some(name) => MapSource::Pattern(Pattern::from_name(name).ok_or_else(|| {
            Error::parse(
                at.clone(),
                format!("unknown pattern `{name}` (rings, checker)"),
            )
        })?),
        None => MapSource::File(absolute(
            &path.parent().unwrap_or(Path::new("")).join(args[0]),
        )),
    };
    let nums = numbers(&args[1..], at, "tspread_map")?;
    Ok(TranslucencyMap {
        source,
        black: nums[0],
        white: nums[1],
        tile: nums.get(2).copied().unwrap_or(1.0),
    })
}

fn numbers(args: &[&str], at: &Location, key: &str) -> Result<Vec<f32>> {
    args.iter()
        .map(|a| {
            a.parse::<f32>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    Error::parse(at.clone(), format!("`{key}`: `{a}` is not a finite number"))
                })
        })
        .collect()
}

fn rgb(args: &[&str], at: &Location, key: &str) -> Result<Rgb> {
    if args.first() == Some(&"spectral") || args.first() == Some(&"xyz") {
        return Err(Error::parse(
            at.clone(),
            format!("`{key}`: only linear RGB colours are supported"),
        ));
    }
    let v = numbers(args, at, key)?;
    match v.len() {
        1 => Ok(Rgb::splat(v[0])),
        3 => Ok(Rgb::new(v[0], v[1], v[2])),
        n => Err(Error::parse(
            at.clone(),
            format!("`{key}` takes 1 or 3 numbers, got {n}"),
        )),
    }
}

fn scalar(args: &[&str], at: &Location, key: &str) -> Result<f32> {
    let v = numbers(args, at, key)?;
    if v.len() != 1 {
        return Err(Error::parse(
            at.clone(),
            format!("`{key}` takes one number, got {}", v.len()),
        ));
    }
    Ok(v[0])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(text: &str) -> Result<MtlFile> {
        parse(text, Path::new("m.mtl"))
    }

    #[test]
    fn reads_the_cornell_materials_and_extensions() {
        let f = p("newmtl light\nKd 0 0 0\nKe 17 12 4\nillum 1\n\nnewmtl glass\nKd 0 0 0\nKs 1 1 1\nTf 1 1 1\nNi 1.5\nillum 7\n\
                   newmtl sheet\nKd 0.3 0.3 0.3\nTd 0.5 0.5 0.5\nnewmtl gloss\nKd 0.5 0.5 0.5\nKs 0.3 0.3 0.3\nNs 50\n")
        .unwrap();
        let m: Vec<_> = f.materials.iter().map(|(m, _)| m).collect();
        assert_eq!(m[0].emission, Rgb::new(17.0, 12.0, 4.0));
        assert!(m[1].dielectric && (m[1].ior - 1.5).abs() < 1e-6);
        assert!(m[2].two_sided && !m[0].two_sided);
        assert!((m[3].spread - spread_from_ns(50.0)).abs() < 1e-6);
    }

    #[test]
    fn errors_name_the_line() {
        let e = p("newmtl a\nKd 0.5 x 0.5\n").err().unwrap().to_string();
        assert!(e.contains("m.mtl:2"), "{e}");
        let e = p("newmtl a\nKd 1.5 0.5 0.5\n").err().unwrap().to_string();
        assert!(e.contains("m.mtl:1") && e.contains("[0, 1]"), "{e}");
        let e = p("newmtl a\nKd 0.6 0.6 0.6\nKs 0.6 0.6 0.6\n")
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("exceeds 1"), "{e}");
        let e = p("Kd 1 1 1\n").err().unwrap().to_string();
        assert!(e.contains("before any"), "{e}");
        let e = p("newmtl a\nKd 0.1 0.2\n").err().unwrap().to_string();
        assert!(e.contains("1 or 3"), "{e}");
    }

    #[test]
    fn unknown_statements_warn_but_load() {
        let f = p("newmtl a\nKd 0.5 0.5 0.5\nfoo 1\nmap_Ks tex.png\n").unwrap();
        assert_eq!(f.warnings.len(), 2);
        assert!(f.warnings[0].contains("m.mtl:3"));
    }

    #[test]
    fn map_kd_reads_clamp_and_warns_once_for_other_options() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/texture/half");
        let path = dir.join("m.mtl");
        let f = parse(
            "newmtl a\nmap_Kd -s 2 2 1 -bm 0.5 -clamp off half.png\nnewmtl b\nmap_Kd -clamp on half.png\n",
            &path,
        )
        .unwrap();
        let wrap = |i: usize| f.materials[i].0.kd_map.as_ref().unwrap().wrap;
        assert_eq!(wrap(0), [Wrap::Repeat; 2]);
        assert_eq!(wrap(1), [Wrap::Clamp; 2]);
        assert_eq!(f.warnings.len(), 1, "{:?}", f.warnings);
        assert!(f.warnings[0].contains("m.mtl:2") && f.warnings[0].contains("-s, -bm"));
        let e = parse("newmtl a\nmap_Kd -clamp maybe half.png\n", &path)
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("m.mtl:2") && e.contains("on or off"), "{e}");
        let e = parse("newmtl a\nmap_Kd -q 1 half.png\n", &path)
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("unknown `map_Kd` option `-q`"), "{e}");
    }
}
