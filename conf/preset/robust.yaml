# @package _global_
# The quick preset's budgets with every airframe randomisation and realism switch on: each
# training robot flies its own mass, inertia, arm, thrust, torque, motor lag, latency and
# noise (ranges beyond the robustness stage's `all` case, so it is inside what was trained),
# and every flight senses a Crazyflie's state-estimate noise through one step of latency.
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
    latency_steps: [0, 2]
    noise_scale: [0.0, 1.5]
sim:
  airframe:
    latency_steps: 1
    position_noise_m: 0.01
    velocity_noise_ms: 0.02
    attitude_noise_rad: 0.009
    rate_noise_rads: 0.005
