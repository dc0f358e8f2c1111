//! `eval --alerts --sweep --sweep-plot FILE.png`: the operating curves of the sweep as one PNG.
//!
//! Two panels share their axes: every alert listed, and the alerts held by the tiers (advisory
//! and above), the two halves of `--sweep`'s table. In each, x is the alerted pair-updates per
//! hour followed by no loss (the table's `nuisance/h`) and y the share of the losses not warned
//! 30 s ahead (its `<30 s` over the losses); one curve per look-ahead of the model as its
//! threshold rises, and one for the straight line and one for the constant turn as their
//! look-ahead grows. The model's point as run (`--alert-within-s`, `--alert-threshold`) and the
//! main table's kinematic systems are marked and named.
//!
//! The picture is drawn into a pixel buffer and encoded in memory, then written by
//! [`ascent::files::AtomicFile`]: the file appears whole or not at all. The text needs a
//! TrueType font, read at run time (`--plot-font`, or the first of [`FONT_PATHS`]); none is
//! shipped. A point that is not finite (a recording without a loss has no share) is counted
//! and left out, never drawn.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::Context;
use ascent::alerts::replay::{Evaluation, Level, Source};
use plotters::prelude::*;
use plotters::style::FontStyle;

/// The picture's size, pixels: two panels side by side.
pub const WIDTH: u32 = 1600;
pub const HEIGHT: u32 = 800;

/// The largest font file read (DejaVu Sans is 0.7 MB; a CJK font tens of MB).
pub const MAX_FONT_BYTES: u64 = 64 << 20;

/// Where a font is looked for without `--plot-font`: Debian and Ubuntu (`fonts-dejavu-core`),
/// Fedora, Arch, Alpine, then Liberation, macOS and Windows.
pub const FONT_PATHS: [&str; 8] = [
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu-sans-fonts/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
    "/usr/share/fonts/liberation-sans/LiberationSans-Regular.ttf",
    "/System/Library/Fonts/Supplemental/Arial.ttf",
    "C:\\Windows\\Fonts\\arial.ttf",
];

/// The family name the font is registered under and the text is drawn in.
const FAMILY: &str = "sans-serif";

/// Reads the font (`flag`, or the first of [`FONT_PATHS`] that exists) and registers it for the
/// plot's text; an error names what was tried and how to get one. Called before the replay, so
/// a missing font costs nothing.
pub fn load_font(flag: Option<&Path>) -> anyhow::Result<()> {
    let path = match flag {
        Some(p) => p.to_path_buf(),
        None => FONT_PATHS
            .iter()
            .map(PathBuf::from)
            .find(|p| p.is_file())
            .ok_or_else(|| {
                anyhow::anyhow!(
                    "--sweep-plot needs a TrueType font for its text and found none at {}: install one \
                     (Debian, Ubuntu: `apt-get install fonts-dejavu-core`) or name a .ttf with --plot-font",
                    FONT_PATHS.join(", ")
                )
            })?,
    };
    let bytes =
        ascent::files::read_limited(&path, MAX_FONT_BYTES, "--plot-font").with_context(|| {
            format!(
                "--plot-font {}: the plot's font (a .ttf such as {}, Debian's fonts-dejavu-core)",
                path.display(),
                FONT_PATHS[0]
            )
        })?;
    // ab_glyph keeps the font for the process's life: the one plot of a run.
    let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
    plotters::style::register_font(FAMILY, FontStyle::Normal, bytes).map_err(|_| {
        anyhow::anyhow!(
            "--plot-font {}: not a TrueType or OpenType font",
            path.display()
        )
    })?;
    Ok(())
}

/// One line of a panel: a source (and the model's look-ahead) through the sweep's points.
#[derive(Debug, PartialEq)]
struct Curve {
    label: String,
    colour: RGBColor,
    points: Vec<(f64, f64)>,
}

/// A named point of a panel: the model as run, or one of the main table's kinematic systems.
#[derive(Debug, PartialEq)]
struct Mark {
    label: String,
    point: (f64, f64),
    model: bool,
}

/// One panel's curves and marks, and how many of their points were not finite.
#[derive(Debug, Default, PartialEq)]
struct Panel {
    curves: Vec<Curve>,
    marks: Vec<Mark>,
    skipped: usize,
}

const MODEL_COLOURS: [RGBColor; 4] = [
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(23, 190, 207),
];
const STRAIGHT_LINE: RGBColor = RGBColor(255, 127, 14);
const CONSTANT_TURN: RGBColor = RGBColor(214, 39, 40);

