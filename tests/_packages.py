"""The packages whose ``__all__`` is the public surface: one list for the API, docstring and site tests."""

PACKAGES: tuple[str, ...] = (
    "mpadrc",
    "mpadrc.campaign",
    "mpadrc.cli",
    "mpadrc.config",
    "mpadrc.controllers",
    "mpadrc.design",
    "mpadrc.export",
    "mpadrc.linear",
    "mpadrc.plants",
    "mpadrc.plotting",
    "mpadrc.report",
    "mpadrc.sim",
    "mpadrc_gouvea2023.plant",
    "mpadrc_gouvea2023.wing",
    "mpadrc_gouvea2023.readings",
    "mpadrc_gouvea2023.report",
    "mpadrc_gouvea2023.validation",
)
