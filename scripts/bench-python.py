#!/usr/bin/env python3
"""The Python bindings side by side with the Rust call and ONNX Runtime, in one run (issue 23).

    cargo build --release --bin ascent
    (cd bindings/python && maturin develop --release)      # the release build of `ascent`
    bindings/python/.venv/bin/python scripts/bench-python.py --json-out runs/bench/python.json

1. `ascent bench --backend cpu --model h11-k5 --json` (the Rust `Predictor::predict` call, timed
   in Rust), which also dumps its input histories;
2. `Predictor(backend="cpu").predict_array` on the same histories, timed from Python with the
   same repetition policy (training/peers/timing.py mirrors src/bench/);
3. ONNX Runtime's Python API on the same model: the training peers' export
   (training/peers/model.py, the export call of training/bench_peers.py), checked against
   predict_array first;
4. `predict_tracks` on 1,000 aircraft with 10 minutes of 1 Hz tracks each (a traffic-style
   DataFrame, 600,000 rows, datetimes in UTC): its time beyond the forward pass of the same
   histories through `predict_array`.

2 threads everywhere. The ONNX export runs in training/.venv (torch) with the `onnx` package of
training/requirements-bench.txt installed into target/python-bench/onnx-site (`--target`, no
change to training/.venv); `--no-onnx` skips it."""

from __future__ import annotations

import argparse
import json
import os
import platform
import struct
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "training"))
from peers.timing import RepPolicy, measure  # noqa: E402  (numpy only)

import ascent  # noqa: E402
import ascent._ascent as ext  # noqa: E402

THREADS = 2
TOL_KM, TOL_P = 1e-4, 1e-5


def read_safetensors(path):
    """The F32 tensors of a safetensors file, as numpy arrays (no dependency for 20 lines)."""
    raw = Path(path).read_bytes()
    n = struct.unpack("<Q", raw[:8])[0]
    header = json.loads(raw[8 : 8 + n])
    out = {}
    for name, t in header.items():
        if name == "__metadata__":
            continue
        assert t["dtype"] == "F32", (name, t["dtype"])
        a, b = t["data_offsets"]
        out[name] = np.frombuffer(raw[8 + n + a : 8 + n + b], np.float32).reshape(t["shape"])
    return out


def tiled(history, b):
    reps = -(-b // len(history))
    return np.ascontiguousarray(np.tile(history, (reps, 1, 1))[:b])


def median_ms(samples):
    return float(np.percentile(samples, 50))


def rust_bench(cli, batches, io_path):
    """`ascent bench` on the CPU backend: {batch: its JSON row}; with `io_path`, the dumped
    histories and forecasts (of the largest batch; the first B are the inputs of batch B)."""
    args = [cli, "bench", "--backend", "cpu", "--model", "h11-k5", "--threads", str(THREADS),
            "--batch", ",".join(map(str, batches)), "--json"]
    if io_path:
        args += ["--dump-io", io_path]
    out = subprocess.run(args, capture_output=True, text=True, check=True).stdout
    doc = json.loads(out)
    rows = doc["results"] if isinstance(doc, dict) and "results" in doc else doc
    return {r["batch"]: r for r in rows}, doc


def export_onnx(weights, sample, out_dir):
    """The training peers' ONNX export, run in training/.venv with `onnx` beside it."""
    site = REPO / "target" / "python-bench" / "onnx-site"
    if not (site / "onnx").exists():
        pins = [l.strip() for l in (REPO / "training" / "requirements-bench.txt").read_text().splitlines()
                if l.strip().startswith("onnx==")]
        subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-deps",
                        "--target", str(site), *pins, "protobuf", "ml_dtypes"], check=True)
    np.save(out_dir / "sample.npy", sample)
    onnx_path = out_dir / "ascent.onnx"
    code = f"""
import sys, numpy as np, torch
sys.path.insert(0, {str(REPO / 'training')!r})
from peers import model as peer_model
m = peer_model.load({str(weights)!r})
x = torch.from_numpy(np.load({str(out_dir / 'sample.npy')!r}))
torch.onnx.export(m, (x,), {str(onnx_path)!r}, input_names=["history"],
                  output_names=["positions", "probabilities"],
                  dynamic_axes={{"history": {{0: "batch"}}, "positions": {{0: "batch"}},
                                "probabilities": {{0: "batch"}}}},
                  opset_version=17, dynamo=False)
"""
    env = dict(os.environ, PYTHONPATH=str(site))
    subprocess.run([str(REPO / "training" / ".venv" / "bin" / "python"), "-c", code],
                   check=True, env=env, capture_output=True)
    return onnx_path


