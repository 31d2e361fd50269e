# Four landmarks about 1.5 m apart: the smallest map whose loop chains every landmark.
format: zenith-landmark-map/1
reference_id: 530
landmarks:
  - {id: 530, x: 0.0, y: 0.0, z: 2.80, yaw: 0.0}
  - {id: 1094, x: 1.5, y: 0.0, z: 2.85, yaw: 1.5708}
  - {id: 2066, x: 3.0, y: 0.3, z: 2.78, yaw: -0.7}
  - {id: 18, x: 1.6, y: 1.5, z: 2.82, yaw: 2.5}
