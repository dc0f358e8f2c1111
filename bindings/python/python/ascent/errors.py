"""The exceptions of ``ascent``: one class per kind of failure, each also a built-in exception
(``ValueError`` for bad data, ``RuntimeError`` for the engine), so ``except ValueError`` works."""

from __future__ import annotations

from typing import Any, Hashable, Optional


class AscentError(Exception):
    """Base class of every exception ``ascent`` raises (besides ``OSError`` for files)."""


class InvalidRowError(AscentError, ValueError):
    """A row of the tracks is unusable: NaN, a latitude out of range, a time going backwards
    within an aircraft, ... ``index`` is the row's label in the DataFrame's index, ``position``
    its 0-based position, ``column`` the column at fault."""

    def __init__(self, message: str, position: int, column: str, index: Any = None):
        super().__init__(message)
        self.message = message
        self.position = position
        self.column = column
        self.index: Optional[Hashable] = position if index is None else index

    def __str__(self) -> str:
        return self.message


class InputError(AscentError, ValueError):
    """A history cannot be fed to the model (``index``: its position in the batch)."""

    def __init__(self, message: str, index: int = -1):
        super().__init__(message)
        self.index = index

    def __str__(self) -> str:
        return str(self.args[0])


class ParseError(AscentError, ValueError):
    """A track or scene file is malformed at ``path``:``line``."""

    def __init__(self, message: str, path: str = "", line: int = 0):
        super().__init__(message)
        self.path = path
        self.line = line

    def __str__(self) -> str:
        return str(self.args[0])


class WeightsError(AscentError, ValueError):
    """A weights file does not fit the model; the message names the tensor, with the expected
    and found shapes."""


class ConfigError(AscentError, ValueError):
    """An inconsistent model config, scene or option."""


class GpuError(AscentError, RuntimeError):
    """The GPU engine failed (no adapter, a device limit, a lost device); ``backend="cpu"``
    runs the native CPU backend instead."""


class InternalError(AscentError, RuntimeError):
    """A bug in ascent, caught before it could reach the interpreter: please report it."""