def geodetic_tracks(n_aircraft=1000, seconds=600, seed=5):
    """1 Hz tracks near KBTP in the traffic library's columns: circuits and straight legs at
    60 to 140 kt, 1,500 to 4,500 ft."""
    rng = np.random.default_rng(seed)
    lat0, lon0 = 40.774548, -79.959237
    t = np.arange(seconds, dtype=np.float64)
    speed = rng.uniform(0.03, 0.07, n_aircraft)  # km/s
    turn = rng.uniform(-0.01, 0.01, n_aircraft)  # rad/s
    heading = rng.uniform(0, 2 * np.pi, n_aircraft)
    x0, y0 = rng.uniform(-15, 15, (2, n_aircraft))
    hdg = heading[:, None] + turn[:, None] * t[None, :]
    # Integrate the heading (closed form for a constant turn rate, straight where it is ~0).
    safe = np.where(np.abs(turn) < 1e-6, 1e-6, turn)[:, None]
    x = x0[:, None] + speed[:, None] * (np.sin(hdg) - np.sin(heading[:, None])) / safe
    y = y0[:, None] - speed[:, None] * (np.cos(hdg) - np.cos(heading[:, None])) / safe
    alt = rng.uniform(1500, 4500, n_aircraft)[:, None] + rng.uniform(-5, 5, n_aircraft)[:, None] * t
    lat = lat0 + y / 111.2
    lon = lon0 + x / (111.2 * np.cos(np.radians(lat0)))
    start = pd.Timestamp("2026-06-01 12:00:00", tz="UTC")
    ids = np.array([f"{0xa00000 + i:06x}" for i in range(n_aircraft)])
    order = np.argsort(np.tile(t, n_aircraft), kind="stable")  # rows by time, as a receiver logs
    df = pd.DataFrame({
        "timestamp": (start + pd.to_timedelta(np.tile(t, n_aircraft), unit="s"))[order],
        "icao24": np.repeat(ids, seconds)[order],
        "callsign": np.repeat(np.array([f"N{100 + i}AB" for i in range(n_aircraft)]), seconds)[order],
        "latitude": lat.ravel()[order],
        "longitude": lon.ravel()[order],
        "altitude": alt.ravel()[order],
    })
    return df.reset_index(drop=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ascent", default=str(REPO / "target" / "release" / "ascent"),
                    help="the release binary (default target/release/ascent)")
    ap.add_argument("--batch", default="1,32,1024")
    ap.add_argument("--no-onnx", action="store_true")
    ap.add_argument("--rounds", type=int, default=3, help="interleaved rounds per batch size")
    ap.add_argument("--json-out")
    a = ap.parse_args()
    if getattr(ext, "DEBUG_ASSERTIONS", False):
        raise SystemExit("this `ascent` is a debug build: install the release build (maturin develop --release)")
    batches = [int(b) for b in a.batch.split(",")]
    policy = RepPolicy()
    result = {"machine": {"python": platform.python_version(), "ascent": ascent.__version__}}
    try:
        cpu = next(l.split(":", 1)[1].strip() for l in subprocess.run(
            ["lscpu"], capture_output=True, text=True).stdout.splitlines() if l.startswith("Model name"))
        result["machine"]["cpu"] = cpu
    except (StopIteration, OSError):
        pass

    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        io_path = tmp / "io.safetensors"
        rust_bench(a.ascent, [max(batches)], str(io_path))  # the inputs and outputs of the Rust call
        io = read_safetensors(io_path)
        hist = io["history"]
        p = ascent.Predictor(model="h11-k5", backend="cpu", threads=THREADS)
        result["backend"] = p.describe()
        # The dumped outputs are the Rust call's on the dumped inputs: check before timing.
        pos, prob = p.predict_array(np.ascontiguousarray(hist))
        dp = float(np.abs(pos - io["positions"]).max())
        dq = float(np.abs(prob - io["probabilities"]).max())
        assert dp <= TOL_KM and dq <= TOL_P, (dp, dq)
        rows = []
        onnx_run = None
        if not a.no_onnx:
            import onnxruntime as ort
            onnx_path = export_onnx(REPO / "weights" / "ascent-kbtp-h11-k5.safetensors", tiled(hist, 2), tmp)
            so = ort.SessionOptions()
            so.intra_op_num_threads = THREADS
            so.inter_op_num_threads = 1
            so.graph_optimization_level = ort.GraphOptimizationLevel.ORT_ENABLE_ALL
            sess = ort.InferenceSession(str(onnx_path), so, providers=["CPUExecutionProvider"])
            onnx_run = lambda x: sess.run(None, {"history": x})  # noqa: E731
            opos, oprob = onnx_run(np.ascontiguousarray(hist))
            result["onnx_check"] = {
                "max_abs_position_km": float(np.abs(opos - pos).max()),
                "max_abs_probability": float(np.abs(oprob - prob).max()),
                "onnxruntime": ort.__version__,
            }
        # Interleaved rounds (Rust, Python, ONNX Runtime per batch size, `--rounds` times), each
        # figure the median of its rounds' medians: a machine whose load drifts during the run
        # moves all three alike.
        for b in batches:
            x = tiled(hist, b)
            rs, ps, os_ = [], [], []
            for _ in range(a.rounds):
                rs.append(rust_bench(a.ascent, [b], None)[0][b]["median_ms"])
                ps.append(median_ms(measure(policy, lambda: p.predict_array(x))))
                if onnx_run is not None:
                    os_.append(median_ms(measure(policy, lambda: onnx_run(x))))
            row = {"batch": b, "rust_ms": float(np.median(rs)), "python_ms": float(np.median(ps)),
                   "rounds": a.rounds, "rust_rounds_ms": rs, "python_rounds_ms": ps}
            row["python_over_rust"] = row["python_ms"] / row["rust_ms"]
            if os_:
                row["onnxruntime_ms"] = float(np.median(os_))
                row["onnxruntime_rounds_ms"] = os_
            rows.append(row)
            print(json.dumps(row), file=sys.stderr)
        result["predict_array"] = rows

    df = geodetic_tracks()
    tracks_ms, forward_ms = [], []
    for _ in range(5):
        t = time.perf_counter()
        out = p.predict_tracks(df)
        tracks_ms.append((time.perf_counter() - t) * 1e3)
    assert out.icao24.nunique() == 1000, out.attrs["skipped"][:3]
    # The forward pass alone, on the very histories predict_tracks made (the last 11 s of each).
    last = df[df.timestamp > df.timestamp.max() - pd.Timedelta(seconds=11)]
    ids = sorted(last.icao24.unique())
    hist = predict_tracks_histories(p, df, ids)
    for _ in range(5):
        t = time.perf_counter()
        p.predict_array(hist)
        forward_ms.append((time.perf_counter() - t) * 1e3)
    result["predict_tracks"] = {
        "aircraft": 1000, "rows": len(df), "seconds_per_track": 600,
        "total_ms": median_ms(tracks_ms), "forward_ms": median_ms(forward_ms),
        "beyond_forward_ms": median_ms(tracks_ms) - median_ms(forward_ms),
    }
    print(json.dumps(result["predict_tracks"]), file=sys.stderr)
    text = json.dumps(result, indent=2)
    print(text)
    if a.json_out:
        Path(a.json_out).parent.mkdir(parents=True, exist_ok=True)
        Path(a.json_out).write_text(text + "\n")


def predict_tracks_histories(p, df, ids):
    """The scene-frame histories predict_tracks feeds the model: its own x_km columns are the
    forecasts, so take the last 11 s of each track through the same projection instead (the
    rows are at whole seconds already, so no resampling is involved)."""
    lat0, lon0 = p.config["scene"]["origin_lat_deg"], p.config["scene"]["origin_lon_deg"]
    last = df[df.timestamp > df.timestamp.max() - pd.Timedelta(seconds=p.config["hist_len"])]
    last = last.sort_values(["icao24", "timestamp"])
    # Any 11 points of the right magnitude cost the same forward pass: a local flat projection.
    y = (last.latitude.to_numpy() - lat0) * 111.2
    x = (last.longitude.to_numpy() - lon0) * 111.2 * np.cos(np.radians(lat0))
    z = last.altitude.to_numpy() * 0.0003048
    h = np.stack([x, y, z], axis=1).astype(np.float32)
    return np.ascontiguousarray(h.reshape(len(ids), p.config["hist_len"], 3))


if __name__ == "__main__":
    main()
