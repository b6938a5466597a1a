"""pair vdw/hamaker (SPEC.md 3.4) between two particles at a set surface gap,
against the closed form F = H_a d_p / (24 max(s, H0)^2) for equal diameters,
zero beyond the cut-off gap; attractive, equal and opposite. Checked with
newton on and off and with the two particles on one rank and on two.

Reference: liggfoam.kernels.vdw_force, 1e-10 relative (the gap is the
difference of two positions of about 1e-4 m, a round-off of 1e-20 m, which
is 3e-11 of H0)."""

from __future__ import annotations

import re

import pytest

from liggfoam import kernels
from liggfoam.mpi import run_mpi

from conftest import INPUTS

D_P, H0, HAMAKER, CUT_GAP = 54e-6, 0.4e-9, 1e-20, 2.7e-5


def expected_force(gap: float) -> float:
    return float(kernels.vdw_force(gap, HAMAKER, D_P, h0=H0, cutoff=CUT_GAP))


def pair_force(tmp_path, exe, ranks, newton, gap):
    tangential = "no_history" if newton == "on" else "history"  # pair gran's rule
    log = tmp_path / f"vdw_{ranks}_{newton}_{gap}.log"
    code = run_mpi(ranks, [str(exe), "-in", str(INPUTS / "vdw_pair.in"), "-log", "none",
                           "-var", "gap", repr(gap), "-var", "newton", newton,
                           "-var", "tangential", tangential, "-var", "hamaker", repr(HAMAKER)],
                   cwd=tmp_path, log=log, timeout=120)
    text = log.read_text(errors="replace")
    assert code == 0, text[-2000:]
    match = re.search(r"^VDW_RESULT (\S+) (\S+) (\S+)$", text, re.MULTILINE)
    assert match, text[-2000:]
    return [float(v) for v in match.groups()]


@pytest.mark.parametrize("ranks", [1, 2])
@pytest.mark.parametrize("newton", ["on", "off"])
@pytest.mark.parametrize("gap", [1e-10, H0, 10 * H0, 1e-8, 2e-5, 3e-5],
                         ids=["below-H0", "H0", "10H0", "10nm", "20um-inside-cutoff",
                              "30um-beyond-cutoff"])
def test_force_matches_closed_form(tmp_path, liggghts_pcdd, ranks, newton, gap):
    fx1, fy1, fx2 = pair_force(tmp_path, liggghts_pcdd, ranks, newton, gap)
    want = expected_force(gap)
    # Particle 1 is on the left: attraction pulls it to +x, particle 2 to -x.
    assert fx1 == pytest.approx(want, rel=1e-10, abs=0.0)
    assert fx2 == -fx1
    assert fy1 == 0.0


def test_unknown_keyword_is_rejected_by_name(tmp_path, liggghts_pcdd):
    script = tmp_path / "bad.in"
    script.write_text((INPUTS / "vdw_pair.in").read_text().replace("cutgap 2.7e-5", "cutgapp 2.7e-5"))
    log = tmp_path / "bad.log"
    code = run_mpi(1, [str(liggghts_pcdd), "-in", str(script), "-log", "none",
                       "-var", "gap", "1e-8", "-var", "newton", "off", "-var", "tangential",
                       "history", "-var", "hamaker", "1e-20"], cwd=tmp_path, log=log, timeout=60)
    assert code != 0
    assert "unknown keyword 'cutgapp'" in log.read_text(errors="replace")
