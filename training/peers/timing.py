"""The repetition policy and statistics of src/bench/timer.rs and stats.rs, so peers are timed
exactly like ours: warm-up calls, then timed calls until both a minimum count and a minimum time
are reached, capped by a maximum count and (after 3 calls) a maximum time; median and p90 with
linear interpolation between ranks (numpy's default, as ours)."""

import time
from dataclasses import dataclass

import numpy as np

MIN_REPS_AFTER_CAP = 3


@dataclass
class RepPolicy:
    warmup: int = 3
    min_reps: int = 10
    min_time_s: float = 1.0
    max_reps: int = 10_000
    max_time_s: float = 20.0

    def wants_more(self, reps, spent_s):
        if reps >= self.max_reps:
            return False
        if spent_s >= self.max_time_s and reps >= min(MIN_REPS_AFTER_CAP, self.min_reps):
            return False
        return reps < self.min_reps or spent_s < self.min_time_s


def measure(policy, f):
    """Wall time of each timed call of `f`, in milliseconds."""
    for _ in range(policy.warmup):
        f()
    samples, spent = [], 0.0
    while policy.wants_more(len(samples), spent):
        t = time.perf_counter()
        f()
        dt = time.perf_counter() - t
        spent += dt
        samples.append(dt * 1e3)
    return samples


def summary(batch, samples_ms, flops_per_aircraft):
    """One result row in the JSON schema of `ascent bench --json`."""
    med = float(np.percentile(samples_ms, 50))
    return {
        "batch": batch,
        "reps": len(samples_ms),
        "min_ms": float(min(samples_ms)),
        "median_ms": med,
        "p90_ms": float(np.percentile(samples_ms, 90)),
        "aircraft_per_s": batch / (med / 1e3),
        "dispatches": 0,
        "submissions": 0,
        "gflops": flops_per_aircraft * batch / (med / 1e3) / 1e9,
    }


def flops_per_aircraft(c):
    """The FLOP count of src/bench/flops.rs (see its doc for the formula)."""
    t, d, f, g, k, tf = (c[n] for n in ("hist_len", "d_model", "ffn_dim", "head_hidden", "modes", "fut_len"))
    lin = lambda rows, i, o: 2 * rows * i * o
    tokens = lin(t, 3, d) + lin(t, 1, d)
    block = lin(t, d, 3 * d) + 2 * (2 * t * t * d) + lin(t, d, d) + lin(t, d, f) + lin(t, f, d)
    pose = lin(1, 7, d) + lin(1, d, d)
    heads = k * (4 * (lin(1, d, g) + lin(1, g, g)) + lin(1, g, 5 * tf + 1))
    return tokens + c["n_layers"] * block + pose + heads
