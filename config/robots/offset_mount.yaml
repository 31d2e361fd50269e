# Camera 15 cm ahead of and 6 cm left of the robot's centre, 0.42 m above the floor,
# turned 90 degrees about the vertical: a mount as a second robot model may have it.
frame_id: base_link
camera_mount: {x: 0.15, y: 0.06, z: 0.42, roll: 0.0, pitch: 0.0, yaw: 1.5708}
