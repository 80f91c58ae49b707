rosbag2_bagfile_information:
  compression_format: ''
  compression_mode: ''
  custom_data:
    planetary_monitor.gearbox_description: "format: planetary_monitor/gearbox_description/1\n\
      gearset:\n  name: dong2021\n  sha256: 1d6ea43baa49a156267ab466c8ae71b9cc7f3c4bb374ceeefb72c94d8339fa79\n\
      \  overrides: []\n  text: |\n    # The seed paper's gear set: Dong, Bi, Liu,
      Zhao, Mech. Sci. 12 (2021) 1093,\n    # Table 1 (geometry, masses, inertias),
      Table 2 (stiffness, damping, clearances)\n    # and the harmonic sets of Sect.
      4.1. Inertias AS PRINTED (kg m^2); they are about\n    # 1e4 times what the
      geometry implies (model-notes item 8): see dong2021_consistent.yaml.\n    #
      Not in the paper (assumptions, documented in docs/model.md):\n    #   carrier
      bearing stiffness/damping (taken equal to the sun/planet supports),\n    # \
      \  carrier torsional anchor (output-shaft stiffness), harmonic phases (0).\n\
      \    schema_version: 1\n    name: dong2021\n    description: Seed paper planetary
      set, Tables 1-2 and Sect. 4.1 harmonics, inertias as printed\n    source: Dong
      et al., Mech. Sci. 12, 1093-2021, doi:10.5194/ms-12-1093-2021\n    kind: planetary\n\
      \    geometry:\n      module_m: 0.002\n      sun_teeth: 18\n      planet_teeth:
      27\n      ring_teeth: 72\n      sun_pressure_angle_deg: 20.0\n      ring_pressure_angle_deg:
      20.0\n    planets:\n      count: 3\n      mesh_phasing: false          # the
      paper ignores planet mesh phasing\n    members:\n      sun:     {mass_kg: 0.122,
      inertia_kg_m2: 0.2217}\n      planet:  {mass_kg: 0.143, inertia_kg_m2: 0.2209}\n\
      \      carrier: {mass_kg: 1.26,  inertia_kg_m2: 1.3425}\n    ring:\n      fixed:
      true\n    meshes:\n      sun_planet:                  # external mesh, Table
      2 k_sm, Sect. 4.1 external harmonics\n        mean_stiffness_n_per_m: 1.16e9\n\
      \        stiffness_harmonics: [{amplitude: 0.10}, {amplitude: 0.04}, {amplitude:
      0.05}]\n        damping_ratio: 0.025\n        backlash_m: 10.0e-6\n        transmission_error:\n\
      \          mean_m: 10.0e-6\n          harmonics: [{amplitude: 0.05}, {amplitude:
      0.02}, {amplitude: 0.01}]\n      ring_planet:                 # internal mesh,
      Table 2 k_rm, Sect. 4.1 internal harmonics\n        mean_stiffness_n_per_m:
      1.03e9\n        stiffness_harmonics: [{amplitude: 0.05}, {amplitude: 0.02},
      {amplitude: 0.01}]\n        damping_ratio: 0.025\n        backlash_m: 10.0e-6\n\
      \        transmission_error:\n          mean_m: 10.0e-6\n          harmonics:
      [{amplitude: 0.05}, {amplitude: 0.02}, {amplitude: 0.01}]\n    supports:\n \
      \     sun:     {stiffness_n_per_m: 0.5e9, damping_n_s_per_m: 1.0e4, clearance_m:
      10.0e-6}\n      planet:  {stiffness_n_per_m: 0.5e9, damping_n_s_per_m: 1.0e4,
      clearance_m: 10.0e-6}\n      carrier:                     # not in the paper:
      assumed equal to the other supports\n        stiffness_n_per_m: 0.5e9\n    \
      \    damping_n_s_per_m: 1.0e4\n        clearance_m: 0.0\n        # Soft output-shaft
      anchor of the free rotation (assumption; model-notes item 7 \"carrier\n    \
      \    # rotation softly anchored\"): an anchored rigid-train mode near 2.4 Hz
      (damping ratio 0.30,\n        # a damped load), leaving the torsional modes
      near 219 (x2), 227 and 384 Hz.\n        torsional_stiffness_n_per_m: 1.0e6\n\
      \        torsional_damping_n_s_per_m: 4.0e4\n    excitation:\n      convention:
      physical\n      mean_force: 1.0\n      force_harmonics: [{amplitude: 0.05},
      {amplitude: 0.02}, {amplitude: 0.01}]\n    nondimensional:\n      length_scale_m:
      10.0e-6\n    faults: []\nchannels:\n- accel_x\nchannel: ''\npipeline: {}\n"
    planetary_monitor.version: 0.1.0
  duration:
    nanoseconds: 25000000000
  files:
  - duration:
      nanoseconds: 25000000000
    message_count: 518
    path: planet_fault_1500rpm.mcap
    starting_time:
      nanoseconds_since_epoch: 1735732800000000000
  message_count: 518
  relative_file_paths:
  - planet_fault_1500rpm.mcap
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
  - message_count: 240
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
  - message_count: 240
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
  - message_count: 12
    topic_metadata:
      name: /gearbox/predicted_mesh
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
  - message_count: 25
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
