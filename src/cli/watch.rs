//! `ascent watch`: forecasts and conflict alerts every `--every` seconds from a live ADS-B feed
//! (SBS-1 over TCP, a recorded SBS-1 log, or a polled aircraft.json). See docs/LIVE.md.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::Context;

use ascent::data::time::parse_offset;
use ascent::geo::Projection;
use ascent::live::feed::{self, AircraftJson, Feed, SbsFile, SbsTcp, Speed, State};
use ascent::live::session::{Session, SessionOptions, MAX_EVERY_S, MIN_EVERY_S};
use ascent::live::tracker::TrackerOptions;
use ascent::output::geojson::MapAircraft;
use ascent::output::{self as out};

use super::watch_fields;
use super::watch_status::{Stages, Status};

#[derive(clap::Args, Debug)]
#[command(group(clap::ArgGroup::new("input").required(true).args(["sbs", "sbs_file", "aircraft_json"])))]
pub struct Args {
    /// SBS-1 TCP stream of a receiver, HOST:PORT (dump1090 and readsb serve it on port 30003).
    #[arg(long)]
    sbs: Option<String>,
    /// A recorded SBS-1 log, replayed at its own timestamps.
    #[arg(long)]
    sbs_file: Option<PathBuf>,
    /// dump1090's or readsb's aircraft.json, read every update.
    #[arg(long)]
    aircraft_json: Option<PathBuf>,
    /// Replay speed of --sbs-file: N seconds of log per second (0.01 to 1e6), or `max`.
    #[arg(long, default_value = "1", allow_hyphen_values = true)]
    speed: String,
    /// Time zone of the SBS-1 date and time fields: UTC, or a fixed offset like +02:00.
    #[arg(long, default_value = "UTC", allow_hyphen_values = true)]
    sbs_timezone: String,
    /// Scene definition (JSON) to project onto; default: the scene of the weights.
    #[arg(long, conflicts_with_all = ["fields", "icao"])]
    scene: Option<PathBuf>,
    /// Many fields: a folder of field files (scene files as `ascent scene` writes them, each
    /// may name its "weights" and "radius_km"); each aircraft belongs to its nearest field.
    /// Files added, changed or removed take effect within --fields-poll-s.
    #[arg(long, value_name = "DIR", conflicts_with = "icao")]
    fields: Option<PathBuf>,
    /// Many fields by ICAO code, comma-separated (KBTP,KAGC,...), each on its longest runway in
    /// the runway database, all with the watch's model.
    #[arg(long, value_name = "CODES")]
    icao: Option<String>,
    /// An aircraft changes field once another field is this much nearer, km (0 to 50).
    #[arg(long, default_value_t = ascent::region::DEFAULT_HYSTERESIS_KM, allow_negative_numbers = true)]
    field_hysteresis_km: f64,
    /// Seconds between two looks at the --fields folder (0.1 to 3600).
    #[arg(long, default_value_t = super::watch_fields::POLL_S, allow_negative_numbers = true, requires = "fields")]
    fields_poll_s: f64,
    #[command(flatten)]
    model: super::ModelArgs,
    /// Seconds between two looks at the --weights file and the weights that --fields files
    /// name, each read again, between updates, when it was replaced (an atomic rename), and all
    /// of them on SIGHUP (0.1 to 3600).
    #[arg(long, default_value_t = super::watch_fields::POLL_S, allow_negative_numbers = true)]
    weights_poll_s: f64,
    #[arg(long, value_enum, default_value = "auto")]
    backend: super::Backend,
    /// Seconds between updates (0.1 to 60).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    every: f64,
    /// Stop after this many updates, 1 to 1e9 (default: until the feed ends or forever).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=MAX_UPDATES))]
    updates: Option<u64>,
    /// One JSON object per update to FILE, or `-` for standard output.
    #[arg(long)]
    out_jsonl: Option<String>,
    /// A GeoJSON FeatureCollection, rewritten atomically every update.
    #[arg(long)]
    out_geojson: Option<PathBuf>,
    /// The pilot's own aircraft, its ICAO address in hex (a0beef): never sent as traffic; the
    /// alerts for the pilot are its conflicts.
    #[arg(long, value_name = "HEX")]
    ownship: Option<String>,
    /// Send GDL90 over UDP to HOST:PORT each update (an EFB listens on 4000); repeatable, at
    /// most 16.
    #[arg(long, value_name = "HOST:PORT")]
    gdl90: Vec<String>,
    /// Also send GDL90 to every EFB that announces itself as ForeFlight does (a JSON broadcast
    /// on UDP 63093 naming its port); ADDR:PORT to listen elsewhere (at most 16 EFBs).
    #[arg(long, value_name = "ADDR:PORT", num_args = 0..=1, default_missing_value = "0.0.0.0:63093")]
    gdl90_discover: Option<String>,
    /// Serve FLARM's NMEA data port on ADDR:PORT (TCP, several clients; XCSoar and SkyDemon
    /// connect to port 2000). Needs --ownship.
    #[arg(long, value_name = "ADDR:PORT")]
    flarm_listen: Option<String>,
    /// Serve the live map on ADDR:PORT (http://ADDR:PORT/; also /aircraft.json, dump1090's
    /// schema with the forecasts, and /forecast.geojson).
    #[arg(long, value_name = "ADDR:PORT")]
    http: Option<String>,
    /// Map tiles under the live map: a URL template like https://HOST/{z}/{x}/{y}.png (the
    /// map needs none).
    #[arg(long, value_name = "URL", requires = "http")]
    tiles: Option<String>,
    /// Record the airborne positions tracked as geodetic CSV for scripts/new-airport.sh:
    /// BASE.csv names the files, one per UTC day (BASE-YYYY-MM-DD.csv, .1.csv, ...).
    #[arg(long, value_name = "BASE.csv")]
    record: Option<PathBuf>,
    /// Size of one recording file at most, MB (1 to 100,000).
    #[arg(long, default_value_t = 100)]
    record_file_mb: u64,
    /// All recording files together at most, MB (twice --record-file-mb to 1e7): the oldest
    /// are removed.
    #[arg(long, default_value_t = 2000)]
    record_total_mb: u64,
    /// Ignore positions farther than this from the scene origin, km.
    #[arg(long, default_value_t = TrackerOptions::default().radius_km, allow_negative_numbers = true)]
    radius_km: f64,
    /// A longer silence between two positions restarts a track, s.
    #[arg(long, default_value_t = TrackerOptions::default().max_gap_s, allow_negative_numbers = true)]
    max_gap_s: f64,
    /// Drop aircraft not heard for this long, s.
    #[arg(long, default_value_t = TrackerOptions::default().drop_after_s, allow_negative_numbers = true)]
    drop_after_s: f64,
    /// The most aircraft tracked at once, 1 to 100,000 (default 5,000; 25,000 for a region's
    /// watch): each costs its share of the forward pass, so this bounds an update whatever the
    /// feed sends.
    #[arg(long, value_name = "N")]
    max_tracked: Option<usize>,
    /// Predict an aircraft only if its last position is at most this old, s.
    #[arg(long, default_value_t = TrackerOptions::default().max_stale_s, allow_negative_numbers = true)]
    max_stale_s: f64,
    #[command(flatten)]
    alert: super::alert_args::AlertArgs,
}

