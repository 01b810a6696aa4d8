# Parameters of the ddr_escape node (the defaults of ddr_escape.model.NODE_DEFAULTS).
# Numbers may be written as integers or floats (rate_hz: 20 works).
ddr_escape:
  ros__parameters:
    evader_speed: 1.0       # V_r, m/s: the largest wheel speed
    pursuer_speed: 0.6      # V_d, m/s: the detection region's largest speed
    half_axle: 1.0          # b, m: half the distance between the wheels
    detection_radius: 2.0   # r_d, m
    rate_hz: 20.0           # control rate, Hz: each command is held for 1 / rate_hz s
    pose_timeout: 0.5       # s: a pose older than this (by its header stamp) stops the robot
    frame_id: "map"         # the world frame of both poses ("" accepts any one frame)
