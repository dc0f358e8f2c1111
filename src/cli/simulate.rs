//! `ascent simulate`: writes a SIMULATED traffic data set for KBTP or the field of a scene file,
//! or a SIMULATED encounter set sampled from an MIT Lincoln Laboratory encounter model (see
//! `docs/DATA.md`).

use std::path::{Path, PathBuf};
use std::time::Instant;

use ascent::data::scene_json::{self, SceneDef};
use ascent::sim::airport::Airfield;
use ascent::sim::{write_dataset, SimOptions};

#[derive(clap::Args, Debug)]
#[command(group(clap::ArgGroup::new("to").required(true).args(["out", "sbs", "encounter_out"])))]
#[command(
    long_about = "Writes SIMULATED general-aviation traffic at KBTP in the TrajAir frame, or at \
the field of --scene FILE (not recorded data): departures, arrivals, touch-and-goes and \
transients under a slowly varying wind, with ADS-B-like noise and dropouts. Writes DIR/train and \
DIR/test, one scene file per hour (and DIR/scene.json with --scene), or with --sbs one SBS-1 log \
of --hours hours (what `ascent watch --sbs-file` replays). With --encounters N, writes instead N \
SIMULATED encounters of two aircraft sampled from an MIT Lincoln Laboratory encounter model \
(uncorrelated VFR aircraft, gliders, or the correlated terminal geometry), one after another in \
one geodetic track CSV, for scoring conflict alerts (`ascent eval --alerts`)."
)]
pub struct Args {
    /// Output folder (gets train/ and test/).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Write --hours of traffic (at most 48) as one SBS-1 log instead, starting 2026-06-01 12:00 UTC.
    #[arg(long)]
    sbs: Option<PathBuf>,
    /// Hours of simulated training traffic (at most 9999).
    #[arg(long, default_value_t = 10.0)]
    hours: f64,
    /// Hours of simulated test traffic (default: a quarter of --hours, at least one).
    #[arg(long)]
    test_hours: Option<f64>,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Most aircraft flying at once (1 to 64).
    #[arg(long, default_value_t = 6)]
    max_aircraft: usize,
    /// Exact positions every second, without the ADS-B measurement model.
    #[arg(long)]
    no_noise: bool,
    /// The share of aircraft (0 to 1) recorded as the state-vector archives keep them: one
    /// report every 5 s, interpolated to whole seconds as `ascent convert` does with such a
    /// recording (the real recordings of the `traffic` package are so). Default 0: every
    /// aircraft measured every second.
    #[arg(long, default_value_t = 0.0, conflicts_with_all = ["sbs", "region"])]
    archive_share: f64,
    /// Record what a receiver at the field hears out to R km (more than 5, at most 100) and up
    /// to 10,000 ft above the field, with distant traffic in it (crossings, arrivals from the
    /// edge, departures to it, holds far out), instead of TrajAir's 5 km and 6,000 ft.
    #[arg(long, value_name = "R", conflicts_with_all = ["sbs", "region"])]
    coverage_km: Option<f64>,
    /// The field to simulate: a scene file with its runway and elevation (`ascent scene`,
    /// `scenes/*.json`); default KBTP. With --encounters: where the encounters fly (around the
    /// scene's origin, heights above its field elevation).
    #[arg(long, value_name = "FILE", conflicts_with = "fields")]
    scene: Option<PathBuf>,
    /// Instead of one field, N made-up ones (1 to 256) for pretraining a generalist, each with
    /// its own runway, elevation, circuit and traffic mix (GA, gliding, helicopters, regional
    /// in turn): OUT/SYN-000-ga/{train,test,scene.json}, ... (--hours each).
    #[arg(long, value_name = "N", conflicts_with = "sbs")]
    fields: Option<usize>,
    /// A region instead (with --sbs and --fields-out): the N fields of the runway database
    /// nearest --near (1 to 2,000), each with its pattern traffic, and --local-aircraft flying
    /// between them, as one SBS-1 log of --minutes; the field files for `watch --fields`.
    #[arg(long, value_name = "N", requires_all = ["sbs", "fields_out", "near"], conflicts_with_all = ["fields", "scene", "out"])]
    region: Option<usize>,
    /// The region's centre: an ICAO code of the runway database or LAT,LON.
    #[arg(
        long,
        value_name = "CODE|LAT,LON",
        allow_hyphen_values = true,
        requires = "region"
    )]
    near: Option<String>,
    /// Aircraft of local traffic in the air at once, each around a field (0 to 100,000).
    #[arg(long, default_value_t = 1000, requires = "region")]
    local_aircraft: usize,
    /// Minutes of region traffic (at most 1,440; about 5 MB of log a second at 20,000 aircraft).
    #[arg(long, default_value_t = 10.0, requires = "region")]
    minutes: f64,
    /// Where the region's field files go (one per field, what `watch --fields` reads).
    #[arg(long, value_name = "DIR", requires = "region")]
    fields_out: Option<PathBuf>,
    /// Instead of traffic, N SIMULATED encounters (1 to 100,000): two aircraft sampled from
    /// --encounter-model coming close, each encounter 180 s and a 90 s gap before the next.
    #[arg(
        long,
        value_name = "N",
        requires = "encounter_out",
        conflicts_with_all = ["out", "sbs", "fields", "region", "hours", "test_hours", "max_aircraft", "no_noise", "archive_share", "coverage_km"]
    )]
    encounters: Option<usize>,
    /// The encounter model: `uncor` (MIT LL's uncorrelated model of VFR 1200-code aircraft; the
    /// default), `glider`, `terminal` (the correlated terminal geometry), or a model file in
    /// their format.
    #[arg(
        long,
        value_name = "uncor|glider|terminal|PATH",
        requires = "encounters",
        conflicts_with_all = ["out", "sbs", "fields", "region", "encounter_scenario"]
    )]
    encounter_model: Option<String>,
    /// Instead of an LL model, encounters flown by this simulator at the field (--scene, default
    /// KBTP): `overshoot` (a base turn through the final of a straight-in), `opposite-ends` (the
    /// two runway ends' patterns), `straight-in` (against the circuit), `go-around` (under a
    /// departure), `thermal` (two gliders in one), `towplane` (descending through a glider),
    /// `helicopter` (crossing the circuit), `parallel` (an overshoot towards a parallel runway's
    /// final), or `mixed` (all in turn). docs/DATA.md, "Field scenarios".
    #[arg(long, value_name = "NAME", requires = "encounters")]
    encounter_scenario: Option<String>,
    /// Where the encounter set goes: one geodetic track CSV (`time_s,id,lat,lon,alt_ft`).
    #[arg(long, value_name = "FILE.csv", requires = "encounters")]
    encounter_out: Option<PathBuf>,
}

