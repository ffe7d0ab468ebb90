"""The time-indexed MILP with sound non-crossing tether constraints (``models/tethered.md``).

:mod:`.grid` the time grid and the conflict rules (no Pyomo); :mod:`.regions` the tether regions of
legs and waits and their conflict table; :mod:`.swept` the per-slot swept pieces; :mod:`.model` all
Pyomo code (the one place the model is built); :mod:`.schedule` decoding and grid schedules;
:mod:`.retime` and :mod:`.compact` continuous re-timing; :mod:`.prepare` warm start and horizon;
:mod:`.finish` the tie-break and the returned plan; :mod:`.params` and :mod:`.result` the
parameters and result; :mod:`.solve` the driver (``solve_tethered``, ``solve_tethered_cascade``,
``export_tethered``).  Beyond the whole-instance MILP (``models/tethered_bracket.md``):
:mod:`.routesets` MDTSP route sets in order of makespan, :mod:`.restricted` the MILP restricted to
one route set, :mod:`.tries` and :mod:`.bracket` (``tethered_bracket``) the bracket of the tethered
optimum, :mod:`.bracket_result` its result.  Imported one by one, so that the grid does not load Pyomo.
"""
