# diagnostic_aggregator configuration for a plant of two planetary_monitor rigs, each in
# its namespace (/rig1, /rig2: `ros2 launch planetary_monitor monitor.launch.py namespace:=rig1`).
# A comparison node in /rig1 publishes "rig1/planetary_monitor: <check>" with hardware_id
# "rig1"; one analyzer per rig groups its checks, so rqt_robot_monitor shows a tree
# Plant / Rig 1 gearbox / ..., and the two rigs are never merged (the aggregator keys by name).
#
#   ros2 run diagnostic_aggregator aggregator_node --ros-args \
#     --params-file $(ros2 pkg prefix planetary_monitor)/share/planetary_monitor/config/diagnostic_aggregator.yaml
#   ros2 run rqt_robot_monitor rqt_robot_monitor
#
# The aggregator node is named "analyzers"; its parameters follow the diagnostic_aggregator
# examples (ROS 2 Jazzy). `expected` lists every check (planetary_monitor.monitoring CHECK_NAMES):
# a check that never reports shows as stale instead of being absent. For one rig at the root
# namespace use startswith ['planetary_monitor'] and the names without the "rigN/" prefix;
# for more rigs, copy a block and change the namespace.
analyzers:
  ros__parameters:
    path: Plant
    rig1:
      type: diagnostic_aggregator/GenericAnalyzer
      path: Rig 1 gearbox
      startswith: ['rig1/planetary_monitor']
      expected:
        - 'rig1/planetary_monitor: speed consistency'
        - 'rig1/planetary_monitor: mesh family'
        - 'rig1/planetary_monitor: sideband fault'
        - 'rig1/planetary_monitor: gear condition'
        - 'rig1/planetary_monitor: vibration level'
        - 'rig1/planetary_monitor: vibration severity'
        - 'rig1/planetary_monitor: data quality'
        - 'rig1/planetary_monitor: input vibration'
        - 'rig1/planetary_monitor: input speed'
        - 'rig1/planetary_monitor: input prediction'
      timeout: 5.0
    rig2:
      type: diagnostic_aggregator/GenericAnalyzer
      path: Rig 2 gearbox
      startswith: ['rig2/planetary_monitor']
      expected:
        - 'rig2/planetary_monitor: speed consistency'
        - 'rig2/planetary_monitor: mesh family'
        - 'rig2/planetary_monitor: sideband fault'
        - 'rig2/planetary_monitor: gear condition'
        - 'rig2/planetary_monitor: vibration level'
        - 'rig2/planetary_monitor: vibration severity'
        - 'rig2/planetary_monitor: data quality'
        - 'rig2/planetary_monitor: input vibration'
        - 'rig2/planetary_monitor: input speed'
        - 'rig2/planetary_monitor: input prediction'
      timeout: 5.0
