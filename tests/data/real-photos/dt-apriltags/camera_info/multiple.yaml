# test_image_multiple_01..10.png (test_info.yaml's multiple_tags_test). Undistorted images.
image_width: 640
image_height: 480
camera_name: dt-apriltags-multiple
camera_matrix:
  rows: 3
  cols: 3
  data: [338.563277422543, 0.0, 336.45495347495824, 0.0, 338.939280638548, 230.486982216255, 0.0, 0.0, 1.0]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [0.0, 0.0, 0.0, 0.0, 0.0]
