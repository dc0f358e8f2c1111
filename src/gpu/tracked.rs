//! Forecasts keyed by the caller's aircraft ids, so that one bad track fails alone.

use std::fmt;

use crate::forecast::Predictions;

/// A caller's stable identity for an aircraft (an ICAO 24-bit address, a track number): the
/// engine only compares and reports it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct AircraftId(pub u64);

impl fmt::Display for AircraftId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "#{}", self.0)
    }
}

/// An aircraft that was not forecast, and why.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Failure {
    pub id: AircraftId,
    /// What is wrong with its history (its length, the first non-finite point) or its id.
    pub reason: String,
}

/// The result of [`Engine::predict_tracked`](super::Engine::predict_tracked).
#[derive(Clone, Debug, PartialEq)]
pub struct TrackedForecast {
    /// The forecast aircraft, in the order given; row `i` of `predictions` is `ids[i]`.
    pub ids: Vec<AircraftId>,
    pub predictions: Predictions,
    /// The aircraft that were not forecast, in the order given.
    pub failures: Vec<Failure>,
}

impl TrackedForecast {
    /// The row of `id` in [`predictions`](Self::predictions), if it was forecast.
    pub fn row(&self, id: AircraftId) -> Option<usize> {
        self.ids.iter().position(|&i| i == id)
    }
}
