"""Simulation: quadrotor parameters and dynamics (PyBullet and batched torch), the
warehouse world, suction grippers, contacts and headless rendering."""
