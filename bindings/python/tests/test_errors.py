"""Every error class as a Python exception: bad rows name their index and column, a bad weights
file names the tensor, bad options say what to pass."""

from __future__ import annotations

import json
import struct

import numpy as np
import pandas as pd
import pytest

import ascent
from conftest import LFBO, REPO, no_scene_warning


def with_value(tracks, position, column, value):
    df = tracks.copy()
    df.index = pd.Index([f"row-{i}" for i in range(len(df))])
    df[column] = df[column].astype(object) if value is None else df[column]
    df.iloc[position, df.columns.get_loc(column)] = value
    return df


@pytest.mark.parametrize(
    "column, value, message",
    [
        ("latitude", np.nan, "latitude nan"),
        ("latitude", 91.5, "outside -90 to 90"),
        ("longitude", -181.0, "outside -180 to 180"),
        ("altitude", np.nan, "altitude NaN"),
        ("altitude", 250_000, "outside ±100000"),
        ("timestamp", pd.NaT, "timestamp is NaN"),
        ("icao24", None, "icao24 is missing"),
    ],
)
def test_a_bad_value_names_its_row_and_column(cpu, tracks, column, value, message):
    df = with_value(tracks, 37, column, value)
    with pytest.raises(ascent.InvalidRowError) as e:
        cpu.predict_tracks(df, scene=LFBO)
    err = e.value
    assert isinstance(err, ValueError)
    assert (err.index, err.position, err.column) == ("row-37", 37, column)
    assert "'row-37'" in str(err) and repr(column) in str(err)
    assert message.lower() in str(err).lower()


def test_times_going_backwards_within_an_aircraft(cpu, tracks):
    df = tracks.copy()
    rows = np.flatnonzero(df.icao24 == "39ac45")
    a, b = rows[10], rows[11]
    df.iloc[[a, b]] = df.iloc[[b, a]].to_numpy()  # two rows of one aircraft swapped
    with pytest.raises(ascent.InvalidRowError, match="goes back from") as e:
        cpu.predict_tracks(df, scene=LFBO)
    assert e.value.index == df.index[b] and e.value.column == "timestamp"
    # Rows of different aircraft may interleave in any order; a repeated time is refused.
    df = tracks.copy()
    df.iloc[b, df.columns.get_loc("timestamp")] = df.timestamp.iloc[a]
    with pytest.raises(ascent.InvalidRowError, match="repeats"):
        cpu.predict_tracks(df, scene=LFBO)


def test_a_text_in_a_number_column_names_its_row(cpu, tracks):
    df = tracks.astype({"altitude": object})
    df.loc[5, "altitude"] = "FL120"
    with pytest.raises(ascent.InvalidRowError, match="'FL120' is not a number") as e:
        cpu.predict_tracks(df, scene=LFBO)
    assert e.value.index == 5 and e.value.column == "altitude"


def test_missing_columns_and_wrong_types(cpu, tracks):
    with pytest.raises(ValueError, match="'altitude'"):
        cpu.predict_tracks(tracks.drop(columns="altitude"), scene=LFBO)
    with pytest.raises(TypeError, match="DataFrame"):
        cpu.predict_tracks([1, 2, 3])
    with pytest.raises(ValueError, match="nothing to forecast"):
        cpu.predict_tracks(tracks.iloc[:0], scene=LFBO)


def bad_weights(tmp_path, name, shape):
    """The embedded model's file with tensor `name` declared with `shape` (same byte count)."""
    raw = (REPO / "weights" / "ascent-kbtp-h11-k5.safetensors").read_bytes()
    n = struct.unpack("<Q", raw[:8])[0]
    header = json.loads(raw[8 : 8 + n])
    header[name]["shape"] = shape
    h = json.dumps(header).encode()
    h += b" " * (-len(h) % 8)
    p = tmp_path / "bad.safetensors"
    p.write_bytes(struct.pack("<Q", len(h)) + h + raw[8 + n :])
    return p


def test_a_bad_weights_file_names_the_tensor(tmp_path):
    p = bad_weights(tmp_path, "decoder.pitch.linear1.weight", [128, 256])
    with pytest.raises(ascent.WeightsError, match=r"decoder\.pitch\.linear1\.weight") as e:
        ascent.Predictor(weights=p, backend="cpu")
    assert "256" in str(e.value) and "128" in str(e.value)
    assert isinstance(e.value, ValueError)
    garbage = tmp_path / "garbage.safetensors"
    garbage.write_bytes(b"\x10\x00\x00\x00\x00\x00\x00\x00not json at all!")
    with pytest.raises(ascent.WeightsError):
        ascent.Predictor(weights=garbage)
    with pytest.raises(FileNotFoundError):
        ascent.Predictor(weights=tmp_path / "absent.safetensors")


def test_bad_options():
    with pytest.raises(ascent.ConfigError, match="unknown backend `tpu`"):
        ascent.Predictor(backend="tpu")
    with pytest.raises(ValueError, match="no embedded model `h99`"):
        ascent.Predictor(model="h99")
    with pytest.raises(ValueError, match="not both"):
        ascent.Predictor(model="h11-k5", weights="x.safetensors")
    with pytest.raises(ValueError, match="between 1 and 256"):
        ascent.Predictor(backend="cpu", threads=0)
    with pytest.raises(OverflowError):
        ascent.Predictor(backend="cpu", threads=-1)


def test_bad_scenes_and_envelopes(cpu, tracks, tmp_path):
    with pytest.raises(ascent.ConfigError, match="scene: no 'origin_lat_deg', 'origin_lon_deg'"):
        cpu.predict_tracks(tracks, scene={"name": "X"})
    lfbo = json.loads(LFBO.read_text())
    for key, value, what in (("origin_lat_deg", float("nan"), "not finite"),
                             ("x_bearing_deg", None, "not a number"),
                             ("name", 7, "not a string")):
        with pytest.raises(ascent.ConfigError, match=f"scene: {key} .* {what}"):
            cpu.predict_tracks(tracks, scene={**lfbo, key: value})
    # numpy numbers are numbers
    np_scene = {**lfbo, **{k: np.float32(lfbo[k]) for k in ("origin_lat_deg", "origin_lon_deg")}}
    with no_scene_warning():
        assert len(cpu.predict_tracks(tracks, scene=np_scene)) > 0
    bad = tmp_path / "scene.json"
    bad.write_text('{"name": "X", "origin_lat_deg": 95, "origin_lon_deg": 0, "x_bearing_deg": 0}')
    with pytest.raises(ascent.ConfigError, match="not a place on Earth"):
        cpu.predict_tracks(tracks, scene=bad)
    bad.write_text("{")
    with pytest.raises(ascent.ConfigError, match="scene.json"):
        cpu.predict_tracks(tracks, scene=bad)
    with pytest.raises(ValueError, match="radius_km"):
        cpu.predict_tracks(tracks, scene=LFBO, radius_km=10_000)


def test_a_narrow_envelope_skips_with_the_reason(cpu, tracks):
    with no_scene_warning():
        df = cpu.predict_tracks(tracks, scene=LFBO, ceiling_ft=1200)
    reasons = {s["icao24"]: s["reason"] for s in df.attrs["skipped"]}
    assert "outside the plausibility envelope" in reasons["39b415"] or "outside the plausibility envelope" in reasons["39ac45"]
    assert len(df.attrs["skipped"]) + df.icao24.nunique() == 3
