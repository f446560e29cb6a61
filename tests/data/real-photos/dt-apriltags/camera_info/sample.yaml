# test_image.png (test_info.yaml's sample_test). The images are undistorted: no distortion.
image_width: 640
image_height: 480
camera_name: dt-apriltags-sample
camera_matrix:
  rows: 3
  cols: 3
  data: [336.7755634193813, 0.0, 333.3575643300718, 0.0, 336.02729840829176, 212.77376312080065, 0.0, 0.0, 1.0]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [0.0, 0.0, 0.0, 0.0, 0.0]
