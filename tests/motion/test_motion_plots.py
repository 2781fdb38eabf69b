"""Figure 4's layout: the stages' learning curves in rows a screen can show."""

from __future__ import annotations

from pathlib import Path

import matplotlib.image as mpimg
import numpy as np

from htamp.viz.motion_plots import plot_learning_curves


def _curves(n: int) -> dict[str, dict]:
    rng = np.random.default_rng(0)
    return {
        f"stage{k}": {"episodes": 400, "returns": rng.normal(size=200).tolist()} for k in range(n)
    }


def test_eight_stages_make_two_rows_of_four_and_two_stages_one_row(tmp_path: Path) -> None:
    eight = mpimg.imread(plot_learning_curves(_curves(8), tmp_path / "eight.png"))
    two = mpimg.imread(plot_learning_curves(_curves(2), tmp_path / "two.png"))
    assert eight.shape[:2] == (912, 2400)  # 120 dpi: 4 panels of 5 in by 2 rows of 3.8 in
    assert two.shape[:2] == (456, 1200)
