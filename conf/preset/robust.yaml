# @package _global_
# The quick preset's budgets with each training robot on its own airframe: mass, inertia,
# arm, thrust and torque factors, a motor lag and a control latency of 0 or 1 step drawn
# per robot and episode, wider than the robustness stage's `all` case. The policy sees its
# last command, the one a latency still has on its way to the motors
# (docs/experiments/2026-12-22-robust-training.md).
defaults:
  - quick
  - _self_
preset:
  name: robust
motion:
  env:
    observation:
      last_action: true
  randomize:
    mass_scale: [0.75, 1.25]
    inertia_scale: [0.75, 1.25]
    arm_scale: [0.95, 1.05]
    thrust_scale: [0.88, 1.12]
    torque_scale: [0.85, 1.15]
    motor_time_constant: [0.0, 0.06]
    latency_steps: [0, 1]
