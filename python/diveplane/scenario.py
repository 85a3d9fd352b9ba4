"""Scenarios and single runs: :class:`Scenario` (a validated scenario file or dict),
:func:`run` and its :class:`RunResult`."""

from __future__ import annotations

import json
import os
import sys
import warnings
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from . import _native
from ._native import DiveplaneError


class DiveplaneWarning(UserWarning):
    """A scenario that runs but probably not as meant (the CLI's ``warning: ...`` lines)."""

if sys.version_info >= (3, 11):
    import tomllib
else:  # the same parser, before it joined the standard library
    import tomli as tomllib


class Scenario:
    """A validated scenario, built by the same loader as ``diveplane run``.

    Build one with :func:`load_scenario` (a TOML file), :meth:`Scenario.from_dict` or
    :meth:`Scenario.from_toml`. It is immutable: :meth:`with_` returns a changed copy.
    """

    __slots__ = ("_native",)

    def __init__(self, native: _native.NativeScenario):
        self._native = native
        # What `diveplane run` prints as "warning: ...": gains set for another vehicle, a foil
        # table measured at another speed, a vehicle-computer period too slow for the loop.
        for message in native.warnings:
            where = native.path if native.path is not None else native.name
            warnings.warn(f"{where}: {message}", DiveplaneWarning, stacklevel=3)

    @classmethod
    def load(cls, path: str | os.PathLike) -> "Scenario":
        """Reads and validates a scenario file; relative paths in it (``vehicle``) resolve
        against the file's folder, as on the command line."""
        return cls(_native.NativeScenario.load(Path(path)))

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], base_dir: str | os.PathLike | None = None) -> "Scenario":
        """Builds a scenario from a dict with the scenario file's schema (tables become
        nested dicts). Relative paths in it, such as ``vehicle``, resolve against
        ``base_dir`` (default: the current working directory); error messages name the
        dict as ``<base_dir>/<dict>`` and the field."""
        base = Path(base_dir) if base_dir is not None else Path.cwd()
        d = dict(d) if isinstance(d, Mapping) else d
        return cls(_native.NativeScenario.from_dict(d, base.absolute()))

    @classmethod
    def from_toml(cls, text: str, base_dir: str | os.PathLike | None = None) -> "Scenario":
        """Builds a scenario from TOML text, with relative paths resolved against
        ``base_dir`` as in :meth:`from_dict`."""
        try:
            d = tomllib.loads(text)
        except tomllib.TOMLDecodeError as e:
            raise DiveplaneError(f"scenario TOML text: {e}") from None
        return cls.from_dict(d, base_dir)

    def with_(self, overrides: Mapping[str, Any] | None = None, /, **keywords: Any) -> "Scenario":
        """A copy with some values changed, as ``diveplane run --set key=value`` does.

        Keys are dotted paths into the scenario file (``"controller.k1"``,
        ``"command.lambda_c"``, ``"controller.switching"`` with a dict value); in keyword
        form a double underscore stands for the dot (``controller__k1=2.0``). A key the
        schema does not have is refused with a :class:`DiveplaneError` naming it, and the
        result is validated like a file.
        """
        items = list((overrides or {}).items())
        items += [(k.replace("__", "."), v) for k, v in keywords.items()]
        if not items:
            return self
        return Scenario(self._native.with_overrides([(str(k), v) for k, v in items]))

    def to_dict(self) -> dict:
        """The scenario document as a dict (as written, with any overrides)."""
        return self._native.to_dict()

    def to_toml(self) -> str:
        """The scenario document as TOML text."""
        return self._native.to_toml()

    @property
    def name(self) -> str:
        return self._native.name

    @property
    def overrides(self) -> dict[str, str]:
        """The values :meth:`with_` changed, by dotted key, each as its TOML text (sorted by
        key, as ``diveplane run --set`` records them in ``summary.json``)."""
        return dict(sorted(self._native.overrides))

    @property
    def warnings(self) -> list[str]:
        """The loader's warnings, which building the scenario also issued as
        :class:`DiveplaneWarning`\ s (as ``diveplane run`` prints them)."""
        return list(self._native.warnings)

    @property
    def path(self) -> Path | None:
        """The scenario file, or ``None`` when built from a dict."""
        p = self._native.path
        return None if p is None else Path(p)

    @property
    def base_dir(self) -> Path:
        """The folder that relative paths in the scenario resolve against."""
        return Path(self._native.base_dir)

    @property
    def target_depth_m(self) -> float:
        return self._native.target_depth_m

    @property
    def figure_layout(self) -> str:
        """The paper figure the scenario is drawn as: ``fig3`` ... ``fig6`` or ``combined``."""
        return self._native.figure_layout

    def run(self, depth_law: Any = None, pitch_law: Any = None) -> "RunResult":
        """Simulates the scenario, optionally with laws written in Python (see :func:`run`)."""
        try:
            native = self._native.run(depth_law, pitch_law)
        except DiveplaneError as e:
            _attach_partial(e)
            raise
        return RunResult(native, self)

    def __repr__(self) -> str:
        return repr(self._native)


