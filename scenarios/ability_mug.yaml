# yaml-language-server: $schema=../schemas/scenario.schema.json
#
# Written by `grasp init` (grasp 0.1.0) from the hand hands/ability/ability_hand_right.urdf
# and the object meshes/mug.stl.
# Lines marked GUESS are the tool's reading of those files: check them (`grasp hand`
# prints how the hand was read, `grasp validate` what this file describes) and change
# what differs. Units: m, N, N·m, rad.
name: ability_mug
description: >-
  5-fingered hand ability_hand_right on mug, placed by the
  object's outward normal; task: hold it against its weight with a small load in every
  direction.
units: {length: m, force: N, moment: N*m, angle: rad}

object:
  density: 500    # GUESS: kg/m³, for its weight (0.0363965 kg from its volume)
  parts:
    - name: mug
      kind: mesh
      file: meshes/mug.stl
      scale: 0.001    # GUESS: the file is 96.5 x 60 x 80 units across: read as mm
      convex: decompose   # split into convex pieces by CoACD (cached beside the mesh)
      decomposition: {max_hulls: 16}   # GUESS: more pieces follow the surface closer, and the search
                                   # time grows with them

hand:
  urdf:
    file: hands/ability/ability_hand_right.urdf
    root: base    # the link above every fingertip
  # GUESS: the hand frame H in the root link. z is the palm's normal: the way a ball set
  # against the palm is touched soonest by the most fingertips as they close, turned to
  # the palm face that looks that way; x is the fingers' direction; the origin is the
  # palm's centre.
  frame: {position: [0.000275958, -0.00651091, 0.0549067], rpy: [-0.0752654636, -1.33184839, -1.48683995]}
  palm: {offset: 0.0177011, contact: false}   # GUESS: the palm face, 17.7 mm along z; a body, never a contact
  fingers:   # q = gain · β + offset for each joint named; the rest follow their <mimic>
    - name: index_L2
      tip_link: index_L2   # the distal link with collision geometry
      joints:
        index_q1: {gain: 1.0}   # GUESS: closes the finger (bends it toward the palm's normal)
        # index_q2 follows index_q1 × 1.05851 (its <mimic>)
      beta: {lo: 0, hi: 1.74}   # rad: from open to where the closing joints meet their limits
    - name: middle_L2
      tip_link: middle_L2   # the distal link with collision geometry
      joints:
        middle_q1: {gain: 1.0}   # GUESS: closes the finger (bends it toward the palm's normal)
        # middle_q2 follows middle_q1 × 1.05851 (its <mimic>)
      beta: {lo: 0, hi: 1.74}   # rad: from open to where the closing joints meet their limits
    - name: ring_L2
      tip_link: ring_L2   # the distal link with collision geometry
      joints:
        ring_q1: {gain: 1.0}   # GUESS: closes the finger (bends it toward the palm's normal)
        # ring_q2 follows ring_q1 × 1.05851 (its <mimic>)
      beta: {lo: 0, hi: 1.74}   # rad: from open to where the closing joints meet their limits
    - name: pinky_L2
      tip_link: pinky_L2   # the distal link with collision geometry
      joints:
        pinky_q1: {gain: 1.0}   # GUESS: closes the finger (bends it toward the palm's normal)
        # pinky_q2 follows pinky_q1 × 1.05851 (its <mimic>)
      beta: {lo: 0, hi: 1.74}   # rad: from open to where the closing joints meet their limits
    - name: thumb_L2   # (GUESS: the thumb, it opposes the other fingers)
      tip_link: thumb_L2   # the distal link with collision geometry
      joints:
        thumb_q1: {gain: 0, offset: -1.74}   # GUESS: held where the thumb's tip passes nearest the other fingertips
        thumb_q2: {gain: 1.0}   # GUESS: closes the finger (bends it toward the palm's normal)
      beta: {lo: 0, hi: 1.74}   # rad: from open to where the closing joints meet their limits

friction:   # GUESS: rubber fingertips (μ 0.5), 10 N at most per contact
  default: {mu: 0.5, force_limit: 10, edges: 8}

placements:   # GUESS: 9600 placements, about 43 s of search on two cores
  # (edited: 100 directions, 2400 placements, so that CI plans it in seconds)
  # (by the cost model of docs/performance.md: fingers × the object's pieces × tip size)
  - kind: outward_normal
    near_uniform: {count: 100}
    names: [lat, lon]
    rotation: {name: theta, from: 0, to: 2*pi, step: pi/3, endpoint: false}
    standoff: {name: depth, from: 0.0038, to: 0.0209, step: 0.0057}   # m from the palm face: the fingertips reach 38 mm past it

search: {joint_samples: 64}

tasks:
  - name: hold
    kind: box   # GUESS: the weight (-z: the mesh's +z is up), 0.35705 N at the centre of mass
                # (3.83, 1.78e-15, 35) mm, and a push of up to ±20% of it along each axis there
    lower: [-0.07141, -0.07141, -0.42846, -0.00249665, -0.00140133, -0.000273829]
    upper: [0.07141, 0.07141, -0.28564, 0.00249665, 0.00413962, 0.000273829]
    gravity: [0, 0, -9.81]   # grasp verify turns gravity on and applies the rest
