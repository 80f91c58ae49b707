# Parameters of the planetary_monitor nodes, in ROS 2 `ros__parameters` form:
#   ros2 run planetary_monitor monitor --ros-args --params-file config/monitor.yaml
#   ros2 run planetary_monitor sensor_node --ros-args --params-file config/monitor.yaml
#   ros2 launch planetary_monitor monitor.launch.py          (uses this file)
# `/**/<node>` applies to that node in any namespace, `/**` to every node. `/**` comes last:
# `-p name:=value` given AFTER --params-file lands in the `/**` section and so wins.
# All parameters, their ranges and meaning: docs/nodes.md.
/**/sensor_node:
  ros__parameters:
    source: virtual_rig             # virtual_rig | file | daq
    sample_rate_hz: 25600.0
    channels: [accel_x, accel_y, accel_z]
    block_rate_hz: 10.0
    speed_rate_hz: 0.0
    # virtual rig
    profile: "constant:1500"        # constant:RPM | ramp:FROM:TO:SECONDS | steps:RPM@S,...
    noise_m_s2: 0.05
    fault: ""                       # e.g. "sun:0.3@20"
    seed: 0
    # file source
    file_path: ""
    file_sample_rate_hz: 0.0        # 0 = from the file (WAV, MAT rate variable, CSV time column)
    file_speed_rpm: 0.0
    file_loop: true
    file_scale: 1.0
    # DAQ source
    daq_device: fake                # fake | sounddevice
    daq_speed_rpm: 0.0

/**/simulator_node:
  ros__parameters:
    sample_rate_hz: 25600.0
    publish_rate_hz: 10.0
    speed_tolerance_rpm: 10.0

/**/spectral_comparison_node:
  ros__parameters:
    # hardware_id: gearbox_42      # default: the namespace (rig1 in /rig1), planetary_gearbox at /
    baseline_file: ""               # "" = learn the healthy baseline on line
    publish_rate_hz: 1.0
    channel: ""                     # "" = the first channel of the blocks
    window_s: 4.0
    overlap: 0.75
    speed_tolerance: 0.02
    min_snr_db: 6.0
    sideband_warn_db: 6.0
    sideband_error_db: 12.0
    level_warn_db: 6.0
    level_error_db: 12.0
    baseline_windows: 8
    stale_after_s: 3.0
    stamp_tolerance_s: 0.001        # block stamps' jitter still continuous [s]: raise for a DAQ that jitters more

/**:
  ros__parameters:
    gearset: dong2021
    input_joint: input_shaft
