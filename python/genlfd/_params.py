"""The scikit-learn parameter protocol and argument checks shared by the estimators."""

from __future__ import annotations

from typing import Any

import numpy as np

from genlfd.errors import InvalidInput


class Params:
    """``get_params``, ``set_params`` and ``repr`` over the hyper-parameter names in ``_PARAMS``."""

    _PARAMS: tuple[str, ...] = ()

    def get_params(self, deep: bool = True) -> dict:
        """Hyper-parameters as a dict."""
        return {k: getattr(self, k) for k in self._PARAMS}

    def set_params(self, **params: Any):
        """Set hyper-parameters; they take effect at the next ``fit``."""
        for k, v in params.items():
            if k not in self._PARAMS:
                raise InvalidInput(f"set_params: unknown parameter {k!r}; valid: {', '.join(self._PARAMS)}")
            setattr(self, k, v)
        return self

    def __repr__(self) -> str:
        return f"{type(self).__name__}(" + ", ".join(f"{k}={getattr(self, k)!r}" for k in self._PARAMS) + ")"


def as_int(value: Any, name: str) -> int:
    """``value`` as an int that fits the core's 64-bit integers; bools and floats are refused
    (they are usually a mistake)."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise InvalidInput(f"{name}: expected an integer, got {value!r}")
    if not -2 ** 63 <= int(value) < 2 ** 63:
        raise InvalidInput(f"{name}: {value} does not fit a 64-bit integer")
    return int(value)


def as_path(value: Any, name: str = "path") -> str:
    """A file name as a string (str or os.PathLike), or InvalidInput."""
    import os

    if not isinstance(value, (str, os.PathLike)):
        raise InvalidInput(f"{name}: expected a file name, got {type(value).__name__}")
    return os.fspath(value)


def as_float(value: Any, name: str) -> float:
    try:
        return float(value)
    except (TypeError, ValueError):
        raise InvalidInput(f"{name}: expected a number, got {value!r}") from None
