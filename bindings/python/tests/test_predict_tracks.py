"""predict_tracks against `ascent predict` on the same tracks: the same forecasts (1e-4 km,
1e-5 in probability), the same skipped aircraft, and geodetic columns that match the CLI's
GeoJSON."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

import ascent
from conftest import LFBO, cli_json, no_scene_warning, run_cli, unix_seconds

# Times to forecast from, seconds before the last whole second of the data (None: the latest).
BEFORE_END = [None, 45, 200]


def t0_and_end(tracks):
    t = unix_seconds(tracks.timestamp)
    return math.ceil(t.min()), math.floor(t.max())


def at_and_frame(tracks, before):
    t0, end = t0_and_end(tracks)
    if before is None:
        return None, []
    at = end - before
    return pd.Timestamp(at, unit="s", tz="UTC"), ["--frame", str(at - t0)]


@pytest.mark.parametrize("before", BEFORE_END)
def test_same_forecasts_as_the_cli(cli, cpu, tracks, tracks_csv, before):
    at, frame = at_and_frame(tracks, before)
    with no_scene_warning():
        df = cpu.predict_tracks(tracks, scene=LFBO, at=at)
    want = cli_json(cli, "predict", "--backend", "cpu", "--scene", LFBO, *frame, tracks_csv)
    assert want["aircraft"], "the CLI forecast nobody: the comparison would be empty"
    ids = [a["id"] for a in want["aircraft"]]
    assert sorted(df.icao24.unique()) == sorted(ids)
    k, f = cpu.config["modes"], cpu.config["fut_len"]
    assert len(df) == len(ids) * k * f
    for a in want["aircraft"]:
        mine = df[df.icao24 == a["id"]]
        for rank, m in enumerate(a["modes"]):
            rows = mine[mine["rank"] == rank]
            assert (rows["mode"] == m["mode"]).all()
            assert np.allclose(rows.probability, m["probability"], atol=1e-5, rtol=0)
            pts = np.array(m["points"])
            assert np.allclose(rows.t_s, pts[:, 0])
            got = rows[["x_km", "y_km", "z_km"]].to_numpy()
            assert np.abs(got - pts[:, 1:]).max() <= 1e-4, (a["id"], m["mode"])
    skipped = {(s["icao24"], s["reason"]) for s in df.attrs["skipped"]}
    assert skipped == {(s["id"], s["reason"]) for s in want["skipped"]}
    # The callsign comes from the rows; the forecast time from `at`.
    assert set(df.callsign) <= set(tracks.callsign)
    assert (df.timestamp == df.attrs["at"] + pd.to_timedelta(df.t_s, unit="s")).all()


def test_the_latest_second_is_the_default_and_one_aircraft_is_skipped(cpu, tracks):
    with no_scene_warning():
        df = cpu.predict_tracks(tracks, scene=LFBO)
    _, end = t0_and_end(tracks)
    assert df.attrs["at"] == pd.Timestamp(end, unit="s", tz="UTC")
    # The survey aircraft's track ends 30 s before the others: reported, not dropped silently.
    (s,) = df.attrs["skipped"]
    assert s["icao24"] == "39b861" and s["callsign"] == "PXR31F"
    assert "not seen at frame" in s["reason"]
    assert s["index"] in tracks.index and tracks.loc[s["index"], "icao24"] == "39b861"


def test_geodetic_columns_match_the_cli_geojson(cli, cpu, tracks, tracks_csv):
    with no_scene_warning():
        df = cpu.predict_tracks(tracks, scene=LFBO)
    fc = cli_json(cli, "predict", "--backend", "cpu", "--scene", LFBO, "--format", "geojson", tracks_csv)
    forecasts = [f for f in fc["features"] if f["properties"]["kind"] == "forecast"]
    assert len(forecasts) == df.groupby(["icao24", "mode"]).ngroups > 0
    for feat in forecasts:
        p = feat["properties"]
        rows = df[(df.icao24 == p["id"]) & (df["mode"] == p["mode"])]
        coords = np.array(feat["geometry"]["coordinates"][1:])  # [0] is the position now
        assert len(coords) == len(rows)
        # GeoJSON rounds degrees to 1e-7 and metres to 0.1.
        assert np.abs(rows.longitude.to_numpy() - coords[:, 0]).max() <= 1e-6
        assert np.abs(rows.latitude.to_numpy() - coords[:, 1]).max() <= 1e-6
        assert np.abs(rows.altitude.to_numpy() * 0.3048 - coords[:, 2]).max() <= 0.1
        assert (rows["rank"] == p["rank"]).all()


def test_seconds_and_datetimes_give_the_same_forecasts(cpu, tracks):
    secs = tracks.assign(timestamp=unix_seconds(tracks.timestamp))
    with no_scene_warning():
        a = cpu.predict_tracks(tracks, scene=LFBO)
        b = cpu.predict_tracks(secs, scene=LFBO)
    cols = ["icao24", "mode", "probability", "x_km", "y_km", "z_km", "latitude", "longitude", "altitude"]
    pd.testing.assert_frame_equal(a[cols], b[cols])
    assert b.attrs["at"] == a.attrs["at"].timestamp()
    # Timedeltas are seconds from their zero, in any unit (not their raw ticks); categorical
    # datetimes are datetimes.
    zero = tracks.timestamp.min()
    for unit in ("s", "ms", "us", "ns"):
        rel = tracks.assign(timestamp=(tracks.timestamp - zero).astype(f"timedelta64[{unit}]"))
        with no_scene_warning():
            c = cpu.predict_tracks(rel, scene=LFBO)
        pd.testing.assert_frame_equal(a[cols], c[cols])
        assert c.attrs["at"] == a.attrs["at"].timestamp() - zero.timestamp()
    with no_scene_warning():
        d = cpu.predict_tracks(tracks.assign(timestamp=tracks.timestamp.astype("category")), scene=LFBO)
    pd.testing.assert_frame_equal(a, d)


def test_one_icao24_text_from_two_values_is_refused_naming_the_row(cpu, tracks):
    df = tracks.assign(icao24=tracks.icao24.astype(object))
    df.loc[df.index[0], "icao24"] = 1
    df.loc[df.index[5], "icao24"] = "1"
    with pytest.raises(ascent.InvalidRowError, match="two values with one text") as e:
        cpu.predict_tracks(df, scene=LFBO)
    assert e.value.index == df.index[5] and e.value.column == "icao24"


def test_a_traffic_flight_or_traffic_is_taken_through_its_data(cpu, tracks):
    class Flight:  # the one attribute of traffic's Flight and Traffic that predict_tracks reads
        def __init__(self, data):
            self.data = data

    with no_scene_warning():
        a = cpu.predict_tracks(Flight(tracks), scene=LFBO)
        b = cpu.predict_tracks(tracks, scene=LFBO)
    pd.testing.assert_frame_equal(a, b)


def test_a_scene_dict_is_a_scene_file(cpu, tracks):
    import json

    scene = json.loads(LFBO.read_text())
    with no_scene_warning():
        a = cpu.predict_tracks(tracks, scene=scene)
        b = cpu.predict_tracks(tracks, scene=str(LFBO))
    pd.testing.assert_frame_equal(a, b)


def test_a_scene_warns_where_the_model_never_trained(tracks):
    # The KBTP-only model learned KBTP's frame alone; for the generalist, Francazal (9 km from
    # LFBO, not among its 19 real fields) is a field it never saw, and the warning says that.
    with pytest.warns(UserWarning, match="untested"):
        ascent.Predictor(model="kbtp-h11-k5", backend="cpu").predict_tracks(tracks, scene=LFBO)
    lfbf = {"name": "LFBF", "origin_lat_deg": 43.5456, "origin_lon_deg": 1.3678, "x_bearing_deg": 146.0}
    with pytest.warns(UserWarning, match="trained at 19 real fields.*`LFBF`"):
        ascent.Predictor(backend="cpu").predict_tracks(tracks, scene=lfbf)


def test_a_predictor_lists_the_fields_it_trained_at(cpu, cli):
    # What the warnings rest on, for a caller to check before it forecasts; as `ascent model`.
    names = [f["name"] for f in cpu.fields]
    assert len(names) == 19 and "LFBO" in names, names
    lfbo = next(f for f in cpu.fields if f["name"] == "LFBO")
    assert abs(lfbo["origin_lat_deg"] - 43.6) < 0.1 and abs(lfbo["origin_lon_deg"] - 1.37) < 0.1
    assert float(cpu.metadata["ascent.calibration.temperature"]) > 0
    assert "ascent.config" not in cpu.metadata and "ascent.fields" not in cpu.metadata
    kbtp = ascent.Predictor(model="kbtp-h11-k5", backend="cpu")
    assert kbtp.fields == []
    assert cli_json(cli, "model", "--model", "h11-k5", "--json")["fields"] == cpu.fields


def test_the_model_scene_is_the_default_and_far_tracks_are_refused(cpu, tracks):
    # Toulouse is 6,700 km from KBTP, the model's scene: an error naming the row, not a forecast.
    with pytest.raises(ascent.InvalidRowError, match="km from the scene origin") as e:
        cpu.predict_tracks(tracks)
    assert e.value.index == tracks.index[0]


def test_rows_in_any_aircraft_order_and_a_shuffled_index(cpu, tracks):
    shuffled = tracks.sort_values(["icao24", "timestamp"]).set_index(
        pd.Index([f"r{i}" for i in range(len(tracks))])
    )
    with no_scene_warning():
        a = cpu.predict_tracks(tracks, scene=LFBO)
        b = cpu.predict_tracks(shuffled, scene=LFBO)
    pd.testing.assert_frame_equal(a.drop(columns=[]), b)
    assert b.attrs["skipped"][0]["index"].startswith("r")


def test_forecasts_are_finite_and_probabilities_sum_to_one(cpu, tracks):
    with no_scene_warning():
        df = cpu.predict_tracks(tracks, scene=LFBO, at=pd.Timestamp("2019-05-17 11:27:00", tz="UTC"))
    num = df.select_dtypes("number")
    assert np.isfinite(num.to_numpy()).all()
    sums = df[df.t_s == df.t_s.min()].groupby("icao24").probability.sum()
    assert np.allclose(sums, 1.0, atol=1e-5)


def test_at_outside_the_data_is_a_value_error(cpu, tracks):
    with pytest.raises(ValueError, match="outside the data"):
        cpu.predict_tracks(tracks, scene=LFBO, at=pd.Timestamp("2030-01-01", tz="UTC"))
    with pytest.raises(TypeError):
        cpu.predict_tracks(tracks, scene=LFBO, at=12.0)


def test_every_kind_of_skip_is_reported_as_the_cli_reports_it(cli, cpu, tracks, tmp_path):
    """Aircraft left out for each reason, some with rows far from the forecast time (which
    predict_tracks does not resample for the forecasts): the same reasons, word for word, and
    the same rows, as the command's."""
    t = unix_seconds(tracks.timestamp)
    at = math.floor(t.max()) - 60
    heli = tracks[tracks.icao24 == "39ac45"]
    calib = tracks[tracks.icao24 == "39b415"]
    th, tc = unix_seconds(heli.timestamp), unix_seconds(calib.timestamp)
    parts = [
        heli[(th < at - 40) | (th > at - 4)],  # a gap in the history
        calib[tc < at - 100].assign(icao24="a00001"),  # last seen 100 s before
        calib[tc > at - 5].assign(icao24="a00002"),  # tracked for 5 s only
        calib[tc > at + 20].assign(icao24="a00003"),  # first seen after
        calib.assign(icao24="a00004", altitude=calib.altitude + 80_000),  # outside the envelope
        # one sample between whole seconds, long gaps around it: no 1 Hz row at all
        calib[tc <= at - 30].tail(1).assign(
            icao24="a00005", timestamp=pd.Timestamp(at - 30.5, unit="s", tz="UTC")
        ),
        calib,  # forecast
        tracks[tracks.icao24 == "39b861"],  # split tracks
    ]
    df = pd.concat(parts).sort_values("timestamp", kind="stable").reset_index(drop=True)
    csv = tmp_path / "skips.csv"
    pd.DataFrame(
        {"time_s": unix_seconds(df.timestamp), "id": df.icao24, "lat": df.latitude,
         "lon": df.longitude, "alt_ft": df.altitude}
    ).to_csv(csv, index=False)
    t0 = math.ceil(unix_seconds(df.timestamp).min())
    want = cli_json(cli, "predict", "--backend", "cpu", "--scene", LFBO, "--frame", str(at - t0), csv)
    with no_scene_warning():
        got = cpu.predict_tracks(df, scene=LFBO, at=pd.Timestamp(at, unit="s", tz="UTC"))
    assert [a["id"] for a in want["aircraft"]] == sorted(got.icao24.unique())
    assert len(want["skipped"]) >= 6
    mine = [(s["icao24"], s["reason"], s["index"]) for s in got.attrs["skipped"]]
    # The CLI's line is the CSV's: the header, then row 0 on line 2.
    assert mine == [(s["id"], s["reason"], s["line"] - 2) for s in want["skipped"]]
    reasons = " ".join(r for _, r, _ in mine)
    for kind in ("gap in history", "last seen at frame", "history too short",
                 "first seen at frame", "outside the plausibility envelope",
                 "no 1 Hz track"):
        assert kind in reasons, kind
    assert {s["icao24"] for s in got.attrs["splits"]} >= {"39b861", "39ac45"}
    # The forecasts of the one aircraft forecast are the command's.
    for a in want["aircraft"]:
        for rank, m in enumerate(a["modes"]):
            rows = got[(got.icao24 == a["id"]) & (got["rank"] == rank)]
            assert np.abs(rows[["x_km", "y_km", "z_km"]].to_numpy() - np.array(m["points"])[:, 1:]).max() <= 1e-4
