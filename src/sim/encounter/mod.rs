//! SIMULATED encounter sets sampled from MIT Lincoln Laboratory's published airspace encounter
//! models (BSD-2-Clause, `data/encounter-models/`), or flown by the field simulator's scenarios:
//! pairs of aircraft that come close, to score conflict alerts the way ACAS X and DAIDALUS are
//! scored. `docs/DATA.md` ("Encounter sets") says what is sampled, from what, with which limits.
//!
//! A model file ([`parse`]) holds a Bayesian network of initial conditions and, for the
//! uncorrelated models, a dynamic network of their changes second by second. Sampling goes
//!
//! ```text
//! model file ──parse──► Model ──bn──► initial bins ──dbn──► bins per second
//!        ──values──► values per second ──track──► 1 Hz track ──pair──► Encounter ──set──► CSV
//! ```
//!
//! with the correlated terminal model's geometry instead of `dbn`/`track`/`pair` ([`terminal`]).
//! The field scenarios ([`scenario`]) fly two aircraft of the project's own simulator instead,
//! each alone, and [`align`] shifts one in time so that they meet.
//! Every draw comes from [`crate::rng::Rng`] seeded per encounter, so a set is the same for a
//! seed, and encounter `k` the same whatever the set's size.
//!
//! ```
//! use ascent::rng::Rng;
//! use ascent::sim::encounter::{Builtin, Generator};
//! let model = Builtin::Glider.model().unwrap();
//! let generator = Generator::new(&model, Builtin::Glider.presets()).unwrap();
//! let mut stats = Default::default();
//! let e = generator.encounter(7, 0, &mut stats).unwrap();
//! assert!(e.hmd_ft <= 3000.0 && e.vmd_ft.abs() <= 900.0);
//! ```

pub mod align;
pub mod bn;
pub mod dbn;
pub mod limits;
pub mod model;
pub mod network;
pub mod pair;
pub mod parse;
pub mod scenario;
pub mod set;
pub mod terminal;
pub mod track;
pub mod values;

use std::path::{Path, PathBuf};

pub use model::Model;
pub use track::Stats;

use crate::error::{Error, Result};
use crate::rng::Rng;

/// Two aircraft of one encounter, relative to the scene origin.
#[derive(Clone, Debug, PartialEq)]
pub struct Encounter {
    /// Per aircraft (ownship, intruder): its first second and its points from there at 1 Hz,
    /// (east, north, up above the field) ft.
    pub tracks: [(usize, Vec<[f64; 3]>); 2],
    /// The second of closest approach.
    pub tca_s: usize,
    /// The horizontal distance there, ft, and the intruder's height above the ownship, ft.
    pub hmd_ft: f64,
    pub vmd_ft: f64,
}

impl Encounter {
    /// Whether the two are closer than `h` ft horizontally and `v` ft vertically at `t_ca`.
    pub fn loses(&self, h: f64, v: f64) -> bool {
        self.hmd_ft < h && self.vmd_ft.abs() < v
    }
}

/// The models shipped in `data/encounter-models/` and embedded in the binary.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Builtin {
    /// `uncor_1200code_v2p1.txt`: VFR (1200-code) aircraft.
    Uncor,
    /// `glider_v1.txt`: gliders.
    Glider,
    /// `terminal_v3_opensky_encounter_model.txt`: the correlated terminal geometry.
    Terminal,
}

impl Builtin {
    pub const ALL: [Builtin; 3] = [Builtin::Uncor, Builtin::Glider, Builtin::Terminal];

