"""The HTML report's typesetting of plain-text mathematics (mpadrc.report.writer.typeset): the forms the sections
write become Greek letters, sub- and superscripts and operators; identifiers, dotted names and code are kept."""

from __future__ import annotations

import pytest

from mpadrc.report.writer import typeset


@pytest.mark.parametrize(
    ("plain", "html"),
    [
        ("s^3 I + c0 B beta0 (sI + pI)^2", "s<sup>3</sup> I + c<sub>0</sub> B β<sub>0</sub> (sI + pI)<sup>2</sup>"),
        ("c0 = (1 + (omega/omega0)^2)^(-3/2)", "c<sub>0</sub> = (1 + (ω/ω<sub>0</sub>)<sup>2</sup>)<sup>−3/2</sup>"),
        ("sigma_m(c0 B beta0) >> M0", "σ<sub>m</sub>(c<sub>0</sub> B β<sub>0</sub>) ≫ M<sub>0</sub>"),
        ("B = M^-1, J_u^T", "B = M<sup>−1</sup>, J<sub>u</sub><sup>T</sup>"),
        ("beta0_i = k/B_ii", "β<sub>0,i</sub> = k/B<sub>ii</sub>"),
        ("1.082e+09, 7.02e-16, -0.861, -Lambda", "1.082×10<sup>9</sup>, 7.02×10<sup>−16</sup>, −0.861, −Λ"),
        ("Ts = 2e-07 s, 3 x 3, a <= b", "T<sub>s</sub> = 2×10<sup>−7</sup> s, 3 × 3, a ≤ b"),
        ("l**2*m*cos(beta)**2/4", "l<sup>2</sup>·m·cos(β)<sup>2</sup>/4"),
    ],
)
def test_mathematics(plain: str, html: str) -> None:
    assert typeset(plain) == html


@pytest.mark.parametrize(
    "kept",
    [
        "sigma_Lambda1c0Bbeta0_M0",
        "mpadrc.linear.eso.c0_from_omega",
        "gouvea2023-sim1",
        "mp-adrc-workbench",
        "eq54",
        "pd-1e-4",
        "wing_mass_kg=0.03014",
    ],
)
def test_identifiers_kept(kept: str) -> None:
    assert typeset(kept) == kept


def test_code_and_escaping() -> None:
    assert typeset("`beta0` <b> & beta0") == "<code>beta0</code> &lt;b&gt; &amp; β<sub>0</sub>"
    assert typeset("an unpaired ` beta") == "an unpaired \u2018 β"
