"""``liggfoam view RUN_DIR``: a ParaView Python state of a run, RUN_DIR/view.py.

The state shows the gas (the series file's gas, or pcddFoam's own case
through ParaView's OpenFOAM reader for a run with text outputs) coloured by
its porosity, and the particles as spheres of their radius coloured by
their vertical velocity, on one time axis, seen from the slab's front.
``paraview --script=RUN_DIR/view.py`` opens it (``--open`` does that);
``pvbatch RUN_DIR/view.py --screenshot PNG --time T`` saves a picture
without a window, ``--describe JSON`` writes what the view holds at T (the
particles' ids and v_y, the gas's cells and eps), which the tests check
against the run's own files.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

from ..base.atomic_files import write_text
from ..runs import run_outputs, series_file
from . import virtual_display

VIEW_FILE = "view.py"

# The state script: plain ParaView Python (paraview.simple), run by
# ParaView's own interpreter, so it imports nothing of the toolkit. The
# sources' arrays differ by format: the series file holds vy as a column,
# the VTK files a velocity vector.
_SCRIPT = '''\
"""ParaView state of the liggfoam run in this folder (written by liggfoam view).

    paraview --script=view.py                           the view, in ParaView
    pvbatch view.py --screenshot view.png [--time T]    a picture, no window
    pvbatch view.py --describe view.json [--time T]     what the view holds at T
"""
import argparse
import json
import os
import sys

from paraview import servermanager
from paraview.simple import *

RUN = os.path.dirname(os.path.abspath(__file__))
FORMAT = {dump_format!r}
DIAMETER = {diameter!r}

if FORMAT == "hdf5":
    series = XDMFReader(registrationName="series", FileNames=[os.path.join(RUN, "series.xdmf")])
    gas = ExtractBlock(registrationName="gas", Input=series, Selectors=["/Root/gas"])
    particles = ExtractBlock(registrationName="particles", Input=series, Selectors=["/Root/particles"])
    VY = ("POINTS", "vy")
else:
    gas = OpenFOAMReader(registrationName="gas", FileName=os.path.join(RUN, "cfd", "case.foam"))
    gas.MeshRegions = ["internalMesh"]
    gas.SkipZeroTime = 0  # the gas from its start
    gas.CellArrays = ["eps", "U", "p"]
    particles = PVDReader(registrationName="particles", FileName=os.path.join(RUN, "vtk", "particles.pvd"))
    VY = ("POINTS", "velocity", "Y")

view = GetActiveViewOrCreate("RenderView")
gas_display = Show(gas, view)
ColorBy(gas_display, ("CELLS", "eps"))
eps_colours = GetColorTransferFunction("eps")
eps_colours.ApplyPreset("Grayscale", True)
eps_colours.RescaleTransferFunction(0.4, 1.0)
gas_display.SetScalarBarVisibility(view, True)
GetScalarBar(eps_colours, view).WindowLocation = "Lower Left Corner"
gas_display.Position = [0.0, 0.0, -DIAMETER]  # drawn behind the spheres, which share its mid-plane

spheres = Show(particles, view)
spheres.SetRepresentationType("Point Gaussian")
spheres.ShaderPreset = "Sphere"
spheres.ScaleByArray = 1
spheres.SetScaleArray = ["POINTS", "radius"]
spheres.UseScaleFunction = 0
spheres.GaussianRadius = 1.0  # times the radius array: each sphere its own radius
ColorBy(spheres, VY)
vy_colours = GetColorTransferFunction(VY[1])
if len(VY) == 3:
    vy_colours.VectorMode = "Component"
    vy_colours.VectorComponent = 1
vy_colours.ApplyPreset("Cool to Warm", True)
spheres.SetScalarBarVisibility(view, True)
GetScalarBar(vy_colours, view).WindowLocation = "Upper Right Corner"

scene = GetAnimationScene()
scene.UpdateAnimationUsingDataTimeSteps()  # one time axis: the gas's and the particles' times
view.InteractionMode = "2D"
view.CameraPosition = [{width} / 2, {height} / 2, 1.0]
view.CameraFocalPoint = [{width} / 2, {height} / 2, DIAMETER / 2]
view.CameraViewUp = [0.0, 1.0, 0.0]
view.CameraParallelProjection = 1
view.ResetCamera(False)


def _arrays(source, t, association):
    source.UpdatePipeline(t)
    data = servermanager.Fetch(source)
    while data.IsA("vtkMultiBlockDataSet") or data.IsA("vtkMultiPieceDataSet"):
        data = data.GetBlock(0)  # one block each here
    fields = data.GetPointData() if association == "POINTS" else data.GetCellData()
    out = {{"points": data.GetNumberOfPoints(), "cells": data.GetNumberOfCells()}}
    for k in range(fields.GetNumberOfArrays()):
        a = fields.GetArray(k)
        comps = a.GetNumberOfComponents()
        out[a.GetName()] = [[a.GetComponent(i, c) for c in range(comps)] if comps > 1 else a.GetValue(i)
                            for i in range(a.GetNumberOfTuples())]
    return out


if sys.argv[1:]:
    parser = argparse.ArgumentParser()
    parser.add_argument("--time", type=float, default=None)
    parser.add_argument("--screenshot")
    parser.add_argument("--describe")
    args = parser.parse_args()
    times = list(scene.TimeKeeper.TimestepValues)
    t = args.time if args.time is not None else times[-1]
    scene.AnimationTime = t
    spheres.RescaleTransferFunctionToDataRange(False, True)
    if args.describe:
        with open(args.describe, "w") as f:
            json.dump({{"time": t, "times": times, "particles": _arrays(particles, t, "POINTS"),
                        "gas": _arrays(gas, t, "CELLS")}}, f)
    if args.screenshot:
        Render(view)
        SaveScreenshot(args.screenshot, view, ImageResolution=[900, 900])
'''


def write_view(run_dir: Path) -> Path:
    """RUN_DIR/view.py for the run's outputs (the series file, or the VTK
    files and pcddFoam's case of a run with text outputs)."""
    run_dir = Path(run_dir)
    case = run_outputs.load_inputs(run_dir)
    if case.dump_format == "hdf5" and not series_file.series_path(run_dir).is_file():
        raise FileNotFoundError(f"{run_dir}: no series.h5 yet (the run writes it from its first snapshot)")
    text = _SCRIPT.format(dump_format=case.dump_format, diameter=case.diameter, width=case.width, height=case.height)
    return write_text(run_dir / VIEW_FILE, text)


def paraview_command(program: str, script: Path, *args: str) -> list[str]:
    """``program`` (paraview, pvbatch) on ``script``."""
    found = shutil.which(program)
    if found is None:
        raise FileNotFoundError(f"{program}: not installed (make deps installs Debian's paraview)")
    return [found, f"--script={script}"] if program == "paraview" else [found, str(script), *args]


def run_paraview(program: str, script: Path, *args: str, timeout: float = 600) -> subprocess.CompletedProcess:
    """``program`` on ``script`` to its end; without a display, on a private
    virtual one (ParaView's Debian build renders through X only)."""
    command = paraview_command(program, script, *args)
    if os.environ.get("DISPLAY"):
        return subprocess.run(command, capture_output=True, text=True, timeout=timeout)
    with virtual_display.virtual_display() as display:
        return subprocess.run(command, capture_output=True, text=True, timeout=timeout,
                              env={**os.environ, "DISPLAY": display})
