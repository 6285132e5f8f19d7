//! The time-to-quality plot: reads the CSV that `cargo bench --bench
//! quality` writes (method, setting, seconds, error %) and draws error
//! against wall time, both on log axes, one line per method.
//!
//!     cargo run --release --manifest-path bench/plot/Cargo.toml -- \
//!         target/quality.csv docs/images/quality.png
//!
//! Labels need a TrueType font: the first of a few usual DejaVu/Liberation
//! paths, or the file named by `TWOPASS_PLOT_FONT`.

use std::error::Error;

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{register_font, FontStyle};

const FONTS: &[&str] = &[
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
    "/Library/Fonts/Arial.ttf",
    "C:\\Windows\\Fonts\\arial.ttf",
];

fn main() -> Result<(), Box<dyn Error>> {
    let args: Vec<String> = std::env::args().collect();
    if args.len() != 3 {
        return Err("usage: twopass-plot QUALITY.csv OUT.png".into());
    }
    let text = std::fs::read_to_string(&args[1]).map_err(|e| format!("{}: {e}", args[1]))?;
    let mut series: Vec<(String, Vec<(f64, f64, String)>)> = Vec::new();
    for (i, line) in text.lines().enumerate().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != 4 {
            return Err(format!(
                "{}:{}: expected method,setting,seconds,error",
                args[1],
                i + 1
            )
            .into());
        }
        let secs: f64 = f[2]
            .parse()
            .map_err(|e| format!("{}:{}: {e}", args[1], i + 1))?;
        let err: f64 = f[3]
            .parse()
            .map_err(|e| format!("{}:{}: {e}", args[1], i + 1))?;
        match series.iter_mut().find(|(m, _)| m == f[0]) {
            Some((_, v)) => v.push((secs, err, f[1].to_string())),
            None => series.push((f[0].to_string(), vec![(secs, err, f[1].to_string())])),
        }
    }
    let font = std::env::var("TWOPASS_PLOT_FONT")
        .ok()
        .into_iter()
        .chain(FONTS.iter().map(|s| s.to_string()))
        .find_map(|p| std::fs::read(p).ok())
        .ok_or("no TrueType font found (set TWOPASS_PLOT_FONT)")?;
    register_font(
        "sans-serif",
        FontStyle::Normal,
        Box::leak(font.into_boxed_slice()),
    )
    .map_err(|_| "the font does not load")?;

    let all = series.iter().flat_map(|(_, v)| v.iter());
    let (mut t0, mut t1, mut e0, mut e1) = (f64::MAX, 0f64, f64::MAX, 0f64);
    for (t, e, _) in all {
        t0 = t0.min(*t);
        t1 = t1.max(*t);
        e0 = e0.min(*e);
        e1 = e1.max(*e);
    }
    let root = BitMapBackend::new(&args[2], (900, 600)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "Cornell box: error against wall time (2 cores)",
            ("sans-serif", 24),
        )
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d(
            (t0 * 0.7..t1 * 3.0).log_scale(),
            (e0 * 0.7..e1 * 1.4).log_scale(),
        )?;
    // plotters 0.3's log-scale key points repeat values where the range
    // crosses a decade (two "10.0" labels and a band of grid lines on the
    // error axis): draw the error axis's ticks here, at 1, 2, 3, 5 and 7
    // times each power of ten inside the range, each labelled once.
    let (y0, y1) = (e0 * 0.7, e1 * 1.4);
    chart
        .configure_mesh()
        .x_desc("wall time, s (scene load to image)")
        .y_desc("clamped relative RMSE, %")
        .y_labels(0)
        .y_label_formatter(&|_| String::new())
        .disable_y_mesh()
        .label_style(("sans-serif", 16))
        .draw()?;
    let (x0, x1) = (t0 * 0.7, t1 * 3.0);
    for v in log_ticks(y0, y1) {
        let major = (v.log10() - v.log10().round()).abs() < 1e-9;
        let grey = if major {
            BLACK.mix(0.25)
        } else {
            BLACK.mix(0.08)
        };
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(x0, v), (x1, v)],
            grey,
        )))?;
        let (px, py) = chart.backend_coord(&(x0, v));
        let style = TextStyle::from(("sans-serif", 16).into_font())
            .pos(Pos::new(HPos::Right, VPos::Center));
        root.draw(&Text::new(tick_label(v), (px - 6, py), style))?;
    }
    let colours = [
        RGBColor(200, 60, 30),
        RGBColor(30, 90, 200),
        RGBColor(40, 150, 60),
    ];
    for (k, (method, points)) in series.iter().enumerate() {
        let c = colours[k % colours.len()];
        let xy: Vec<(f64, f64)> = points.iter().map(|(t, e, _)| (*t, *e)).collect();
        chart
            .draw_series(LineSeries::new(xy.clone(), c.stroke_width(2)))?
            .label(method.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
        chart.draw_series(xy.iter().map(|&p| Circle::new(p, 4, c.filled())))?;
        chart.draw_series(points.iter().map(|(t, e, name)| {
            Text::new(
                name.clone(),
                (*t * 1.06, *e * 1.04),
                ("sans-serif", 13).into_font().color(&c),
            )
        }))?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .border_style(BLACK)
        .background_style(WHITE.mix(0.9))
        .label_font(("sans-serif", 16))
        .draw()?;
    root.present()?;
    println!("wrote {}", args[2]);
    Ok(())
}

/// 1, 2, 3, 5 and 7 times the powers of ten inside `lo..=hi`.
fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    let mut out = Vec::new();
    let mut decade = 10f64.powi(lo.log10().floor() as i32);
    while decade <= hi {
        for m in [1.0, 2.0, 3.0, 5.0, 7.0] {
            let v = m * decade;
            if (lo..=hi).contains(&v) {
                out.push(v);
            }
        }
        decade *= 10.0;
    }
    out
}

/// A tick's label: as many decimals as a value below 1 needs, none above.
fn tick_label(v: f64) -> String {
    if v >= 1.0 {
        format!("{v:.0}")
    } else {
        let d = (-v.log10()).ceil() as usize;
        format!("{v:.d$}")
    }
}
