//! `ascent eval`: minADE_K / minFDE_K of the model or the constant-velocity baseline over a data
//! set of scene files, with the window protocol of `docs/DATA.md`.

use std::path::PathBuf;

use anyhow::Context;
use ascent::calibration::{AtTemperature, Calibration};
use ascent::data::dataset::scene_files;
use ascent::data::windows::{for_each_window, WindowSpec};
use ascent::metrics::Protocol;
use ascent::{Config, History, Predictions};
use indicatif::{ProgressBar, ProgressStyle};

mod alerts;
mod sweep_plot;

/// A forecaster that can be scored.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Baseline {
    /// Constant velocity: the last history step's velocity, extrapolated (K = 1).
    Cv,
}

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    model: super::ModelArgs,
    /// Score a baseline instead of the model.
    #[arg(long, value_enum, conflicts_with_all = ["weights", "model"])]
    baseline: Option<Baseline>,
    #[arg(long, value_enum, default_value = "auto")]
    backend: super::Backend,
    #[arg(long, value_enum, default_value = "agent")]
    protocol: Protocol,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
    /// Keep every N-th start frame.
    #[arg(long, default_value_t = 1)]
    stride: usize,
    /// History samples (default: the weights' hist_len).
    #[arg(long)]
    hist_len: Option<usize>,
    /// Frames between history samples (default: the weights' hist_dt_s).
    #[arg(long)]
    hist_step: Option<usize>,
    /// Future steps (default: the weights' fut_len).
    #[arg(long)]
    fut_len: Option<usize>,
    /// Frames between future steps (default: the weights' fut_dt_s).
    #[arg(long)]
    fut_step: Option<usize>,
    #[command(flatten)]
    envelope: super::envelope::EnvelopeArgs,
    #[command(flatten)]
    input_args: super::input::InputArgs,
    /// Aircraft per forward pass.
    #[arg(long, default_value_t = 1024)]
    batch: usize,
    /// Also measure the mode probabilities: the reliability of the top mode, the NLL of the
    /// closest mode, and the best temperature (docs/EVAL.md).
    #[arg(long, conflicts_with = "baseline")]
    calibration: bool,
    /// Score only the N most probable of the model's K modes (1 to K): minADE_N / minFDE_N,
    /// comparable with an N-mode model (h40-k20's 5 most probable beside a K = 5 model's five).
    /// The calibration, if asked, stays over all K modes.
    #[arg(long, value_name = "N", conflicts_with = "baseline")]
    top_k: Option<usize>,
    /// Score the conflict alerts instead of the forecasts: replay the track file (an SBS-1 log,
    /// a geodetic CSV or a scene file) through `watch`'s live session and check every alert of
    /// the model, of a straight line and of a constant turn against what the recorded aircraft
    /// did next (docs/EVAL.md, "Alerts"). The probe and tier flags are `watch`'s.
    #[arg(long, conflicts_with_all = ["baseline", "calibration", "top_k", "protocol", "stride"])]
    alerts: bool,
    #[command(flatten)]
    alert: super::alert_args::AlertArgs,
    /// With --alerts: seconds between updates (0.1 to 60), as `watch --every`.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    every: f64,
    /// With --alerts: every alerted pair-update of every system to FILE, one JSON line each,
    /// with what the recording shows next (`loss_in_s`, `judged`).
    #[arg(long, value_name = "FILE", requires = "alerts")]
    alert_log: Option<PathBuf>,
    /// With --alerts: also the operating curves, losses not warned 30 s ahead against nuisance
    /// alerts per hour, as the model's look-ahead and threshold and the kinematic probes'
    /// look-ahead vary (the model's probe then runs at threshold 0.05).
    #[arg(long, requires = "alerts")]
    sweep: bool,
    /// With --sweep: also draw the operating curves into FILE, a PNG of 1600 x 800 pixels (the
    /// table's losses not warned 30 s ahead, as a share, against its nuisance per hour; every
    /// alert listed and held by the tiers side by side, the model's point as run marked).
    #[arg(long, value_name = "FILE.png", requires = "sweep")]
    sweep_plot: Option<PathBuf>,
    /// The TrueType font of --sweep-plot's text (default: the first of DejaVu Sans's and
    /// Liberation Sans's usual paths; Debian's package fonts-dejavu-core).
    #[arg(long, value_name = "FILE.ttf", requires = "sweep_plot")]
    plot_font: Option<PathBuf>,
    /// Data set folder (all *.txt scene files below it) or one track file of any format (one
    /// recording with --alerts).
    dir: PathBuf,
}

use ascent::scoring::{whole_frames as frames, Scorer, MAX_BATCH};

/// The window shape: flags over the config's values. The model only takes its own shape.
fn spec(a: &Args, config: &Config, model: bool) -> anyhow::Result<WindowSpec> {
    let s = WindowSpec {
        hist_len: a.hist_len.unwrap_or(config.hist_len),
        hist_step: a
            .hist_step
            .map_or_else(|| frames(config.hist_dt_s, "hist_dt_s"), Ok)?,
        fut_len: a.fut_len.unwrap_or(config.fut_len),
        fut_step: a
            .fut_step
            .map_or_else(|| frames(config.fut_dt_s, "fut_dt_s"), Ok)?,
        stride: a.stride,
    };
    s.validate()?;
    if model {
        let want = (
            config.hist_len,
            frames(config.hist_dt_s, "hist_dt_s")?,
            config.fut_len,
            frames(config.fut_dt_s, "fut_dt_s")?,
        );
        anyhow::ensure!(
            (s.hist_len, s.hist_step, s.fut_len, s.fut_step) == want,
            "the weights were trained for hist_len {}, hist_step {}, fut_len {}, fut_step {}; \
             the window flags ask for {}, {}, {}, {} (other shapes need other weights, or --baseline cv)",
            want.0, want.1, want.2, want.3, s.hist_len, s.hist_step, s.fut_len, s.fut_step
        );
    }
    Ok(s)
}