/// The point (nuisance per hour, share not warned 30 s ahead), or `None` when not finite.
fn point(nuisance_per_hour: f64, not_warned: usize, losses: usize) -> Option<(f64, f64)> {
    let p = (nuisance_per_hour, not_warned as f64 / losses as f64);
    (p.0.is_finite() && p.1.is_finite()).then_some(p)
}

/// The panel of `ev`'s curves with the tiers' hold (`held`) or without.
fn panel(ev: &Evaluation, held: bool) -> Panel {
    let mut p = Panel::default();
    // One curve per model look-ahead and per kinematic source, in the sweep's order; each
    // curve's source, look-ahead and the range of what varies along it, for its name.
    let mut by: BTreeMap<(usize, u64), usize> = BTreeMap::new();
    let mut ranges: Vec<(Source, f64, f64, f64)> = Vec::new();
    for c in ev.curve.iter().filter(|c| c.held == held) {
        let (order, within) = match c.source {
            Source::Model => (0, c.rule.within_s.to_bits()),
            Source::StraightLine => (1, 0),
            Source::ConstantTurn => (2, 0),
        };
        let i = *by.entry((order, within)).or_insert_with(|| {
            let colour = match c.source {
                Source::Model => MODEL_COLOURS[p.curves.len() % MODEL_COLOURS.len()],
                Source::StraightLine => STRAIGHT_LINE,
                Source::ConstantTurn => CONSTANT_TURN,
            };
            p.curves.push(Curve {
                label: String::new(),
                colour,
                points: Vec::new(),
            });
            ranges.push((c.source, c.rule.within_s, f64::INFINITY, f64::NEG_INFINITY));
            p.curves.len() - 1
        });
        // What the curve runs through: the model's threshold, a kinematic look-ahead.
        let r = &mut ranges[i];
        let v = match c.source {
            Source::Model => c.rule.threshold,
            _ => c.rule.within_s,
        };
        (r.2, r.3) = (r.2.min(v), r.3.max(v));
        match point(c.nuisance_per_hour, c.not_warned_30_s, c.losses) {
            Some(xy) => p.curves[i].points.push(xy),
            None => p.skipped += 1,
        }
    }
    for (c, &(source, within_s, lo, hi)) in p.curves.iter_mut().zip(&ranges) {
        c.label = match source {
            Source::Model => format!("model within {within_s:.0} s, threshold {lo} → {hi}"),
            s => format!("{}, {lo:.0} → {hi:.0} s", s.name()),
        };
    }
    let level = if held { Level::Advisory } else { Level::Any };
    for s in &ev.systems {
        let Some((_, sc)) = s.levels.iter().find(|(l, _)| *l == level) else {
            continue;
        };
        let model = s.system.source == Source::Model;
        let label = match model {
            true => format!(
                "model as run: within {:.0} s, threshold {}",
                s.system.rule.within_s, s.system.rule.threshold
            ),
            false => s.name.clone(),
        };
        match point(sc.nuisance_per_hour, sc.not_warned_30_s, sc.losses) {
            Some(point) => p.marks.push(Mark {
                label,
                point,
                model,
            }),
            None => p.skipped += 1,
        }
    }
    p
}

type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;

/// Draws one panel on `area`, x from 0 to `x_max`.
fn draw(area: &Area, caption: &str, p: &Panel, x_max: f64, losses: usize) -> anyhow::Result<()> {
    let decimals = match x_max {
        x if x >= 20.0 => 0,
        x if x >= 2.0 => 1,
        _ => 2,
    };
    let mut chart = ChartBuilder::on(area)
        .caption(caption, (FAMILY, 22))
        .margin(18)
        .x_label_area_size(55)
        .y_label_area_size(75)
        .build_cartesian_2d(0f64..x_max, 0f64..1.05)?;
    chart
        .configure_mesh()
        .x_desc("alerted pair-updates per hour followed by no loss (nuisance/h)")
        .y_desc(format!("losses not warned 30 s ahead (share of {losses})"))
        .x_label_formatter(&|v| format!("{v:.*}", decimals))
        .y_label_formatter(&|v| format!("{:.0} %", 100.0 * v))
        .label_style((FAMILY, 15))
        .axis_desc_style((FAMILY, 17))
        .draw()?;
    for c in p.curves.iter().filter(|c| !c.points.is_empty()) {
        let style = c.colour.stroke_width(2);
        chart.draw_series(LineSeries::new(c.points.iter().copied(), style))?;
        chart.draw_series(
            c.points
                .iter()
                .map(|&xy| Circle::new(xy, 3, c.colour.filled())),
        )?;
    }
    for m in &p.marks {
        if m.model {
            // Beside the point, on the side with room.
            let (x, y) = m.point;
            let dx = match x > 0.6 * x_max {
                true => -(m.label.chars().count() as i32 * 9) - 12,
                false => 12,
            };
            let dy = if y > 0.9 { 10 } else { -30 };
            chart.draw_series(std::iter::once(
                EmptyElement::at(m.point)
                    + Circle::new((0, 0), 9, BLACK.stroke_width(3))
                    + Text::new(m.label.clone(), (dx, dy), (FAMILY, 17)),
            ))?;
        } else {
            chart.draw_series(std::iter::once(Circle::new(
                m.point,
                7,
                BLACK.stroke_width(1),
            )))?;
        }
    }
    if p.curves.iter().all(|c| c.points.is_empty()) && p.marks.is_empty() {
        let (w, h) = area.dim_in_pixel();
        area.draw(&Text::new(
            "no point to draw (no loss of separation to share)",
            (w as i32 / 2 - 220, h as i32 / 2),
            (FAMILY, 20),
        ))?;
    }
    Ok(())
}

