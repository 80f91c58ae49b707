# The seed paper's reading as isolated mesh oscillators (issue 12; docs/model.md,
# "Mesh oscillators"): Dong, Bi, Liu, Zhao, Mech. Sci. 12 (2021) 1093. Each mesh, sun-planet
# and ring-planet, is its own single-DOF backlash oscillator with the paper's values
# unchanged: Table 1 masses and inertias AS PRINTED (kg m^2), Table 2 mesh stiffness,
# damping ratio, backlash and transmission error, the Sect. 4.1 stiffness, transmission-error
# and force harmonics (zero phases), F_1 = 1, and the paper's excitation convention
# w_m = f_m numerically (model-notes item 7). Natural frequencies from these data:
# sun-planet sqrt(k_sm (1/m_es + 1/m_ep)) = 2209 rad/s, ring-planet sqrt(k_rm / m_ep) =
# 1732 rad/s, i.e. Omega = 1 at 9204 and 7216 rpm in the paper convention.
schema_version: 1
name: dong2021_uncoupled
description: Seed paper meshes as isolated backlash oscillators (the paper's reading)
source: Dong et al., Mech. Sci. 12, 1093-2021, doi:10.5194/ms-12-1093-2021, Tables 1-2, Sect. 4.1
kind: mesh_oscillators
geometry:
  module_m: 0.002
  sun_teeth: 18
  planet_teeth: 27
  ring_teeth: 72
  sun_pressure_angle_deg: 20.0
  ring_pressure_angle_deg: 20.0
members:
  sun:     {mass_kg: 0.122, inertia_kg_m2: 0.2217}
  planet:  {mass_kg: 0.143, inertia_kg_m2: 0.2209}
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
excitation:
  convention: paper
  mean_force: 1.0
  force_harmonics: [{amplitude: 0.05}, {amplitude: 0.02}, {amplitude: 0.01}]
nondimensional:
  length_scale_m: 10.0e-6
