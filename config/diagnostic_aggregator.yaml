# diagnostic_aggregator configuration for planetary_monitor: every status whose name starts
# with "planetary_monitor" (e.g. "planetary_monitor: speed consistency") is grouped under
# one "Gearbox" item, which rqt_robot_monitor shows as a tree.
#
#   ros2 run diagnostic_aggregator aggregator_node --ros-args \
#     --params-file $(ros2 pkg prefix planetary_monitor)/share/planetary_monitor/config/diagnostic_aggregator.yaml
#   ros2 run rqt_robot_monitor rqt_robot_monitor
#
# The aggregator node is named "analyzers"; its parameters follow the diagnostic_aggregator
# examples (ROS 2 Jazzy). `expected` lists the checks of planetary_monitor/monitoring/pipeline.py
# (CHECK_NAMES): a check that never reports shows as stale instead of being absent.
analyzers:
  ros__parameters:
    path: Aggregation
    gearbox:
      type: diagnostic_aggregator/GenericAnalyzer
      path: Gearbox
      startswith: ['planetary_monitor']
      expected:
        - 'planetary_monitor: speed consistency'
        - 'planetary_monitor: mesh family'
        - 'planetary_monitor: sideband fault'
        - 'planetary_monitor: vibration level'
        - 'planetary_monitor: data quality'
        - 'planetary_monitor: input vibration'
        - 'planetary_monitor: input speed'
        - 'planetary_monitor: input prediction'
      timeout: 5.0
