"""The plotting package behind `regrasp-plot` (tools/regrasp_plot.py), its figure families
(tools/plot_batch.py: atlas, scaling; tools/plot_reach.py: evolve, study) and tools/plot_plan.py.

Modules, each importing only modules listed above it (tests/tools/regrasp_plot_test.py checks):
  errors   PlotError (bad input: one stderr line) and one_line(); the program name PROG
  scene    the scene file as the plots need it (Scene) and the geometry of a drawn motion frame
  logs     reading the engine's LCM messages (a log file, or one message at a time; the scene of a
           request) and JSON files
  series   the numbers behind the figures: trajectory_series(), tree_layout(), pick_frames()
  figures  matplotlib drawing: one motion frame, the six plan figures, saving as png/svg
  animation  the animated plan: one self-contained HTML page of inline SVG frames (--animate)
  report   the plain-text summary of one plotted request
  live     following a request on the LCM bus (--live URL)
  cli      the command line: option parsing, the plan figures command, the figure-family
           dispatch (atlas/scaling: tools/plot_batch.py, evolve/study: tools/plot_reach.py)

Conventions as in docs/formats.md: W frame, scene length unit, radians, forces in units of
|g_ext|. Geometry comes only from the scene file and a sample's joints and object pose, through
tools/geometry_model.py, so a picture shows exactly what the plan says.
"""
