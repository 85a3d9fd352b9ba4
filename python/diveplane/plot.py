"""Drawing runs with matplotlib (an optional dependency, imported only here): the panels
of the paper's figures, in the command line's two-column grid."""

from __future__ import annotations

import math


def plot_run(result, layout: str | None = None, fig=None):
    """Draws ``result`` in the paper's layout (``fig3`` ... ``fig6``, ``combined``; default the
    scenario's) and returns the matplotlib Figure. Pass ``fig`` to draw into an existing one."""
    from .scenario import _optional

    plt = _optional("matplotlib.pyplot", "plot", "RunResult.plot()")

    panels = result.panels(layout)
    cols = 1 if len(panels) == 1 else 2
    rows = max(1, math.ceil(len(panels) / cols))
    if fig is None:
        fig = plt.figure(figsize=(6 * cols, 3.2 * rows), layout="constrained")
    axes = fig.subplots(rows, cols, squeeze=False).ravel()
    for ax, p in zip(axes, panels):
        for s in p["series"]:
            if s["markers"]:
                ax.plot(s["x"], s["y"], ".", label=s["label"])
            else:
                ax.plot(s["x"], s["y"], label=s["label"])
        ax.set_title(p["title"], fontsize="medium")
        ax.set_xlabel(p["x_label"])
        ax.set_ylabel(p["y_label"])
        ax.grid(True, alpha=0.3)
        if len(p["series"]) > 1:
            ax.legend(fontsize="small")
    for ax in axes[len(panels) :]:
        ax.set_visible(False)
    fig.suptitle(result.title)
    return fig
