format: regrasp.scene/1
name: typo
hand:
  palm:
    polygon: [[-50, -10], [50, -10], [50, 0], [-50, 0]]
  fingerz: []
