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
    """While one thread is inside a long call, another completes many calls of its own: the two
    ran in native code at the same time. With the GIL held through a call, the second thread could
    not even start one until the first returned (at most a call or two slip in at the edges,
    before the first takes the GIL back). Counted, not timed: a loaded machine slows both threads
    alike and changes the count, not the verdict."""
    # One worker thread each (the reference would take every core for each call).
    a = ascent.Predictor(backend="cpu", threads=1)
    b = ascent.Predictor(backend="cpu", threads=1)
    big, small = histories(4096), histories(2, seed=7)
    want = b.predict_array(small)[0]
    out = {}
    worker = threading.Thread(target=timed_call, args=(a, big, out, "a"))
    calls = []
    worker.start()
    while worker.is_alive():
        t0 = time.perf_counter()
        got = b.predict_array(small)[0]
        calls.append((t0, time.perf_counter()))
        assert np.array_equal(got, want)
    worker.join()
    start, end = out["a_start"], out["a_end"]
    inside = sum(1 for t0, t1 in calls if start < t0 and t1 < end)
    assert end - start > 0.02, f"the long call took {(end - start) * 1e3:.1f} ms: too short to tell"
    assert inside > 20, f"{inside} calls completed during a call of {(end - start) * 1e3:.0f} ms"
    assert np.array_equal(out["a"][0][:2], a.predict_array(big[:2])[0])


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
