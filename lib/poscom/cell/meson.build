# Sources of this area (each file one idea); lib/meson.build makes the
# library. Workcell calibration: hand-eye and robot-world solves on stations of robot
# flange poses and rig target poses, a simulated robot cell, and the
# fusion of several rigs' poses in the cell frame.
poscom_cell_sources = files(
  'closed_form.cpp',
  'fused_lines.cpp',
  'half_turn.cpp',
  'handeye_model.cpp',
  'handeye_result.cpp',
  'handeye_simulation.cpp',
  'handeye_solver.cpp',
  'motion_check.cpp',
  'pose_fuser.cpp',
  'pose_fusion.cpp',
  'residual_plot.cpp',
  'robot_arm.cpp',
  'rig_noise.cpp',
  'rotation.cpp',
  'station_files.cpp',
  'station_views.cpp',
)
poscom_cell_deps = [poscom_core_dep, poscom_render_dep, poscom_stereo_dep]
