# Camera at the robot's centre, 0.3 m above the floor, looking straight up.
frame_id: base_link
camera_mount: {x: 0.0, y: 0.0, z: 0.30, roll: 0.0, pitch: 0.0, yaw: 0.0}