    /// The name `--encounter-model` takes.
    pub fn name(self) -> &'static str {
        match self {
            Builtin::Uncor => "uncor",
            Builtin::Glider => "glider",
            Builtin::Terminal => "terminal",
        }
    }

    /// Where the file is in the repository.
    pub fn path(self) -> &'static str {
        match self {
            Builtin::Uncor => "data/encounter-models/uncor_1200code_v2p1.txt",
            Builtin::Glider => "data/encounter-models/glider_v1.txt",
            Builtin::Terminal => "data/encounter-models/terminal_v3_opensky_encounter_model.txt",
        }
    }

    /// The file's text (540, 180 and 630 KB).
    pub fn text(self) -> &'static str {
        match self {
            Builtin::Uncor => {
                include_str!("../../../data/encounter-models/uncor_1200code_v2p1.txt")
            }
            Builtin::Glider => include_str!("../../../data/encounter-models/glider_v1.txt"),
            Builtin::Terminal => include_str!(
                "../../../data/encounter-models/terminal_v3_opensky_encounter_model.txt"
            ),
        }
    }

    /// The variables sampled at fixed bins (from 0): for the 1200-code model the geographic
    /// domain 1 (mainland USA) and airspace class 4 (other than B, C, D: E and G, where
    /// non-towered fields are); for the terminal model its airspace class 4 too.
    pub fn presets(self) -> &'static [(&'static str, usize)] {
        match self {
            Builtin::Uncor => &[("G", 0), ("A", 3)],
            Builtin::Glider => &[],
            Builtin::Terminal => &[("airspace_class", 3)],
        }
    }

    /// The builtin called `name`.
    pub fn from_name(name: &str) -> Option<Builtin> {
        Builtin::ALL.into_iter().find(|b| b.name() == name)
    }

    /// The parsed model.
    pub fn model(self) -> Result<Model> {
        parse::parse(self.text(), Path::new(self.path()))
    }
}

/// A model file of the user's, read within [`parse::MAX_MODEL_BYTES`].
pub fn read(path: &Path) -> Result<Model> {
    let bytes = crate::files::read_limited(path, parse::MAX_MODEL_BYTES, "encounter model")?;
    parse::parse(crate::files::utf8(&bytes, path)?, path)
}

/// What makes encounters: a model's pairs of uncorrelated tracks or its terminal geometry, or
/// the field simulator's scenarios.
#[derive(Clone, Debug)]
pub enum Generator<'m> {
    Pairs(pair::Pairs<'m>),
    Terminal(terminal::Terminal<'m>),
    Field(scenario::Scenarios),
}

/// Mixed into every encounter's seed, apart from the simulator's other streams.
const ENCOUNTER_STREAM: u64 = 0xE5C0_0517;

impl<'m> Generator<'m> {
    /// The generator `model`'s variables call for, with `presets` (label, bin from 0): a model
    /// with the terminal geometry's variables is correlated, one with a transition network and
    /// the variables of [`track::LABELS`] uncorrelated.
    pub fn new(model: &'m Model, presets: &[(&str, usize)]) -> Result<Generator<'m>> {
        if terminal::Terminal::fits(model) {
            return Ok(Generator::Terminal(terminal::Terminal::new(
                model, presets,
            )?));
        }
        let sampler = track::Uncorrelated::new(model)?;
        Ok(Generator::Pairs(pair::Pairs::new(sampler, presets)?))
    }

    /// Encounter `k` of the set of `seed`.
    pub fn encounter(&self, seed: u64, k: u64, stats: &mut Stats) -> Result<Encounter> {
        let mut rng = Rng::new(crate::sim::derive_seed(&[seed, ENCOUNTER_STREAM, k]));
        match self {
            Generator::Pairs(p) => p.encounter(&mut rng, stats),
            Generator::Terminal(t) => t.encounter(&mut rng, stats),
            Generator::Field(s) => s.encounter(k, &mut rng, stats),
        }
    }
}

/// What `--encounter-model` names: a builtin or a file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Source {
    Builtin(Builtin),
    File(PathBuf),
}

impl Source {
    /// `uncor`, `glider`, `terminal` or a path.
    pub fn from_arg(arg: &str) -> Source {
        Builtin::from_name(arg).map_or_else(|| Source::File(arg.into()), Source::Builtin)
    }

    /// The model and its presets (a file's: none).
    pub fn load(&self) -> Result<(Model, &'static [(&'static str, usize)])> {
        match self {
            Source::Builtin(b) => Ok((b.model()?, b.presets())),
            Source::File(p) => match read(p) {
                Err(Error::Io { path, cause }) if cause.kind() == std::io::ErrorKind::NotFound => {
                    Err(Error::Io {
                        path,
                        cause: std::io::Error::new(
                            cause.kind(),
                            format!("{cause} (an encounter model is uncor, glider, terminal or a model file)"),
                        ),
                    })
                }
                r => Ok((r?, &[])),
            },
        }
    }
}
#[cfg(test)]
mod tests;
