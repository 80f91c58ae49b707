"""Reproduction of the seed paper's Sect. 4 (Dong et al., Mech. Sci. 12, 1093, 2021) with the
planetary_monitor model: :mod:`.settings` (what is run), :mod:`.runs` (the model runs),
:mod:`.verdicts` (the claims and their verdicts, from the data), :mod:`.explain` (why the
model and the paper differ, from the data) and :mod:`.report` (the Markdown report, its
figures and summary JSON). ``planetary-monitor reproduce`` is the entry point."""
