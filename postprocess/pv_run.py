"""pvpython postprocess/pv_run.py SCRIPT [ARGS...]: runs SCRIPT as __main__ with ParaView's own
Python modules (LBDEM_PARAVIEW_PYTHONPATH, set by postprocess/pvpython) ahead of everything on the
path: pvpython puts /usr/lib/python3/dist-packages first, where python3-vtk9's vtkmodules (not
ParaView's) would be found."""
import os
import runpy
import sys

extra = [p for p in os.environ.get("LBDEM_PARAVIEW_PYTHONPATH", "").split(os.pathsep) if p]
sys.path[:0] = extra
if len(sys.argv) < 2:
    print("usage: pvpython pv_run.py SCRIPT [ARGS...]", file=sys.stderr)
    sys.exit(2)
sys.argv = sys.argv[1:]
sys.path.insert(len(extra), os.path.dirname(os.path.abspath(sys.argv[0])))
runpy.run_path(sys.argv[0], run_name="__main__")
