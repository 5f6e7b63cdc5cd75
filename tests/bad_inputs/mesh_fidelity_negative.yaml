# A mesh part planned with a negative fidelity.
name: mug
description: >-
  Mug with a handle (a non-convex mesh, decomposed into convex pieces); palm anywhere on the
  mug's hull by outward normal; tasks: hold it upright, and hold it while it is stirred.
units: {length: mm, force: N, moment: N*mm, angle: rad}

constants:
  L: 60             # finger length, base joint to fingertip centre
  R: 10             # radius of the finger bases around the axle
  alpha: pi/3       # approach direction, turned from the finger's axis
  r: 5              # fingertip radius

object:
  parts:
    - {name: mug, kind: mesh, file: meshes/cube.stl}
  fidelity: -0.1

hand:
  palm:
    offset: 30      # h: hand origin to palm surface, along the hand's z axis
    contact: true
  fingers:
    - name: f1
      joints:
        - {name: f1_hinge, type: revolute, axis: [0, 1, 0],
           origin: {position: [R*cos(0), R*sin(0), 0], rpy: [0, 0, 0]}}
      tip: {kind: ball, center: [0, 0, L], radius: r}
      approach: [-sin(alpha), 0, cos(alpha)]
      beta: {lo: 0, hi: pi/2}
    - name: f2
      joints:
        - {name: f2_hinge, type: revolute, axis: [0, 1, 0],
           origin: {position: [R*cos(2*pi/3), R*sin(2*pi/3), 0], rpy: [0, 0, 2*pi/3]}}
      tip: {kind: ball, center: [0, 0, L], radius: r}
      approach: [-sin(alpha), 0, cos(alpha)]
      beta: {lo: 0, hi: pi/2}
    - name: f3
      joints:
        - {name: f3_hinge, type: revolute, axis: [0, 1, 0],
           origin: {position: [R*cos(4*pi/3), R*sin(4*pi/3), 0], rpy: [0, 0, 4*pi/3]}}
      tip: {kind: ball, center: [0, 0, L], radius: r}
      approach: [-sin(alpha), 0, cos(alpha)]
      beta: {lo: 0, hi: pi/2}
  coupling:
    equal: [f1, f2, f3]     # one actuator drives all three fingers
    tolerance: 0.05         # rad: largest difference between the fingers' contact angles

friction:
  default: {mu: 0.5, force_limit: 10, edges: 8}

placements:
  - kind: outward_normal
    near_uniform: {count: 60}
    names: [lat, lon]
    rotation: {name: theta, from: 0, to: 2*pi/3, step: pi/12, endpoint: false}

search: {joint_samples: 128}   # ρ(β) is smooth here: 128 points bracket every contact

tasks:
  - name: hold
    kind: box      # the weight of a full mug (3 to 5 N down) through its centre, a little sway
    lower: [-0.3, -0.3, -5, -20, -20, -5]
    upper: [0.3, 0.3, -3, 20, 20, 5]
  - name: stir
    kind: trajectory   # a spoon stirring at 2 Hz: a swirling side force and a twist
    period: 0.5
    samples: 200
    wrench:
      - 0.8*cos(4*pi*t)
      - 0.8*sin(4*pi*t)
      - -4
      - -60*sin(4*pi*t)
      - 60*cos(4*pi*t)
      - 15
