format: regrasp.scene/1
name: hexagon-roll-1-to-2
description: "An irregular hexagon (gen-scenes --seed 21, scene 6) rolled over vertex 2 from resting edge 1 to edge 2."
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
  polygon: [[-6.586449531591754, -28.228986915261636], [11.076312363748308, -20.70608255463623], [14.610654465140923, -10.696449626464632], [11.848464563638236, 22.879177619622677], [-9.473805200269567, 24.89885271400638], [-15.961871413671043, 1.2077532475271422]]
start: {palm_edge: 1, x: 0}
goal:  {palm_edge: 2, x: 0}
planner:
  spokes: 12
  contact_epsilon: 0.05
  step_deg: 1.5
  min_step_deg: 0.005
  max_nodes: 20000
  time_limit_s: 300
  joint_speed_deg_s: 10
