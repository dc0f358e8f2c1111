//! The `status` object of each `watch --out-jsonl` line: the feed, the tracker, every output's
//! counters and what each stage of the update cost, typed (docs/LIVE.md, "The JSONL record").

use ascent::conflict::Probe;
use ascent::live::clock::ClockCounts;
use ascent::live::feed::FeedStats;
use ascent::live::tracker::Counts;
use ascent::output::record::RecordStats;
use ascent::serve::map::ServerStats;
use serde::Serialize;

use super::cockpit::{FlarmStats, Gdl90Stats};
use super::gdl90_discover::DiscoveryStats;

/// One update's status; `None` outputs are the ones not asked for (serialized as `null`).
#[derive(Serialize)]
pub struct Status<'a> {
    pub feed: &'a FeedStats,
    /// Aircraft with a track slot, forecast or not.
    pub tracked: usize,
    pub predicted: usize,
    pub skipped: usize,
    pub alerts: usize,
    pub probe: &'a Probe,
    pub tracker: &'a Counts,
    pub clock: &'a ClockCounts,
    pub clock_warning: Option<String>,
    pub record: Option<&'a RecordStats>,
    pub gdl90: Option<&'a Gdl90Stats>,
    pub gdl90_discover: Option<&'a DiscoveryStats>,
    pub flarm: Option<&'a FlarmStats>,
    pub http: Option<ServerStats>,
    pub backend: &'a str,
    /// How `--backend auto` chose the backend: both candidates' times on a forward pass
    /// (`measured a forward pass of 32 aircraft: gpu ... ms, cpu ... ms; kept the CPU`), or why
    /// the GPU was passed over; `null` for the other backends.
    pub backend_auto: Option<&'a str>,
    pub latency_ms: Stages,
    /// How late this update started against the feed's clock, wall-clock ms (a live feed, or a
    /// replay at `--speed N`; 0 on time).
    pub late_ms: f64,
    /// Updates not run so far because the one before ran past their time: the watch skips
    /// ahead to the feed's clock rather than queue them (every report is still read).
    pub updates_skipped: u64,
    /// The fields of a region's watch (`--fields`, `--icao`), else `null`.
    pub fields: Option<usize>,
    /// The model in use (its file, SHA-256, when loaded, the fields it trained at) and what its
    /// live reloads did.
    pub model: &'a super::watch_model::ModelStatus,
    /// Addresses reporting two places at once now (shared, duplicated or spoofed): tracked, not
    /// forecast or alerted (`tracker.two_places` counts them).
    pub two_places: Vec<String>,
}

/// What each stage of an update took, ms.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Stages {
    /// Reading and parsing the feed up to the update time; on a live feed mostly waiting for
    /// its data, so not part of `update`.
    pub ingest: f64,
    /// The clock policy, the tracker and expiry.
    pub track: f64,
    /// Resampling every track into the model's history.
    pub histories: f64,
    /// The forward pass.
    pub forward: f64,
    /// The conflict probe.
    pub probe: f64,
    /// The outputs before this line: the recording, the cockpit outputs, the GeoJSON file, the
    /// live map's hand-over (writing this line itself is not in it: `cargo bench --bench watch`
    /// measures it).
    pub write: f64,
    /// Serializing and writing the previous update's JSONL line (0 for the first): with
    /// `update`, what an update costs in all.
    pub previous_line: f64,
    /// `track` to `write`: what the update cost, waiting excluded.
    pub update: f64,
}
