0# edgescene rig: T_world_camera maps camera -> world (metres, z up); K in pixels; distortion k1 k2 p1 p2 k3 (OpenCV)
cameras:
  - id: "0"
    kind: rgb
    image_size: [1032, 776]
    K: [[1000, 0, 500], [0, 1000, 380], [0, 0, 1]]
    distortion: [0, 0, 0, 0, 0]
    T_world_camera: [[1, 0, 0, -0.1], [0, 1, 0, -0.2], [0, 0, 1, -3], [0, 0, 0, 1]]
  - id: "1"
    kind: rgb
    image_size: [1032, 776]
    K: [[1000, 0, 500], [0, 1000, 380], [0, 0, 1]]
    distortion: [0, 0, 0, 0, 0]
    T_world_camera: [[0, -1, 0, 0.2], [1, 0, 0, -0.1], [0, 0, 1, -3], [0, 0, 0, 1]]
