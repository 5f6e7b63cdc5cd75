# A parallel-jaw gripper (two prismatic fingers driven together) with rounded box pads, on a
# box 40 × 30 × 20 with its palm on the top face. Used by the fingertip tests.
name: gripper_pads
units: {length: mm, force: N, moment: N*mm, time: s, angle: rad}

constants:
  h: 15           # hand origin to palm surface
  d0: 35          # pad centre's distance from the axis when open
  w: 2            # pad core thickness (along the closing direction)
  r: 1            # pad rounding

object:
  parts:
    - {name: block, kind: box, size: [40, 30, 20], pose: {position: [0, 0, -10]}}

hand:
  palm: {offset: h, contact: true}
  fingers:
    - name: left
      joints:
        - {name: left_slide, type: prismatic, axis: [-1, 0, 0],
           origin: {position: [d0, 0, h + 10]}}
      tip: {kind: box, size: [w, 8, 8], extension: r}
      approach: [-1, 0, 0]
      beta: {lo: 0, hi: 30}
    - name: right
      joints:
        - {name: right_slide, type: prismatic, axis: [1, 0, 0],
           origin: {position: [-d0, 0, h + 10]}}
      tip: {kind: box, size: [w, 8, 8], extension: r}
      approach: [1, 0, 0]
      beta: {lo: 0, hi: 30}
  coupling:
    equal: [left, right]
    tolerance: 1e-6

friction:
  default: {mu: 0.5, force_limit: 20, edges: 8}

placements:
  - kind: plane_polar
    part: block
    origin: [0, 0, 0]
    outward_normal: [0, 0, 1]
    x_axis: [1, 0, 0]
    radius:   {name: rho,   from: 0, to: 4, step: 2}
    angle:    {name: psi,   from: 0, to: pi, step: pi/2, endpoint: false}
    rotation: {name: theta, from: 0, to: pi, step: pi/2, endpoint: false}

tasks:
  - name: lift
    kind: box
    lower: [-1, -1, -5, -20, -20, -20]
    upper: [1, 1, 5, 20, 20, 20]
