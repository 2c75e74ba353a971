"""Studies that fan out over many analyses: the orientation workspace of a spatial rigid robot
(:mod:`cdpr.studies.orientation`) and design searches with motor sizing
(:mod:`cdpr.studies.design`). Their tasks run on :mod:`cdpr.engine` (serial, local processes or
Dask). Not imported by ``import cdpr``."""
