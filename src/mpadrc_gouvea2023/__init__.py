"""The study of one paper: Gouvêa et al., "MIMO Modified-Plant ADRC for an ornithopter wing", Sensors 23 (2023)
6602, built on mpadrc's public API only.

What is specific to the paper lives here, not in the core:

* :mod:`mpadrc_gouvea2023.wing` -- the wing's sets (Table 1's ``sim1``/``sim2``), its sweeps over the working
  envelope, along the flapping trajectory and over the Table 1 parameter box;
* :mod:`mpadrc_gouvea2023.readings` -- the readings of Table 2 (what the printed gains can mean), checked on the
  exact loop, and the premise failure of Theorem 1;
* :mod:`mpadrc_gouvea2023.report` -- the report sections only this study has (the wing's Table 1 and Appendix A,
  the Table 2 readings, the paper's claims), which the core's report runs through the study's ``extension``;
* ``study/`` -- the study files (``paper.toml``, the scenarios ``sim1``/``sim2``, the campaigns), offered to the
  core by the entry point ``mpadrc.studies`` so that ``mpadrc report`` and ``--scenario sim1`` find them by name.

Importing this package loads no numerical library (the CLI resolves bundled names through it at start-up).
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["STUDY_DIR"]

#: The folder of this study's files (the entry point ``mpadrc.studies: paper``).
STUDY_DIR: Path = Path(__file__).resolve().parent / "study"
