# Wetland edge: the outdoor fen by a line of trees. The canopy blocks and
# reflects the sky, so multipath is larger and slower and the receiver loses
# its fix every few minutes: float spells of tens of seconds, outages with a
# longer re-convergence, more wrong fixes (assumptions: fidelity.md §2 found
# no published dwell times; the anecdotes there put float at decimetres).
extends: outdoor
gnss:
  multipath_sigma_m: 0.012
  multipath_tau_s: 60
  float_sigma_m: 0.40
  float_spells_per_h: 20
  float_spell_mean_s: 40
  outages_per_h: 8
  outage_mean_s: 15
  reconvergence_s: 20
  wrong_fixes_per_h: 2
