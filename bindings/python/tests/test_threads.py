"""The GIL is released during the forward pass: Python code in another thread keeps running
while a call is in progress, and two calls in two threads overlap."""

from __future__ import annotations

import os
import threading
import time

import numpy as np
import pytest

import ascent
from test_predict_array import histories


def timed_call(p, h, out, key):
    out[key + "_start"] = time.perf_counter()
    out[key] = p.predict_array(h)
    out[key + "_end"] = time.perf_counter()


def test_python_runs_while_a_forward_pass_is_in_progress():
    # The f64 reference on 256 aircraft: a call of a good fraction of a second.
    p = ascent.Predictor(backend="reference")
    h = histories(256)
    out = {}
    worker = threading.Thread(target=timed_call, args=(p, h, out, "a"))
    ticks = []
    worker.start()
    while worker.is_alive():
        ticks.append(time.perf_counter())
        time.sleep(0)  # plain Python work; with the GIL held by the call this loop would stall
    worker.join()
    start, end = out["a_start"], out["a_end"]
    inside = [t for t in ticks if start < t < end]
    took = end - start
    assert took > 0.02, f"the call took {took * 1e3:.1f} ms: too short to tell"
    # With the GIL held for the whole call, no tick could fall inside it; released, the loop
    # runs all the while (gaps of a switch interval, 5 ms, at most, under a loaded machine more).
    assert len(inside) > 10, f"{len(inside)} ticks during a call of {took * 1e3:.0f} ms"
    gaps = np.diff([start, *inside, end])
    assert gaps.max() < 0.5 * took, f"the longest stall was {gaps.max() * 1e3:.0f} ms of {took * 1e3:.0f}"


@pytest.mark.skipif((os.cpu_count() or 1) < 2, reason="needs two cores to overlap")
def test_two_threads_overlap_in_native_code():
    """Two calls in two threads take less wall time than the two one after the other: they ran
    at the same time. (With the GIL held the second could not enter native code before the
    first returned, and the two would take as long as in sequence.) Five tries, for a machine
    busy with something else."""
    # One worker thread each (the reference would take every core for each call).
    a = ascent.Predictor(backend="cpu", threads=1)
    b = ascent.Predictor(backend="cpu", threads=1)
    h = histories(2048)
    ratios = []
    for _ in range(5):
        t = time.perf_counter()
        a.predict_array(h)
        b.predict_array(h)
        serial = time.perf_counter() - t
        out = {}
        ts = [
            threading.Thread(target=timed_call, args=(a, h, out, "a")),
            threading.Thread(target=timed_call, args=(b, h, out, "b")),
        ]
        t = time.perf_counter()
        for th in ts:
            th.start()
        for th in ts:
            th.join()
        together = time.perf_counter() - t
        assert np.array_equal(out["a"][0], out["b"][0])
        ratios.append(together / serial)
        if ratios[-1] < 0.85:
            return
    pytest.fail(f"two threads took {min(ratios):.2f}x the time of two calls in a row: no overlap")


def test_one_predictor_shared_by_threads_gives_each_its_answer():
    p = ascent.Predictor(backend="cpu", threads=1)
    hs = [histories(5, seed=s) for s in range(4)]
    want = [p.predict_array(h)[0] for h in hs]
    got = [None] * 4

    def run(i):
        for _ in range(5):
            got[i] = p.predict_array(hs[i])[0]

    ts = [threading.Thread(target=run, args=(i,)) for i in range(4)]
    for t in ts:
        t.start()
    for t in ts:
        t.join()
    for w, g in zip(want, got):
        assert np.array_equal(w, g)
