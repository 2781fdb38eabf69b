"""Simulation: quadrotor parameters and dynamics (PyBullet and batched torch), the
warehouse world, suction grippers, contacts and headless rendering.

PyBullet loads only with the modules that call it (:mod:`htamp.sim.bullet` imports it,
muted); the pure math (:mod:`~htamp.sim.rotations`, :mod:`~htamp.sim.params`,
:mod:`~htamp.sim.dynamics`) does not.
"""
