"""Law tuning: :func:`tune`, the one procedure of ``diveplane tune`` (the same code), and its
:class:`Tuned` result."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from . import _native
from ._native import DiveplaneError
from .scenario import Scenario
from .sweep import _checked_threads


class Tuned:
    """A tuned law: the scenario file ``diveplane tune`` would write, and the objective.

    ``train`` is (start, tuned) of the training objective; ``held_out`` is ((objective,
    stopped runs) at the start point, the same tuned). ``text`` is the file, its header
    recording the objective, the budget and the held-out result; :attr:`scenario` builds it,
    :meth:`write` saves it.
    """

    __slots__ = ("_native",)

    def __init__(self, native: _native.NativeTuned):
        self._native = native

    @property
    def text(self) -> str:
        return self._native.text

    @property
    def train(self) -> tuple[float, float]:
        return self._native.train

    @property
    def held_out(self) -> tuple[tuple[float, int], tuple[float, int]]:
        return self._native.held_out

    @property
    def law_path(self) -> Path:
        """The untuned law file."""
        return Path(self._native.law_path)

    @property
    def scenario(self) -> Scenario:
        """The tuned law as a :class:`Scenario` (its paths resolve beside the untuned file)."""
        return Scenario.from_toml(self.text, base_dir=self.law_path.parent)

    def write(self, path: str | os.PathLike) -> Path:
        """Writes the tuned file to ``path`` atomically (its ``vehicle`` path rewritten for
        the new folder, which must exist), as ``diveplane tune --out PATH`` does; returns it."""
        path = Path(path)
        text = self._native.text_at(path)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
        try:
            # mkstemp's file is private (0600); the command's file has the umask's mode.
            umask = os.umask(0)
            os.umask(umask)
            os.fchmod(fd, 0o666 & ~umask)
            with os.fdopen(fd, "w", encoding="utf-8", newline="") as f:
                f.write(text)
            os.replace(tmp, path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
        return path

    def __repr__(self) -> str:
        (h0, s0), (h1, s1) = self.held_out
        return (
            f"<Tuned {self.law_path.name}: training {self.train[0]:.4f} -> {self.train[1]:.4f}, "
            f"held out {h0:.4f} ({s0} stopped) -> {h1:.4f} ({s1} stopped)>"
        )


def tune(
    scenario: str | os.PathLike | Scenario,
    *,
    spec: str | os.PathLike = "sweeps/comparison.toml",
    budget: int = 30,
    seed: int = 1,
    threads: int | None = None,
) -> Tuned:
    """Tunes the law of a scenario file by the procedure of ``diveplane tune`` (its module doc
    in ``crates/diveplane/src/tuning/mod.rs``; docs/python.md, "Tuning a law"): its free gains, in log space, on the training runs of ``spec`` (the nominal
    plant, every condition, sea seeds 1-2), then scored on the held-out runs (seeds 4-6, the
    other plants). The result is the same, bit for bit, as the command's for the same
    ``budget`` and ``seed``, whatever ``threads`` (default: all cores).

    ``scenario`` is a file, or a :class:`Scenario` loaded from one without overrides (the
    procedure reads the law's file). Ctrl-C stops the tuning once the runs in flight (one per
    thread) finish, and raises ``KeyboardInterrupt``.
    """
    if isinstance(scenario, Scenario):
        if scenario.path is None or scenario.overrides:
            raise DiveplaneError(
                f"{scenario.name}: tune() reads the law's file; this scenario "
                + ("has overrides" if scenario.path is not None else "was built from a dict or text")
                + ": write it with to_toml() and pass the file"
            )
        scenario = scenario.path
    if isinstance(budget, bool) or not isinstance(budget, int) or not 1 <= budget <= 100_000:
        raise DiveplaneError(f"budget must be an integer between 1 and 100000 evaluations, got {budget!r}")
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**64:
        raise DiveplaneError(f"seed must be an integer between 0 and 2**64 - 1, got {seed!r}")
    return Tuned(_native.tune_law(Path(scenario), Path(spec), budget, seed, _checked_threads(threads)))
