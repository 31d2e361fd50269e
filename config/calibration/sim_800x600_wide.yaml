# A second simulated camera for mixed fleets: 800x600, a wider lens with barrel
# distortion (about 90 degrees across).
image_width: 800
image_height: 600
camera_name: simulated_wide_cam
camera_matrix: {rows: 3, cols: 3, data: [420, 0, 401.2, 0, 421.5, 297.8, 0, 0, 1]}
distortion_model: plumb_bob
distortion_coefficients: {rows: 1, cols: 5, data: [-0.12, 0.03, 0.0004, -0.0002, 0]}
rectification_matrix: {rows: 3, cols: 3, data: [1, 0, 0, 0, 1, 0, 0, 0, 1]}
projection_matrix: {rows: 3, cols: 4, data: [420, 0, 401.2, 0, 0, 421.5, 297.8, 0, 0, 0, 1, 0]}