/// The field and its frame: KBTP, or those of `--scene`.
fn field(a: &Args) -> anyhow::Result<(Airfield, Option<SceneDef>)> {
    let Some(path) = &a.scene else {
        return Ok((with_coverage(Airfield::kbtp(), a)?, None));
    };
    let def = scene_json::read_def(path)?;
    let field =
        Airfield::from_scene(&def).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    Ok((with_coverage(field, a)?, Some(def)))
}

/// `field` with the coverage of `--coverage-km`, checked against its limits.
fn with_coverage(mut field: Airfield, a: &Args) -> anyhow::Result<Airfield> {
    if let Some(r) = a.coverage_km {
        let c = ascent::sim::coverage::Coverage::receiver(r);
        c.validate()
            .map_err(|e| anyhow::anyhow!("--coverage-km {r}: {e} (docs/LIMITS.md)"))?;
        field.coverage = c;
    }
    Ok(field)
}

/// Writes the scene next to the data it framed, so the data set says where it is.
fn write_scene(out: &Path, def: &SceneDef) -> anyhow::Result<()> {
    let mut text = serde_json::to_string_pretty(def)?;
    text.push('\n');
    ascent::files::write_atomically(&out.join("scene.json"), text.as_bytes())?;
    Ok(())
}

pub fn run(a: Args) -> anyhow::Result<()> {
    if let Some(n) = a.encounters {
        return encounters(&a, n);
    }
    if let Some(n) = a.region {
        return region(&a, n);
    }
    if let Some(path) = &a.sbs {
        return sbs(&a, path);
    }
    if let Some(n) = a.fields {
        return fields(&a, n);
    }
    let test_hours = a.test_hours.unwrap_or((a.hours / 4.0).max(1.0));
    let start = Instant::now();
    let (airfield, def) = field(&a)?;
    let opts = SimOptions {
        train_hours: a.hours,
        test_hours,
        seed: a.seed,
        max_aircraft: a.max_aircraft,
        noise: !a.no_noise,
        archive_share: a.archive_share,
        airfield,
    };
    opts.validate().map_err(|e| {
        anyhow::anyhow!("{e} (--hours, --test-hours, --max-aircraft, --archive-share)")
    })?;
    let out = a.out.as_ref().expect("clap requires --out or --sbs");
    let r = write_dataset(out, &opts)?;
    if let Some(def) = &def {
        write_scene(out, def)?;
    }
    eprintln!(
        "simulated {} h train + {} h test at {}: {} files, {} aircraft, {} rows in {}/{{train,test}} ({:.1} s; simulated data)",
        a.hours,
        test_hours,
        opts.airfield.name,
        r.files,
        r.aircraft,
        r.rows,
        out.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

/// `--fields N`: N made-up fields, each a data set of its own in its own frame.
fn fields(a: &Args, n: usize) -> anyhow::Result<()> {
    use ascent::sim::fields::{synthetic, MAX_FIELDS};
    anyhow::ensure!(
        (1..=MAX_FIELDS).contains(&n),
        "--fields {n}: give 1 to {MAX_FIELDS} (docs/LIMITS.md)"
    );
    let out = a.out.as_ref().expect("clap requires --out or --sbs");
    let test_hours = a.test_hours.unwrap_or((a.hours / 4.0).max(1.0));
    let start = Instant::now();
    let (mut rows, mut aircraft) = (0, 0);
    for k in 0..n {
        let def = synthetic(k, a.seed)?;
        let opts = SimOptions {
            train_hours: a.hours,
            test_hours,
            seed: ascent::sim::derive_seed(&[a.seed, k as u64]),
            max_aircraft: a.max_aircraft,
            noise: !a.no_noise,
            archive_share: a.archive_share,
            airfield: with_coverage(Airfield::from_scene(&def)?, a)?,
        };
        opts.validate().map_err(|e| {
            anyhow::anyhow!("{e} (--hours, --test-hours, --max-aircraft, --archive-share)")
        })?;
        let dir = out.join(&def.frame.name);
        let r = write_dataset(&dir, &opts)?;
        write_scene(&dir, &def)?;
        rows += r.rows;
        aircraft += r.aircraft;
    }
    eprintln!(
        "simulated {n} made-up fields, {} h train + {test_hours} h test each: {aircraft} aircraft, {rows} rows in {}/SYN-* ({:.1} s; simulated data)",
        a.hours,
        out.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

/// `--sbs FILE`: the hours one after the other in one log.
fn sbs(a: &Args, path: &std::path::Path) -> anyhow::Result<()> {
    use ascent::sim::sbs_log::{sbs_log, MAX_HOURS, START_S};
    anyhow::ensure!(
        a.hours.is_finite() && a.hours > 0.0 && a.hours <= MAX_HOURS,
        "--hours {} with --sbs: it must be above 0 and at most {MAX_HOURS} (docs/LIMITS.md)",
        a.hours
    );
    let (airfield, def) = field(a)?;
    let frame = def.map_or_else(ascent::Scene::kbtp, |d| d.frame);
    let opts = SimOptions {
        train_hours: a.hours,
        test_hours: 0.0,
        seed: a.seed,
        max_aircraft: a.max_aircraft,
        noise: !a.no_noise,
        archive_share: 0.0,
        airfield,
    };
    opts.validate()?;
    let split_seed = ascent::sim::derive_seed(&[a.seed, 0]);
    let total_s = (a.hours * 3600.0).round() as i64;
    let mut samples = Vec::new();
    for h in 0..(total_s + 3599) / 3600 {
        let seconds = (total_s - h * 3600).min(3600);
        let hour = ascent::sim::simulate_hour(
            &opts.airfield,
            split_seed,
            h as u64,
            seconds,
            a.max_aircraft,
            !a.no_noise,
        );
        samples.extend(hour.into_iter().map(|mut s| {
            s.frame += h * 3600;
            s
        }));
    }
    let text = sbs_log(&samples, &frame, START_S, a.seed);
    ascent::files::write_atomically(path, text.as_bytes())?;
    eprintln!(
        "simulated {} h of {} traffic as SBS-1: {} lines in {} (simulated data)",
        a.hours,
        opts.airfield.name,
        text.lines().count(),
        path.display()
    );
    Ok(())
}

/// `--region N`: a region's fields and traffic.
fn region(a: &Args, n: usize) -> anyhow::Result<()> {
    use ascent::sim::region::{generate, RegionOptions};
    let (Some(near), Some(log), Some(dir)) = (&a.near, &a.sbs, &a.fields_out) else {
        unreachable!("clap requires --near, --sbs and --fields-out with --region");
    };
    let near = match near.split_once(',') {
        Some((lat, lon)) => {
            let p = [lat.trim().parse::<f64>(), lon.trim().parse::<f64>()];
            match p {
                [Ok(lat), Ok(lon)] if lat.abs() <= 90.0 && lon.abs() <= 180.0 => [lat, lon],
                _ => anyhow::bail!("--near `{near}`: an ICAO code or LAT,LON in degrees"),
            }
        }
        None => {
            let db = ascent::data::runways::Database::embedded()?;
            let f = db.field(near).map_err(|e| anyhow::anyhow!("--near: {e}"))?;
            f.longest().thresholds[0]
        }
    };
    let opts = RegionOptions {
        fields: n,
        near,
        local: a.local_aircraft,
        local_radius_km: 40.0,
        minutes: a.minutes,
        seed: a.seed,
    };
    let start = Instant::now();
    let r = generate(&opts, dir, log)?;
    eprintln!(
        "simulated {} min of a region of {} fields ({}{}) with {} aircraft of local traffic: at most {} aircraft at once, {} lines in {}; field files in {} ({:.0} s; simulated data)",
        a.minutes,
        r.fields.len(),
        r.fields[..r.fields.len().min(5)].join(", "),
        if r.fields.len() > 5 { ", ..." } else { "" },
        a.local_aircraft,
        r.peak_aircraft,
        r.lines,
        log.display(),
        dir.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

/// `--encounters N`: an encounter set from an MIT LL model, one geodetic CSV.
fn encounters(a: &Args, n: usize) -> anyhow::Result<()> {
    use ascent::sim::encounter::{set, Generator, Source};
    anyhow::ensure!(
        (1..=set::MAX_ENCOUNTERS).contains(&n),
        "--encounters {n}: give 1 to {} (docs/LIMITS.md)",
        set::MAX_ENCOUNTERS
    );
    let out = a
        .encounter_out
        .as_ref()
        .expect("clap requires --encounter-out");
    if let Some(name) = &a.encounter_scenario {
        return scenario_encounters(a, n, name, out);
    }
    let source = Source::from_arg(a.encounter_model.as_deref().unwrap_or("uncor"));
    let mut inputs: Vec<(&str, &Path)> = Vec::new();
    if let Source::File(p) = &source {
        inputs.push(("--encounter-model", p));
    }
    if let Some(p) = &a.scene {
        inputs.push(("--scene", p));
    }
    ascent::files::check_outputs(&inputs, &[("--encounter-out", out)])?;
    let (scene, field_ft) = match &a.scene {
        None => (ascent::Scene::kbtp(), ascent::sim::airport::KBTP_FIELD_FT),
        Some(p) => {
            let def = scene_json::read_def(p)?;
            let ft = def.field_elevation_ft.ok_or_else(|| {
                anyhow::anyhow!(
                    "{}: no `field_elevation_ft`; the encounters' heights are above it (`ascent scene --elevation-ft N`)",
                    p.display()
                )
            })?;
            (def.frame, ft)
        }
    };
    let start = Instant::now();
    let (model, presets) = source.load()?;
    let generator = Generator::new(&model, presets)?;
    let place = set::Placement { scene, field_ft };
    let s = set::write(out, &generator, n, a.seed, &place)?;
    let st = s.stats;
    eprintln!(
        "simulated {n} encounters of {} at {}: {} lose separation (1,500 ft / 450 ft at closest approach), {} rows in {}; {} draws, {} outside the model's limits, {} pairs not placeable, {} empty-column draws ({:.1} s; SIMULATED data, not recorded)",
        model.origin.display(),
        place.scene.name,
        s.losses,
        s.rows,
        out.display(),
        st.drawn,
        st.rejected,
        st.unplaced,
        st.empty_initial + st.held_transition,
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

/// `--encounters N --encounter-scenario NAME`: encounters flown by the simulator at the field.
fn scenario_encounters(a: &Args, n: usize, name: &str, out: &Path) -> anyhow::Result<()> {
    use ascent::sim::encounter::scenario::{Choice, Scenario, Scenarios};
    use ascent::sim::encounter::{set, Generator};
    let choice = Choice::from_name(name).ok_or_else(|| {
        let names: Vec<_> = Scenario::ALL.iter().map(|s| s.name()).collect();
        anyhow::anyhow!(
            "--encounter-scenario {name}: not a scenario (give one of {} or mixed)",
            names.join(", ")
        )
    })?;
    let inputs: Vec<(&str, &Path)> = a.scene.iter().map(|p| ("--scene", p.as_path())).collect();
    ascent::files::check_outputs(&inputs, &[("--encounter-out", out)])?;
    let (airfield, def) = field(a)?;
    let scene = def.map_or_else(ascent::Scene::kbtp, |d| d.frame);
    let place = set::Placement {
        scene,
        field_ft: airfield.field_ft,
    };
    let start = Instant::now();
    let generator = Generator::Field(Scenarios {
        field: airfield,
        choice,
    });
    let s = set::write(out, &generator, n, a.seed, &place)?;
    let st = s.stats;
    eprintln!(
        "simulated {n} `{name}` encounters at {}: {} lose separation (1,500 ft / 450 ft at closest approach), {} rows in {}; {} pairs flown, {} that never met, {} without the drawn outcome, {} without a thermal ({:.1} s; SIMULATED data, not recorded)",
        place.scene.name,
        s.losses,
        s.rows,
        out.display(),
        st.drawn,
        st.unplaced,
        st.rejected,
        st.empty_initial,
        start.elapsed().as_secs_f64()
    );
    Ok(())
}