def _optional(module: str, extra: str, what: str):
    """Imports an optional dependency, or says which extra of the package installs it."""
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError as e:
        raise ImportError(f'{what} needs {module}: pip install "diveplane[{extra}]" (or "./python[{extra}]" from a clone)') from e


def load_scenario(path: str | os.PathLike) -> Scenario:
    """Reads and validates a scenario file (see :meth:`Scenario.load`)."""
    return Scenario.load(path)


def run(scenario: Scenario | str | os.PathLike, depth_law: Any = None, pitch_law: Any = None) -> "RunResult":
    """Simulates a scenario (or a scenario file), with the GIL released unless a law is Python.

    ``depth_law`` and ``pitch_law`` replace the scenario's laws by laws written in Python
    (docs/python.md, "Laws written in Python"), in the same closed loop, with the same
    actuators, foils and disturbances. A depth law is an object with ``command(inp)``
    (or a function of ``inp``, a :class:`DepthInput`) returning the camber delta (m), or
    ``(delta, aux_rates)`` for a law that names its own states in ``aux_names``; a pitch
    law has ``cycle(inp)`` (a :class:`PitchInput`, once per flap cycle) returning the two
    foils' Strouhal deviations ``(st1, st2)``. The loop calls them with the GIL held.

    Raises :class:`SimulationError` if the run stops early (divergence, a law that
    cannot be evaluated, a Python law that raised), with the time in the message and the
    samples up to the stop in ``err.partial``; a Python law's exception is its
    ``__cause__``. A Python law that returns a non-number, a non-finite number or the
    wrong shape raises :class:`DiveplaneError` naming the law and the time.
    """
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario)
    return scenario.run(depth_law=depth_law, pitch_law=pitch_law)


def _columns(raw) -> dict[str, np.ndarray]:
    """Column-major little-endian f64 (names, rows, bytes) as a dict of numpy arrays."""
    names, n, data = raw
    table = np.frombuffer(data, dtype="<f8").reshape(len(names), n)
    return {name: table[i] for i, name in enumerate(names)}


def _cycle_columns(raw) -> dict[str, np.ndarray]:
    """The ``cycles.csv`` columns: ``k`` as int64 and ``clipped`` as bool, a missing
    prediction error (cycle 0) as NaN, the rest float64."""
    cols = _columns(raw)
    out: dict[str, np.ndarray] = {}
    for name, v in cols.items():
        if name == "k":
            v = v.astype(np.int64)
        elif name == "clipped":
            v = v != 0.0
        out[name] = v
    return out


def _attach_partial(e: BaseException) -> None:
    """Gives a stopped run's exception its record as numpy arrays: ``partial`` (the
    ``timeseries.csv`` columns up to the stop) and ``cycles`` (the flap cycles run)."""
    raw = getattr(e, "_partial", None)
    if raw is not None:
        e.partial = _columns(raw)
        del e._partial
    raw = getattr(e, "_cycles", None)
    if raw is not None:
        e.cycles = _cycle_columns(raw)
        del e._cycles


