# Hierarchical mission execution in PyBullet (paper figure 7); schema: htamp/config/schema.py MissionConfig.
missions: 20
time_limit_s: 120.0
controller: policy          # policy: the learned motion policy; pid: the PID baseline (mission.pid); geometric: Lee et al. (mission.geometric)
cruise_height: 1.0
video: true
snapshots: true
start_jitter: 0.02
rest_tolerance: 0.01
flight:
  cruise_speed: 0.8
  vertical_speed: 0.5
  accel: 1.0
  approach_speed: 0.15
  approach_distance: 0.08
  waypoint_tolerance: 0.04
  settle_speed: 0.15
  engage_gap: 0.004
  engage_timeout_s: 1.5
  drop_clearance: 0.005
  release_settle_s: 0.3
  wait_s: 1.0
  drop_slots: start_free_first   # or first_free (slots emptied by picks count too)
  lane_offset: 0.0          # > 0: moves keep this far right of the straight line (a traffic rule)
safety:
  safety_distance: 0.15
  response: retreat         # retreat: colliding robots fly back to where the step began; ignore
  crash_tilt_deg: 75.0
  step_time_limit_s: 20.0
recording:
  fps: 10.0
  format: auto              # mp4 (needs imageio-ffmpeg), gif, or auto
  max_frames: 2000
  camera: {width: 448, height: 336, fov_deg: 60.0, distance: 2.7, yaw_deg: 15.0, pitch_deg: -50.0,
           target: [0.0, 0.0, 0.45], near: 0.05, far: 20.0, marker_radius: 0.03,
           marker_color: [0.1, 0.8, 0.2, 0.8]}
estimate:
  trials: 8
  start_jitter: 0.03
  collision_combine: max    # max or pooled
  confidence: 0.95
  seed: 0
trim:                       # controller=policy: slow integral shift of the reference (htamp/config/mission.py TrimConfig)
  gain: 1.0
  limit: 0.3
  max_ref_speed: 0.2
pid:                        # the mission.controller=pid baseline (htamp/mission/controllers.py)
  kp_pos: [12.0, 12.0, 27.0]
  kd_pos: [6.0, 6.0, 9.0]
  ki_pos: [2.0, 2.0, 27.0]
  integral_limit: 0.2
  max_tilt_deg: 30.0
  max_accel: 6.0
  kp_att: 300.0
  kd_att: 30.0
  ki_att: 1000.0
  att_integral_limit: 0.05
  kp_yaw: 60.0
  kd_yaw: 12.0
geometric:                  # the mission.controller=geometric baseline (htamp/mission/geometric.py),
  pos_freq: 5.0             # gains from tools/tune_geometric.py's grid (htamp/config/mission.py GeometricConfig)
  pos_damping: 0.7
  ki_z: 20.0
  integral_limit: 0.2
  att_freq: 40.0
  att_damping: 0.9
  yaw_freq: 8.0
  feedforward: true
  max_tilt_deg: 65.0
  max_pos_error: 1.0
  thrust_share: 0.95
world:                      # how the scenario becomes the PyBullet warehouse (htamp/config/sim.py WorldConfig)
  start_altitude: 0.3       # robots start this high above their table top (m)
  floor_color: [0.75, 0.75, 0.72, 1.0]
  table_color: [0.55, 0.4, 0.25, 1.0]
  colors:                   # RGBA per object colour name; others are drawn grey
    red: [0.85, 0.1, 0.1, 1.0]
    yellow: [0.95, 0.85, 0.1, 1.0]
    green: [0.1, 0.7, 0.2, 1.0]
    blue: [0.1, 0.3, 0.9, 1.0]
  object_friction: 0.8      # lateral friction of objects and table tops
  suction:
    max_distance: 0.01      # grab only an object within this of the robot's shape (m)
    max_force: 1.0          # strongest pull of the suction constraint (N)
