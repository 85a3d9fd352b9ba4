"""Linear analysis of a vehicle's design model (the paper's Eq. 40-43): :func:`analyze`
and its :class:`Analysis`, exportable to a python-control ``StateSpace``."""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from . import _native


@dataclass(frozen=True)
class Analysis:
    """A, b, poles, zeros, mu1, mu2, k_p and C~ of a vehicle, as ``diveplane analyze`` prints
    them. The state order is (z, w, q, theta); the input is the camber delta (m).

    ``zeros`` are those of z/delta, ``mu1`` the right-half-plane zero and ``-mu2`` the
    stable one: ``H(s) = k_p (s - mu1)(s + mu2) / d_p(s)``. ``c_tilde`` is the output row
    of Eq. (43) whose output z_a has no right-half-plane zero.
    """

    A: np.ndarray
    b: np.ndarray
    poles: np.ndarray
    zeros: np.ndarray
    mu1: float
    mu2: float
    k_p: float
    c_tilde: np.ndarray
    numerator: np.ndarray
    denominator: np.ndarray
    state_order: tuple[str, ...]

    @classmethod
    def _from_json(cls, text: str) -> "Analysis":
        d = json.loads(text)
        pairs = lambda v: np.array([complex(re, im) for re, im in v])  # noqa: E731
        # A minimum-phase vehicle has no mu1, mu2 or C~ (JSON null): NaN here.
        num = lambda v: float("nan") if v is None else float(v)  # noqa: E731
        order = tuple(d["state_order"])
        return cls(
            A=np.array(d["a"], dtype=float),
            b=np.array(d["b"], dtype=float),
            poles=pairs(d["poles"]),
            zeros=pairs(d["zeros"]),
            mu1=num(d["mu1"]),
            mu2=num(d["mu2"]),
            k_p=float(d["k_p"]),
            c_tilde=np.array([num(d["c_tilde"][k]) for k in order], dtype=float),
            numerator=np.array(d["numerator_ascending"], dtype=float),
            denominator=np.array(d["denominator_ascending"], dtype=float),
            state_order=order,
        )

    def to_statespace(self, output: str = "z"):
        """The design model as a python-control ``StateSpace`` from delta (m) to the depth
        ``z`` (default; its zeros are mu1 and -mu2) or to the output ``z_a`` = C~ x of
        Eq. (43). Needs python-control (``pip install control``)."""
        try:
            import control
        except ImportError as e:
            raise ImportError('to_statespace() needs python-control: pip install "diveplane[control]" (or "./python[control]" from a clone)') from e
        if output == "z":
            c = np.eye(1, 4)
        elif output == "z_a":
            c = self.c_tilde.reshape(1, 4)
        else:
            raise ValueError(f"output must be 'z' or 'z_a', got {output!r}")
        return control.ss(
            self.A,
            self.b.reshape(4, 1),
            c,
            np.zeros((1, 1)),
            states=list(self.state_order),
            inputs=["delta"],
            outputs=[output],
        )


def analyze(vehicle: str | os.PathLike | Mapping[str, Any], base_dir: str | os.PathLike | None = None) -> Analysis:
    """The linear analysis of a vehicle file, or of a dict with the vehicle file's schema.

    Relative paths (a relative file name, or a foil table named in a dict) resolve against
    ``base_dir`` (default: the current working directory). Bad input raises
    :class:`DiveplaneError` naming the file (or ``<base_dir>/<dict>``) and the field.
    """
    base = (Path(base_dir) if base_dir is not None else Path.cwd()).absolute()
    if isinstance(vehicle, Mapping):
        vehicle = dict(vehicle)
    else:
        vehicle = Path(vehicle)
    return Analysis._from_json(_native.analyze_json(vehicle, base))
