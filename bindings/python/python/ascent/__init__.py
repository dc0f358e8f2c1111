"""ASCENT trajectory forecasts for general-aviation aircraft, from Python.

``ascent`` wraps the Rust engine (``cargo run -- predict`` is the same code): the native f32 CPU
backend, the WGSL GPU engine and the f64 reference, behind one :class:`Predictor`.

    >>> import ascent
    >>> p = ascent.Predictor()                      # the embedded h11-k5 model, backend "auto"
    >>> forecasts = p.predict_tracks(flight.data)   # traffic's columns in, one row per point out
    >>> points, probs = p.predict_array(histories)  # float32 [B, T, 3] km in the scene frame

Tracks use the column names of the ``traffic`` library: ``timestamp`` (datetime64 in UTC, or
seconds), ``icao24``, ``latitude``, ``longitude`` (degrees, WGS-84), ``altitude`` (barometric,
ft) and optionally ``callsign``. docs/PYTHON.md has a worked example.
"""

from __future__ import annotations

import json
import os
import warnings
from typing import Any, Dict, List, Mapping, Optional, Tuple, Union

import numpy as np
import pandas as pd

from . import _ascent
from .errors import (
    AscentError,
    ConfigError,
    GpuError,
    InputError,
    InternalError,
    InvalidRowError,
    ParseError,
    WeightsError,
)

__all__ = [
    "Predictor",
    "evaluate",
    "embedded_models",
    "AscentError",
    "ConfigError",
    "GpuError",
    "InputError",
    "InternalError",
    "InvalidRowError",
    "ParseError",
    "WeightsError",
    "MAX_BATCH",
    "MAX_ROWS",
]

__version__: str = _ascent.__version__

#: The most aircraft one ``predict_array`` call takes (docs/LIMITS.md).
MAX_BATCH: int = _ascent.MAX_BATCH
#: The most rows one ``predict_tracks`` or ``evaluate`` call takes.
MAX_ROWS: int = _ascent.MAX_SAMPLES
#: The largest scene file read, bytes.
MAX_SCENE_BYTES = 1 << 20

PathLike = Union[str, "os.PathLike[str]"]
Scene = Union[PathLike, Mapping[str, Any], None]

_REQUIRED = ("timestamp", "icao24", "latitude", "longitude", "altitude")


def embedded_models() -> List[str]:
    """The names of the models embedded in this build (``model=`` takes them)."""
    return list(_ascent.embedded_models())


def _frame(data: Any) -> pd.DataFrame:
    """The DataFrame of ``data``: itself, or the ``.data`` of a ``traffic`` Flight or Traffic."""
    if isinstance(data, pd.DataFrame):
        return data
    inner = getattr(data, "data", None)
    if isinstance(inner, pd.DataFrame):
        return inner
    raise TypeError(
        f"expected a pandas DataFrame or a traffic Flight/Traffic, got {type(data).__name__}"
    )


def _bad_row(df: pd.DataFrame, position: int, column: str, message: str) -> InvalidRowError:
    label = df.index[position] if 0 <= position < len(df) else position
    return InvalidRowError(
        f"row {label!r} (position {position}), column {column!r}: {message}",
        position,
        column,
        label,
    )


def _float_column(df: pd.DataFrame, name: str) -> np.ndarray:
    """Column ``name`` as contiguous float64, a value that is not a number named by its row."""
    col = df[name]
    try:
        return np.ascontiguousarray(col.to_numpy(dtype=np.float64, na_value=np.nan))
    except (TypeError, ValueError):
        num = pd.to_numeric(col, errors="coerce")
        bad = np.flatnonzero(num.isna().to_numpy() & col.notna().to_numpy())
        if len(bad):
            raise _bad_row(
                df, int(bad[0]), name, f"{name} {col.iloc[bad[0]]!r} is not a number"
            ) from None
        return np.ascontiguousarray(num.to_numpy(dtype=np.float64, na_value=np.nan))


def _is_datetime(col: pd.Series) -> bool:
    return pd.api.types.is_datetime64_any_dtype(col.dtype)