/// Where each update goes.
struct Outputs {
    jsonl: Option<Box<dyn Write>>,
    geojson: Option<PathBuf>,
}

/// ALERT lines on stderr per update (the rest are counted on one line).
const MAX_ALERT_LINES: usize = 20;

/// `--speed` bounds: slower than a hundredth of real time is a stalled replay, faster than a
/// million times is `max` (docs/LIMITS.md).
const MIN_SPEED: f64 = 0.01;
const MAX_SPEED: f64 = 1e6;
/// The default tracker capacity of a region's watch: 20,000 aircraft over hundreds of fields
/// with room to spare (docs/SCALE.md).
const REGION_MAX_TRACKED: usize = 25_000;
/// `--updates` at most: a billion updates is 30 years at one a second (docs/LIMITS.md).
const MAX_UPDATES: u64 = 1_000_000_000;

pub fn run(a: Args) -> anyhow::Result<()> {
    anyhow::ensure!(
        (MIN_EVERY_S..=MAX_EVERY_S).contains(&a.every),
        "--every {}: it must be between {MIN_EVERY_S} and {MAX_EVERY_S} s",
        a.every
    );
    let offset_s = parse_offset(&a.sbs_timezone).with_context(|| {
        format!(
            "--sbs-timezone `{}`: use UTC or an offset like +02:00",
            a.sbs_timezone
        )
    })?;
    let speed = match a.speed.as_str() {
        "max" => Speed::Max,
        s => match s.parse::<f64>() {
            Ok(n) if (MIN_SPEED..=MAX_SPEED).contains(&n) => Speed::Times(n),
            _ => anyhow::bail!(
                "--speed `{s}`: a number of times real time ({MIN_SPEED} to {MAX_SPEED:e}) or `max`"
            ),
        },
    };
    // Outputs never touch inputs or each other: checked before anything is opened.
    let jsonl_path = a.out_jsonl.as_deref().filter(|p| *p != "-").map(Path::new);
    let inputs: Vec<(&str, &Path)> = [
        ("--sbs-file", a.sbs_file.as_deref()),
        ("--aircraft-json", a.aircraft_json.as_deref()),
        ("--scene", a.scene.as_deref()),
        ("--fields", a.fields.as_deref()),
        ("--weights", a.model.weights.as_deref()),
    ]
    .into_iter()
    .filter_map(|(f, p)| Some((f, p?)))
    .collect();
    let outputs: Vec<(&str, &Path)> = [
        ("--out-jsonl", jsonl_path),
        ("--out-geojson", a.out_geojson.as_deref()),
        ("--record", a.record.as_deref()),
    ]
    .into_iter()
    .filter_map(|(f, p)| Some((f, p?)))
    .collect();
    ascent::files::check_outputs(&inputs, &outputs)?;
    let tiers = a.alert.tiers()?;
    if let Some(t) = &a.tiles {
        super::live_map::check_tiles(t)?;
    }
    let mut cockpit = super::cockpit::Cockpit::new(
        a.ownship.as_deref(),
        &a.gdl90,
        a.gdl90_discover.as_deref(),
        a.flarm_listen.as_deref(),
    )?;
    // Checked now; it creates its first file with its first rows.
    let mut recorder = match &a.record {
        Some(base) => {
            use ascent::output::record::{RecordLimits, Recorder};
            let limits = RecordLimits::from_mb(a.record_file_mb, a.record_total_mb)?;
            Some(Recorder::new(base, limits)?)
        }
        None => None,
    };
    let (weights, info) = super::watch_model::load(&a.model)?;
    let mut model_status = super::watch_model::ModelStatus::new(info);
    let mut reloader =
        super::watch_model::Reloader::new(a.model.weights.as_deref(), a.weights_poll_s)?;
    let config = weights.config.clone();
    let source = match (&a.fields, &a.icao) {
        (Some(d), _) => Some(watch_fields::Source::Dir(d.clone())),
        (_, Some(c)) => Some(watch_fields::Source::Codes(c.clone())),
        _ => None,
    };
    // Read before anything is opened: a bad field file is a start-up error.
    let specs = source.as_ref().map(watch_fields::read).transpose()?;
    let scene = match &a.scene {
        Some(p) => {
            let s = ascent::data::scene_json::read(p)?;
            if let Some(w) = ascent::weights::fields::mismatch(&s, &config.scene, &weights.fields) {
                eprintln!("warning: {w}");
            }
            s
        }
        None => config.scene.clone(),
    };
    let tracker_opts = TrackerOptions {
        radius_km: a.radius_km,
        max_gap_s: a.max_gap_s,
        drop_after_s: a.drop_after_s,
        max_stale_s: a.max_stale_s,
        max_tracked: a
            .max_tracked
            .unwrap_or(if a.fields.is_some() || a.icao.is_some() {
                REGION_MAX_TRACKED
            } else {
                TrackerOptions::default().max_tracked
            }),
    };
    let conflict = a.alert.conflict()?;
    // Checked before the feed is opened (Session::start checks them again).
    tracker_opts.validate()?;
    let envelope = ascent::data::Envelope {
        radius_km: a.radius_km.max(ascent::data::Envelope::default().radius_km),
        ..Default::default()
    };
    let feed: Box<dyn Feed> = match (&a.sbs, &a.sbs_file, &a.aircraft_json) {
        (Some(addr), _, _) => {
            feed::check_address(addr).map_err(|e| anyhow::anyhow!("--sbs {e}"))?;
            Box::new(SbsTcp::new(addr.clone(), offset_s))
        }
        (_, Some(path), _) => Box::new(SbsFile::open(path.clone(), offset_s, speed)?),
        (_, _, Some(path)) => Box::new(AircraftJson::new(path.clone())),
        _ => unreachable!("clap requires one input"),
    };
    let popts = ascent::PredictorOptions::default();
    let (predictor, backend_auto) = super::runner::open_reporting(&weights, a.backend, &popts)?;
    let mut models = watch_fields::Models::new(weights, predictor, a.backend);
    models.backend_auto = backend_auto;
    let region = match specs {
        Some(specs) => Some(watch_fields::region(
            specs,
            &mut models,
            a.radius_km,
            a.field_hysteresis_km,
            None,
        )?),
        None => None,
    };
    let mut watcher = match &a.fields {
        Some(d) => Some(watch_fields::Watcher::new(d, a.fields_poll_s)?),
        None => None,
    };
    // Outputs are in the region's frame (one field's own for one field).
    let scene = region.as_ref().map_or(scene, |r| r.scene().clone());
    let map_radius_km = region.as_ref().map_or(a.radius_km, |r| r.extent_km());
    let envelope = match &region {
        Some(r) => ascent::data::Envelope {
            radius_km: r
                .fields()
                .iter()
                .map(|f| f.radius_km)
                .fold(envelope.radius_km, f64::max),
            ..envelope
        },
        None => envelope,
    };
    if let Some(r) = &region {
        eprintln!(
            "fields: {} ({}), {} models; outputs in the region frame centred at {:.4}, {:.4} (the fields' maps into it at most {:.1} mm off)",
            r.fields().len(),
            field_names(r),
            models.weights.len(),
            scene.origin_lat_deg,
            scene.origin_lon_deg,
            r.max_map_error_km() * 1e6
        );
    }
    let proj = Projection::new(&scene);
    let opts = SessionOptions {
        every_s: a.every,
        tracker: tracker_opts,
        conflict,
        envelope,
        record_positions: a.record.is_some(),
        tiers,
    };
    let mut session = match region {
        Some(r) => Session::start_region(feed, r, &config, opts)?,
        None => Session::start(feed, &scene, &config, opts)?,
    };
    let mut live_map = match &a.http {
        Some(addr) => Some(super::live_map::LiveMap::start(
            addr,
            a.tiles.as_deref(),
            &scene,
            a.scene.as_deref(),
            map_radius_km,
            a.every,
            config.hist_dt_s,
        )?),
        None => None,
    };
    // Created once the run has started: a start-up error (an empty log, no backend) leaves no
    // empty output behind.
    let mut outputs = Outputs {
        jsonl: match a.out_jsonl.as_deref() {
            None => None,
            Some("-") => Some(Box::new(std::io::stdout())),
            Some(p) => Some(Box::new(std::io::BufWriter::new(
                std::fs::File::create(p).with_context(|| format!("--out-jsonl {p}"))?,
            ))),
        },
        geojson: a.out_geojson.clone(),
    };
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get().min(16));
    let mut done = 0u64;
    // What writing the previous JSONL line took (a line cannot hold its own cost).
    let mut previous_line_ms = 0.0;
    let mut line_buffers = out::jsonl::LineBuffers::default();
    let mut clock_named = false;
    super::watch_model::catch_hangup();
    // The scene a reloaded model must fit (one field's watch; a region's fields are its own).
    let fit_scene = region_scene_none(&session, &scene);
    loop {
        if let (Some(w), Some(source)) = (&mut watcher, &source) {
            if w.changed() {
                reload(&mut session, source, &mut models, &a);
            }
        }
        if let Some(tick) = reloader.tick() {
            if tick.hangup || tick.changed {
                reload_model(
                    &reloader,
                    &mut models,
                    &mut model_status,
                    fit_scene.as_ref(),
                    a.backend,
                );
            }
            // The weights that field files name: replaced ones, or all on SIGHUP.
            for line in models.reload_changed(tick.hangup) {
                eprintln!("{line}");
            }
        }
        let t = session.next_time_s();
        let step = session.step_models(&mut models.forwards())?;
        let u = &step.update;
        match session.clock().describe() {
            Some(why) if !clock_named => {
                eprintln!("warning: {why}");
                clock_named = true;
            }
            None => clock_named = false,
            _ => {}
        }
        if let Some(why) = &u.fell_back {
            eprintln!("backend auto: {why}; running the native CPU backend");
        }
        let write = web_time::Instant::now();
        if let Some(r) = &mut recorder {
            r.write(&step.positions);
        }
        let region = session.region().filter(|r| r.is_region());
        let map: Vec<MapAircraft> = u
            .aircraft
            .iter()
            .map(|x| MapAircraft {
                id: &x.id,
                callsign: x.callsign.as_deref(),
                velocity: x.velocity,
                history: &x.history.points,
                field: region.map(|r| r.fields()[x.field as usize].name.as_str()),
            })
            .collect();
        if cockpit.is_on() {
            let states =
                ascent::output::traffic::states(&proj, scene.x_bearing_deg, &map, config.hist_dt_s);
            cockpit.send(t, &states, session.tiers(), scene.x_bearing_deg);
        }
        let geojson = match outputs.geojson.is_some() {
            true => {
                let v = out::feature_collection(&proj, &map, &u.predictions, &u.alerts, Some(t));
                Some(serde_json::to_string(&v)? + "\n")
            }
            false => None,
        };
        if let (Some(path), Some(text)) = (&outputs.geojson, &geojson) {
            // Rewritten every update: atomic for readers, not synced (see files::Durability).
            ascent::files::replace(path, text.as_bytes(), ascent::files::Durability::Unsynced)?;
        }
        if let Some(m) = &mut live_map {
            let seen: Vec<f64> = u.aircraft.iter().map(|x| t - x.last_position_s).collect();
            let not_forecast: Vec<(String, String)> = u
                .skipped
                .iter()
                .map(|s| (s.id.clone(), s.reason.clone()))
                .collect();
            m.publish(ascent::serve::frame::FrameView {
                time_s: t,
                aircraft: &map,
                seen_pos_s: seen,
                predictions: &u.predictions,
                alerts: &u.alerts,
                tiers: &step.tiers,
                not_forecast,
                messages: session.feed_stats().messages,
                geojson,
            });
        }
        let write_ms = write.elapsed().as_secs_f64() * 1e3;
        let latency = Stages {
            ingest: step.ingest_ms,
            track: step.track_ms,
            histories: u.timings.histories_ms,
            forward: u.timings.forward_ms,
            probe: u.timings.probe_ms,
            write: write_ms,
            previous_line: previous_line_ms,
            update: step.track_ms
                + u.timings.histories_ms
                + u.timings.forward_ms
                + u.timings.probe_ms
                + write_ms,
        };
        if let Some(w) = &mut outputs.jsonl {
            let tracker = session.tracker();
            let backend = models.predictors[0].describe();
            let status = Status {
                feed: session.feed_stats(),
                tracked: tracker.len(),
                predicted: u.aircraft.len(),
                skipped: u.skipped.len(),
                alerts: u.alerts.len(),
                probe: &u.probe,
                tracker: &tracker.counts,
                clock: &session.clock().counts,
                clock_warning: session.clock().describe(),
                record: recorder.as_ref().map(|r| &r.stats),
                gdl90: cockpit.gdl90.as_ref().map(|g| &g.stats),
                gdl90_discover: cockpit
                    .gdl90
                    .as_ref()
                    .and_then(|g| g.discovery.as_ref())
                    .map(|d| &d.stats),
                flarm: cockpit.flarm.as_ref().map(|f| &f.stats),
                http: live_map.as_ref().map(|m| m.stats()),
                backend: &backend,
                backend_auto: models.backend_auto.as_deref(),
                latency_ms: latency,
                late_ms: step.late_ms,
                updates_skipped: session.updates_skipped(),
                fields: session.region().map(|r| r.fields().len()),
                model: &model_status,
                two_places: tracker
                    .two_places(t)
                    .iter()
                    .map(|i| i.to_string())
                    .collect(),
            };
            let record = out::jsonl::UpdateRecord {
                time_s: t,
                proj: &proj,
                aircraft: &map,
                predictions: &u.predictions,
                skipped: &u.skipped,
                alerts: &u.alerts,
                tiers: Some(&step.tiers),
                status: &status,
                frame: region.map(|r| r.scene()),
            };
            // One write per line, flushed: a reader never sees half an update.
            let at = web_time::Instant::now();
            // On every core: the forward pass is done, and at 20,000 aircraft a line is 47 MB.
            record
                .write_line(threads, &mut line_buffers, w)
                .context("writing --out-jsonl")?;
            previous_line_ms = at.elapsed().as_secs_f64() * 1e3;
        }
        // At most MAX_ALERT_LINES on stderr per update, the most probable; the rest counted.
        for (al, tier) in u.alerts.iter().zip(&step.tiers).take(MAX_ALERT_LINES) {
            let (a, b) = (&map[al.a].id, &map[al.b].id);
            if al.inside_now {
                // No loss to come: they are inside the volume (a tow, a formation, one thermal).
                let together = if session.tiers().together(a, b, t) {
                    ", together on purpose"
                } else {
                    ""
                };
                eprintln!(
                    "ALERT t={t:.0}: {a} and {b}: inside the volume now{together}, tier {tier}"
                );
            } else {
                eprintln!(
                    "ALERT t={t:.0}: {a} and {b}: p = {:.2}, first loss in {:.0} s, tier {tier}",
                    al.probability, al.likely.first_loss_s
                );
            }
        }
        let unprinted = u.alerts.len().saturating_sub(MAX_ALERT_LINES) + u.probe.alerts_not_listed;
        if unprinted > 0 {
            eprintln!(
                "ALERT t={t:.0}: and {unprinted} more alerts (--out-jsonl lists up to {})",
                ascent::conflict::ProbeLimits::default().max_alerts
            );
        }
        if u.probe.pairs_not_probed > 0 {
            eprintln!(
                "warning t={t:.0}: {} of {} close aircraft pairs not probed (at most {} per update, the closest first): the feed is denser than any real traffic",
                u.probe.pairs_not_probed,
                u.probe.candidate_pairs,
                ascent::conflict::ProbeLimits::default().max_pairs
            );
        }
        done += 1;
        if step.state == State::Ended || a.updates.is_some_and(|n| done >= n) {
            break;
        }
        if let Some(why) = &step.jumped {
            eprintln!(
                "warning: {}: {why}",
                a.sbs_file.as_deref().unwrap_or(Path::new("-")).display()
            );
        }
    }
    eprintln!(
        "watch: {done} updates, {} messages ({} malformed), {} aircraft tracked at the end",
        session.feed_stats().messages,
        session.feed_stats().malformed,
        session.tracker().len()
    );
    Ok(())
}

