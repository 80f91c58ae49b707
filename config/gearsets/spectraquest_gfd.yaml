# The parallel-shaft stage of the SpectraQuest Gearbox Fault Diagnostics Simulator recordings in
# data/gfd/ (NREL "Gearbox Fault Diagnosis Data", 2018). The tooth numbers are NOT
# documented with the data: 32 and 80 are an inference from its spectrum (mesh line at exactly
# 32 x the base line f0 = 0.0023245 cycles/sample, sidebands at +-0.4 f0 = the 80-tooth shaft),
# see data/gfd/README.md. The input (reference) shaft is the pinion (f0) shaft.
schema_version: 1
name: spectraquest_gfd
kind: parallel
description: SpectraQuest GFD parallel stage, 32:80 (inferred from the spectrum)
source: inferred from data/gfd (Mukherjee et al., Procedia Comput. Sci. 167, 2020)
geometry:
  pinion_teeth: 32
  gear_teeth: 80
  input: pinion
faults: []
