//! The surfaces file of `twopass radiation` (docs/radiation.md): TOML,
//!
//! ```toml
//! [surroundings]          # optional: all that no surface covers, black
//! temperature = 300       # K
//! [surface.A1]            # a named object of the model
//! emissivity = 0.8        # grey, diffuse, in (0, 1]
//! temperature = 1000      # K, or instead:
//! [surface.A2]
//! emissivity = 0.5
//! heat_flux = 0           # W/m2, net radiative flux leaving it
//! ```
//!
//! Every surface of the model must have a table, with an emissivity and
//! exactly one of `temperature` and `heat_flux`; unknown keys, names the
//! model lacks, emissivities outside (0, 1] and temperatures at or below
//! 0 K are errors naming the file and the line.

use std::collections::BTreeMap;
use std::path::Path;

use serde::Deserialize;
use toml::Spanned;

use super::{Condition, Problem, SurfaceSpec};
use crate::base::error::{Error, Location, Result};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileDef {
    surroundings: Option<SurroundingsDef>,
    #[serde(default)]
    surface: BTreeMap<Spanned<String>, SurfaceDef>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SurroundingsDef {
    temperature: Spanned<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SurfaceDef {
    emissivity: Spanned<f64>,
    temperature: Option<Spanned<f64>>,
    heat_flux: Option<Spanned<f64>>,
}

/// Reads the surfaces file for a model whose surfaces are `names`, in
/// their order.
pub fn load(path: &Path, names: &[String]) -> Result<Problem> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    parse(&text, path, names)
}

/// The 1-based line of a byte offset.
fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].matches('\n').count() + 1
}