class RunResult:
    """One run: the ``timeseries.csv`` columns as numpy arrays and ``summary.json`` as a dict;
    :attr:`cycles` holds the ``cycles.csv`` columns (flap cycles of an active pitch law).

    ``result["z_m"]`` (or ``result.columns["z_m"]``) is a read-only float64 array; the names
    carry their units as in the CSV (``t_s``, ``z_m``, ``w_m_s``, ``delta_mm``, ...).
    :attr:`time` is ``t_s``. :meth:`to_pandas` gives a DataFrame and :meth:`plot` draws
    the paper's figure layout.
    """

    def __init__(self, native: _native.NativeRun, scenario: Scenario):
        self._native = native
        self.scenario = scenario
        self.columns: dict[str, np.ndarray] = _columns(native.columns())
        # One row per flap cycle of an active pitch law, as cycles.csv (empty columns otherwise).
        self.cycles: dict[str, np.ndarray] = _cycle_columns(native.cycles())
        self.summary: dict = json.loads(native.summary_json())
        # As the CLI's summary.json: an `overrides` object only when values were changed.
        if scenario.overrides:
            self.summary["overrides"] = scenario.overrides

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.columns[name]
        except KeyError:
            raise KeyError(f"no column {name!r}; the columns are {', '.join(self.columns)}") from None

    def __len__(self) -> int:
        return len(self.time)

    @property
    def time(self) -> np.ndarray:
        """Sample times (s): the ``t_s`` column."""
        return self.columns["t_s"]

    @property
    def title(self) -> str:
        """The figure's title: the scenario's name and, after :meth:`Scenario.with_`, the
        changed values as the CLI's title lists them (``[set controller.k1 = 2]``)."""
        title = self.scenario.name
        if self.scenario.overrides:
            title += " [set " + ", ".join(f"{k} = {v}" for k, v in self.scenario.overrides.items()) + "]"
        return title

    def to_pandas(self):
        """The columns as a pandas DataFrame, in the CSV's order (needs pandas)."""
        pd = _optional("pandas", "pandas", "RunResult.to_pandas()")

        return pd.DataFrame(self.columns)

    def cycles_to_pandas(self):
        """The flap cycles (:attr:`cycles`, the rows of ``cycles.csv``) as a pandas DataFrame
        (needs pandas)."""
        pd = _optional("pandas", "pandas", "RunResult.cycles_to_pandas()")

        return pd.DataFrame(self.cycles)

    def cycles_csv(self) -> bytes:
        """The flap cycles as ``cycles.csv`` bytes, exactly as ``diveplane run`` writes them
        (the CLI writes the file only when there is a cycle)."""
        return self._native.cycles_csv()

    def timeseries_csv(self) -> bytes:
        """The run as ``timeseries.csv`` bytes, exactly as ``diveplane run`` writes them."""
        return self._native.timeseries_csv()

    def panels(self, layout: str | None = None) -> list[dict]:
        """The figure's panels as data (title, axis labels and series of numpy arrays), as
        the command line draws them; ``layout`` defaults to the scenario's."""
        out = []
        for p in self._native.panels(layout):
            series = [
                {
                    "label": s["label"],
                    "markers": s["markers"],
                    "x": np.frombuffer(s["x"], dtype="<f8"),
                    "y": np.frombuffer(s["y"], dtype="<f8"),
                }
                for s in p["series"]
            ]
            out.append({**p, "series": series})
        return out

    def plot(self, layout: str | None = None, fig=None):
        """Draws the run in the paper's layout with matplotlib (see :func:`diveplane.plot.plot_run`)."""
        from .plot import plot_run

        return plot_run(self, layout=layout, fig=fig)

    def __repr__(self) -> str:
        return f"RunResult({self.scenario.name!r}, {len(self)} samples, settling_time_s={self.summary.get('settling_time_s')})"
