//! Live traffic: the receiver outputs people already run (SBS-1 on port 30003, dump1090's and
//! readsb's `aircraft.json`), a tracker that turns their reports into model histories, and the
//! update loop of `ascent watch` (docs/LIVE.md).

pub mod aircraft_json;
pub mod clock;
#[cfg(not(target_arch = "wasm32"))]
pub mod feed;
pub mod report;
pub mod sbs;
#[cfg(not(target_arch = "wasm32"))]
pub mod session;
pub mod time;
pub mod tracker;
#[cfg(not(target_arch = "wasm32"))]
pub mod update;

pub use report::{Icao, Report};
