"""Scenarios and single runs: :class:`Scenario` (a validated scenario file or dict),
:func:`run` and its :class:`RunResult`."""

from __future__ import annotations

import json
import os
import tomllib
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from . import _native
from ._native import DiveplaneError


class Scenario:
    """A validated scenario, built by the same loader as ``diveplane run``.

    Build one with :func:`load_scenario` (a TOML file), :meth:`Scenario.from_dict` or
    :meth:`Scenario.from_toml`. It is immutable: :meth:`with_` returns a changed copy.
    """

    __slots__ = ("_native",)

    def __init__(self, native: _native.NativeScenario):
        self._native = native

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

    def run(self) -> "RunResult":
        """Simulates the scenario (see :func:`run`)."""
        return RunResult(self._native.run(), self)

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


def run(scenario: Scenario | str | os.PathLike) -> "RunResult":
    """Simulates a scenario (or a scenario file) with the GIL released.

    Raises :class:`SimulationError` if the run stops early (divergence, a law that
    cannot be evaluated), with the time and state in the message.
    """
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario)
    return scenario.run()


class RunResult:
    """One run: the ``timeseries.csv`` columns as numpy arrays and ``summary.json`` as a dict.

    ``result["z_m"]`` (or ``result.columns["z_m"]``) is a read-only float64 array; the names
    carry their units as in the CSV (``t_s``, ``z_m``, ``w_m_s``, ``delta_mm``, ...).
    :attr:`time` is ``t_s``. :meth:`to_pandas` gives a DataFrame and :meth:`plot` draws
    the paper's figure layout.
    """

    def __init__(self, native: _native.NativeRun, scenario: Scenario):
        self._native = native
        self.scenario = scenario
        names, n, data = native.columns()
        table = np.frombuffer(data, dtype="<f8").reshape(len(names), n)
        self.columns: dict[str, np.ndarray] = {name: table[i] for i, name in enumerate(names)}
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
