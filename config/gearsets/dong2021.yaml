# The seed paper's gear set: Dong, Bi, Liu, Zhao, Mech. Sci. 12 (2021) 1093,
# Table 1 (geometry, masses, inertias), Table 2 (stiffness, damping, clearances)
# and the harmonic sets of Sect. 4.1. Inertias AS PRINTED (kg m^2); they are about
# 1e4 times what the geometry implies (model-notes item 8): see dong2021_consistent.yaml.
# Not in the paper (assumptions, documented in docs/model.md):
#   carrier bearing stiffness/damping (taken equal to the sun/planet supports),
#   carrier torsional anchor (output-shaft stiffness), harmonic phases (0).
schema_version: 1
name: dong2021
description: Seed paper planetary set, Tables 1-2 and Sect. 4.1 harmonics, inertias as printed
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
  sun:     {mass_kg: 0.122, inertia_kg_m2: 0.2217}
  planet:  {mass_kg: 0.143, inertia_kg_m2: 0.2209}
  carrier: {mass_kg: 1.26,  inertia_kg_m2: 1.3425}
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
    # Soft output-shaft anchor of the free rotation (assumption; model-notes item 7 "carrier
    # rotation softly anchored"): an anchored rigid-train mode near 2.4 Hz (damping ratio 0.30,
    # a damped load), leaving the torsional modes near 219 (x2), 227 and 384 Hz.
    torsional_stiffness_n_per_m: 1.0e6
    torsional_damping_n_s_per_m: 4.0e4
excitation:
  convention: physical
  mean_force: 1.0
  force_harmonics: [{amplitude: 0.05}, {amplitude: 0.02}, {amplitude: 0.01}]
nondimensional:
  length_scale_m: 10.0e-6
faults: []
