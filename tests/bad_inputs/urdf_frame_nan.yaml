# A URDF hand whose frame has a NaN angle (the URDF is never read: the scenario is refused first).
name: urdf_frame_nan
object:
  parts:
    - {name: block, kind: box, size: [10, 10, 10], pose: {position: [0, 0, -5]}}
hand:
  urdf: {file: hands/urdf_nan_origin.urdf, root: base}
  frame: {position: [0, 0, 0], rpy: [0, .nan, 0]}
  palm: {offset: 0, contact: false}
  fingers:
    - {name: left, tip_link: left, joints: {slide_l: {gain: -1, offset: 20}},
       beta: {lo: 0, hi: 20}}
    - {name: right, tip_link: right, joints: {slide_r: {gain: -1, offset: 20}},
       beta: {lo: 0, hi: 20}}
  coupling: {equal: [left, right], tolerance: 0.001}
friction:
  default: {mu: 0.5, force_limit: 20, edges: 8}
placements:
  - kind: plane_polar
    part: block
    origin: [0, 0, 0]
    outward_normal: [0, 0, 1]
    x_axis: [1, 0, 0]
    radius: {name: rho, from: 0, to: 0, step: 1}
    angle: {name: psi, from: 0, to: 0, step: 1}
    rotation: {name: theta, from: 0, to: pi, step: pi/2, endpoint: false}
    standoff: {name: d, from: 0, to: 10, step: 5}
tasks:
  - {name: lift, kind: box, lower: [-1, -1, -1, -1, -1, -1], upper: [1, 1, 1, 1, 1, 1]}
