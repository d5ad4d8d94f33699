"""Monte Carlo campaigns: thousands of flights over an uncertain vehicle and its disturbances, their
failure classification, statistics, figures and table, run on local processes or a Dask cluster.

May import every room below it (``common`` … ``outputs``); it is a peer of ``experiments`` and does
not import it, nor ``quadsym.verify``, ``report`` or ``cli``.
"""
