"""Hierarchical mission execution (paper figure 7): task policy -> primitives -> waypoints -> controller."""
