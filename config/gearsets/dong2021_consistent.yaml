# The seed paper's gear set (dong2021.yaml) with geometry-consistent inertias
# (model-notes item 8): each body a uniform disc of its pitch radius (carrier: the
# planet-centre radius), I = m r^2 / 2. The printed Table 1 inertias read as kg cm^2
# (2.2e-5 kg m^2 for the sun) agree with these within a factor of 2.5. Everything
# else is as in dong2021.yaml, with the same documented assumptions.
schema_version: 1
name: dong2021_consistent
description: Seed paper planetary set with geometry-consistent inertias (uniform discs, I = m r^2 / 2)
source: Dong et al., Mech. Sci. 12, 1093-2021, doi:10.5194/ms-12-1093-2021
kind: planetary
geometry:
  module_m: 0.002
  sun_teeth: 18
  planet_teeth: 27
  ring_teeth: 72
  sun_pressure_angle_deg: 20.0
  ring_pressure_angle_deg: 20.0
planets:
  count: 3
  mesh_phasing: false          # the paper ignores planet mesh phasing
members:
  sun:     {mass_kg: 0.122, inertia_kg_m2: 1.976e-5}   # 0.5 * 0.122 * 0.018^2 (pitch radius 18 mm)
  planet:  {mass_kg: 0.143, inertia_kg_m2: 5.212e-5}   # 0.5 * 0.143 * 0.027^2 (pitch radius 27 mm)
  carrier: {mass_kg: 1.26,  inertia_kg_m2: 1.276e-3}   # 0.5 * 1.26 * 0.045^2 (planet-centre radius 45 mm)
ring:
  fixed: true
meshes:
  sun_planet:                  # external mesh, Table 2 k_sm, Sect. 4.1 external harmonics
    mean_stiffness_n_per_m: 1.16e9
    stiffness_harmonics: [{amplitude: 0.10}, {amplitude: 0.04}, {amplitude: 0.05}]
    damping_ratio: 0.025
    backlash_m: 10.0e-6
    transmission_error:
      mean_m: 10.0e-6
      harmonics: [{amplitude: 0.05}, {amplitude: 0.02}, {amplitude: 0.01}]
  ring_planet:                 # internal mesh, Table 2 k_rm, Sect. 4.1 internal harmonics
    mean_stiffness_n_per_m: 1.03e9
    stiffness_harmonics: [{amplitude: 0.05}, {amplitude: 0.02}, {amplitude: 0.01}]
    damping_ratio: 0.025
    backlash_m: 10.0e-6
    transmission_error:
      mean_m: 10.0e-6
      harmonics: [{amplitude: 0.05}, {amplitude: 0.02}, {amplitude: 0.01}]
supports:
  sun:     {stiffness_n_per_m: 0.5e9, damping_n_s_per_m: 1.0e4, clearance_m: 10.0e-6}
  planet:  {stiffness_n_per_m: 0.5e9, damping_n_s_per_m: 1.0e4, clearance_m: 10.0e-6}
  carrier:                     # not in the paper: assumed equal to the other supports
    stiffness_n_per_m: 0.5e9
    damping_n_s_per_m: 1.0e4
    clearance_m: 0.0
    # Soft output-shaft anchor of the free rotation, the same as dong2021.yaml (assumption;
    # model-notes item 7): with these inertias the anchored rigid-train motion is overdamped
    # (real eigenvalues) and the lowest oscillating mode is 3870 Hz.
    torsional_stiffness_n_per_m: 1.0e6
    torsional_damping_n_s_per_m: 4.0e4
excitation:
  convention: physical
  mean_force: 1.0
  force_harmonics: [{amplitude: 0.05}, {amplitude: 0.02}, {amplitude: 0.01}]
nondimensional:
  length_scale_m: 10.0e-6
faults: []
