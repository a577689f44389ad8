"""Jobs: many renders, and what is made of them.

Animations (:mod:`~oceanboat.jobs.animation`, :mod:`~oceanboat.jobs.frames`,
:mod:`~oceanboat.jobs.video`), Dask (:mod:`~oceanboat.jobs.cluster`), datasets
(:mod:`~oceanboat.jobs.datasets`, :mod:`~oceanboat.jobs.vary`), the comparison
with a path-traced reference (:mod:`~oceanboat.jobs.comparison`,
:mod:`~oceanboat.jobs.report`), export to Mitsuba XML
(:mod:`~oceanboat.jobs.export`), the benchmark (:mod:`~oceanboat.jobs.bench`)
and leaving nothing behind when stopped (:mod:`~oceanboat.jobs.cleanup`).
"""
