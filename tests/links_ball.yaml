# Two planar fingers of two links each over a ball, for links that touch (tests/test_links.py):
# each finger's proximal link (a capsule) or its second link's capsule or its tip ball may meet
# the ball first as the finger closes, depending on where the hand stands.
name: links_ball
units: {length: mm, force: N, moment: N*mm, angle: rad}
constants: {R0: 27, L1: 30, L2: 25, rc: 4, r: 5}
object:
  parts:
    - {name: ball, kind: sphere, radius: 20}
hand:
  palm: {offset: 0, contact: false}
  touch: {at_least: 1, links: true}
  fingers:
    - name: f1
      joints:
        - name: f1_base
          type: revolute
          axis: [0, -1, 0]
          origin: {position: [R0, 0, 0], rpy: [0, 0, 0]}
          link: [{kind: capsule, ends: [[0, 0, 0], [0, 0, L1]], radius: rc}]
        - name: f1_end
          type: revolute
          axis: [0, -1, 0]
          origin: {position: [0, 0, L1], rpy: [0, 0, 0]}
          link: [{kind: capsule, ends: [[0, 0, 0], [0, 0, L2 - r - 1]], radius: rc}]
      tip: {kind: ball, center: [0, 0, L2], radius: r}
      beta: {lo: 0, hi: 1.2}
    - name: f2
      joints:
        - name: f2_base
          type: revolute
          axis: [0, -1, 0]
          origin: {position: [-R0, 0, 0], rpy: [0, 0, pi]}
          link: [{kind: capsule, ends: [[0, 0, 0], [0, 0, L1]], radius: rc}]
        - name: f2_end
          type: revolute
          axis: [0, -1, 0]
          origin: {position: [0, 0, L1], rpy: [0, 0, 0]}
          link: [{kind: capsule, ends: [[0, 0, 0], [0, 0, L2 - r - 1]], radius: rc}]
      tip: {kind: ball, center: [0, 0, L2], radius: r}
      beta: {lo: 0, hi: 1.2}
friction:
  default: {mu: 0.5, force_limit: 10, edges: 8}
placements:
  - kind: plane_polar
    part: ball
    origin: [0, 0, 20]
    outward_normal: [0, 0, 1]
    x_axis: [1, 0, 0]
    radius:   {name: rho, from: 0, to: 12, step: 4}
    angle:    {name: psi, from: 0, to: 2*pi, step: pi/4, endpoint: false}
    rotation: {name: theta, from: 0, to: pi, step: pi/8, endpoint: false}
    standoff: {name: h, from: 0, to: 30, step: 6}
search: {joint_samples: 64}
tasks:
  - {name: push, kind: box, lower: [-1, -1, -1, 0, 0, 0], upper: [1, 1, 1, 0, 0, 0]}
