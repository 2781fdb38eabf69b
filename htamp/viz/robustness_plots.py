"""The robustness envelope as a figure: hover success and 4 m/s RMSE against each
perturbation's size, one column per perturbation, one line per controller."""

from __future__ import annotations

from pathlib import Path

from htamp.viz.figure import new_figure, save_figure


def plot_envelope(rows: list[dict], path: Path | str) -> Path:
    """Write the figure of :func:`htamp.motion.robustness.envelope`'s ``rows``."""
    kinds = [k for k in dict.fromkeys(r["kind"] for r in rows) if k not in ("nominal", "all")]
    columns = max(1, len(kinds))
    fig = new_figure((3.2 * columns, 5.5))
    axes = fig.subplots(2, columns, squeeze=False)
    for col, kind in enumerate(kinds):
        for name in dict.fromkeys(r["controller"] for r in rows):
            mine = sorted(
                (r for r in rows if r["kind"] == kind and r["controller"] == name),
                key=lambda r: r["size"],
            )
            sizes = [r["size"] for r in mine]
            axes[0, col].plot(sizes, [r["hover_success_rate"] for r in mine], "o-", label=name)
            axes[1, col].plot(sizes, [r["track_rmse_m"] for r in mine], "o-", label=name)
        axes[0, col].set_title(kind, fontsize=9)
        axes[0, col].set_ylim(-0.05, 1.05)
        axes[1, col].set_xlabel("size")
        axes[1, col].set_yscale("log")
    axes[0, 0].set_ylabel("hover success")
    axes[1, 0].set_ylabel("4 m/s RMSE (m)")
    axes[0, 0].legend(fontsize=7)
    return save_figure(fig, path)
