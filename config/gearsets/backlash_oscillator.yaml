# A single nondimensional backlash oscillator (kind: oscillator), the classic
# Kahraman & Singh (J. Sound Vib. 142, 1990) test case of a gear pair with backlash:
#   x'' + 2 zeta x' + k(tau) f_b(x) = F_m + F_a cos(Omega tau)
# Its swept "speed" is the frequency ratio Omega itself (e.g. sweep --from 0.3 --to 1.6
# --step 0.01). With these values the primary resonance softens into a jump with
# single-sided impacts near Omega = 0.8-1.0.
schema_version: 1
name: backlash_oscillator
description: Single-DOF backlash oscillator (nondimensional), light mean load
source: Kahraman and Singh, J. Sound Vib. 142 (1990) 49-75 (model form; values illustrative)
kind: oscillator
oscillator:
  damping_ratio: 0.05
  backlash: 1.0
  mean_force: 0.1
  alternating_force: 0.05
  stiffness_harmonics: []
