"""ASCENT trajectory forecasts for general-aviation aircraft (docs/PYTHON.md)."""

import os
from typing import Any, Dict, List, Literal, Mapping, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt
import pandas as pd

from .errors import (
    AscentError as AscentError,
    ConfigError as ConfigError,
    GpuError as GpuError,
    InputError as InputError,
    InternalError as InternalError,
    InvalidRowError as InvalidRowError,
    ParseError as ParseError,
    WeightsError as WeightsError,
)

__version__: str
MAX_BATCH: int
MAX_ROWS: int
MAX_SCENE_BYTES: int

PathLike = Union[str, os.PathLike[str]]
Scene = Union[PathLike, Mapping[str, Any], None]
Backend = Literal["auto", "cpu", "gpu", "reference"]
Protocol = Literal["agent", "scene"]
# A pandas DataFrame in the traffic library's columns, or a traffic Flight / Traffic.
Tracks = Any

def embedded_models() -> List[str]: ...

class Predictor:
    def __init__(
        self,
        model: Optional[str] = None,
        weights: Optional[PathLike] = None,
        backend: Backend = "auto",
        threads: Optional[int] = None,
    ) -> None: ...
    def describe(self) -> str: ...
    @property
    def backend(self) -> str: ...
    @property
    def fallback(self) -> Optional[str]: ...
    @property
    def config(self) -> Dict[str, Any]: ...
    @property
    def fields(self) -> List[Dict[str, Any]]: ...
    @property
    def metadata(self) -> Dict[str, str]: ...
    def predict_array(
        self, histories: npt.ArrayLike
    ) -> Tuple[npt.NDArray[np.float32], npt.NDArray[np.float32]]: ...
    def predict_tracks(
        self,
        tracks: Tracks,
        scene: Scene = None,
        at: Any = None,
        *,
        radius_km: Optional[float] = None,
        floor_ft: Optional[float] = None,
        ceiling_ft: Optional[float] = None,
        max_speed_kt: Optional[float] = None,
    ) -> pd.DataFrame: ...
    def evaluate(
        self,
        data: Union[PathLike, Tracks],
        scene: Scene = None,
        *,
        protocol: Protocol = "agent",
        calibration: bool = False,
        stride: int = 1,
        batch: int = 1024,
        radius_km: Optional[float] = None,
        floor_ft: Optional[float] = None,
        ceiling_ft: Optional[float] = None,
        max_speed_kt: Optional[float] = None,
    ) -> Dict[str, Any]: ...

def evaluate(
    data: Union[PathLike, Tracks],
    model: Optional[str] = None,
    weights: Optional[PathLike] = None,
    *,
    baseline: Optional[Literal["cv"]] = None,
    backend: Backend = "auto",
    scene: Scene = None,
    protocol: Protocol = "agent",
    calibration: bool = False,
    stride: int = 1,
    batch: int = 1024,
    radius_km: Optional[float] = None,
    floor_ft: Optional[float] = None,
    ceiling_ft: Optional[float] = None,
    max_speed_kt: Optional[float] = None,
) -> Dict[str, Any]: ...
