//! Track data and every reader of it: TrajAir scene files and the per-aircraft histories taken
//! from them, geodetic CSVs, scene definitions and the runway database they are built from, and
//! the receiver formats (SBS-1 lines and their times, dump1090's aircraft.json) parsed into
//! [`Report`]s.

pub mod aircraft_json;
pub mod dataset;
pub mod envelope;
pub mod geodetic;
pub mod geodetic_csv;
pub mod history;
pub mod input;
pub mod report;
pub mod runways;
pub mod sbs;
pub mod scene_file;
pub mod scene_json;
pub mod scene_writer;
pub mod time;
pub mod windows;

pub use envelope::Envelope;
pub use history::{select_histories, select_histories_in, Selection, Skipped};
pub use report::{Icao, Report};
pub use scene_file::{Row, SceneFile};
