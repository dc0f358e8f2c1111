//! `ascent eval --alerts`: a recording replayed through `watch`'s live session, the alerts of the
//! model and of the straight-line and constant-turn probes scored against what the recorded
//! aircraft did next (docs/EVAL.md, "Alerts").

use std::path::Path;

use anyhow::Context;
use ascent::alerts::recording::Recording;
use ascent::alerts::replay::{self, Evaluation};
use ascent::live::session::{SessionOptions, MAX_EVERY_S, MIN_EVERY_S};
use ascent::live::tracker::TrackerOptions;

use super::Args;

pub fn run(a: &Args) -> anyhow::Result<()> {
    anyhow::ensure!(
        (MIN_EVERY_S..=MAX_EVERY_S).contains(&a.every),
        "--every {}: it must be between {MIN_EVERY_S} and {MAX_EVERY_S} s",
        a.every
    );
    // Outputs never touch inputs or each other, and the plot's font is there: checked before
    // anything is opened or replayed.
    let inputs: Vec<(&str, &Path)> = [
        ("the recording", Some(a.dir.as_path())),
        ("--scene", a.input_args.scene_path()),
        ("--weights", a.model.weights.as_deref()),
        ("--plot-font", a.plot_font.as_deref()),
    ]
    .into_iter()
    .filter_map(|(f, p)| Some((f, p?)))
    .collect();
    let outputs: Vec<(&str, &Path)> = [
        ("--alert-log", a.alert_log.as_deref()),
        ("--sweep-plot", a.sweep_plot.as_deref()),
    ]
    .into_iter()
    .filter_map(|(f, p)| Some((f, p?)))
    .collect();
    ascent::files::check_outputs(&inputs, &outputs)?;
    if a.sweep_plot.is_some() {
        super::sweep_plot::load_font(a.plot_font.as_deref())?;
    }
    // Started now, so that a folder that cannot take it fails before the replay; dropped on an
    // error, it leaves nothing.
    let plot = a
        .sweep_plot
        .as_deref()
        .map(|p| {
            ascent::files::AtomicFile::create(p)
                .with_context(|| format!("--sweep-plot {}", p.display()))
        })
        .transpose()?;
    let weights = a.model.load()?;
    let config = weights.config.clone();
    let scene = a.input_args.scene(&config.scene, Some(&weights.fields))?;
    let envelope = a.envelope.envelope()?;
    let conflict = a.alert.conflict()?;
    let tiers = a.alert.tiers()?;
    // watch's tracker, within the envelope's radius.
    let defaults = TrackerOptions::default();
    let tracker = TrackerOptions {
        radius_km: defaults.radius_km.min(envelope.radius_km),
        ..defaults
    };
    let log_path = a.alert_log.as_deref();
    let rec = Recording::open(
        &a.dir,
        &scene,
        a.input_args.sbs_offset_s()?,
        tracker.radius_km,
        conflict.horizontal_km,
        conflict.vertical_km,
    )?;
    for n in &rec.notes {
        eprintln!("{n}");
    }
    let format = rec.format;
    let mut predictor = super::super::runner::open(&weights, a.backend, &Default::default())?;
    let ran = predictor.describe();
    let opts = SessionOptions {
        every_s: a.every,
        tracker,
        conflict,
        envelope,
        record_positions: false,
        tiers,
    };
    let mut log = log_path
        .map(ascent::files::AtomicFile::create)
        .transpose()?;
    let started = web_time::Instant::now();
    let ev = replay::evaluate(
        rec,
        &scene,
        &config,
        opts,
        &mut predictor,
        a.sweep,
        log.as_mut().map(|f| f as &mut dyn std::io::Write),
    )?;
    if let Some(f) = log {
        f.commit(ascent::files::Durability::Unsynced)
            .context("--alert-log")?;
    }
    let seconds = started.elapsed().as_secs_f64();
    let model = match (&a.model.weights, a.model.model) {
        (Some(p), _) => p.display().to_string(),
        (None, Some(m)) => format!("embedded weights {}", m.name()),
        (None, None) => "embedded weights h11-k5".to_string(),
    };
    if a.json {
        let v = serde_json::json!({
            "input": a.dir.display().to_string(),
            "format": format,
            "model": model,
            "backend": ran,
            "scene": scene.name,
            "every_s": a.every,
            "sep_horizontal_ft": conflict.horizontal_km / ascent::geo::FT_KM,
            "sep_vertical_ft": conflict.vertical_km / ascent::geo::FT_KM,
            "alert_threshold": conflict.threshold,
            "run_s": seconds,
            "evaluation": ev,
        });
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        print_table(&ev, &model, &ran, &scene.name, seconds);
        if a.sweep {
            print_curve(&ev);
        }
    }
    if let Some(mut f) = plot {
        use std::io::Write;
        let (png, skipped) = super::sweep_plot::png(&ev, &a.dir).context("--sweep-plot")?;
        if skipped > 0 {
            eprintln!("--sweep-plot: {skipped} points not finite (a share of no loss), not drawn");
        }
        f.write_all(&png).context("--sweep-plot")?;
        f.commit(ascent::files::Durability::Synced)
            .context("--sweep-plot")?;
    }
    Ok(())
}

