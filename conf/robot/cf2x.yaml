# Crazyflie 2.x (cf2x): public parameters (docs/architecture.md section 3). Field names are those of
# htamp.config.robot.RobotConfig; see its docstrings for units and frames.
name: cf2x
mass: 0.027                                # kg, without payload
arm_length: 0.0397                         # m, centre to rotor axis
rotor_angles_deg: [-45.0, -135.0, 135.0, 45.0]   # X configuration, clockwise from front-right
rotor_spin: [-1.0, 1.0, -1.0, 1.0]         # sign of each rotor's yaw reaction torque
inertia: [1.4e-5, 1.4e-5, 2.17e-5]         # kg m^2; null computes it from `body` with trimesh
kf: 3.16e-10                               # N / rpm^2
km: 7.94e-12                               # N m / rpm^2
thrust_to_weight: 2.25
action_range: null                         # null: sqrt(thrust_to_weight) - 1 = 0.5
motor_time_constant: 0.0                   # s; 0 = rotors reach their command at once
drag: [0.0, 0.0, 0.0]                      # N s/m per body axis; off
collision_shape: DISC                      # DISC | SPHERE | AIRFRAME
collision_radius: 0.06                     # m
collision_height: 0.02                     # m, DISC only
body:
  hub_size: [0.03, 0.03, 0.02]             # m, central box
  hub_mass: 0.0152                         # relative masses, scaled to `mass`
  arm_radius: 0.003
  arm_mass: 0.0005
  rotor_radius: 0.023
  rotor_thickness: 0.003
  rotor_height: 0.006
  rotor_mass: 0.0025
  disc_sections: 16
  color: [0.15, 0.15, 0.15, 1.0]
aero:                                      # used only where sim.ground_effect / rotor_drag / downwash are on
  prop_radius: 0.0231348                   # m (gym-pybullet-drones' cf2x.urdf)
  ground_effect_coeff: 11.36859            # thrust kf w^2 (1 + C (R / 4h)^2), h clipped below
  drag_coeff: [9.1785e-7, 9.1785e-7, 10.311e-7]   # N s^2/m per body axis, times sum of rotor rad/s
  downwash_coeffs: [2267.18, 0.16, -0.11]  # c1 (R / 4 dz)^2 exp(-(dxy / (c2 dz + c3))^2 / 2)
