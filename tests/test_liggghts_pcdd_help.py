"""'liggghts-pcdd -h' prints the stock help unchanged, then the toolkit's styles."""

from __future__ import annotations

import subprocess

# Every toolkit style registered so far (liggghts_plugin/src/style_registry.cpp).
TOOLKIT_STYLES = [("pair", "vdw/hamaker"), ("fix", "couple/socket"), ("fix", "pcdd/drag"), ("fix", "riser/feed"),
                  ("fix", "wall/vdw")]


def _help(exe: str, cwd, expected_exit: int) -> str:
    result = subprocess.run([exe, "-h"], cwd=cwd, capture_output=True, text=True, timeout=60)
    assert result.returncode == expected_exit, result.stdout[-500:] + result.stderr
    return result.stdout


def test_help_lists_stock_and_toolkit_styles(tmp_path, liggghts_pcdd):
    (tmp_path / "stock").mkdir()
    (tmp_path / "ours").mkdir()
    # Stock LIGGGHTS ends its help through its error path (exit 1); ours exits 0.
    stock = _help("/usr/bin/liggghts", tmp_path / "stock", 1)
    ours = _help(str(liggghts_pcdd), tmp_path / "ours", 0)

    # The stock part, from "Command line options" on, is identical.
    start = stock.index("Command line options")
    assert ours[ours.index("Command line options"):].startswith(stock[start:].rstrip("\n"))
    for section, example in (("* Pair styles:", "gran"), ("* Fix styles", "wall/gran")):
        assert section in ours and example in ours

    toolkit = ours[ours.index("* liggfoam styles"):].splitlines()[1:]
    listed = [tuple(line.split()) for line in toolkit if line.strip()]
    assert listed == TOOLKIT_STYLES
    assert not list((tmp_path / "ours").iterdir()), "a help request must not write a log"