def _utc_ns(values: Any) -> np.ndarray:
    """Datetimes as int64 nanoseconds since the Unix epoch, UTC (naive ones are taken as UTC);
    NaT as the int64 minimum."""
    idx = pd.DatetimeIndex(values)
    idx = idx.tz_localize("UTC") if idx.tz is None else idx.tz_convert("UTC")
    if hasattr(idx, "as_unit"):
        idx = idx.as_unit("ns")
    return np.asarray(idx.asi8)


def _seconds(ns: np.ndarray) -> np.ndarray:
    """int64 nanoseconds as float64 seconds, whole seconds exact; NaT as NaN."""
    s = (ns // 1_000_000_000).astype(np.float64) + (ns % 1_000_000_000) / 1e9
    s[ns == np.iinfo(np.int64).min] = np.nan
    return s


def _columns(df: pd.DataFrame) -> Tuple[Dict[str, Any], bool]:
    """The arrays the extension takes, and whether ``timestamp`` holds datetimes."""
    if len(df) > MAX_ROWS:
        raise ValueError(f"{len(df)} rows; at most {MAX_ROWS} in one call (docs/PYTHON.md): split the data")
    missing = [c for c in _REQUIRED if c not in df.columns]
    if missing:
        raise ValueError(
            f"the tracks have no column {', '.join(map(repr, missing))}; they need "
            f"{', '.join(_REQUIRED)} (the traffic library's names; altitude in ft)"
        )
    ts = df["timestamp"]
    if isinstance(ts.dtype, pd.CategoricalDtype):
        ts = ts.astype(ts.cat.categories.dtype)
    datetimes = _is_datetime(ts)
    if datetimes:
        t = _seconds(_utc_ns(ts))
    elif pd.api.types.is_timedelta64_dtype(ts.dtype):
        # Seconds from the timedeltas' zero, whatever their unit (their raw ticks are not).
        idx = pd.TimedeltaIndex(ts)
        if hasattr(idx, "as_unit"):
            idx = idx.as_unit("ns")
        t = _seconds(idx.asi8.copy())
    else:
        t = _float_column(df, "timestamp")
    icao = df["icao24"]
    if icao.dtype == object or pd.api.types.is_string_dtype(icao.dtype):
        icao = icao.to_numpy(dtype=object)  # factorizes faster than the Series
    codes, uniques = pd.factorize(icao, use_na_sentinel=True)
    ids = [str(u) for u in uniques]
    if len(set(ids)) < len(ids):
        # 1 and "1" (a CSV read in chunks of mixed types) are two values but one id.
        seen: Dict[str, int] = {}
        for k, name in enumerate(ids):
            if name in seen:
                first = int(np.flatnonzero(codes == seen[name])[0])
                at = int(np.flatnonzero(codes == k)[0])
                raise _bad_row(
                    df, at, "icao24",
                    f"icao24 {uniques[k]!r} ({type(uniques[k]).__name__}) is written as "
                    f"{uniques[seen[name]]!r} ({type(uniques[seen[name]]).__name__}) at position "
                    f"{first}: two values with one text; give the column one type "
                    f"(tracks.icao24.astype(str))",
                )
            seen[name] = k
    cols = dict(
        time_s=np.ascontiguousarray(t, dtype=np.float64),
        code=np.ascontiguousarray(codes, dtype=np.int64),
        ids=ids,
        lat=_float_column(df, "latitude"),
        lon=_float_column(df, "longitude"),
        alt_ft=_float_column(df, "altitude"),
    )
    return cols, datetimes


def _callsigns(df: pd.DataFrame, cols: Dict[str, Any], last_row: np.ndarray, ids: List[str]) -> List[Any]:
    """The last callsign in the rows of each aircraft of ``ids`` (rows go forward in time within
    an aircraft): the one of its last row, else of its last row that has one; ``None`` if none."""
    if "callsign" not in df.columns:
        return [None] * len(ids)
    cs = df["callsign"].to_numpy(dtype=object)
    code = {name: i for i, name in enumerate(cols["ids"])}
    fallback: Optional[Dict[int, Any]] = None  # each aircraft's last callsign, made once
    out: List[Any] = []
    for name in ids:
        a = code[name]
        v = cs[last_row[a]] if last_row[a] >= 0 else None
        if v is None or pd.isna(v):
            if fallback is None:
                has = pd.notna(cs)
                fallback = pd.Series(cs[has]).groupby(cols["code"][has]).last().to_dict()
            v = fallback.get(a)
        out.append(v)
    return out


def _scene_json(scene: Scene) -> Optional[str]:
    """A scene argument as the JSON the extension takes."""
    if scene is None:
        return None
    if isinstance(scene, Mapping):
        return _scene_dict_json(scene)
    path = os.fspath(scene)
    size = os.path.getsize(path)
    if size > MAX_SCENE_BYTES:
        raise ValueError(f"{path}: {size} bytes; a scene file has at most {MAX_SCENE_BYTES}")
    with open(path, encoding="utf-8") as f:
        return f.read()


_SCENE_KEYS = ("name", "origin_lat_deg", "origin_lon_deg", "x_bearing_deg")


def _scene_dict_json(scene: Mapping[str, Any]) -> str:
    """A scene dict as JSON, its four keys checked here so that the error names the key."""
    d = dict(scene)
    missing = [k for k in _SCENE_KEYS if k not in d]
    if missing:
        raise ConfigError(f"scene: no {', '.join(map(repr, missing))} (a scene has {', '.join(_SCENE_KEYS)})")
    if not isinstance(d["name"], str):
        raise ConfigError(f"scene: name {d['name']!r} is not a string")
    for k in _SCENE_KEYS[1:]:
        v = d[k]
        if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, float, np.integer, np.floating)):
            raise ConfigError(f"scene: {k} {v!r} is not a number")
        if not np.isfinite(float(v)):
            raise ConfigError(f"scene: {k} {v!r} is not finite")
        d[k] = float(v)

    def plain(v: Any) -> Any:  # numpy scalars among the other keys
        if isinstance(v, np.generic):
            return v.item()
        raise TypeError(f"{type(v).__name__} is not JSON")

    try:
        return json.dumps(d, default=plain, allow_nan=False)
    except (TypeError, ValueError) as e:
        raise ConfigError(f"scene: {e}") from None


