rosbag2_bagfile_information:
  compression_format: ''
  compression_mode: ''
  custom_data:
    planetary_monitor.gearbox_description: "format: planetary_monitor/gearbox_description/1\n\
      gearset:\n  name: spectraquest_gfd\n  sha256: e846acb3801212f76ad6deb51c27c40568acfb42b891f497d5026a4a439e43c6\n\
      \  overrides: []\n  text: |\n    # The parallel-shaft stage of the SpectraQuest
      Gearbox Fault Diagnostics Simulator recordings in\n    # data/gfd/ (NREL \"\
      Gearbox Fault Diagnosis Data\", 2018). The tooth numbers are NOT\n    # documented
      with the data: 32 and 80 are an inference from its spectrum (mesh line at exactly\n\
      \    # 32 x the base line f0 = 0.0023245 cycles/sample, sidebands at +-0.4 f0
      = the 80-tooth shaft),\n    # see data/gfd/README.md. The input (reference)
      shaft is the pinion (f0) shaft.\n    schema_version: 1\n    name: spectraquest_gfd\n\
      \    kind: parallel\n    description: SpectraQuest GFD parallel stage, 32:80
      (inferred from the spectrum)\n    source: inferred from data/gfd (Mukherjee
      et al., Procedia Comput. Sci. 167, 2020)\n    geometry:\n      pinion_teeth:
      32\n      gear_teeth: 80\n      input: pinion\n    faults: []\nchannels:\n-
      a1\n- a2\n- a3\n- a4\nchannel: ''\npipeline:\n  window_revs: 16.0\n  severity_calibrated:
      false\n"
    planetary_monitor.version: 0.1.0
  duration:
    nanoseconds: 9000000000
  files:
  - duration:
      nanoseconds: 9000000000
    message_count: 188
    path: gfd_healthy.mcap
    starting_time:
      nanoseconds_since_epoch: 1735732800000000000
  message_count: 188
  relative_file_paths:
  - gfd_healthy.mcap
  ros_distro: jazzy
  starting_time:
    nanoseconds_since_epoch: 1735732800000000000
  storage_identifier: mcap
  topics_with_message_count:
  - message_count: 1
    topic_metadata:
      name: /gearbox/description
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 0
          sec: 0
        depth: 1
        durability: transient_local
        history: keep_last
        lifespan:
          nsec: 0
          sec: 0
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 0
          sec: 0
        reliability: reliable
      serialization_format: cdr
      type: std_msgs/msg/String
      type_description_hash: 
        RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18
  - message_count: 89
    topic_metadata:
      name: /gearbox/input_speed
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 0
          sec: 0
        depth: 10
        durability: volatile
        history: keep_last
        lifespan:
          nsec: 0
          sec: 0
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 0
          sec: 0
        reliability: reliable
      serialization_format: cdr
      type: sensor_msgs/msg/JointState
      type_description_hash: 
        RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e
  - message_count: 89
    topic_metadata:
      name: /gearbox/vibration
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 0
          sec: 0
        depth: 20
        durability: volatile
        history: keep_last
        lifespan:
          nsec: 0
          sec: 0
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 0
          sec: 0
        reliability: reliable
      serialization_format: cdr
      type: std_msgs/msg/Float64MultiArray
      type_description_hash: 
        RIHS01_1025ddc6b9552d191f89ef1a8d2f60f3d373e28b283d8891ddcc974e8c55397f
  - message_count: 9
    topic_metadata:
      name: /diagnostics
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 0
          sec: 0
        depth: 10
        durability: volatile
        history: keep_last
        lifespan:
          nsec: 0
          sec: 0
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 0
          sec: 0
        reliability: reliable
      serialization_format: cdr
      type: diagnostic_msgs/msg/DiagnosticArray
      type_description_hash: 
        RIHS01_5a8a36efb05fb25070fa0fb3810290c0e6cd4862b54a8fb975a1ee8dc55a333e
  version: 9
