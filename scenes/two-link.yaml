format: regrasp.scene/1
name: two-link-square-0-to-1
description: "Two two-link fingers holding a square; link 1 of each finger curls toward the object."
gravity: [0.0, -1.0]
hand:
  palm:
    polygon: [[-50, -10], [50, -10], [50, 0], [-50, 0]]
  fingers:
    - name: right
      base: [35, 0]
      limits_deg: [20, 170]
      links:
        - length: 35
          polygon: [[0, -3], [35, -3], [35, 3], [0, 3]]
        - length: 30
          polygon: [[0, -2.5], [30, -2.5], [30, 2.5], [0, 2.5]]
          limits_deg: [-90, 90]
          rest_deg: 30
    - name: left
      base: [-35, 0]
      limits_deg: [10, 160]
      links:
        - length: 35
          polygon: [[0, -3], [35, -3], [35, 3], [0, 3]]
        - length: 30
          polygon: [[0, -2.5], [30, -2.5], [30, 2.5], [0, 2.5]]
          limits_deg: [-90, 90]
          rest_deg: -30
object:
  regular: {sides: 4, circumradius: 21, rotation_deg: 45}
start: {palm_edge: 0, x: 0}
goal:  {palm_edge: 1, x: 0}
planner:
  # A frictionless square cannot be tipped (it slides instead): the search ends at its node
  # budget, deterministically, with every joint of both fingers moving.
  max_nodes: 200
  time_limit_s: 300
