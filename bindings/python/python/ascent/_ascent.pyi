"""The extension module (Rust, pyo3). Use the package ``ascent``; these are its internals."""

from typing import List, Optional, Tuple

import numpy as np
import numpy.typing as npt

__version__: str
MAX_BATCH: int
MAX_SAMPLES: int
MAX_EVAL_BATCH: int
DEBUG_ASSERTIONS: bool

Envelope = Tuple[Optional[float], Optional[float], Optional[float], Optional[float]]

class Predictor:
    def __init__(
        self,
        model: Optional[str] = None,
        weights: Optional[str] = None,
        backend: str = "auto",
        threads: Optional[int] = None,
    ) -> None: ...
    def describe(self) -> str: ...
    @property
    def backend(self) -> str: ...
    @property
    def fallback(self) -> Optional[str]: ...
    @property
    def label(self) -> str: ...
    def config_json(self) -> str: ...
    def fields_json(self) -> str: ...
    def metadata_json(self) -> str: ...
    def predict_array(
        self, histories: npt.NDArray[np.float32]
    ) -> Tuple[npt.NDArray[np.float32], npt.NDArray[np.float32]]: ...
    def predict_samples(
        self,
        time_s: npt.NDArray[np.float64],
        code: npt.NDArray[np.int64],
        ids: List[str],
        lat: npt.NDArray[np.float64],
        lon: npt.NDArray[np.float64],
        alt_ft: npt.NDArray[np.float64],
        scene_json: Optional[str] = None,
        at_s: Optional[float] = None,
        envelope: Envelope = (None, None, None, None),
    ) -> dict: ...

def evaluate_path(
    predictor: Optional[Predictor],
    path: str,
    scene_json: Optional[str] = None,
    protocol: str = "agent",
    calibration: bool = False,
    stride: int = 1,
    batch: int = 1024,
    envelope: Envelope = (None, None, None, None),
) -> str: ...
def evaluate_samples(
    predictor: Optional[Predictor],
    time_s: npt.NDArray[np.float64],
    code: npt.NDArray[np.int64],
    ids: List[str],
    lat: npt.NDArray[np.float64],
    lon: npt.NDArray[np.float64],
    alt_ft: npt.NDArray[np.float64],
    scene_json: Optional[str] = None,
    protocol: str = "agent",
    calibration: bool = False,
    stride: int = 1,
    batch: int = 1024,
    envelope: Envelope = (None, None, None, None),
) -> str: ...
def embedded_models() -> List[str]: ...
