"""Monte Carlo sweeps of runs (docs/sweeps.md): ``plan`` expands a sweep file into runs,
``executors`` run them (inline, local processes or a Dask cluster), ``runner`` keeps the
journal and writes the tables (``run_sweep``), ``report`` summarises ``runs.csv``.

Nothing is imported here: the sweep command imports ``executors`` (standard library only)
first, and forks its workers before numpy is loaded."""
