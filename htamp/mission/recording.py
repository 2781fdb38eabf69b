"""Video and snapshots of a mission, from headless PyBullet frames.

:class:`MissionRecorder` is the executor's per-control-step hook: it renders a frame every
``1 / fps`` simulated seconds and streams it to an MP4 (when imageio-ffmpeg imports) or a
GIF, so memory stays flat however long the mission. It also keeps a thinned set of
frames (at most ``keep`` of them, evenly spaced) from which the start, middle and end
snapshots are taken.
"""

from __future__ import annotations

import importlib.util
import os
from pathlib import Path

import imageio
import numpy as np

from htamp.atomic import temporary_beside
from htamp.config.mission import RecordingConfig
from htamp.sim.warehouse import Warehouse


def video_suffix(cfg: RecordingConfig) -> str:
    """``.mp4`` or ``.gif`` for ``cfg.format`` (``auto``: mp4 when imageio-ffmpeg is installed)."""
    fmt = cfg.format.lower()
    if fmt == "auto":
        fmt = "mp4" if importlib.util.find_spec("imageio_ffmpeg") is not None else "gif"
    if fmt not in ("mp4", "gif"):
        raise ValueError(f"mission.recording.format must be mp4, gif or auto, got {cfg.format!r}")
    return f".{fmt}"


class MissionRecorder:
    """Renders ``w`` at ``cfg.fps`` while a mission runs; call it with the simulated time."""

    def __init__(
        self, w: Warehouse, cfg: RecordingConfig, video: Path | None, keep: int = 48
    ) -> None:
        """Record into ``video`` (a path ending ``.mp4`` or ``.gif``; None: snapshots only).

        Args:
            w: the world to render.
            cfg: frame rate, format and frame budget.
            video: output file, or None to keep only the frames for snapshots.
            keep: frames kept in memory for the snapshots (thinned evenly as the mission grows).
        """
        self.w = w
        self.cfg = cfg
        self.path = video
        """The video file (None: no video)."""
        self.frames = 0
        """Frames rendered so far."""
        self.kept: list[tuple[float, np.ndarray]] = []
        """(simulated time, RGB frame) of the thinned frames, oldest first."""
        self._keep, self._stride = keep, 1
        self._next_t = 0.0
        self._writer = None
        # Written beside the video and renamed by close(): a failed or killed mission leaves
        # no half-written video to be logged.
        self._tmp = temporary_beside(video) if video is not None else None
        if video is not None and self._tmp is not None:
            video.parent.mkdir(parents=True, exist_ok=True)
            if video.suffix == ".gif":
                self._writer = imageio.get_writer(
                    self._tmp, mode="I", duration=1000.0 / cfg.fps, loop=0
                )
            else:
                self._writer = imageio.get_writer(self._tmp, fps=cfg.fps, macro_block_size=16)
        self._last: tuple[float, np.ndarray] | None = None

    def __call__(self, time_s: float) -> None:
        """Render a frame if one is due at ``time_s``."""
        if time_s + 1e-9 < self._next_t or self.frames >= self.cfg.max_frames:
            return
        frame = self.w.render()
        if self._writer is not None:
            self._writer.append_data(frame)
        if self.frames % self._stride == 0:
            self.kept.append((time_s, frame))
            if len(self.kept) > self._keep:  # keep every other one and halve the rate
                self.kept, self._stride = self.kept[::2], self._stride * 2
        self._last = (time_s, frame)
        self.frames += 1
        self._next_t = time_s + 1.0 / self.cfg.fps

    def snapshots(self) -> list[tuple[float, np.ndarray]]:
        """(time, frame) at the start, the middle and the end of what was recorded."""
        frames = list(self.kept)
        if self._last is not None and (not frames or frames[-1][0] != self._last[0]):
            frames.append(self._last)
        if not frames:
            return []
        middle = min(frames, key=lambda f: abs(f[0] - frames[-1][0] / 2))
        return [frames[0], middle, frames[-1]]

    def close(self) -> Path | None:
        """Finish the video file; returns its path (None when there is none or no frame)."""
        if self._writer is None:
            return None
        self._writer.close()
        self._writer = None
        if not self.frames:
            self.discard()
            return None
        assert self._tmp is not None and self.path is not None  # a writer means a video path
        os.replace(self._tmp, self.path)
        return self.path

    def discard(self) -> None:
        """Drop an unfinished video (after a failure): nothing partial is left behind."""
        if self._writer is not None:
            self._writer.close()
            self._writer = None
        if self._tmp is not None:
            self._tmp.unlink(missing_ok=True)
