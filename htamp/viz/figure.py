"""A headless matplotlib figure and how every plot is written: Agg canvas, no pyplot state."""

from __future__ import annotations

from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from htamp.atomic import atomic_path


def new_figure(figsize: tuple[float, float], dpi: int = 120) -> Figure:
    """A figure drawn on matplotlib's Agg canvas (no display needed)."""
    fig = Figure(figsize=figsize, dpi=dpi)
    FigureCanvasAgg(fig)
    return fig


def save_figure(fig: Figure, path: Path | str) -> Path:
    """Lay ``fig`` out tightly and write it as ``path`` (parent directories made); returns the
    path. Written to a temporary file beside it and renamed, so that a full disk or a kill
    never leaves a truncated image to be logged as an artifact."""
    fig.tight_layout()
    path = Path(path)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format=path.suffix.lstrip(".") or "png")
    return path
