# yaml-language-server: $schema=../schemas/scenario.schema.json
#
# The bottle of Zheng and Qian's second worked example: the same three-fingered hand grasps a
# bottle (an ellipsoid patch on top of a rounded hexahedron) with its fingertips and its palm on the
# flat top, for two tasks given as boxes of wrenches. Units: mm, N, N·mm, rad.
name: bottle
description: >-
  Bottle: ellipsoid patch (a = 10, b = 20, |latitude| <= pi/6) joined with a hexahedron rounded by
  r0 = 2; palm on the patch's flat top; two wrench boxes a and b.
units: {length: mm, force: N, moment: N*mm, angle: rad}

constants:
  L: 60             # finger length, base joint to fingertip centre
  R: 10             # radius of the finger bases around the axle
  alpha: pi/3       # approach direction, turned from the finger's axis
  r: 5              # fingertip radius

object:
  parts:
    - name: shoulder
      kind: ellipsoid_patch
      a: 10
      b: 20
      latitude: {lo: -pi, hi: pi/6}
    - name: body
      kind: polytope
      extension: 2
      vertices:
        - [12, 16, -12]
        - [12, -16, -12]
        - [-12, 16, -12]
        - [-12, -16, -12]
        - [8, 12, -50]
        - [8, -12, -50]
        - [-8, 12, -50]
        - [-8, -12, -50]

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
    tolerance: 0.03         # rad: largest difference between the fingers' contact angles

friction:
  default: {mu: 0.2, force_limit: 10, edges: 10}

placements:
  - kind: plane_polar
    part: shoulder
    origin: [0, 0, 10]
    outward_normal: [0, 0, 1]
    x_axis: [1, 0, 0]
    radius:   {name: rho,   from: 0, to: 8,      step: 2}
    angle:    {name: psi,   from: 0, to: 2*pi,   step: pi/8,  endpoint: false}
    rotation: {name: theta, from: 0, to: 2*pi/3, step: pi/12, endpoint: false}

tasks:
  - name: a
    kind: box
    lower: [-2, -1, -3, -1, -1, -1]
    upper: [1, 1, 1, 1, 1, 1]
  - name: b
    kind: box
    lower: [-1, -1, -3, -1, -1, -1]
    upper: [2, 1, 1, 1, 1, 1]
