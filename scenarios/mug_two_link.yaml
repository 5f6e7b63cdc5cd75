# yaml-language-server: $schema=../schemas/scenario.schema.json
#
# The mug of mug.yaml held by a hand whose fingers have two links (hands/two_link_hand.urdf): a
# spread joint that f2 mirrors, proximal and distal links coupled at a fixed ratio, fingertip
# balls. Each finger has its own motor (no coupling between fingers). The links are boxes, and a
# grasp counts only if no link passes through the mug and no finger through another.
# Units: mm, N, N·mm, rad.
name: mug_two_link
description: >-
  Mug with a handle (a decomposed mesh) in a three-fingered hand with two-link fingers (URDF);
  palm anywhere on the mug's hull by outward normal; link collisions checked.
units: {length: mm, force: N, moment: N*mm, angle: rad}

object:
  parts:
    - name: mug
      kind: mesh
      file: meshes/mug.stl
      scale: 0.6        # 36 mm across, as in mug.yaml (the same cached decomposition)
      convex: decompose
      decomposition: {threshold: 0.08, max_hulls: 16, max_vertices: 32, seed: 0}

hand:
  urdf:
    file: hands/two_link_hand.urdf
    root: palm
  palm: {offset: 0, contact: true}   # the palm link's frame is on the palm face
  fingers:
    - name: f1
      tip_link: f1_tip
      joints:
        f1_proximal: {}                 # β is the flexion; the distal joint follows (<mimic>)
        f1_spread: {gain: 0, offset: 0.3}   # spread held at 0.3 rad (f2 mirrors it)
      beta: {lo: 0, hi: 2.2}
    - name: f2
      tip_link: f2_tip
      joints: {f2_proximal: {}}
      beta: {lo: 0, hi: 2.2}
    - name: f3
      tip_link: f3_tip
      joints: {f3_proximal: {}}
      beta: {lo: 0, hi: 2.2}
  collision: {tolerance: 0.05}   # mm a link may sink into the mug (rubber, rounding of the mesh)

friction:
  default: {mu: 0.5, force_limit: 10, edges: 8}

placements:
  - kind: outward_normal
    near_uniform: {count: 40}
    names: [lat, lon]
    rotation: {name: theta, from: 0, to: 2*pi, step: pi/4, endpoint: false}
    standoff: {name: d, from: 0, to: 10, step: 5}   # mm: the palm touches the mug only at d = 0

search: {joint_samples: 96}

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
