format: regrasp.scene/1
name: heptagon-1-to-2
description: "The thesis' seven-sided object (ch. 5), moved from edge 1 to edge 2 on the palm."
gravity: [0.0, -1.0]
hand:
  palm:
    pose: {x: 0, y: 0, theta_deg: 0}
    polygon: [[-50, -10], [50, -10], [50, 0], [-50, 0]]
  fingers:
    - name: right
      base: [35, 0]
      limits_deg: [20, 170]
      links:
        - length: 60
          polygon: [[0, -3], [60, -3], [60, 3], [0, 3]]
    - name: left
      base: [-35, 0]
      limits_deg: [10, 160]
      links:
        - length: 60
          polygon: [[0, -3], [60, -3], [60, 3], [0, 3]]
object:
  regular: {sides: 7, circumradius: 22, rotation_deg: 0}
start: {palm_edge: 1, x: 0}
goal:  {palm_edge: 2, x: 0}
planner:
  method: thesis                  # the thesis' own move set: this roll ends exhausted
  spokes: 12
  contact_epsilon: 0.05
  step_deg: 1.5
  min_step_deg: 0.005
  max_nodes: 20000
  time_limit_s: 300
  joint_speed_deg_s: 10
