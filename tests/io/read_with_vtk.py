#!/usr/bin/python3
"""Reads a .vtp with VTK's own vtkXMLPolyDataReader (the reader ParaView uses) and prints what
it found as JSON. Exit status 77 when VTK's Python module (Debian python3-vtk9) is absent, so
the calling test can skip; 1 when VTK reports an error.

usage: read_with_vtk.py FILE.vtp
"""
import json
import sys

try:
    import vtk
except ImportError:
    sys.exit(77)


def arrays(data):
    out = {}
    for i in range(data.GetNumberOfArrays()):
        a = data.GetArray(i)
        n, c = a.GetNumberOfTuples(), a.GetNumberOfComponents()
        out[a.GetName()] = {"components": c,
                            "values": [a.GetComponent(t, k) for t in range(n) for k in range(c)]}
    return out


def main():
    # VTK reports problems as messages, not exceptions: collect them and fail on any.
    sink = vtk.vtkStringOutputWindow()
    vtk.vtkOutputWindow.SetInstance(sink)
    reader = vtk.vtkXMLPolyDataReader()
    reader.SetFileName(sys.argv[1])
    reader.Update()
    if reader.GetErrorCode() != 0 or sink.GetOutput().strip():
        sys.stderr.write("VTK: %s\n" % sink.GetOutput())
        sys.exit(1)
    poly = reader.GetOutput()
    pd = poly.GetPointData()
    json.dump({
        "number_of_points": poly.GetNumberOfPoints(),
        "points": [x for i in range(poly.GetNumberOfPoints()) for x in poly.GetPoint(i)],
        "verts": poly.GetNumberOfVerts(), "lines": poly.GetNumberOfLines(),
        "polys": poly.GetNumberOfPolys(),
        "point_data": arrays(pd), "cell_data": arrays(poly.GetCellData()),
        "field_data": arrays(poly.GetFieldData()),
        "vectors": pd.GetVectors().GetName() if pd.GetVectors() else None,
        "tensors": pd.GetTensors().GetName() if pd.GetTensors() else None,
    }, sys.stdout)


if __name__ == "__main__":
    main()
