//! A region's traffic (`ascent simulate --region N`): the N fields of the runway database
//! nearest a place, each with its own pattern traffic from the field simulator, and local
//! traffic flying between them ([`super::local`]), written as one SBS-1 log in time order, with
//! the field files a `watch --fields` reads. **Simulated**, like everything `sim` writes; built
//! second by second, so memory holds the aircraft in the air, not the log.

use std::path::Path;

use crate::data::runways::{Database, Field};
use crate::data::scene_json::{self, OperationsPerHour, SceneDef};
use crate::error::{Error, Result};
use crate::geo::{Projection, FT_KM};
use crate::rng::Rng;

use super::airport::Airfield;
use super::local::Local;
use super::sbs_stream::{Fix, SbsStream};
use super::{derive_seed, HourSim, Sample};

/// The most fields of one region (docs/LIMITS.md).
pub const MAX_FIELDS: usize = 2000;
/// The most aircraft of local traffic (docs/LIMITS.md).
pub const MAX_LOCAL: usize = 100_000;
/// The longest region log, minutes (about 5 MB a second at 20,000 aircraft).
pub const MAX_MINUTES: f64 = 1440.0;
/// Each field's pattern traffic at most (the simulator's own bound).
pub const PATTERN_AIRCRAFT: usize = 16;

/// What to generate.
#[derive(Clone, Debug)]
pub struct RegionOptions {
    /// Fields, the nearest to `near` in the runway database (it included).
    pub fields: usize,
    pub near: [f64; 2],
    /// Aircraft of local traffic in the air at once (each field's pattern traffic comes on top).
    pub local: usize,
    /// Local traffic keeps within this of its home field, km.
    pub local_radius_km: f64,
    pub minutes: f64,
    pub seed: u64,
}

/// What [`generate`] wrote.
#[derive(Clone, Debug, Default)]
pub struct RegionReport {
    pub lines: u64,
    /// The most aircraft in one second.
    pub peak_aircraft: usize,
    pub fields: Vec<String>,
}

/// The `n` fields nearest `near` that have an elevation, nearest first.
pub fn nearest_fields(db: &Database, near: [f64; 2], n: usize) -> Vec<&Field> {
    let mut all: Vec<(f64, &Field)> = db
        .fields()
        .iter()
        .filter(|f| f.elevation_ft.is_some())
        .map(|f| {
            let t = f.longest().thresholds[0];
            (crate::geo::great_circle_km(near, t), f)
        })
        .collect();
    all.sort_by(|a, b| a.0.total_cmp(&b.0).then_with(|| a.1.code.cmp(&b.1.code)));
    all.into_iter().take(n).map(|x| x.1).collect()
}

/// The scene of a database field on its longest runway, with the simulator's KBTP traffic mix.
pub fn field_scene(f: &Field) -> Result<SceneDef> {
    let r = f.longest();
    let mut def =
        scene_json::from_runway(&f.code, r.thresholds[0], r.thresholds[1], f.elevation_ft)?;
    def.operations_per_hour = Some(OperationsPerHour::KBTP);
    Ok(def)
}

impl RegionOptions {
    pub fn validate(&self) -> Result<()> {
        let bad = |what: String| Err(Error::Config(format!("--region: {what} (docs/LIMITS.md)")));
        if !(1..=MAX_FIELDS).contains(&self.fields) {
            return bad(format!("{} fields: give 1 to {MAX_FIELDS}", self.fields));
        }
        if self.local > MAX_LOCAL {
            return bad(format!(
                "{} local aircraft: at most {MAX_LOCAL}",
                self.local
            ));
        }
        if !(self.minutes > 0.0 && self.minutes <= MAX_MINUTES) {
            return bad(format!(
                "{} minutes: above 0, at most {MAX_MINUTES}",
                self.minutes
            ));
        }
        if !(5.0..=200.0).contains(&self.local_radius_km) {
            return bad(format!(
                "local radius {} km: 5 to 200",
                self.local_radius_km
            ));
        }
        Ok(())
    }
}

/// One field's simulator, an hour at a time.
struct FieldSim<'a> {
    index: usize,
    airfield: &'a Airfield,
    proj: Projection,
    sim: HourSim<'a>,
    hour: u64,
    seed: u64,
}

