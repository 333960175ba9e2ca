"""Where simulation and reference meet — the one place that imports both.

* :mod:`~bikesim.validation.errors` — error measures (eigenvalues, relative differences);
* :mod:`~bikesim.validation.identify` — lean–steer eigenvalues identified from the MuJoCo
  model by linearizing the simulation;
* :mod:`~bikesim.validation.regression` — the bicycle's regression against the nonlinear
  reference (eigenvalues, critical speeds, trajectories, steady turns) with its tolerances;
* :mod:`~bikesim.validation.unmanned` — the unmanned bicycle's: statics, the mechanism on
  a welded frame, the whole bicycle with the platform held and driven;
* :mod:`~bikesim.validation.experiments` — standard runs (kick runs, rides, standstill)
  and speed measurements used by the scripts.
"""
