//! The fields of a region's `ascent watch` (`--fields DIR`, `--icao A,B`): the models they
//! name, loaded once each, and the folder watched for changes (docs/LIVE.md, "Many fields").

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::SystemTime;

use anyhow::Context;

use ascent::region::field::{self, FieldSpec};
use ascent::region::{Field, Region};
use ascent::{Predictor, PredictorOptions, Weights};

/// The most distinct weights files one watch runs (docs/LIMITS.md).
pub const MAX_MODELS: usize = 64;
/// Wall-clock seconds between two looks at a `--fields` folder: the default and the bounds
/// of `--fields-poll-s`.
pub const POLL_S: f64 = 2.0;
pub const POLL_S_RANGE: (f64, f64) = (0.1, 3600.0);

/// Where the fields come from.
pub enum Source {
    Dir(PathBuf),
    Codes(String),
}

/// The models of a watch: model 0 is the watch's own (`--weights`, `--model`); the others are
/// the weights files that field files name, each loaded once, kept until the watch ends.
pub struct Models {
    pub weights: Vec<Weights>,
    pub predictors: Vec<Predictor>,
    by_path: BTreeMap<PathBuf, usize>,
    /// Each field model's file as it was when last read (what a reload compares).
    stamps: BTreeMap<PathBuf, Option<super::watch_model::Stamp>>,
    backend: super::Backend,
    pub opts: PredictorOptions,
    /// How `--backend auto` chose model 0's backend (its measurement), for the status.
    pub backend_auto: Option<String>,
}

/// What every model of one watch must share with model 0: the tracker builds one history
/// shape and the outputs one forecast shape.
pub fn same_shape(a: &ascent::Config, b: &ascent::Config) -> bool {
    a.hist_len == b.hist_len
        && a.hist_dt_s == b.hist_dt_s
        && a.fut_len == b.fut_len
        && a.fut_dt_s == b.fut_dt_s
        && a.modes == b.modes
}

impl Models {
    pub fn new(weights: Weights, predictor: Predictor, backend: super::Backend) -> Models {
        Models {
            weights: vec![weights],
            predictors: vec![predictor],
            by_path: BTreeMap::new(),
            stamps: BTreeMap::new(),
            backend,
            opts: PredictorOptions::default(),
            backend_auto: None,
        }
    }

    /// The index of the model of `spec` (loading its weights the first time).
    fn model_of(&mut self, spec: &FieldSpec) -> anyhow::Result<usize> {
        let Some(path) = &spec.weights else {
            return Ok(0);
        };
        let key = path.canonicalize().unwrap_or_else(|_| path.clone());
        if let Some(&m) = self.by_path.get(&key) {
            return Ok(m);
        }
        anyhow::ensure!(
            self.weights.len() < MAX_MODELS,
            "{}: a watch runs at most {MAX_MODELS} distinct weights files (docs/LIMITS.md)",
            spec.source
        );
        let stamp = super::watch_model::stamp(&key);
        let w = Weights::load(path).with_context(|| format!("{}: \"weights\"", spec.source))?;
        let (a, b) = (&self.weights[0].config, &w.config);
        anyhow::ensure!(
            same_shape(a, b),
            "{}: its weights {} read {} × {} s of history and forecast {} modes of {} × {} s; the watch's model {} × {} s and {} of {} × {} s: the models of one watch must have the same shape",
            spec.source,
            path.display(),
            b.hist_len, b.hist_dt_s, b.modes, b.fut_len, b.fut_dt_s,
            a.hist_len, a.hist_dt_s, a.modes, a.fut_len, a.fut_dt_s
        );
        let p = super::runner::open(&w, self.backend, &self.opts)?;
        self.weights.push(w);
        self.predictors.push(p);
        self.stamps.insert(key.clone(), stamp);
        self.by_path.insert(key, self.weights.len() - 1);
        Ok(self.weights.len() - 1)
    }

