"""The sections of a study report, one module each; every ``compute(study, cfg, progress)`` returns a
:class:`~mpadrc.report.results.SectionResult` built only from library calls."""
