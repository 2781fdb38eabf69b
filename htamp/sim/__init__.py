"""Simulation: quadrotor parameters and dynamics (PyBullet and batched torch), the
warehouse world, suction grippers, contacts and headless rendering."""

import os as _os


def _import_pybullet_quietly() -> None:
    """Import pybullet once with stderr muted: its C extension prints a build-time
    banner there on import, which would break one-line error output and clutter logs."""
    try:
        fd = _os.dup(2)
    except OSError:
        import pybullet  # noqa: F401

        return
    devnull = _os.open(_os.devnull, _os.O_WRONLY)
    try:
        _os.dup2(devnull, 2)
        import pybullet  # noqa: F401
    finally:
        _os.dup2(fd, 2)
        _os.close(fd)
        _os.close(devnull)


_import_pybullet_quietly()
