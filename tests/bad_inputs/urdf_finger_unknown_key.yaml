# yaml-language-server: $schema=../schemas/scenario.schema.json
#
# The light bulb of Zheng and Qian's first worked example (as bulb.yaml) with the hand loaded from
# a URDF file (hands/three_finger.urdf): the same fingers, so the same grasps and qualities.
# Units: mm, N, N·mm, s, rad.
name: bulb_urdf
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
  alpha: pi/3       # approach direction, turned from the finger's axis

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
  urdf:
    file: ../../scenarios/hands/three_finger.urdf
    root: palm_link
  palm:
    offset: 30      # h: hand origin to palm surface, along the hand's z axis
    contact: true
  fingers:          # each finger's hinge is its β; the tip is the tip link's collision ball
    - {name: f1, tip_link: f1_link, joints: {f1_hinge: {}}, beta: {lo: 0, hi: pi/2}, tip_lnk: x,
       approach: [-sin(alpha), 0, cos(alpha)]}
    - {name: f2, tip_link: f2_link, joints: {f2_hinge: {}}, beta: {lo: 0, hi: pi/2},
       approach: [-sin(alpha), 0, cos(alpha)]}
    - {name: f3, tip_link: f3_link, joints: {f3_hinge: {}}, beta: {lo: 0, hi: pi/2},
       approach: [-sin(alpha), 0, cos(alpha)]}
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
