"""Closed-loop analysis of a scenario's linear depth law (pid, cascaded_pid, lqi), as
``diveplane analyze SCENARIO --closed-loop`` gives it: the loop L(s) broken at the camber
input, its gain and phase margins, the sensitivity peak Ms and a Bode table, and L(s) as a
python-control ``StateSpace`` for python-control's own ``bode_plot``, ``margin`` and the rest.

The convention is python-control's: closing the loop is ``1 + L = 0``."""

from __future__ import annotations

import json
import os
from dataclasses import dataclass

import numpy as np

from . import _native
from .scenario import Scenario, _optional, load_scenario


@dataclass(frozen=True)
class LoopAnalysis:
    """L(s) = C (sI - A)^-1 B + D of a scenario's depth law on its plant's linear model.

    ``states`` are the plant's (z, w, q, theta), then the law's own. ``margins`` holds
    ``gain_margin`` (with ``phase_crossover_rad_s``), ``phase_margin_deg`` (with
    ``gain_crossover_rad_s``), ``sensitivity_peak`` (with ``sensitivity_peak_rad_s``,
    ``inf`` when the supremum is |S(j inf)| = 1), ``closed_loop_stable`` and
    ``closed_loop_max_real`` (1/s); a missing crossover is NaN. ``w_rad_s``,
    ``magnitude_db`` and ``phase_deg`` are the Bode table of L(jw).
    """

    law: str
    states: tuple[str, ...]
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    margins: dict
    w_rad_s: np.ndarray
    magnitude_db: np.ndarray
    phase_deg: np.ndarray

    @classmethod
    def _from_json(cls, text: str) -> "LoopAnalysis":
        d = json.loads(text)
        loop = d["loop"]
        n = len(loop["b"])
        # JSON has no NaN or infinity: serde writes them as null.
        margins = {k: (float("nan") if v is None else v) for k, v in d["margins"].items()}
        if d["margins"]["sensitivity_peak_rad_s"] is None:
            margins["sensitivity_peak_rad_s"] = float("inf")
        bode = d["bode"]
        return cls(
            law=loop["law"],
            states=tuple(loop["states"]),
            A=np.array(loop["a"], dtype=float).reshape(n, n),
            B=np.array(loop["b"], dtype=float).reshape(n, 1),
            C=np.array(loop["c"], dtype=float).reshape(1, n),
            D=np.array([[loop["d"]]], dtype=float),
            margins=margins,
            w_rad_s=np.array([p["w_rad_s"] for p in bode], dtype=float),
            magnitude_db=np.array([p["magnitude_db"] for p in bode], dtype=float),
            phase_deg=np.array([p["phase_deg"] for p in bode], dtype=float),
        )

    def to_statespace(self):
        """L(s) as a python-control ``StateSpace`` from the camber input to minus the law's
        command (both m). Needs python-control (``pip install "diveplane[control]"``)."""
        control = _optional("control", "control", "to_statespace()")
        return control.ss(self.A, self.B, self.C, self.D, states=list(self.states), inputs=["delta_in"], outputs=["L"])

    def bode_plot(self, omega: np.ndarray | None = None, **keywords):
        """python-control's Bode plot of L(jw) with its margins marked (``display_margins``);
        ``omega`` defaults to 1e-3..1e3 rad/s. Returns python-control's plot object. Needs
        python-control and matplotlib."""
        control = _optional("control", "control", "bode_plot()")
        _optional("matplotlib", "plot", "bode_plot()")
        if omega is None:
            omega = np.logspace(-3, 3, 600)
        keywords.setdefault("display_margins", True)
        return control.bode_plot(self.to_statespace(), omega, **keywords)


def closed_loop(
    scenario: Scenario | str | os.PathLike, w_min: float = 1e-3, w_max: float = 1e3, count: int = 25
) -> LoopAnalysis:
    """The closed-loop analysis of a scenario (or scenario file) whose depth law is linear.

    A law without a linear form (Eq. 13, Eq. 56) raises :class:`DiveplaneError` naming the
    file and the law. The Bode table has ``count`` log-spaced points over
    ``[w_min, w_max]`` rad/s.
    """
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario)
    return LoopAnalysis._from_json(_native.closed_loop_json(scenario._native, w_min, w_max, count))