def _with_path(scene: Scene, call: Any) -> Any:
    """Runs ``call``, naming a scene file in the message of a scene that does not parse."""
    try:
        return call()
    except ValueError as e:
        if scene is not None and "not a scene" in str(e):
            where = "scene" if isinstance(scene, Mapping) else os.fspath(scene)
            raise ConfigError(f"{where}: {e}") from None
        raise


def _at_seconds(at: Any, datetimes: bool) -> Optional[float]:
    if at is None:
        return None
    if isinstance(at, (int, float, np.integer, np.floating)) and not isinstance(at, bool):
        if datetimes:
            raise TypeError("at= must be a time (the tracks' timestamps are datetimes)")
        return float(at)
    if not datetimes:
        raise TypeError("at= must be seconds (the tracks' timestamps are numbers)")
    return float(_seconds(_utc_ns([pd.Timestamp(at)]))[0])


def _time(seconds: float, datetimes: bool) -> Any:
    """Seconds of the rows' clock as the rows have it: a UTC Timestamp, or seconds."""
    if not datetimes:
        return seconds
    return pd.Timestamp(int(round(seconds * 1e9)), unit="ns", tz="UTC")


def _envelope(
    radius_km: Optional[float],
    floor_ft: Optional[float],
    ceiling_ft: Optional[float],
    max_speed_kt: Optional[float],
) -> Tuple[Optional[float], ...]:
    return tuple(None if v is None else float(v) for v in (radius_km, floor_ft, ceiling_ft, max_speed_kt))


def _raise_row(df: pd.DataFrame, e: InvalidRowError) -> None:
    raise _bad_row(df, e.position, e.column, e.message) from None


