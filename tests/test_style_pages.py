"""The style pages (docs/styles/): one page per toolkit style that
`liggghts-pcdd -h` lists, in LIGGGHTS's layout, each with an example input
that runs under liggghts-pcdd and prints what the page says it prints,
checked against the reference kernels."""

from __future__ import annotations

import math
import re
import subprocess
import threading

import pytest

from liggfoam.base import paths
from liggfoam.coupling import protocol as p
from liggfoam.coupling.peers import ReferenceCfd
from liggfoam.models import drag
from liggfoam.models import kernels as k

from liggghts_runs import run_liggghts

STYLES = paths.ROOT / "docs" / "styles"
SECTIONS = ["Syntax", "Examples", "Description", "Restrictions", "Related commands", "Default", "Example input"]
D_P, RHO_P, WIDTH, HEIGHT = 54e-6, 930.0, 2.5e-3, 4e-3


def page_name(kind: str, style: str) -> str:
    return f"{kind}_{style.replace('/', '_')}.md"


def example_input(name: str) -> str:
    text = (STYLES / name).read_text()
    blocks = re.findall(r"^```liggghts\n(.*?)^```$", text.split("## Example input", 1)[1], re.MULTILINE | re.DOTALL)
    assert len(blocks) == 1, f"{name}: one liggghts block under 'Example input'"
    return blocks[0]


def printed_words(text: str, start: str) -> str:
    lines = [line for line in text.splitlines() if line.startswith(start)]
    assert lines, f"no line starting with {start!r}:\n{text[-2000:]}"
    return lines[-1]


def numbers(line: str) -> list[float]:
    return [float(v) for v in re.findall(r"[-+]?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?", line)]


def test_every_style_has_a_page_in_liggghts_layout():
    listing = subprocess.run([str(paths.executable("liggghts-pcdd")), "-h"], capture_output=True, text=True,
                             timeout=60).stdout.split("* liggfoam styles", 1)[1]
    styles = re.findall(r"^(pair|fix)\s+(\S+)$", listing, re.MULTILINE)
    assert len(styles) == 5
    assert sorted(page_name(*s) for s in styles) == sorted(p.name for p in STYLES.glob("*.md"))
    for kind, style in styles:
        text = (STYLES / page_name(kind, style)).read_text()
        title = f"# {'pair_style' if kind == 'pair' else 'fix'} {style} command"
        assert text.startswith(title + "\n"), page_name(kind, style)
        found = re.findall(r"^## (.+)$", text, re.MULTILINE)
        assert found == SECTIONS, page_name(kind, style)


def test_pair_vdw_hamaker_example_prints_the_closed_form(tmp_path):
    text = run_liggghts(tmp_path, example_input("pair_vdw_hamaker.md"))
    (force,) = numbers(printed_words(text, "vdW force on particle 1, x:"))[-1:]
    gap = (1.27701e-3 - 1.223e-3) - D_P   # 10 nm, to a round-off of 1e-19 m
    assert force == pytest.approx(float(k.vdw_force(gap, 1e-20, D_P, h0=0.4e-9, cutoff=2.7e-5)), rel=1e-8)
    assert force == pytest.approx(2.25e-10, rel=1e-6)  # the figure the page quotes


def test_fix_wall_vdw_example_prints_the_closed_form(tmp_path):
    text = run_liggghts(tmp_path, example_input("fix_wall_vdw.md"))
    (force,) = numbers(printed_words(text, "vdW force of the walls on the particles, x:"))[-1:]
    gap = 2.701e-5 - D_P / 2
    assert force == pytest.approx(-float(k.vdw_force(gap, 1e-20, D_P, h0=0.4e-9, wall=True)), rel=1e-8)
    assert force == pytest.approx(-4.5e-10, rel=1e-6)


def test_fix_pcdd_drag_example_prints_the_study_drag_at_the_risers_porosity(tmp_path):
    text = run_liggghts(tmp_path, example_input("fix_pcdd_drag.md"))
    (lam,) = numbers(printed_words(text, "lambda "))
    (force,) = numbers(printed_words(text, "drag on the particle, y:"))[-1:]
    # calibrated on the lone particle: its own kernel term is the riser's solid fraction
    eps = 1.0 - math.pi * D_P**2 / 6.0 / (WIDTH * HEIGHT)
    assert lam == pytest.approx((1.0 - eps) / (k.morris_quintic_2d(0.0, 2.5 * D_P) * math.pi * D_P**2 / 6.0),
                                rel=1e-12)
    law = drag.DragChoice(law="study", porosity="pcdd")
    want = law.force(u=[0.0, 1.7], v=[0.0, 0.0], eps=eps, d_p=D_P, rho_g=1.28, mu_g=1.7e-5)
    assert force == pytest.approx(float(want[1]), rel=1e-10)
    assert force == pytest.approx(2.3e-8, rel=0.01)  # the figure the page quotes


def test_fix_riser_feed_example_removes_three_and_feeds_them_back(tmp_path):
    text = run_liggghts(tmp_path, example_input("fix_riser_feed.md"))
    removed, fed, count, mass = numbers(printed_words(text, "removed "))
    assert (removed, fed, count) == (3, 3, 4)
    assert mass == pytest.approx(3 * RHO_P * math.pi * D_P**3 / 6, rel=1e-12)
    rows = (tmp_path / "outlet_removed.csv").read_text().strip().splitlines()[1:]
    assert len(rows) == 3 and all(float(r.split(",")[5]) > 3.9e-3 for r in rows)  # y above the outlet


def test_fix_couple_socket_example_runs_against_the_reference_peer(tmp_path):
    hello = p.Hello(side="cfd", dem_dt=2.5e-7, cfd_dt=2e-6, interval=8, grid=[10, 16],
                    domain=[0.0, WIDTH, 0.0, HEIGHT, 0.0, D_P], capacity=10**6, sends=p.CFD_SENDS)
    peer = ReferenceCfd(hello, gas_velocity=(0.0, 1.7, 0.0))
    result = {}
    thread = threading.Thread(target=lambda: result.setdefault("exchanges", peer.serve(
        f"unix:{tmp_path}/gas.sock", timeout=60)))
    thread.start()
    text = run_liggghts(tmp_path, example_input("fix_couple_socket.md"))
    thread.join(60)
    exchanges, mean_vy = numbers(printed_words(text, "exchanges "))
    assert exchanges == 100 and result["exchanges"] == 100
    # carried up from rest: below the gas's velocity, above nothing
    assert 0.0 < mean_vy < 1.7