/// The fields' names for the start-up line: the first few, and how many more.
fn field_names(r: &ascent::region::Region) -> String {
    let names: Vec<&str> = r.fields().iter().map(|f| f.name.as_str()).collect();
    match names.len() {
        n if n <= 8 => names.join(", "),
        n => format!("{}, and {} more", names[..8].join(", "), n - 8),
    }
}

/// The scene a reloaded model must fit: a one-field watch's, none for a region.
fn region_scene_none(session: &Session, scene: &ascent::Scene) -> Option<ascent::Scene> {
    session.region().is_none().then(|| scene.clone())
}

/// Reads the `--weights` file again and runs it from the next update, or keeps the running
/// model and says why (docs/LIVE.md, "New weights, live").
fn reload_model(
    reloader: &super::watch_model::Reloader,
    models: &mut watch_fields::Models,
    status: &mut super::watch_model::ModelStatus,
    scene: Option<&ascent::Scene>,
    backend: super::Backend,
) {
    let Some(path) = reloader.path() else {
        eprintln!(
            "model: SIGHUP: the watch's model is {}, built in: nothing to reload (run with --weights FILE)",
            status.info.name
        );
        return;
    };
    let taken =
        super::watch_model::candidate(path, &models.weights[0], scene).and_then(|(w, info)| {
            let (p, auto) = super::runner::open_reporting(&w, backend, &models.opts)?;
            Ok((w, p, auto, info))
        });
    match taken {
        Ok((w, p, auto, info)) => {
            models.weights[0] = w;
            models.predictors[0] = p;
            models.backend_auto = auto;
            status.reloads += 1;
            eprintln!(
                "model: reloaded {} (sha256 {}, trained at {}): it runs from the next update",
                info.name,
                &info.sha256[..16],
                if info.fields.is_empty() {
                    "its config's scene".to_string()
                } else {
                    info.fields.join(", ")
                }
            );
            status.info = info;
        }
        Err(e) => {
            let why = format!("{e:#}");
            eprintln!(
                "warning: model not reloaded, {} (sha256 {}) kept: {why}",
                status.info.name,
                &status.info.sha256[..16]
            );
            status.refused += 1;
            status.last_refused = Some(why);
        }
    }
}

/// Reads the fields again and moves the session onto them; a folder that does not read as a
/// region now (a file half written, a bad one) leaves the fields as they were, said on stderr.
fn reload(
    session: &mut Session,
    source: &watch_fields::Source,
    models: &mut watch_fields::Models,
    a: &Args,
) {
    let frame = session.region().map(|r| r.scene().clone());
    let region = watch_fields::read(source).and_then(|specs| {
        watch_fields::region(
            specs,
            models,
            a.radius_km,
            a.field_hysteresis_km,
            frame.as_ref(),
        )
    });
    match region {
        Ok(r) => {
            let n = r.fields().len();
            let before = session.region().map_or(0, |r| r.fields().len());
            let kept = session.set_region(r);
            eprintln!(
                "fields: reloaded: {n} fields ({kept} of the {before} before kept, {} new)",
                n - kept
            );
        }
        Err(e) => eprintln!(
            "warning: fields not reloaded, the previous {} kept: {e:#}",
            session.region().map_or(0, |r| r.fields().len())
        ),
    }
}
