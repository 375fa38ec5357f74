"""Run by pvbatch (tests/outputs/paraview_fields.py starts it): ParaView's XDMF reader opens an
aggflow lattice run's fluid.xdmf; the velocity array, the grid spacing and origin, and the time
values must equal what aggflow wrote into fluid.h5; a slice through the centre is rendered to PNG.

    pvbatch paraview_slice.py RUN_DIR OUT.png

Writes OUT.png and OUT.json ({"problems": [...], "summary": "..."}): the verdict does not depend on
pvbatch's exit code, which an X error while the window closes can spoil.
"""
import json
import os
import sys

import h5py
import numpy as np
from paraview import servermanager
from paraview.simple import (ColorBy, GetActiveViewOrCreate, Render, ResetCamera, SaveScreenshot, Show, Slice,
                             UpdatePipeline, XDMFReader)
from vtk.numpy_interface import dataset_adapter as dsa

run, png = sys.argv[1], sys.argv[2]
xdmf = os.path.join(run, "fluid.xdmf")
reader = XDMFReader(FileNames=[xdmf])
reader.PointArrayStatus = ["velocity", "density"]
times = list(reader.TimestepValues)

with h5py.File(os.path.join(run, "fluid.h5"), "r") as f:
    dx = float(f.attrs["dx_m"])
    lo, hi = list(f.attrs["region_lo"]), list(f.attrs["region_hi"])
    groups = [f["fields"][k] for k in sorted(f["fields"])]
    want_times = [float(g.attrs["time_s"]) for g in groups]
    want_u = [np.array(g["velocity"]) for g in groups]  # (nz, ny, nx, 3), m/s

problems = []
if times != want_times:
    problems.append(f"time values: ParaView {times}, fluid.h5 {want_times}")
for t, u in zip(want_times, want_u):
    UpdatePipeline(time=t, proxy=reader)
    data = servermanager.Fetch(reader)
    if data.IsA("vtkMultiBlockDataSet"):  # a temporal collection comes as one block per time
        data = data.GetBlock(0)
    img = dsa.WrapDataObject(data)
    spacing = data.GetSpacing()
    dims = data.GetDimensions()
    if any(abs(s - dx) > 1e-12 * dx for s in spacing):
        problems.append(f"t = {t}: spacing {spacing}, fluid.h5 dx_m {dx}")
    # nodes at (i + 1/2 - n/2) dx, the lattice centred on the origin (docs/lbm.md); checked for a
    # field region that is the whole lattice
    origin = data.GetOrigin()
    if lo == [0, 0, 0] and any(abs(origin[a] - (0.5 - 0.5 * hi[a]) * dx) > 1e-9 * dx for a in range(3)):
        problems.append(f"t = {t}: origin {origin}, expected {[(0.5 - 0.5 * h) * dx for h in hi]}")
    if tuple(dims) != (u.shape[2], u.shape[1], u.shape[0]):
        problems.append(f"t = {t}: dimensions {dims}, fluid.h5 velocity {u.shape}")
    v = np.array(img.PointData["velocity"])
    if v.shape != (u.size // 3, 3) or np.abs(v - u.reshape(-1, 3)).max() > 0.0:
        problems.append(f"t = {t}: the velocity array differs from fluid.h5 (max |diff| "
                        f"{np.abs(v - u.reshape(-1, 3)).max() if v.shape == (u.size // 3, 3) else 'shape ' + str(v.shape)})")
    if np.abs(u).max() == 0.0 and t == want_times[-1]:
        problems.append(f"t = {t}: the velocity field is zero (the test run should move the fluid)")

# The picture: |velocity| on the x-z slice through the centre (the shear plane).
UpdatePipeline(time=want_times[-1], proxy=reader)
sl = Slice(Input=reader)
sl.SliceType = "Plane"
sl.SliceType.Normal = [0.0, 1.0, 0.0]
view = GetActiveViewOrCreate("RenderView")
view.ViewTime = want_times[-1]
disp = Show(sl, view)
ColorBy(disp, ("POINTS", "velocity", "Magnitude"))
disp.RescaleTransferFunctionToDataRange(True)
view.CameraPosition = [0.0, -1.0, 0.0]
view.CameraViewUp = [0.0, 0.0, 1.0]
ResetCamera(view)
Render(view)
SaveScreenshot(png, view, ImageResolution=[480, 480])

summary = (f"pvbatch: {len(times)} time values {times}, spacing {spacing[0]:g} m, {tuple(dims)} nodes, velocity "
           f"arrays; {'all equal' if not problems else str(len(problems)) + ' differences'} to fluid.h5; slice -> {png}")
with open(os.path.splitext(png)[0] + ".json", "w") as f:
    json.dump({"problems": problems, "summary": summary}, f)