class Predictor:
    """A model and the backend that runs it.

    ``model`` names an embedded model (``"h11-k5"``, the default generalist; ``"h16-k5"`` and
    ``"h40-k20"``, the generalists of those settings; ``"kbtp-h11-k5"``, ``"kbtp-h16-k5"`` and
    ``"kbtp-h40-k20"``, KBTP-only),
    ``weights`` a safetensors file instead. ``backend`` is ``"auto"`` (a hardware GPU when wgpu
    finds one, otherwise the native CPU backend), ``"cpu"``, ``"gpu"`` (any adapter, software
    ones included) or ``"reference"`` (the f64 oracle, slow). ``threads``: CPU worker threads
    (default every core; 1 to 256).

    Forward passes release the GIL; a predictor may be shared between threads (calls on one
    predictor run one at a time).
    """

    def __init__(
        self,
        model: Optional[str] = None,
        weights: Optional[PathLike] = None,
        backend: str = "auto",
        threads: Optional[int] = None,
    ) -> None:
        self._p = _ascent.Predictor(
            model, None if weights is None else os.fspath(weights), backend, threads
        )
        self._config: Dict[str, Any] = json.loads(self._p.config_json())
        self._predict_array = self._p.predict_array

    def describe(self) -> str:
        """What runs: ``cpu: native f32, 2 threads, Avx512``, ``gpu: ADAPTER (Vulkan), fused
        path`` or ``reference: f64``; with ``backend="auto"`` on the CPU, why (``fallback``)."""
        return self._p.describe()

    @property
    def backend(self) -> str:
        """``"cpu"``, ``"gpu"`` or ``"reference"``: what runs now."""
        return self._p.backend

    @property
    def fallback(self) -> Optional[str]:
        """Why ``backend="auto"`` runs on the CPU (no hardware GPU, or the GPU failed), if so."""
        return self._p.fallback

    @property
    def config(self) -> Dict[str, Any]:
        """The model's settings (docs/MODEL.md): ``hist_len``, ``hist_dt_s``, ``fut_len``,
        ``fut_dt_s``, ``modes``, ``scene``, ..."""
        return json.loads(json.dumps(self._config))

    @property
    def fields(self) -> List[Dict[str, Any]]:
        """The real fields the model trained at, each ``{"name", "origin_lat_deg",
        "origin_lon_deg", "x_bearing_deg"}`` (its weights' ``ascent.fields``); empty for a model
        trained in its config's scene only. A ``scene`` of the same name within 10 km of one of
        them is a field the model knows; elsewhere ``predict_tracks`` warns."""
        return json.loads(self._p.fields_json())

    @property
    def metadata(self) -> Dict[str, str]:
        """The weights file's other metadata as it has them (training provenance, calibration
        temperature, ...), as ``ascent model`` prints it."""
        return json.loads(self._p.metadata_json())

    def __repr__(self) -> str:
        return f"ascent.Predictor({self._p.label!r}, {self.describe()!r})"

    def predict_array(self, histories: Any) -> Tuple[np.ndarray, np.ndarray]:
        """Forecasts for ``histories``, ``[B, T, 3]`` (x, y, z km in the model's scene frame,
        ``T = config["hist_len"]`` points ``hist_dt_s`` apart, oldest first).

        Returns ``(points, probabilities)``: float32 ``[B, K, F, 3]`` (the K modes in the model's
        order, F steps ``fut_dt_s`` apart after the last point) and ``[B, K]`` (each row sums to
        1). A C-contiguous float32 input is read without a copy; the outputs are the engine's
        own buffers. Raises ``InputError`` for a history with a non-finite point or whose
        forecast overflows; at most ``MAX_BATCH`` aircraft.
        """
        a = histories
        if not (isinstance(a, np.ndarray) and a.dtype == np.float32 and a.flags.c_contiguous):
            a = np.ascontiguousarray(a, dtype=np.float32)
        if a.ndim != 3:
            raise ValueError(
                f"histories has {a.ndim} dimensions; it must be [B, {self._config['hist_len']}, 3]"
            )
        return self._predict_array(a)

    def predict_tracks(
        self,
        tracks: Any,
        scene: Scene = None,
        at: Any = None,
        *,
        radius_km: Optional[float] = None,
        floor_ft: Optional[float] = None,
        ceiling_ft: Optional[float] = None,
        max_speed_kt: Optional[float] = None,
    ) -> pd.DataFrame:
        """Forecasts for every aircraft of ``tracks`` at time ``at``, as ``ascent predict`` makes
        them from a geodetic CSV of the same rows.

        ``tracks``: a DataFrame in the ``traffic`` library's columns (``timestamp``, ``icao24``,
        ``latitude``, ``longitude``, ``altitude`` in ft, optional ``callsign``), or a ``traffic``
        ``Flight``/``Traffic``. Within an aircraft the rows must go forward in time. Each
        aircraft's samples are resampled to whole seconds (linear between samples at most 10 s
        apart). ``scene``: a scene file's path, a dict of its keys, or ``None`` for the model's.
        ``at``: the time to forecast from (a datetime when ``timestamp`` holds datetimes,
        seconds otherwise); default the latest whole second of the data. The envelope options
        are ``ascent predict``'s flags of the same names.

        Returns one row per aircraft, mode (most probable first: ``rank`` 0) and step: ``icao24``,
        ``callsign``, ``mode``, ``rank``, ``probability``, ``t_s`` (seconds after ``at``),
        ``timestamp``, ``x_km``, ``y_km``, ``z_km`` (scene frame), ``latitude``, ``longitude``,
        ``altitude`` (ft). ``attrs["skipped"]`` lists every aircraft not forecast with the
        reason (``icao24``, ``callsign``, ``reason``, ``index``: the row the reason is about);
        ``attrs`` also holds ``at``, ``backend``, ``scene`` and ``splits`` (the gaps over 10 s
        that split a track: ``icao24``, ``from``, ``to``).

        Raises ``InvalidRowError`` (a ``ValueError``) naming the row's index and column for NaN,
        out-of-range values or times going backwards within an aircraft.
        """
        df = _frame(tracks)
        cols, datetimes = _columns(df)
        at_s = _at_seconds(at, datetimes)
        scene_json = _scene_json(scene)
        env = _envelope(radius_km, floor_ft, ceiling_ft, max_speed_kt)
        try:
            out = _with_path(
                scene,
                lambda: self._p.predict_samples(
                    cols["time_s"], cols["code"], cols["ids"], cols["lat"], cols["lon"],
                    cols["alt_ft"], scene_json, at_s, env,
                ),
            )
        except InvalidRowError as e:
            _raise_row(df, e)
        if out["warning"]:
            warnings.warn(out["warning"], stacklevel=2)
        aircraft = np.array(out["aircraft"], dtype=object)
        per_aircraft = np.empty(len(aircraft), dtype=object)
        per_aircraft[:] = _callsigns(df, cols, out["last_row"], out["aircraft"])
        rows = out["row_aircraft"]
        icao = aircraft[rows] if len(aircraft) else np.array([], dtype=object)
        callsign = per_aircraft[rows] if len(aircraft) else np.array([], dtype=object)
        skipped_ids = [s[0] for s in out["skipped"]]
        callsigns = dict(zip(skipped_ids, _callsigns(df, cols, out["last_row"], skipped_ids)))
        t_s = out["t_s"]
        if datetimes:
            origin = _time(out["at_s"], True)
            at_value: Any = origin
            stamps = origin + pd.to_timedelta(t_s, unit="s")
        else:
            at_value = out["at_s"]
            stamps = out["at_s"] + t_s
        result = pd.DataFrame(
            {
                "icao24": icao,
                "callsign": callsign,
                "mode": out["mode"],
                "rank": out["rank"],
                "probability": out["probability"],
                "t_s": t_s,
                "timestamp": stamps,
                "x_km": out["x_km"],
                "y_km": out["y_km"],
                "z_km": out["z_km"],
                "latitude": out["latitude"],
                "longitude": out["longitude"],
                "altitude": out["altitude"],
            }
        )
        result.attrs["skipped"] = [
            {
                "icao24": sid,
                "callsign": callsigns.get(sid),
                "reason": reason,
                "index": None if line is None or line >= len(df) else df.index[line],
            }
            for sid, reason, line in out["skipped"]
        ]
        result.attrs["at"] = at_value
        result.attrs["backend"] = out["backend"]
        result.attrs["scene"] = self._config["scene"] if scene is None else json.loads(scene_json)
        result.attrs["splits"] = [
            {"icao24": sid, "from": _time(a, datetimes), "to": _time(b, datetimes)}
            for sid, a, b in out["splits"]
        ]
        if out["fallback"]:
            result.attrs["fallback"] = out["fallback"]
        return result

    def evaluate(
        self,
        data: Any,
        scene: Scene = None,
        *,
        protocol: str = "agent",
        calibration: bool = False,
        stride: int = 1,
        batch: int = 1024,
        radius_km: Optional[float] = None,
        floor_ft: Optional[float] = None,
        ceiling_ft: Optional[float] = None,
        max_speed_kt: Optional[float] = None,
        top_k: Optional[int] = None,
    ) -> Dict[str, Any]:
        """What ``ascent eval --json`` reports for this model, as a dict: ``min_ade_km``,
        ``min_fde_km``, ``per_step_km``, ``windows``, ``aircraft``, ... (and ``calibration``
        when asked). ``data``: a data set folder (every ``*.txt`` scene file below it), one track
        file of any format ``ascent`` reads, or tracks as ``predict_tracks`` takes them.
        ``top_k``: score only the ``top_k`` most probable of the K modes (``ascent eval
        --top-k``; ``k`` in the result is then ``top_k``, ``model_modes`` K)."""
        return _evaluate(
            self._p, data, scene, protocol, calibration, stride, batch,
            _envelope(radius_km, floor_ft, ceiling_ft, max_speed_kt), top_k,
        )


