# Lin & Parker 1999, J. Vib. Acoust. 121:316-321, Table 1: the public validation case
# for the linear modal analysis (ring elastic, 3N+9 DOF). Masses and I/r^2 as published;
# no damping, no backlash, no clearance (free vibration).
# Tooth numbers and module are NOT from the paper (its modal results depend only on
# m, I/r^2, stiffnesses and angles): illustrative values that assemble with 3 planets.
schema_version: 1
name: lin_parker_1999
description: Lin & Parker (1999) Table 1 example system, ring elastic, for modal validation
source: J. Lin, R. G. Parker, J. Vib. Acoust. 121 (1999) 316-321, Table 1
kind: planetary
geometry:
  module_m: 0.002              # illustrative
  sun_teeth: 30                # illustrative
  planet_teeth: 30             # illustrative
  ring_teeth: 90               # illustrative
  sun_pressure_angle_deg: 24.6
  ring_pressure_angle_deg: 24.6
planets:
  count: 3
members:
  sun:     {mass_kg: 0.4,  equivalent_mass_kg: 0.39}
  planet:  {mass_kg: 0.66, equivalent_mass_kg: 0.61}
  ring:    {mass_kg: 2.35, equivalent_mass_kg: 3.0}
  carrier: {mass_kg: 5.43, equivalent_mass_kg: 6.29}
ring:
  fixed: false
meshes:
  sun_planet:
    mean_stiffness_n_per_m: 5.0e8
    damping_ratio: 0.0
    backlash_m: 0.0
  ring_planet:
    mean_stiffness_n_per_m: 5.0e8
    damping_ratio: 0.0
    backlash_m: 0.0
supports:
  sun:     {stiffness_n_per_m: 1.0e8, torsional_stiffness_n_per_m: 0.0}
  planet:  {stiffness_n_per_m: 1.0e8}
  carrier: {stiffness_n_per_m: 1.0e8, torsional_stiffness_n_per_m: 0.0}
  ring:    {stiffness_n_per_m: 1.0e8, torsional_stiffness_n_per_m: 1.0e9}
excitation:
  mean_force: 0.0
faults: []
