"""Shared fixtures: the repository, the `ascent` command line to compare against, and real
tracks (tests/fixtures/toulouse-3ac.csv: three aircraft from the `traffic` package's samples,
see fixtures/make_toulouse.py)."""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import subprocess
import warnings
from pathlib import Path

import pandas as pd
import pytest

import ascent

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[2]
FIXTURES = HERE / "fixtures"
LFBO = REPO / "scenes" / "lfbo.json"


@contextlib.contextmanager
def no_scene_warning():
    """LFBO is one of the embedded generalist's real fields (its weights' `ascent.fields`): a
    forecast there warns about nothing."""
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        yield
    assert not [w for w in seen if issubclass(w.category, UserWarning)], [str(w.message) for w in seen]


def _find_cli() -> Path:
    """`ascent` the binary: $ASCENT_BIN, else the dev build in $CARGO_TARGET_DIR or target/."""
    if os.environ.get("ASCENT_BIN"):
        return Path(os.environ["ASCENT_BIN"])
    dirs = [os.environ.get("CARGO_TARGET_DIR"), str(REPO / "target")]
    for d in filter(None, dirs):
        p = Path(d) / "debug" / "ascent"
        if p.exists():
            return p
    found = shutil.which("ascent")
    if found:
        return Path(found)
    pytest.fail(
        "no `ascent` binary to compare against: run `cargo build --bin ascent` or set ASCENT_BIN"
    )


@pytest.fixture(scope="session")
def cli() -> Path:
    return _find_cli()


def run_cli(cli: Path, *args: str) -> str:
    r = subprocess.run(
        [str(cli), *map(str, args)], capture_output=True, text=True, timeout=300
    )
    assert r.returncode == 0, f"ascent {' '.join(map(str, args))} failed:\n{r.stderr}"
    return r.stdout


@pytest.fixture(scope="session")
def tracks() -> pd.DataFrame:
    """The Toulouse tracks as `traffic` has them: timestamp datetime64 UTC, altitude ft."""
    df = pd.read_csv(FIXTURES / "toulouse-3ac.csv")
    df["timestamp"] = pd.to_datetime(df["timestamp"], utc=True)
    return df


def unix_seconds(ts: pd.Series) -> pd.Series:
    return (ts - pd.Timestamp("1970-01-01", tz="UTC")).dt.total_seconds()


@pytest.fixture(scope="session")
def tracks_csv(tracks: pd.DataFrame, tmp_path_factory) -> Path:
    """The same rows as the geodetic CSV `ascent predict` reads (time_s,id,lat,lon,alt_ft)."""
    p = tmp_path_factory.mktemp("csv") / "toulouse.csv"
    pd.DataFrame(
        {
            "time_s": unix_seconds(tracks.timestamp),
            "id": tracks.icao24,
            "lat": tracks.latitude,
            "lon": tracks.longitude,
            "alt_ft": tracks.altitude,
        }
    ).to_csv(p, index=False)
    return p


@pytest.fixture(scope="session")
def cpu() -> ascent.Predictor:
    return ascent.Predictor(backend="cpu")


def cli_json(cli: Path, *args: str):
    return json.loads(run_cli(cli, *args))
