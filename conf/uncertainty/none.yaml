# Deterministic task level: every pick, drop and move succeeds and robots never collide.
kind: none
