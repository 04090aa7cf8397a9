"""pvpython helper of test_paraview.py: opens RUN_DIR/fields.pvd and RUN_DIR/particles.pvd with
ParaView's own reader (PVDReader, which joins a .pvti's pieces) and prints, as one JSON line, what
ParaView sees at the last step: the time steps, the bounds, every cell/point array with its number
of components, range and tuple count, the string field data (the *_units arrays) and, for the
particles, each disk's x, y and hydraulic radius.

    pvpython tests/postprocess/pv_arrays.py RUN_DIR
"""
import json
import os
import sys

from paraview import servermanager
from paraview.simple import PVDReader


def describe(pvd, kind):
    reader = PVDReader(FileName=pvd)
    reader.UpdatePipelineInformation()
    values = reader.TimestepValues
    try:
        times = [float(x) for x in values]
    except TypeError:
        times = [] if values is None else [float(values)]
    reader.UpdatePipeline(times[-1] if times else 0.0)
    data = servermanager.Fetch(reader)
    if data.IsA("vtkMultiBlockDataSet"):  # a reader may wrap its output
        data = data.GetBlock(0)
    attrs = data.GetCellData() if kind == "cells" else data.GetPointData()
    arrays = {}
    for i in range(attrs.GetNumberOfArrays()):
        arr = attrs.GetArray(i)
        lo, hi = arr.GetRange(-1) if arr.GetNumberOfComponents() > 1 else arr.GetRange(0)
        arrays[arr.GetName()] = {"components": arr.GetNumberOfComponents(), "tuples": arr.GetNumberOfTuples(),
                                 "min": lo, "max": hi}
    units = {}
    fd = data.GetFieldData()
    for i in range(fd.GetNumberOfArrays()):
        arr = fd.GetAbstractArray(i)
        if arr.IsA("vtkStringArray") and arr.GetNumberOfValues() > 0:
            units[arr.GetName()] = arr.GetValue(0)
    disks = []
    if kind == "points" and attrs.GetArray("hydraulic_radius") is not None:
        rh = attrs.GetArray("hydraulic_radius")
        disks = [list(data.GetPoint(i)[:2]) + [rh.GetValue(i)] for i in range(data.GetNumberOfPoints())]
    return {"times": times, "disks": disks, "bounds": list(data.GetBounds()), "arrays": arrays, "field_data": units,
            "class": data.GetClassName(), "cells": data.GetNumberOfCells(), "points": data.GetNumberOfPoints()}


def main():
    run = sys.argv[1]
    out = {"fields": describe(os.path.join(run, "fields.pvd"), "cells")}
    if os.path.isfile(os.path.join(run, "particles.pvd")):
        out["particles"] = describe(os.path.join(run, "particles.pvd"), "points")
    print("pv_arrays: " + json.dumps(out))


if __name__ == "__main__":
    main()
