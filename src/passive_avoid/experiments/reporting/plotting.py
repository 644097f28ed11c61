"""Shared plotting setup: headless matplotlib and the colour-blind-safe palette."""

from __future__ import annotations

#: Okabe-Ito colours used by every figure of the project.
VERMILLION = "#D55E00"  # velocity-preserving baseline
BLUE = "#0072B2"  # obstacle-aware (ours)
GREY = "#7F7F7F"  # undisturbed
REDDISH_PURPLE = "#CC79A7"  # disturbances / pushes
DARK = "#4D4D4D"  # obstacle cores
ORANGE = "#E69F00"  # margins
GREEN = "#009E73"


def pyplot():
    """``matplotlib.pyplot`` on the headless Agg backend with the project's style."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.rcParams.update(
        {
            "figure.dpi": 110,
            "savefig.dpi": 150,
            "font.size": 9,
            "axes.spines.top": False,
            "axes.spines.right": False,
        }
    )
    return plt