impl<'a> FieldSim<'a> {
    fn hour(airfield: &'a Airfield, seed: u64, hour: u64) -> HourSim<'a> {
        let mut sim = HourSim::new(airfield, seed, hour, PATTERN_AIRCRAFT, true);
        let mut none = Vec::new();
        while sim.next_second() < 0 {
            sim.step(&mut none);
        }
        sim
    }

    /// One second's samples (the next hour begins, warmed up, at each hour's end).
    fn step(&mut self, out: &mut Vec<Sample>) {
        if self.sim.next_second() >= 3600 {
            self.hour += 1;
            self.sim = FieldSim::hour(self.airfield, self.seed, self.hour);
        }
        self.sim.step(out);
    }
}

/// Writes the region's field files into `fields_dir` and its SBS-1 log to `log`; the log
/// appears whole or not at all.
pub fn generate(opts: &RegionOptions, fields_dir: &Path, log: &Path) -> Result<RegionReport> {
    opts.validate()?;
    let db = Database::embedded().map_err(|e| Error::Config(e.to_string()))?;
    let picked = nearest_fields(db, opts.near, opts.fields);
    let defs = picked
        .iter()
        .map(|f| field_scene(f))
        .collect::<Result<Vec<_>>>()?;
    std::fs::create_dir_all(fields_dir).map_err(|e| Error::io(fields_dir, e))?;
    for d in &defs {
        let text =
            serde_json::to_string_pretty(d).map_err(|e| Error::Config(e.to_string()))? + "\n";
        crate::files::write_atomically(
            &fields_dir.join(format!("{}.json", d.frame.name)),
            text.as_bytes(),
        )?;
    }
    let airfields = defs
        .iter()
        .map(Airfield::from_scene)
        .collect::<Result<Vec<_>>>()?;
    let mut sims: Vec<FieldSim> = airfields
        .iter()
        .zip(&defs)
        .enumerate()
        .map(|(i, (a, d))| {
            let seed = derive_seed(&[opts.seed, 0x4E6, i as u64]);
            FieldSim {
                index: i,
                airfield: a,
                proj: Projection::new(&d.frame),
                sim: FieldSim::hour(a, seed, 0),
                hour: 0,
                seed,
            }
        })
        .collect();
    let mut rng = Rng::new(derive_seed(&[opts.seed, 0x10CA1]));
    let elev = |i: usize| defs[i].field_elevation_ft.unwrap_or(0.0);
    // Local traffic: (key, home field, aircraft); replaced as each leaves.
    let mut next_key = 0u64;
    let mut spawn = |rng: &mut Rng| {
        let home = rng.below(defs.len());
        next_key += 1;
        (
            derive_seed(&[0x10CA1, next_key]),
            home,
            Local::spawn(opts.local_radius_km, elev(home), rng),
        )
    };
    let mut locals: Vec<(u64, usize, Local)> = (0..opts.local).map(|_| spawn(&mut rng)).collect();
    let local_projs: Vec<Projection> = defs
        .iter()
        .map(|d| {
            Projection::new(&crate::config::Scene {
                x_bearing_deg: 0.0,
                ..d.frame.clone()
            })
        })
        .collect();
    let mut file = crate::files::AtomicFile::create(log)?;
    let mut stream = SbsStream::new(&mut file, super::sbs_log::START_S, opts.seed);
    let mut report = RegionReport {
        fields: defs.iter().map(|d| d.frame.name.clone()).collect(),
        ..Default::default()
    };
    let seconds = (opts.minutes * 60.0).round() as i64;
    let mut samples = Vec::new();
    let io = |e: std::io::Error| Error::io(log, e);
    for _ in 0..seconds {
        for f in &mut sims {
            samples.clear();
            f.step(&mut samples);
            for s in &samples {
                let (lat, lon, alt_ft) = f.proj.to_geodetic(s.measured);
                let key = derive_seed(&[0xF1E1D, f.index as u64, s.id]);
                stream.push(key, Fix { lat, lon, alt_ft });
            }
        }
        for l in locals.iter_mut() {
            if l.2.life_s <= 0.0 {
                *l = spawn(&mut rng);
            }
            let (key, home, a) = l;
            a.step(&mut rng);
            if let Some(p) = a.measurement.measure(a.pos, &mut rng) {
                let (lat, lon, _) = local_projs[*home].to_geodetic(p);
                stream.push(
                    *key,
                    Fix {
                        lat,
                        lon,
                        alt_ft: p[2] / FT_KM,
                    },
                );
            }
        }
        stream.end_second().map_err(io)?;
        report.peak_aircraft = report.peak_aircraft.max(stream.aircraft);
    }
    report.lines = stream.written;
    stream.finish().map_err(io)?;
    file.commit(crate::files::Durability::Synced)?;
    Ok(report)
}