/// The legend's height under the panels, pixels: two rows.
const LEGEND_H: u32 = 56;

/// One legend for both panels (their curves have the same names and colours): each curve's
/// line, then the marks' rings, in rows.
fn legend(area: &Area, panels: &[Panel]) -> anyhow::Result<()> {
    let font: TextStyle = (FAMILY, 15).into();
    let mut names: Vec<(&str, RGBColor)> = Vec::new();
    for c in panels.iter().flat_map(|p| &p.curves) {
        if !names.iter().any(|(n, _)| *n == c.label) {
            names.push((&c.label, c.colour));
        }
    }
    let (width, _) = area.dim_in_pixel();
    let (mut x, mut y) = (20i32, 8i32);
    let mut place = |text: &str| -> anyhow::Result<(i32, i32)> {
        let (w, _) = area.estimate_text_size(text, &font)?;
        let w = w as i32 + 60;
        if x > 20 && x + w > width as i32 - 20 {
            (x, y) = (20, y + 26);
        }
        let at = (x, y);
        x += w;
        Ok(at)
    };
    for (name, colour) in names {
        let (x, y) = place(name)?;
        area.draw(&PathElement::new(
            vec![(x, y + 8), (x + 28, y + 8)],
            colour.stroke_width(3),
        ))?;
        area.draw(&Text::new(name, (x + 36, y), font.clone()))?;
    }
    for (text, size, width) in [
        ("the model as run", 8, 3),
        ("the main table's straight line and constant turn", 6, 1),
    ] {
        let (x, y) = place(text)?;
        area.draw(&Circle::new(
            (x + 14, y + 8),
            size,
            BLACK.stroke_width(width),
        ))?;
        area.draw(&Text::new(text, (x + 36, y), font.clone()))?;
    }
    Ok(())
}

