# yaml-language-server: $schema=../schemas/scenario.schema.json
#
# A parallel-jaw gripper (hands/parallel_gripper.urdf: two prismatic fingers, 0-40 mm stroke each,
# rubber pads) picks up the mug of mug.yaml at full size (60 mm across; meshes/mug.stl split into
# convex pieces by CoACD, cached). The palm never touches the mug: the hand stands off its hull by
# 10 to 40 mm, so the pads grip the mug at some depth. Finger links and the palm block must not
# pass through the mug. Units: m, N, N·m, rad.
name: gripper
description: >-
  Parallel-jaw gripper with pads on a mug (a decomposed mesh), placed by the outward normal of
  the mug's hull at standoffs of 10-40 mm; tasks: lift the mug, and hold it while it is stirred.
units: {length: m, force: N, moment: N*m, angle: rad}

object:
  parts:
    - name: mug
      kind: mesh
      file: meshes/mug.stl
      scale: 0.001      # the file is in mm
      convex: decompose
      decomposition: {threshold: 0.08, max_hulls: 16, max_vertices: 32, seed: 0}

hand:
  urdf:
    file: hands/parallel_gripper.urdf
    root: hand_link
  frame: {position: [0, 0, 0], rpy: [0, 0, 0]}   # the hand frame is the hand link's
  palm: {offset: 0.05, contact: false}           # the palm's face, 50 mm along z
  fingers:
    - name: left
      tip_link: left_pad        # the pad's box touches the object
      joints: {finger_joint1: {gain: -1, offset: 0.04}}   # β = 0 open, β = 0.04 closed
      beta: {lo: 0, hi: 0.04}
    - name: right
      tip_link: right_pad
      joints: {finger_joint2: {gain: -1, offset: 0.04}}
      beta: {lo: 0, hi: 0.04}
  coupling: {equal: [left, right], tolerance: 0.001}   # m: the jaws close together (within 1 mm)
  collision: {tolerance: 0.0002}                        # m: 0.2 mm of rubber may sink in

friction:   # rubber pads, 40 N grip per finger; a pad also resists a twist about its normal,
            # up to torsion · f_n (about 2/3 μ times the contact patch's radius, here ~5 mm)
            # where it touches at a point. The pads (20 x 4 x 20 mm, 30 Shore A silicone) give
            # 0.092 mm under 40 N: Young's modulus 1.14 MPa from the hardness by Gent's relation,
            # the bonded block's compression modulus (grasp_cli/hand/pad.py)
  default: {mu: 0.8, force_limit: 40, edges: 8, model: soft, torsion: 0.003, compliance: 9.2e-5}

placements:
  - kind: outward_normal
    near_uniform: {count: 60}
    faces: 6           # also over the middle of the hull's six largest flat faces, lined up
    names: [lat, lon]
    rotation: {name: theta, from: 0, to: pi, step: pi/6, endpoint: false}
    standoff: {name: depth, from: 0.01, to: 0.04, step: 0.01}

search: {joint_samples: 64}

tasks:
  - name: lift
    kind: box      # the weight of a full mug (3 to 5 N down) and a little sway, in N and N·m
    lower: [-0.5, -0.5, -5, -0.2, -0.2, -0.05]
    upper: [0.5, 0.5, -3, 0.2, 0.2, 0.05]
  - name: stir
    kind: trajectory   # a spoon stirring at 2 Hz: a swirling side force and a twist
    period: 0.5
    samples: 100
    wrench:
      - 0.8*cos(4*pi*t)
      - 0.8*sin(4*pi*t)
      - -4
      - -0.06*sin(4*pi*t)
      - 0.06*cos(4*pi*t)
      - 0.015
