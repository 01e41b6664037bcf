# Sources of this area (each file one idea); lib/meson.build makes the
# library. Workcell calibration: hand-eye and robot-world solves on stations of robot
# flange poses and rig target poses, and a simulated robot cell.
poscom_cell_sources = files(
  'closed_form.cpp',
  'half_turn.cpp',
  'handeye_model.cpp',
  'handeye_result.cpp',
  'handeye_simulation.cpp',
  'handeye_solver.cpp',
  'motion_check.cpp',
  'residual_plot.cpp',
  'robot_arm.cpp',
  'rig_noise.cpp',
  'rotation.cpp',
  'station_files.cpp',
)
poscom_cell_deps = [poscom_core_dep]
