"""diveplane from Python: load a scenario, change a gain, run it, plot it, sweep it.

The simulations are the Rust library's (the same code as the ``diveplane`` command line),
called through a compiled extension with the GIL released. Results follow python-control's
conventions: :func:`run` returns a :class:`RunResult` holding numpy arrays and a summary
dict, and plotting is a separate, optional step (:meth:`RunResult.plot`, matplotlib).

    >>> import diveplane
    >>> s = diveplane.load_scenario("scenarios/paper/fig3_nominal.toml")
    >>> r = diveplane.run(s.with_({"controller.k1": 2.0}))
    >>> r.summary["max_camber_mm"], r["z_m"][-1]
    >>> r = diveplane.run(s, depth_law=MyLaw())   # a law written in Python (docs/python.md)
    >>> t = diveplane.tune("my_law.toml", budget=30)   # the procedure of `diveplane tune`
"""

from ._native import TIMESERIES_COLUMNS, DepthInput, DiveplaneError, PitchInput, SimulationError, __version__
from .analysis import Analysis, analyze
from .closed_loop import LoopAnalysis, closed_loop
from .scenario import DiveplaneWarning, RunResult, Scenario, load_scenario, run
from .sweep import merge_shards, sweep
from .tuning import Tuned, tune

__all__ = [
    "Analysis",
    "DepthInput",
    "DiveplaneError",
    "DiveplaneWarning",
    "LoopAnalysis",
    "PitchInput",
    "RunResult",
    "Scenario",
    "SimulationError",
    "TIMESERIES_COLUMNS",
    "Tuned",
    "__version__",
    "analyze",
    "closed_loop",
    "load_scenario",
    "merge_shards",
    "run",
    "sweep",
    "tune",
]
