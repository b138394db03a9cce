"""varbeam benchmark suite: ``python -m benchmarks`` (run from the repository root).

One module per case (:mod:`.compile`, :mod:`.seed`, :mod:`.scaling`,
:mod:`.work_precision`, :mod:`.startup`, :mod:`.peer`), shared timing and record
keeping in :mod:`.common`. Nothing here asserts on timings; the targets of the
issue are evaluated and printed as a summary table.
"""
