//! The learning curve of `scripts/learning-curve.sh` as a PNG (docs/EVAL.md, "Learning curve"):
//! minFDE over constant velocity's on the later day against the hours of the field's own
//! recording, the generalist as it is at 0 h.
//!
//!     cargo run --example plot_curve -- OUT/curve.tsv CURVE.png [FONT.ttf] [TITLE]
//!
//! Reads the tab-separated `curve.tsv` (a header, then `budget hours windows model cv ratio
//! seconds`); the font defaults to Debian's DejaVu Sans (`fonts-dejavu-core`). The x axis is
//! log(1 + hours), so an hour and a week both show.

use std::path::Path;

use anyhow::Context;
use plotters::prelude::*;
use plotters::style::FontStyle;

const SIZE: (u32, u32) = (1000, 640);

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    anyhow::ensure!(
        (2..=4).contains(&args.len()),
        "usage: plot_curve CURVE.tsv OUT.png [FONT.ttf] [TITLE]"
    );
    let font = args
        .get(2)
        .map_or("/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf", |s| s);
    let title = args
        .get(3)
        .map_or("learning curve of a field's own recording", |s| s);
    let text = std::fs::read_to_string(&args[0]).with_context(|| args[0].clone())?;
    let mut points = Vec::new();
    for (i, line) in text.lines().enumerate().skip(1) {
        let f: Vec<&str> = line.split('\t').collect();
        let num = |k: usize| -> anyhow::Result<f64> {
            let v: f64 = f
                .get(k)
                .context("too few columns")?
                .parse()
                .with_context(|| format!("{}:{}: column {}", args[0], i + 1, k + 1))?;
            anyhow::ensure!(v.is_finite(), "{}:{}: not finite", args[0], i + 1);
            Ok(v)
        };
        points.push((num(1)?, num(5)?));
    }
    anyhow::ensure!(!points.is_empty(), "{}: no rows", args[0]);
    let bytes = std::fs::read(font).with_context(|| format!("the font {font}"))?;
    plotters::style::register_font("sans-serif", FontStyle::Normal, Box::leak(bytes.into()))
        .map_err(|_| anyhow::anyhow!("{font}: not a TrueType or OpenType font"))?;
    let x = |h: f64| (1.0 + h).ln();
    let x_max = points.iter().map(|p| x(p.0)).fold(1.0, f64::max) * 1.05;
    let y_max = points.iter().map(|p| p.1).fold(0.1, f64::max) * 1.2;
    let mut buf = vec![255u8; (SIZE.0 * SIZE.1 * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(|e| anyhow::anyhow!("{e}"))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 22))
            .margin(20)
            .x_label_area_size(50)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..x_max, 0.0..y_max)
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        let ticks: Vec<f64> = points.iter().map(|p| p.0).collect();
        chart
            .configure_mesh()
            .x_desc("hours of the field's own recording (log scale)")
            .y_desc("minFDE_5 / constant velocity's, on the later day")
            .x_labels(0)
            .label_style(("sans-serif", 16))
            .draw()
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        for h in ticks {
            chart
                .draw_series(std::iter::once(Text::new(
                    format!("{h}"),
                    (x(h), -y_max * 0.04),
                    ("sans-serif", 15),
                )))
                .map_err(|e| anyhow::anyhow!("{e}"))?;
        }
        let blue = RGBColor(31, 119, 180);
        chart
            .draw_series(LineSeries::new(
                points.iter().map(|&(h, r)| (x(h), r)),
                blue.stroke_width(3),
            ))
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        chart
            .draw_series(points.iter().map(|&(h, r)| {
                EmptyElement::at((x(h), r))
                    + Circle::new((0, 0), 5, blue.filled())
                    + Text::new(format!("{r:.3}"), (8, -18), ("sans-serif", 15))
            }))
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        root.present().map_err(|e| anyhow::anyhow!("{e}"))?;
    }
    let mut png = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut png, SIZE.0, SIZE.1);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.write_header()?.write_image_data(&buf)?;
    }
    let out = Path::new(&args[1]);
    let mut f = ascent::files::AtomicFile::create(out)?;
    std::io::Write::write_all(&mut f, &png).with_context(|| out.display().to_string())?;
    f.commit(ascent::files::Durability::Synced)?;
    eprintln!("wrote {} ({} points)", out.display(), points.len());
    Ok(())
}
