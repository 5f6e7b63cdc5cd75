# A three-fingered hand (the bulb's fingers, uncoupled) over a ball, its axis moved off the
# ball's centre: beyond about 12 mm one finger closes past the ball. tests/test_touch.py
name: offset_ball
units: {length: mm, force: N, moment: N*mm, angle: rad}
constants: {L: 60, R: 10, alpha: pi/3, r: 5}
object:
  parts:
    - {name: ball, kind: sphere, radius: 20}
hand:
  palm: {offset: 30, contact: false}
  touch: {at_least: 2}   # a finger may close past the ball touching nothing
  fingers:
    - name: f1
      joints:
        - {name: f1_hinge, type: revolute, axis: [0, 1, 0], origin: {position: [R, 0, 0], rpy: [0, 0, 0]}}
      tip: {kind: ball, center: [0, 0, L], radius: r}
      approach: [-sin(alpha), 0, cos(alpha)]
      beta: {lo: 0, hi: pi/2}
    - name: f2
      joints:
        - {name: f2_hinge, type: revolute, axis: [0, 1, 0], origin: {position: [R*cos(2*pi/3), R*sin(2*pi/3), 0], rpy: [0, 0, 2*pi/3]}}
      tip: {kind: ball, center: [0, 0, L], radius: r}
      approach: [-sin(alpha), 0, cos(alpha)]
      beta: {lo: 0, hi: pi/2}
    - name: f3
      joints:
        - {name: f3_hinge, type: revolute, axis: [0, 1, 0], origin: {position: [R*cos(4*pi/3), R*sin(4*pi/3), 0], rpy: [0, 0, 4*pi/3]}}
      tip: {kind: ball, center: [0, 0, L], radius: r}
      approach: [-sin(alpha), 0, cos(alpha)]
      beta: {lo: 0, hi: pi/2}
friction:
  default: {mu: 0.5, force_limit: 10, edges: 8}
placements:
  - kind: plane_polar
    part: ball
    origin: [0, 0, 20]
    outward_normal: [0, 0, 1]
    x_axis: [1, 0, 0]
    radius:   {name: rho, from: 0, to: 24, step: 4}
    angle:    {name: psi, from: 0, to: 2*pi, step: pi/6, endpoint: false}
    rotation: {name: theta, from: 0, to: 2*pi/3, step: pi/12, endpoint: false}
tasks:
  - {name: push, kind: box, lower: [-1, -1, -1, 0, 0, 0], upper: [1, 1, 1, 0, 0, 0]}
