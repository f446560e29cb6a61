# test_image_rotation_<deg>.png (test_info.yaml's rotation_test). Undistorted images.
image_width: 1056
image_height: 792
camera_name: dt-apriltags-rotation
camera_matrix:
  rows: 3
  cols: 3
  data: [329.8729619143081, 0.0, 528.0, 0.0, 332.94611303946357, 396.0, 0.0, 0.0, 1.0]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [0.0, 0.0, 0.0, 0.0, 0.0]
