# yaml-language-server: $schema=../schemas/scenario.schema.json
#
# The light bulb of Zheng and Qian's first worked example: a three-fingered hand with one actuator
# grasps a bulb (a sphere joined with a frustum) with its fingertips and palm, for two tasks that
# vary in time. Units: mm, N, N·mm, s, rad.
name: bulb
description: >-
  Light bulb (sphere R0 = 20 mm joined with a frustum below it), three-fingered hand with one
  actuator, palm on the sphere; two periodic tasks a and b (+10 N and -10 N along x).
units: {length: mm, force: N, moment: N*mm, time: s, angle: rad}

constants:
  R0: 20            # sphere radius
  alpha0: -pi/6     # the frustum's half-angle (it narrows downward)
  H0: 18            # frustum height
  R1: R0*cos(alpha0)
  h1: R0*sin(alpha0)
  R2: R1 + H0*tan(alpha0)
  h2: h1 - H0
  L: 60             # finger length, base joint to fingertip centre
  R: 10             # radius of the finger bases around the axle
  alpha: pi/3       # approach direction, turned from the finger's axis
  r: 5              # fingertip radius

object:
  parts:
    - name: head
      kind: sphere
      radius: R0
    - name: neck
      kind: frustum
      circles:
        - {z: h1, radius: R1}
        - {z: h2, radius: R2}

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
    tolerance: 0.01         # rad: largest difference between the fingers' contact angles

friction:
  default: {mu: 0.2, force_limit: 10, edges: 10}

placements:
  - kind: sphere_latlong
    part: head
    latitude:  {name: phi,   from: 0, to: pi/2,   step: pi/8}
    longitude: {name: psi,   from: 0, to: 2*pi,   step: pi/4,  endpoint: false}
    rotation:  {name: theta, from: 0, to: 2*pi/3, step: pi/12, endpoint: false}

tasks:
  - name: a
    kind: trajectory
    period: 5
    samples: 500
    wrench:
      - 0.5*cos(2.4*pi*t) + 10
      - (2 + 0.5*sin(2.4*pi*t))*sin(0.4*pi*t)
      - (2 + 0.5*sin(2.4*pi*t))*cos(0.4*pi*t)
      - cos(sin(1.2*pi*t))*sin(cos(0.4*pi*t))
      - sin(sin(1.2*pi*t))
      - cos(sin(1.2*pi*t))*cos(cos(0.4*pi*t))
  - name: b
    kind: trajectory
    period: 5
    samples: 500
    wrench:
      - 0.5*cos(2.4*pi*t) - 10
      - (2 + 0.5*sin(2.4*pi*t))*sin(0.4*pi*t)
      - (2 + 0.5*sin(2.4*pi*t))*cos(0.4*pi*t)
      - cos(sin(1.2*pi*t))*sin(cos(0.4*pi*t))
      - sin(sin(1.2*pi*t))
      - cos(sin(1.2*pi*t))*cos(cos(0.4*pi*t))

search: {refine: {rounds: 2}}
