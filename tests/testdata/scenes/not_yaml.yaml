format: regrasp.scene/1
name: heptagon: 1
