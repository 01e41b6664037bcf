# Runnable pipelines (shell scripts over gst-launch-1.0); installed, and
# parsed and run by tests/gst/test_pipelines.
pipeline_scripts = files('demo.sh', 'live.sh', 'from-files.sh', 'stream.sh')
install_data(pipeline_scripts, 'common.sh',
  install_dir : get_option('datadir') / 'poscom' / 'pipelines',
  install_mode : 'rwxr-xr-x')
