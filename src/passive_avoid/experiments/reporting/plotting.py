"""Shared figure setup: headless matplotlib, the colour-blind-safe palette, saving.

Every figure of the project uses :func:`pyplot` and :func:`save_figure` (PNG for the
report, SVG for papers).
"""

from __future__ import annotations

from pathlib import Path

#: Okabe-Ito colours used by every figure of the project.
VERMILLION = "#D55E00"  # velocity-preserving baseline
BLUE = "#0072B2"  # obstacle-aware (ours)
GREY = "#7F7F7F"  # undisturbed
REDDISH_PURPLE = "#CC79A7"  # disturbances / pushes
DARK = "#4D4D4D"  # obstacle cores
ORANGE = "#E69F00"  # margins
GREEN = "#009E73"
YELLOW = "#F0E442"  # non-passive regions

#: Formats :func:`save_figure` writes.
FORMATS = ("png", "svg")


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
            "svg.hashsalt": "passive-avoid",  # reproducible SVG ids
        }
    )
    return plt


def save_figure(fig, out: Path, name: str) -> list[Path]:
    """Save ``fig`` as ``out/name.png`` and ``out/name.svg``, close it; the paths (PNG
    first)."""
    import matplotlib.pyplot as plt

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    try:
        for suffix in FORMATS:
            path = out / f"{name}.{suffix}"
            fig.savefig(path, bbox_inches="tight")
            paths.append(path)
    finally:
        plt.close(fig)
    return paths