fn print_table(ev: &Evaluation, model: &str, ran: &str, scene: &str, seconds: f64) {
    println!("model      {model} ({ran}), scene {scene}");
    println!(
        "recording  {:.2} h, {} updates, {} aircraft ({} forecast at some update)",
        ev.hours, ev.updates, ev.aircraft, ev.aircraft_forecast
    );
    println!(
        "losses     {} onsets of a loss of separation ({} pairs first seen already inside the volume, not counted)",
        ev.losses, ev.inside_at_first_sight
    );
    if ev.bounded_updates > 0 {
        println!(
            "warning    at {} updates the probe's bounds left pairs or alerts out",
            ev.bounded_updates
        );
    }
    println!(
        "{:<22} {:<9} {:>7} {:>7} {:>7} {:>6} {:>8} {:>10} {:>9} {:>10} {:>9}",
        "system",
        "level",
        "≥15 s",
        "≥30 s",
        "<30 s",
        "missed",
        "med lead",
        "alerts/h",
        "nuisance",
        "episodes/h",
        "nuisance"
    );
    let pct = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{:.0} %", 100.0 * v));
    for s in &ev.systems {
        for (level, sc) in &s.levels {
            println!(
                "{:<22} {:<9} {:>7} {:>7} {:>7} {:>6} {:>8} {:>10.1} {:>9} {:>10.1} {:>9}",
                s.name,
                level.name(),
                format!("{}/{}", sc.warned_15_s, sc.losses),
                format!("{}/{}", sc.warned_30_s, sc.losses),
                sc.not_warned_30_s,
                sc.missed,
                sc.lead_warned_s
                    .median
                    .map_or("-".to_string(), |m| format!("{m:.0} s")),
                sc.alerted_pair_updates_per_hour,
                pct(sc.nuisance_share),
                sc.episodes_per_hour,
                pct(sc.nuisance_episode_share),
            );
        }
    }
    let r = &ev.reliability;
    if let Some(ece) = r.ece {
        println!(
            "the model's alert probabilities (a first loss within {:.0} s) against what followed, {} pair-updates, ECE {ece:.3}:",
            r.look_ahead_s, r.samples
        );
        for b in r.bins.iter().filter(|b| b.count > 0) {
            println!(
                "  p {:.1} - {:.1}  {:>8} pair-updates   mean p {:.3}   loss followed {:.3}",
                b.lo, b.hi, b.count, b.mean_p, b.rate
            );
        }
    }
    println!(
        "(≥15 s, ≥30 s: losses warned that far ahead; <30 s: not warned 30 s ahead; alerts/h: alerted pair-updates an hour; nuisance: the share followed by no loss within the horizon; {seconds:.1} s)"
    );
}

/// The operating curves: each rule's losses not warned 30 s ahead against its nuisance rate.
fn print_curve(ev: &Evaluation) {
    println!();
    println!("operating curves (every alert listed | held by the tiers' raise rule and hold)");
    println!(
        "{:<14} {:>9} {:>9} {:>8} {:>11} {:>10} {:>8} {:>11} {:>10}",
        "source",
        "within",
        "threshold",
        "<30 s",
        "nuisance/h",
        "alerts/h",
        "<30 s",
        "nuisance/h",
        "alerts/h"
    );
    for pair in ev.curve.chunks(2) {
        let [all, held] = pair else { continue };
        println!(
            "{:<14} {:>7.0} s {:>9.2} {:>8} {:>11.1} {:>10.1} {:>8} {:>11.1} {:>10.1}",
            all.source.name(),
            all.rule.within_s,
            all.rule.threshold,
            format!("{}/{}", all.not_warned_30_s, all.losses),
            all.nuisance_per_hour,
            all.alerted_pair_updates_per_hour,
            format!("{}/{}", held.not_warned_30_s, held.losses),
            held.nuisance_per_hour,
            held.alerted_pair_updates_per_hour,
        );
    }
}
