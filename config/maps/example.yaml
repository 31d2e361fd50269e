# The example from FORMATS.md: two landmarks 1.5 m apart, the first one fixes the world frame.
format: zenith-landmark-map/1
frame_id: map
reference_id: 530
landmark_types:
  default: {pitch_m: 0.05, dot_diameter_m: 0.02, mirrored: false}
  led08:   {pitch_m: 0.08, dot_diameter_m: 0.01, mirrored: false}
landmarks:
  - {id: 530, type: default, x: 0.0, y: 0.0, z: 2.80, yaw: 0.0}
  - {id: 1094, type: default, x: 1.5, y: 0.0, z: 2.80, yaw: 1.5708}
