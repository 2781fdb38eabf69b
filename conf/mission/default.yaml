missions: 20
time_limit_s: 120.0
controller: policy
cruise_height: 1.0
video: true
