# @package _global_
# The quick preset's budgets with each training robot on its own airframe: mass, inertia,
# arm, thrust and torque factors and a motor lag drawn per robot and episode, wider than the
# robustness stage's `all` case. Latency is left out: the error state cannot show a command
# still on its way (docs/experiments/2026-12-22-robust-training.md).
defaults:
  - quick
  - _self_
preset:
  name: robust
motion:
  randomize:
    mass_scale: [0.75, 1.25]
    inertia_scale: [0.75, 1.25]
    arm_scale: [0.95, 1.05]
    thrust_scale: [0.88, 1.12]
    torque_scale: [0.85, 1.15]
    motor_time_constant: [0.0, 0.06]
