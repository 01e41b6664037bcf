# The tools' own helper library: command-line tables, image reading,
# progress lines and the table 5.1 experiment. Tests of the tools link it
# too (poscom_tools_dep).
poscom_tools_lib = static_library('poscom_tools', files(
    'common/bench_scenes.cpp',
    'common/cli_args.cpp',
    'common/image_io.cpp',
    'common/progress.cpp',
    'common/table51.cpp',
  ),
  dependencies : [poscom_dep])
poscom_tools_dep = declare_dependency(link_with : poscom_tools_lib,
  include_directories : include_directories('common'),
  dependencies : [poscom_dep])

# One program per file; every tool listed here must exist (a deleted tool
# fails the build).
tool_names = [
  'poscom-render', 'poscom-detect', 'poscom-bench', 'poscom-demo',
  'poscom-calibrate', 'poscom-locate', 'poscom-collect', 'poscom-table51',
  'poscom-target', 'poscom-train', 'poscom-choose',
  'poscom-handeye',
]
# poscom-table51 carries the thesis's table 5.1 in its binary.
table51_conf = configuration_data()
table51_conf.set('TABLE_5_1_CSV',
  fs.read(meson.project_source_root() / 'tests/data/thesis/table_5_1_positions.csv'))
configure_file(input : 'table51_data.h.in', output : 'table51_data.h',
  configuration : table51_conf)
tool_extra_deps = {'poscom-bench' : [apriltag_dep]}
foreach t : tool_names
  executable(t, t + '.cpp',
    dependencies : [poscom_tools_dep] + tool_extra_deps.get(t, []),
    cpp_args : apriltag_dep.found() ? ['-DPOSCOM_HAVE_APRILTAG=1'] : [],
    install : true)
endforeach

# poscom-serve: RTSP video and MQTT poses from one process; needs GStreamer
# and its RTSP server library (libgstrtspserver-1.0-dev).
rtspserver_dep = dependency('gstreamer-rtsp-server-1.0', version : '>= 1.22',
                            required : false)
if gst_dep.found() and rtspserver_dep.found()
  poscom_serve_exe = executable('poscom-serve', 'poscom-serve.cpp',
    dependencies : [poscom_tools_dep, gst_dep, rtspserver_dep], install : true)
endif

# poscom-fuse: several rigs' poses in one cell frame, from an MQTT broker
# (libmosquitto) or from files.
mosquitto_dep = dependency('libmosquitto', version : '>= 2.0', required : false)
if mosquitto_dep.found()
  poscom_fuse_exe = executable('poscom-fuse',
    ['poscom-fuse.cpp', 'common/mqtt_link.cpp'],
    dependencies : [poscom_tools_dep, mosquitto_dep], install : true)
endif
