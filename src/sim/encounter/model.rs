//! A whole encounter model as one parameter file holds it: the initial network, the transition
//! network if the model has one, the values of every initial variable's bins, and the rates at
//! which values move within their bins.

use std::path::PathBuf;

use super::network::Network;
use super::values::Values;

/// The dynamic part of a model: a network over the initial variables at time `t` and the
/// variables at `t + 1` that are sampled from them each second.
#[derive(Clone, Debug, PartialEq)]
pub struct Transition {
    /// Its first variables are those of the initial network (`\dot h` there is `\dot h(t)`
    /// here); the others are the `(t+1)` variables, the only ones with tables.
    pub network: Network,
    /// For each initial variable, the index of its `(t+1)` variable, if it has one (MATLAB's
    /// `temporal_map`).
    pub next: Vec<Option<usize>>,
}

/// A parsed and checked model file.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    /// Where it came from (a path, or the embedded file's name), for messages.
    pub origin: PathBuf,
    /// The network of initial conditions; every variable has a table.
    pub initial: Network,
    pub transition: Option<Transition>,
    /// The values of each initial variable's bins (`# boundaries`).
    pub values: Vec<Values>,
    /// Per initial variable, the chance per second that its value is drawn again within its bin
    /// (`# resample_rates`), 0 to 1.
    pub resample_rates: Vec<f64>,
}

impl Model {
    /// The index of the initial variable labelled `label`.
    pub fn variable(&self, label: &str) -> Option<usize> {
        self.initial.index(label)
    }

    /// The variables of the initial network that change over time (those with a `(t+1)`).
    pub fn dynamic(&self) -> Vec<usize> {
        match &self.transition {
            Some(t) => (0..t.next.len()).filter(|&i| t.next[i].is_some()).collect(),
            None => Vec::new(),
        }
    }
}
