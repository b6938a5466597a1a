"""liggghts-pcdd is stock LIGGGHTS plus styles: on a stock granular input it
must print the same thermo output as /usr/bin/liggghts, to the last digit
(17 significant digits), on one MPI rank and on two."""

from __future__ import annotations

import pytest

from liggfoam.base.mpi import run_mpi

from conftest import INPUTS, thermo_rows

STOCK = "/usr/bin/liggghts"


@pytest.mark.parametrize("ranks", [1, 2])
def test_same_thermo_output_as_stock_liggghts(tmp_path, liggghts_pcdd, ranks):
    script = INPUTS / "granular_box.in"
    outputs = {}
    for name, exe in (("stock", STOCK), ("pcdd", str(liggghts_pcdd))):
        log = tmp_path / f"{name}.log"
        code = run_mpi(ranks, [exe, "-in", str(script), "-log", "none"],
                       cwd=tmp_path, log=log, timeout=300)
        assert code == 0, f"{name} failed with exit code {code}:\n{log.read_text()[-2000:]}"
        outputs[name] = thermo_rows(log.read_text())

    stock, pcdd = outputs["stock"], outputs["pcdd"]
    # 0..10000 steps every 1000: 11 rows, 5000 particles after insertion.
    assert len(stock) == 11, f"expected 11 thermo rows from stock LIGGGHTS, got {len(stock)}"
    assert stock[-1][1] == "5000"
    assert float(stock[-1][2]) > 0.0, "the particles should still move (non-trivial run)"
    for row_stock, row_pcdd in zip(stock, pcdd):
        assert row_pcdd == row_stock, f"step {row_stock[0]}: stock {row_stock} != liggghts-pcdd {row_pcdd}"
    assert len(pcdd) == len(stock)