pub fn run(a: Args) -> anyhow::Result<()> {
    if a.alerts {
        return alerts::run(&a);
    }
    anyhow::ensure!(
        (1..=MAX_BATCH).contains(&a.batch),
        "--batch {}: it must be between 1 and {MAX_BATCH} (docs/LIMITS.md)",
        a.batch
    );
    let weights = match a.baseline {
        Some(_) => None,
        None => Some(a.model.load()?),
    };
    let config = weights
        .as_ref()
        .map_or_else(Config::default, |w| w.config.clone());
    let spec = spec(&a, &config, weights.is_some())?;
    let envelope = a.envelope.envelope()?;
    let frame = a
        .input_args
        .scene(&config.scene, weights.as_ref().map(|w| w.fields.as_slice()))?;
    let k = weights.as_ref().map_or(1, |w| w.config.modes);
    let files = scene_files(&a.dir)?;
    let bar = ProgressBar::new(files.len() as u64);
    bar.set_style(
        ProgressStyle::with_template("{spinner} [{bar:30}] {pos}/{len} files, {msg} ({eta})")
            .context("progress bar template")?
            .progress_chars("=> "),
    );
    let mut runner = match &weights {
        Some(w) => Some(super::runner::open(w, a.backend, &Default::default())?),
        None => None,
    };
    let ran = runner.as_ref().map_or("none".to_string(), |r| r.describe());
    let mut scorer = Scorer::new(spec, a.protocol, k, envelope, a.batch, a.calibration)?;
    if let Some(n) = a.top_k {
        scorer = scorer
            .top_modes(n)
            .with_context(|| format!("--top-k {n}"))?;
    }
    let scored = scorer.scored_modes();
    let mut cv = ascent::scoring::constant_velocity_for::<ascent::Error>(spec);
    let mut forward = |h: &[History]| -> ascent::Result<Predictions> {
        match &mut runner {
            Some(r) => r.predict(h),
            None => cv(h),
        }
    };
    for path in &files {
        let scene = a.input_args.read(path, &frame)?.scene;
        // Windows stream into the scorer's batch: memory stays at one file plus one batch.
        for_each_window(&scene, &spec, |w| scorer.push(w, &mut forward))?;
        bar.inc(1);
        let s = scorer.metrics.summary();
        bar.set_message(format!("{} windows, {} aircraft", s.windows, s.aircraft));
    }
    scorer.flush(&mut forward)?;
    bar.finish_and_clear();
    if scorer.outside > 0 {
        eprintln!(
            "left out {} aircraft-windows with a point outside the plausibility envelope ({} km, {:.0} to {:.0} ft, {:.0} kt; docs/LIMITS.md)",
            scorer.outside,
            envelope.radius_km,
            envelope.floor_km / ascent::geo::FT_KM,
            envelope.ceiling_km / ascent::geo::FT_KM,
            envelope.max_speed_km_s / ascent::data::envelope::KT_KM_S
        );
    }
    let s = scorer.metrics.summary();
    anyhow::ensure!(
        s.windows > 0,
        "no window of {} frames with a complete aircraft in {} file(s) under {}",
        spec.span(),
        files.len(),
        a.dir.display()
    );
    let model = match (a.baseline, &a.model.weights, a.model.model) {
        (Some(Baseline::Cv), _, _) => "constant velocity".to_string(),
        (None, Some(p), _) => p.display().to_string(),
        (None, None, Some(m)) => format!("embedded weights {}", m.name()),
        (None, None, None) => "embedded weights".to_string(),
    };
    let calibration = scorer.calibration.as_ref().and_then(Calibration::report);
    if a.json {
        let v = scorer.json(&model, &ran, files.len());
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        println!("model      {model}");
        if scored < k {
            println!(
                "protocol   {:?}, K = {scored} (the {scored} most probable of {k} modes)",
                a.protocol
            );
        } else {
            println!("protocol   {:?}, K = {k}", a.protocol);
        }
        println!(
            "data       {} files, {} windows, {} aircraft",
            files.len(),
            s.windows,
            s.aircraft
        );
        println!("minADE_{scored}   {:.4} km", s.min_ade_km);
        println!("minFDE_{scored}   {:.4} km", s.min_fde_km);
        println!("step   t (s)   error (km)");
        for (j, e) in s.per_step_km.iter().enumerate() {
            println!("{:>4} {:>7} {:>12.4}", j + 1, (j + 1) * spec.fut_step, e);
        }
        if let Some(c) = &calibration {
            println!(
                "calibration of the mode probabilities ({} aircraft-windows; closest mode = lowest ADE)",
                c.samples
            );
            println!(
                "NLL of the closest mode  {:.4} (ln K = {:.4} says nothing)",
                c.as_given.nll, c.nll_uniform
            );
            print_reliability(&c.as_given);
            println!(
                "best temperature {:.3}: NLL {:.4}, ECE {:.4} (as given: ECE {:.4})",
                c.best.temperature, c.best.nll, c.best.ece, c.as_given.ece
            );
        }
    }
    Ok(())
}

/// The reliability table: top-mode probability against how often the top mode is the closest.
fn print_reliability(t: &AtTemperature) {
    println!("  p(top mode)   samples   mean p   top is closest");
    for b in t.bins.iter().filter(|b| b.count > 0) {
        println!(
            "  {:.1} - {:.1}  {:>9}   {:>6.3}   {:>6.3}",
            b.lo, b.hi, b.count, b.mean_p, b.hit_rate
        );
    }
    println!("  ECE {:.4}", t.ece);
}