    /// Reads again the field models' files that were replaced since they were read (all of
    /// them with `all`, a SIGHUP), each into its place, so its fields run it from the next
    /// update; one that does not load or has another shape keeps the running model. Returns
    /// what to say of each.
    pub fn reload_changed(&mut self, all: bool) -> Vec<String> {
        let mut said = Vec::new();
        for (path, &m) in &self.by_path {
            let now = super::watch_model::stamp(path);
            let before = self.stamps.get(path).cloned().flatten();
            if now.is_none() || (!all && now == before) {
                continue;
            }
            self.stamps.insert(path.clone(), now);
            let taken = super::watch_model::candidate(path, &self.weights[m], None).and_then(
                |(w, info)| {
                    let p = super::runner::open(&w, self.backend, &self.opts)?;
                    Ok((w, p, info))
                },
            );
            match taken {
                Ok((w, p, info)) => {
                    self.weights[m] = w;
                    self.predictors[m] = p;
                    said.push(format!(
                        "model: reloaded {} (sha256 {}), its fields' model from the next update",
                        info.name,
                        &info.sha256[..16]
                    ));
                }
                Err(e) => said.push(format!(
                    "warning: {} not reloaded, its fields keep the running model: {e:#}",
                    path.display()
                )),
            }
        }
        said
    }

    /// The forward passes of one update, `[m]` running model `m`.
    pub fn forwards(&mut self) -> Vec<ascent::live::update::Forward<'_>> {
        let auto = self.backend == super::Backend::Auto;
        let opts = &self.opts;
        self.predictors
            .iter_mut()
            .zip(&self.weights)
            .map(|(predictor, w)| ascent::live::update::Forward {
                predictor,
                fallback: auto.then_some((w, opts)),
            })
            .collect()
    }
}

/// The region of `specs`, their models resolved (and loaded) in `models`; in the frame of
/// `frame` (the running watch's, when its fields change) or one centred on them.
pub fn region(
    specs: Vec<FieldSpec>,
    models: &mut Models,
    radius_km: f64,
    hysteresis_km: f64,
    frame: Option<&ascent::Scene>,
) -> anyhow::Result<Region> {
    let fields = specs
        .into_iter()
        .map(|s| {
            Ok(Field {
                name: s.scene.name.clone(),
                radius_km: s.radius_km.unwrap_or(radius_km),
                model: models.model_of(&s)?,
                source: s.source,
                scene: s.scene,
            })
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    Ok(match frame {
        Some(f) => Region::within(fields, hysteresis_km, f)?,
        None => Region::new(fields, hysteresis_km)?,
    })
}

/// Reads the fields of `source`.
pub fn read(source: &Source) -> anyhow::Result<Vec<FieldSpec>> {
    Ok(match source {
        Source::Dir(d) => {
            field::read_dir(d).with_context(|| format!("--fields {}", d.display()))?
        }
        Source::Codes(c) => field::from_codes(c)?,
    })
}

/// A `--fields` folder's listing: each field file's name, size and modification time.
type Stamp = Vec<(PathBuf, u64, Option<SystemTime>)>;

fn stamp(dir: &Path) -> anyhow::Result<Stamp> {
    Ok(field::list_dir(dir)?
        .into_iter()
        .map(|p| {
            let m = std::fs::metadata(&p).ok();
            let len = m.as_ref().map_or(0, |m| m.len());
            let at = m.and_then(|m| m.modified().ok());
            (p, len, at)
        })
        .collect())
}

/// Watches a `--fields` folder: [`Watcher::changed`] says when its field files changed.
pub struct Watcher {
    dir: PathBuf,
    last: Stamp,
    looked: web_time::Instant,
    every_s: f64,
}

impl Watcher {
    pub fn new(dir: &Path, every_s: f64) -> anyhow::Result<Watcher> {
        anyhow::ensure!(
            (POLL_S_RANGE.0..=POLL_S_RANGE.1).contains(&every_s),
            "--fields-poll-s {every_s}: it must be between {} and {} s",
            POLL_S_RANGE.0,
            POLL_S_RANGE.1
        );
        Ok(Watcher {
            every_s,
            dir: dir.to_path_buf(),
            last: stamp(dir)?,
            looked: web_time::Instant::now(),
        })
    }

    /// Whether the folder's field files changed since the last call that said so (at most one
    /// look per `every_s` of wall-clock time; a folder that cannot be listed counts as
    /// unchanged, said by the caller's next successful reload).
    pub fn changed(&mut self) -> bool {
        if self.looked.elapsed().as_secs_f64() < self.every_s {
            return false;
        }
        self.looked = web_time::Instant::now();
        match stamp(&self.dir) {
            Ok(s) if s != self.last => {
                self.last = s;
                true
            }
            _ => false,
        }
    }
}