/// Parses surfaces-file text (`path` names it in errors).
pub fn parse(text: &str, path: &Path, names: &[String]) -> Result<Problem> {
    let def: FileDef = toml::from_str(text).map_err(|e| {
        let at = match e.span() {
            Some(s) => Location::line(path, line_of(text, s.start)),
            None => Location::file(path),
        };
        Error::parse(at, e.message().to_string())
    })?;
    let at = |offset: usize| Location::line(path, line_of(text, offset));
    let mut errors = Vec::new();
    let positive = |v: &Spanned<f64>, what: &str, errors: &mut Vec<Error>| {
        let x = *v.get_ref();
        if !(x > 0.0 && x.is_finite()) {
            errors.push(Error::invalid(
                at(v.span().start),
                format!("{what}: temperature {x} K is not above 0"),
            ));
        }
    };
    let surroundings_temperature = def.surroundings.as_ref().map(|s| {
        positive(&s.temperature, "surroundings", &mut errors);
        *s.temperature.get_ref()
    });
    let mut specs: Vec<Option<SurfaceSpec>> = vec![None; names.len()];
    for (key, s) in &def.surface {
        let name = key.get_ref();
        let Some(i) = names.iter().position(|n| n == name) else {
            errors.push(Error::invalid(
                at(key.span().start),
                format!(
                    "surface `{name}` is not an object of the model (its objects: {})",
                    names.join(", ")
                ),
            ));
            continue;
        };
        let e = *s.emissivity.get_ref();
        if !(e > 0.0 && e <= 1.0) {
            errors.push(Error::invalid(
                at(s.emissivity.span().start),
                format!("surface {name}: emissivity {e} outside (0, 1]"),
            ));
        }
        let condition = match (&s.temperature, &s.heat_flux) {
            (Some(t), None) => {
                positive(t, &format!("surface {name}"), &mut errors);
                Condition::Temperature(*t.get_ref())
            }
            (None, Some(q)) => {
                if !q.get_ref().is_finite() {
                    errors.push(Error::invalid(
                        at(q.span().start),
                        format!("surface {name}: heat flux {} is not finite", q.get_ref()),
                    ));
                }
                Condition::HeatFlux(*q.get_ref())
            }
            (Some(t), Some(_)) => {
                errors.push(Error::invalid(
                    at(t.span().start),
                    format!("surface {name}: give `temperature` or `heat_flux`, not both"),
                ));
                continue;
            }
            (None, None) => {
                errors.push(Error::invalid(
                    at(key.span().start),
                    format!("surface {name}: needs `temperature` (K) or `heat_flux` (W/m2)"),
                ));
                continue;
            }
        };
        specs[i] = Some(SurfaceSpec {
            emissivity: e,
            condition,
        });
    }
    let missing: Vec<&str> = names
        .iter()
        .zip(&specs)
        .filter(|(_, s)| s.is_none())
        .map(|(n, _)| n.as_str())
        .filter(|n| !def.surface.keys().any(|k| k.get_ref() == n))
        .collect();
    if !missing.is_empty() {
        errors.push(Error::invalid(
            Location::file(path),
            format!(
                "no [surface.NAME] table for the model's surfaces {} (every surface needs an \
                 emissivity and a temperature or heat flux)",
                missing.join(", ")
            ),
        ));
    }
    if let Some(e) = Error::collect(errors) {
        return Err(e);
    }
    Ok(Problem {
        surfaces: specs.into_iter().flatten().collect(),
        surroundings_temperature,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names() -> Vec<String> {
        vec!["A1".to_string(), "A2".to_string()]
    }

    fn err(text: &str) -> String {
        parse(text, Path::new("s.toml"), &names())
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn reads_the_issue_example_in_the_models_order() {
        let text =
            "[surroundings]\ntemperature = 300\n[surface.A2]\nemissivity = 0.5\nheat_flux = 0\n\
                    [surface.A1]\nemissivity = 0.8\ntemperature = 1000\n";
        let p = parse(text, Path::new("s.toml"), &names()).unwrap();
        assert_eq!(p.surroundings_temperature, Some(300.0));
        assert_eq!(p.surfaces[0].condition, Condition::Temperature(1000.0));
        assert_eq!(p.surfaces[1].condition, Condition::HeatFlux(0.0));
        assert_eq!(p.surfaces[1].emissivity, 0.5);
    }

    #[test]
    fn bad_values_are_named_with_their_line() {
        let ok2 = "[surface.A2]\nemissivity = 0.5\nheat_flux = 0\n";
        let e = err(&format!(
            "[surface.A1]\nemissivity = 1.5\ntemperature = 1\n{ok2}"
        ));
        assert!(
            e.contains("s.toml:2") && e.contains("emissivity 1.5"),
            "{e}"
        );
        let e = err(&format!(
            "[surface.A1]\nemissivity = 0\ntemperature = 1\n{ok2}"
        ));
        assert!(
            e.contains("s.toml:2") && e.contains("outside (0, 1]"),
            "{e}"
        );
        let e = err(&format!(
            "[surface.A1]\nemissivity = 0.5\ntemperature = -3\n{ok2}"
        ));
        assert!(e.contains("s.toml:3") && e.contains("-3 K"), "{e}");
        let e = err(&format!(
            "[surroundings]\ntemperature = 0\n[surface.A1]\nemissivity = 0.5\ntemperature = 3\n{ok2}"
        ));
        assert!(e.contains("s.toml:2") && e.contains("surroundings"), "{e}");
        let e = err(&format!(
            "[surface.A1]\nemissivity = 0.5\ntemperature = 3\n{ok2}[surface.B7]\nemissivity = 0.5\nheat_flux = 1\n"
        ));
        assert!(
            e.contains("s.toml:7") && e.contains("`B7` is not an object"),
            "{e}"
        );
        let e = err(&format!(
            "[surface.A1]\nemissivity = 0.5\ntemperature = 3\nheat_flux = 2\n{ok2}"
        ));
        assert!(e.contains("s.toml:3") && e.contains("not both"), "{e}");
        let e = err(&format!("[surface.A1]\nemissivity = 0.5\n{ok2}"));
        assert!(e.contains("s.toml:1") && e.contains("needs"), "{e}");
        let e = err(&format!(
            "[surface.A1]\nemissivity = 0.5\ntemprature = 3\n{ok2}"
        ));
        assert!(e.contains("s.toml:3") && e.contains("temprature"), "{e}");
        let e = err(ok2);
        assert!(e.contains("s.toml:") && e.contains("A1"), "{e}");
    }
}