/// The PNG of `ev`'s operating curves (`ev.curve`, from a sweep), titled with `recording`'s
/// name, and the count of points left out as not finite. The font must be loaded
/// ([`load_font`]).
pub fn png(ev: &Evaluation, recording: &Path) -> anyhow::Result<(Vec<u8>, usize)> {
    let panels = [panel(ev, false), panel(ev, true)];
    let skipped = panels.iter().map(|p| p.skipped).sum();
    let xs = panels.iter().flat_map(|p| {
        p.curves
            .iter()
            .flat_map(|c| c.points.iter().map(|xy| xy.0))
            .chain(p.marks.iter().map(|m| m.point.0))
    });
    let x_max = xs.fold(1.0f64, f64::max) * 1.1;
    let name = recording.file_name().map_or_else(
        || recording.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    );
    let title = format!(
        "operating curves of {name}: {:.2} h, {} aircraft, losses of separation: {}",
        ev.hours, ev.aircraft, ev.losses
    );
    let mut rgb = vec![0u8; WIDTH as usize * HEIGHT as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (WIDTH, HEIGHT)).into_drawing_area();
        root.fill(&WHITE)?;
        let root = root.titled(&title, (FAMILY, 26))?;
        let (body, foot) = root.split_vertically(root.dim_in_pixel().1 - LEGEND_H - 28);
        let (strip, foot) = foot.split_vertically(LEGEND_H);
        legend(&strip, &panels)?;
        let halves = body.split_evenly((1, 2));
        let captions = [
            "every alert listed",
            "held by the tiers (advisory and above)",
        ];
        for ((area, p), caption) in halves.iter().zip(&panels).zip(captions) {
            draw(area, caption, p, x_max, ev.losses)?;
        }
        let mut note = String::from(
            "a point per threshold (model) or look-ahead (straight line, constant turn); \
             ascent eval --alerts --sweep prints them as a table",
        );
        if skipped > 0 {
            note += &format!("; {skipped} points not finite, not drawn");
        }
        foot.draw(&Text::new(note, (20, 4), (FAMILY, 15)))?;
        root.present()?;
    }
    let mut out = Vec::new();
    let mut enc = ::png::Encoder::new(&mut out, WIDTH, HEIGHT);
    enc.set_color(::png::ColorType::Rgb);
    enc.set_depth(::png::BitDepth::Eight);
    let mut w = enc.write_header()?;
    w.write_image_data(&rgb)?;
    w.finish()?;
    Ok((out, skipped))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_point_without_losses_is_not_finite_and_left_out() {
        assert_eq!(point(12.0, 3, 4), Some((12.0, 0.75)));
        assert_eq!(point(12.0, 0, 0), None);
        assert_eq!(point(f64::INFINITY, 1, 4), None);
        assert_eq!(point(f64::NAN, 1, 4), None);
    }

    /// An evaluation of `losses` losses whose sweep has `points` (source, look-ahead,
    /// threshold, nuisance per hour, not warned), each listed and held alike.
    fn evaluation(losses: usize, points: &[(Source, f64, f64, f64, usize)]) -> Evaluation {
        use ascent::alerts::replay::{CurvePoint, Rule, System, SystemScore};
        let curve = points
            .iter()
            .flat_map(|&(source, within_s, threshold, nuisance, not_warned)| {
                [false, true].map(|held| CurvePoint {
                    source,
                    rule: Rule {
                        within_s,
                        threshold,
                    },
                    held,
                    losses,
                    warned_30_s: losses - not_warned,
                    not_warned_30_s: not_warned,
                    alerted_pair_updates_per_hour: nuisance,
                    nuisance_per_hour: nuisance,
                    nuisance_share: None,
                })
            })
            .collect();
        let score = ascent::alerts::score::Score {
            losses,
            not_warned_30_s: losses,
            nuisance_per_hour: 5.0,
            ..Default::default()
        };
        let model = System {
            source: Source::Model,
            rule: Rule {
                within_s: 60.0,
                threshold: 0.3,
            },
        };
        Evaluation {
            updates: 10,
            first_update_s: 0.0,
            every_s: 1.0,
            hours: 1.0,
            aircraft: 2,
            aircraft_forecast: 2,
            losses,
            inside_at_first_sight: 0,
            onsets: Vec::new(),
            systems: vec![SystemScore {
                name: "model".into(),
                system: model,
                levels: Level::ALL.iter().map(|&l| (l, score.clone())).collect(),
            }],
            curve,
            reliability: ascent::alerts::reliability::Reliability::new(60.0, &[]),
            bounded_updates: 0,
        }
    }

    #[test]
    fn panels_keep_the_sweeps_order_and_count_what_they_leave_out() {
        let ev = evaluation(
            4,
            &[
                (Source::Model, 30.0, 0.1, 20.0, 1),
                (Source::Model, 30.0, 0.5, f64::NAN, 2),
                (Source::Model, 60.0, 0.1, 30.0, 0),
                (Source::Model, 60.0, 0.5, f64::INFINITY, 3),
                (Source::StraightLine, 20.0, 0.5, 4.0, 4),
                (Source::StraightLine, 120.0, 0.5, 9.0, 3),
            ],
        );
        for held in [false, true] {
            let p = panel(&ev, held);
            let got: Vec<(&str, &[(f64, f64)])> = p
                .curves
                .iter()
                .map(|c| (c.label.as_str(), c.points.as_slice()))
                .collect();
            assert_eq!(
                got,
                [
                    (
                        "model within 30 s, threshold 0.1 → 0.5",
                        &[(20.0, 0.25)][..]
                    ),
                    ("model within 60 s, threshold 0.1 → 0.5", &[(30.0, 0.0)][..]),
                    ("straight line, 20 → 120 s", &[(4.0, 1.0), (9.0, 0.75)][..]),
                ]
            );
            assert_eq!(p.skipped, 2);
            assert_eq!(p.marks.len(), 1);
            assert!(p.marks[0].model);
            assert_eq!(p.marks[0].point, (5.0, 1.0));
        }
        // Without a loss nothing has a share: every curve empty, every point counted.
        let p = panel(&evaluation(0, &[(Source::Model, 30.0, 0.1, 20.0, 0)]), true);
        assert!(p.curves.iter().all(|c| c.points.is_empty()));
        assert!(p.marks.is_empty());
        assert_eq!(p.skipped, 2);
    }
}
