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
      false\nbaseline:\n  format: planetary_monitor.baseline\n  version: 2\n  gearset:
      spectraquest_gfd\n  bin_rpm: 100.0\n  windows: 8\n  bins:\n  - speed_rpm: 1400.0\n\
      \    crest_factor: 6.3210201607818615\n    envelope_gear: 0.5466102933026826\n\
      \    envelope_pinion: 0.8733928861618333\n    kurtosis: 5.868209818024747\n\
      \    mesh_h1: 0.002815015128175673\n    mesh_h2: 0.023530671521335582\n    mesh_h3:
      0.020824142003710355\n    rms: 5.868224406699547\n    sideband_gear: 0.06112976328232794\n\
      \    sideband_line0: 0.014299448398652008\n    sideband_line1: 0.006450099861910965\n\
      \    sideband_line2: 0.0056718351501521495\n    sideband_line3: 0.009567059363017326\n\
      \    sideband_line4: 0.00755351671321701\n    sideband_line5: 0.0062125885308592\n\
      \    sideband_line6: 0.009224559549043013\n    sideband_noise0: 0.00791163027496722\n\
      \    sideband_noise1: 0.006852617939748215\n    sideband_noise2: 0.007203852680186871\n\
      \    sideband_noise3: 0.00860467725466935\n    sideband_noise4: 0.008440800599203437\n\
      \    sideband_noise5: 0.008342345595453125\n    sideband_noise6: 0.006628562568041632\n\
      \    sideband_pinion: 0.030866094735959436\n    tsa_gear_averages: 4.0\n   \
      \ tsa_gear_difference_m2: 8.862160144550723\n    tsa_gear_difference_m4: 283.9700191083548\n\
      \    tsa_gear_envelope_m2: 0.31609881859221367\n    tsa_gear_envelope_m4: 0.4446638624761644\n\
      \    tsa_gear_fm0: 6.210925297259561\n    tsa_gear_fm4: 3.7157533151401965\n\
      \    tsa_gear_noise_m2: 1.6324247192971248\n    tsa_gear_residual_m2: 9.892900236256775\n\
      \    tsa_gear_residual_m4: 364.70911657640124\n    tsa_pinion_averages: 10.0\n\
      \    tsa_pinion_difference_m2: 5.956688199146333\n    tsa_pinion_difference_m4:
      119.09516116840406\n    tsa_pinion_envelope_m2: 0.28005478750919854\n    tsa_pinion_envelope_m4:
      0.22839528804396186\n    tsa_pinion_fm0: 4.8084426196541346\n    tsa_pinion_fm4:
      3.3856169537039706\n    tsa_pinion_noise_m2: 0.6529698877188501\n    tsa_pinion_residual_m2:
      6.235775121708486\n    tsa_pinion_residual_m4: 127.058898367377\n    velocity_rms_mm_s:
      1.3186586793937514\n    spread_db:\n      gear gear difference:\n      - 0.04004656397594656\n\
      \      - 0.19930617045687454\n      gear gear fm4:\n      - -0.018816384976308144\n\
      \      - 0.3596682357252033\n      gear pinion difference:\n      - 0.13128791205858975\n\
      \      - 0.6572941677471799\n      gear pinion fm4:\n      - 0.07963773718731494\n\
      \      - 0.3890946857942813\n      mesh_h1:\n      - -0.20058183635574683\n\
      \      - 0.45324368799066606\n      mesh_h2:\n      - -0.22686163255094594\n\
      \      - 0.72797519446198\n      mesh_h3:\n      - 0.16581457372435243\n   \
      \   - 0.6457695326148694\n      rms:\n      - -0.015681567746962537\n      -
      0.22292981856171026\n      sideband gear:\n      - 0.25764920924593143\n   \
      \   - 0.407155902996162\n      sideband pinion:\n      - 0.2667049278783693\n\
      \      - 0.3746352743158493\n"
    planetary_monitor.version: 0.1.0
  duration:
    nanoseconds: 9000000000
  files:
  - duration:
      nanoseconds: 9000000000
    message_count: 188
    path: gfd_broken_tooth.mcap
    starting_time:
      nanoseconds_since_epoch: 1735732800000000000
  message_count: 188
  relative_file_paths:
  - gfd_broken_tooth.mcap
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