def _evaluate(
    predictor: Any,
    data: Any,
    scene: Scene,
    protocol: str,
    calibration: bool,
    stride: int,
    batch: int,
    env: Tuple[Optional[float], ...],
    top_k: Optional[int] = None,
) -> Dict[str, Any]:
    scene_json = _scene_json(scene)
    if isinstance(data, (str, os.PathLike)):
        text = _with_path(
            scene,
            lambda: _ascent.evaluate_path(
                predictor, os.fspath(data), scene_json, protocol, calibration, stride, batch, env,
                top_k,
            ),
        )
        return json.loads(text)
    df = _frame(data)
    cols, _ = _columns(df)
    try:
        text = _with_path(
            scene,
            lambda: _ascent.evaluate_samples(
                predictor, cols["time_s"], cols["code"], cols["ids"], cols["lat"], cols["lon"],
                cols["alt_ft"], scene_json, protocol, calibration, stride, batch, env, top_k,
            ),
        )
    except InvalidRowError as e:
        _raise_row(df, e)
    return json.loads(text)


def evaluate(
    data: Any,
    model: Optional[str] = None,
    weights: Optional[PathLike] = None,
    *,
    baseline: Optional[str] = None,
    backend: str = "auto",
    scene: Scene = None,
    protocol: str = "agent",
    calibration: bool = False,
    stride: int = 1,
    batch: int = 1024,
    radius_km: Optional[float] = None,
    floor_ft: Optional[float] = None,
    ceiling_ft: Optional[float] = None,
    max_speed_kt: Optional[float] = None,
    top_k: Optional[int] = None,
) -> Dict[str, Any]:
    """``ascent eval --json`` as a dict, for a model (``model``/``weights``, as
    :class:`Predictor` takes them) or ``baseline="cv"`` (constant velocity, K = 1). See
    :meth:`Predictor.evaluate` for ``data`` and the rest."""
    env = _envelope(radius_km, floor_ft, ceiling_ft, max_speed_kt)
    if baseline is not None:
        if baseline != "cv":
            raise ValueError(f"baseline {baseline!r}: the one baseline is 'cv'")
        if model is not None or weights is not None:
            raise ValueError("baseline= scores the baseline: give no model= or weights=")
        if calibration:
            raise ValueError("calibration= needs a model: the baseline has one mode")
        if top_k is not None:
            raise ValueError("top_k= needs a model: the baseline has one mode")
        return _evaluate(None, data, scene, protocol, calibration, stride, batch, env)
    p = Predictor(model=model, weights=weights, backend=backend)
    return _evaluate(p._p, data, scene, protocol, calibration, stride, batch, env, top_k)
