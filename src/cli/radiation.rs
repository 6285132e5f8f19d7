//! `twopass radiation`: the model's view factors, the surfaces file, the
//! net radiation method (`twopass::thermal`), and the result as JSON
//! (`{"surfaces": [...], "summary": {...}}`, plus `"gebhart"` on request)
//! or CSV, written atomically.

use std::path::Path;

use anyhow::{bail, Context, Result};
use serde::Serialize;

use twopass::thermal::{self, Exchange, Gebhart};

use super::tools::compute_view_factors;
use super::Bar;
use crate::RadiationArgs;

#[derive(Serialize)]
struct Output<'a> {
    #[serde(flatten)]
    exchange: &'a Exchange,
    #[serde(skip_serializing_if = "Option::is_none")]
    gebhart: Option<Gebhart>,
}

#[derive(Clone, Copy, PartialEq)]
enum Format {
    Json,
    Csv,
}

fn format_of(path: Option<&Path>) -> Result<Format> {
    let Some(p) = path else {
        return Ok(Format::Json);
    };
    match p
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase())
    {
        Some(e) if e == "json" => Ok(Format::Json),
        Some(e) if e == "csv" => Ok(Format::Csv),
        _ => bail!("{}: the output must end in .json or .csv", p.display()),
    }
}

pub fn radiation(a: &RadiationArgs, progress: &Bar) -> Result<()> {
    let format = format_of(a.output.as_deref())?;
    if a.gebhart && format == Format::Csv {
        bail!("--gebhart adds a matrix to the JSON output: write .json (or to standard output)");
    }
    // Read the surfaces file before the (long) view factors, so that its
    // syntax errors come at once; names are checked against the model after.
    let text = std::fs::read_to_string(&a.surfaces)
        .with_context(|| format!("cannot read {}", a.surfaces.display()))?;
    let vf = compute_view_factors(&a.inputs, &a.factors, progress)?;
    let names: Vec<String> = vf.surfaces.iter().map(|s| s.name.clone()).collect();
    let problem = thermal::surfaces_file::parse(&text, &a.surfaces, &names)?;
    let exchange = thermal::solve(&vf, &problem)
        .with_context(|| format!("solving the surfaces of {}", a.surfaces.display()))?;
    if !progress.quiet {
        for line in exchange.summary_lines() {
            eprintln!("radiation: {line}");
        }
    }
    let text = match format {
        Format::Csv => exchange.to_csv(),
        Format::Json => {
            let gebhart = if a.gebhart {
                let eps: Vec<f64> = problem.surfaces.iter().map(|s| s.emissivity).collect();
                Some(thermal::gebhart(&vf, &eps)?)
            } else {
                None
            };
            serde_json::to_string_pretty(&Output {
                exchange: &exchange,
                gebhart,
            })? + "\n"
        }
    };
    super::write_text(a.output.as_deref(), &text)
}
