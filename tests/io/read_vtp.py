#!/usr/bin/python3
"""An independent reader of granflow's VTK XML output (.vtp PolyData and .pvd collections).

Written from the VTK file-format description, not from granflow's writer: it checks the
structure (header, byte counts, array sizes, cell offsets) and prints what it read as JSON
for the calling test to compare with what was written. Exit status 1 with a message on stderr
when the file is not what VTK expects.

usage: read_vtp.py FILE.vtp|FILE.pvd
"""
import base64
import json
import struct
import sys
import xml.etree.ElementTree as ET

FORMATS = {"Float64": "d", "Float32": "f", "Int64": "q", "Int32": "i", "UInt64": "Q",
           "UInt8": "B"}


def fail(msg):
    sys.stderr.write("read_vtp.py: " + msg + "\n")
    sys.exit(1)


def decode(array, expected_tuples=None):
    """Values of an inline binary DataArray: base64(UInt64 byte count + little-endian data)."""
    if array.get("format") != "binary":
        fail("DataArray %s is not format=binary" % array.get("Name"))
    kind = array.get("type")
    if kind not in FORMATS:
        fail("DataArray %s has unknown type %s" % (array.get("Name"), kind))
    raw = base64.b64decode("".join((array.text or "").split()), validate=True)
    if len(raw) < 8:
        fail("DataArray %s has no UInt64 header" % array.get("Name"))
    (count,) = struct.unpack("<Q", raw[:8])
    data = raw[8:]
    if count != len(data):
        fail("DataArray %s header says %d bytes, holds %d" % (array.get("Name"), count, len(data)))
    size = struct.calcsize("<" + FORMATS[kind])
    if len(data) % size:
        fail("DataArray %s size is not a multiple of %s" % (array.get("Name"), kind))
    values = list(struct.unpack("<%d%s" % (len(data) // size, FORMATS[kind]), data))
    comps = int(array.get("NumberOfComponents", "1"))
    if len(values) % comps:
        fail("DataArray %s: %d values, %d components" % (array.get("Name"), len(values), comps))
    if expected_tuples is not None and len(values) != comps * expected_tuples:
        fail("DataArray %s: %d values, expected %d tuples of %d" %
             (array.get("Name"), len(values), expected_tuples, comps))
    return comps, values


def cells(piece, section, count, npoints):
    """The cells of a Verts/Lines/Polys section as lists of point indices."""
    element = piece.find(section)
    if count == 0 and element is None:
        return []
    if element is None:
        fail("%s missing for %d cells" % (section, count))
    arrays = {a.get("Name"): a for a in element.findall("DataArray")}
    if set(arrays) != {"connectivity", "offsets"}:
        fail("%s must hold connectivity and offsets, holds %s" % (section, sorted(arrays)))
    _, conn = decode(arrays["connectivity"])
    _, offs = decode(arrays["offsets"], count)
    result, begin = [], 0
    for end in offs:
        if end < begin or end > len(conn):
            fail("%s offsets not increasing within connectivity" % section)
        result.append(conn[begin:end])
        begin = end
    if begin != len(conn):
        fail("%s connectivity longer than its last offset" % section)
    for c in result:
        for i in c:
            if not 0 <= i < npoints:
                fail("%s refers to point %d of %d" % (section, i, npoints))
    return result


def read_vtp(path):
    root = ET.parse(path).getroot()
    expect = {"type": "PolyData", "version": "1.0", "byte_order": "LittleEndian",
              "header_type": "UInt64"}
    for key, value in expect.items():
        if root.tag != "VTKFile" or root.get(key) != value:
            fail("VTKFile %s is %r, expected %r" % (key, root.get(key), value))
    poly = root.find("PolyData")
    pieces = poly.findall("Piece")
    if len(pieces) != 1:
        fail("expected one Piece, found %d" % len(pieces))
    piece = pieces[0]
    n = int(piece.get("NumberOfPoints"))
    out = {"number_of_points": n, "field_data": {}, "point_data": {}, "cell_data": {}}
    fd = poly.find("FieldData")
    if fd is not None:
        for a in fd.findall("DataArray"):
            out["field_data"][a.get("Name")] = decode(a, int(a.get("NumberOfTuples")))[1]
    comps, points = decode(piece.find("Points").find("DataArray"), n)
    if comps != 3:
        fail("Points need 3 components, have %d" % comps)
    out["points"] = points
    counts = {s: int(piece.get("NumberOf" + s, "0")) for s in ("Verts", "Lines", "Strips", "Polys")}
    ncells = sum(counts.values())
    for s in ("Verts", "Lines", "Polys"):
        out[s.lower()] = cells(piece, s, counts[s], n)
    for section, key, tuples in (("PointData", "point_data", n), ("CellData", "cell_data", ncells)):
        element = piece.find(section)
        if element is None:
            continue
        for a in element.findall("DataArray"):
            comps, values = decode(a, tuples)
            out[key][a.get("Name")] = {"type": a.get("type"), "components": comps,
                                       "values": values}
        out[key + "_attributes"] = {k: v for k, v in element.attrib.items()}
    return out


def read_pvd(path):
    root = ET.parse(path).getroot()
    if root.tag != "VTKFile" or root.get("type") != "Collection":
        fail("not a VTK Collection")
    collection = root.find("Collection")
    if collection is None:
        fail("no Collection element")
    return {"datasets": [{"timestep": float(d.get("timestep")), "part": int(d.get("part", "0")),
                          "file": d.get("file")} for d in collection.findall("DataSet")]}


def main():
    if len(sys.argv) != 2:
        fail("usage: read_vtp.py FILE.vtp|FILE.pvd")
    path = sys.argv[1]
    try:
        result = read_pvd(path) if path.endswith(".pvd") else read_vtp(path)
    except ET.ParseError as e:
        fail("%s is not well-formed XML: %s" % (path, e))
    json.dump(result, sys.stdout)


if __name__ == "__main__":
    main()
