# The demo's ceiling: 12 landmarks on a 1.5 m grid over 4.5 m x 3 m, IDs from
# `zenith landmark ids --count 12 --min-distance 2`, the first one the reference.
format: zenith-landmark-map/1
frame_id: map
reference_id: 2
landmark_types:
  default: {pitch_m: 0.05, dot_diameter_m: 0.02, mirrored: false}
landmarks:
  - {id: 2,  type: default, x: 0.0, y: 0.0, z: 2.80, yaw: 0.0}
  - {id: 4,  type: default, x: 1.5, y: 0.0, z: 2.82, yaw: 1.5708}
  - {id: 16, type: default, x: 3.0, y: 0.0, z: 2.79, yaw: 0.7854}
  - {id: 22, type: default, x: 4.5, y: 0.0, z: 2.81, yaw: -1.5708}
  - {id: 32, type: default, x: 0.0, y: 1.5, z: 2.80, yaw: 3.1416}
  - {id: 38, type: default, x: 1.5, y: 1.5, z: 2.78, yaw: 0.3}
  - {id: 50, type: default, x: 3.0, y: 1.5, z: 2.83, yaw: -0.6}
  - {id: 52, type: default, x: 4.5, y: 1.5, z: 2.80, yaw: 2.0}
  - {id: 64, type: default, x: 0.0, y: 3.0, z: 2.81, yaw: -2.5}
  - {id: 70, type: default, x: 1.5, y: 3.0, z: 2.80, yaw: 1.0}
  - {id: 82, type: default, x: 3.0, y: 3.0, z: 2.79, yaw: 0.0}
  - {id: 84, type: default, x: 4.5, y: 3.0, z: 2.80, yaw: -0.2}
