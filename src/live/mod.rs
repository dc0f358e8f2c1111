//! Live traffic: the feeds people already run (SBS-1 on port 30003, dump1090's and readsb's
//! `aircraft.json`, read by `data::sbs` and `data::aircraft_json`), the clock policy, a tracker
//! that turns their reports into model histories, and the update loop of `ascent watch`
//! (docs/LIVE.md). Readers live in `data/`, writers in `output/`; this module only moves reports
//! from one to the other.

pub mod clock;
#[cfg(not(target_arch = "wasm32"))]
pub mod feed;
mod samples;
#[cfg(not(target_arch = "wasm32"))]
pub mod session;
pub mod tracker;
#[cfg(not(target_arch = "wasm32"))]
pub mod update;

pub use crate::data::{Icao, Report};
