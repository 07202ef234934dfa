#!/usr/bin/env python3
"""An independent reader of the engine's VTK output, for the test suite (xml.etree + numpy only).

    vtp_check.py run OUT [--radius R]   every OUT/vtk/particles_NNNNNN.vtp equals the .npy snapshot of
                                        the same index, bit for bit; bodies_NNNNNN.vtp matches the
                                        bodies.npy rows of the same time; both .pvd list every snapshot
                                        with its exact time
    vtp_check.py arrays FILE.vtp DIR    every array of FILE.vtp equals DIR/<section>.<name>.npy bit for
                                        bit (sections: Points, Verts, Lines, PointData, CellData,
                                        FieldData; cell arrays are Verts.connectivity etc.), and
                                        FILE.vtp has no other arrays

Exits 1 with a message on the first mismatch. The appended block is decoded from the XML format's
definition (raw encoding, UInt64 size header before each array), not with engine code.
"""
import json
import os
import sys
import xml.etree.ElementTree as ET

import numpy as np

TYPES = {"Float64": "<f8", "Float32": "<f4", "Int8": "i1", "UInt8": "u1", "Int16": "<i2", "UInt16": "<u2",
         "Int32": "<i4", "UInt32": "<u4", "Int64": "<i8", "UInt64": "<u8"}


def fail(message):
    sys.stderr.write("vtp check failed: " + message + "\n")
    sys.exit(1)


def expect(ok, message):
    if not ok:
        fail(message)


def read_vtp(path):
    """{'Points': array (n, 3), 'Verts': {'connectivity', 'offsets'}, 'Lines': {...},
    'PointData': {name: array}, 'CellData': {...}, 'FieldData': {...}, 'piece': attributes,
    'active': PointData attributes}; arrays with several components are (tuples, components)."""
    with open(path, "rb") as f:
        raw = f.read()
    start = raw.find(b"<AppendedData")
    expect(start > 0, f"{path}: no <AppendedData>")
    tag_end = raw.index(b">", start)
    appended_tag = ET.fromstring(raw[start:tag_end] + b"/>")
    expect(appended_tag.get("encoding") == "raw", f"{path}: appended encoding {appended_tag.get('encoding')}")
    underscore = raw.index(b"_", tag_end)
    expect(raw[tag_end + 1:underscore].strip() == b"", f"{path}: text between <AppendedData> and '_'")
    block = underscore + 1
    root = ET.fromstring(raw[:start] + b"</VTKFile>")
    expect(root.tag == "VTKFile" and root.get("type") == "PolyData", f"{path}: not a PolyData VTKFile")
    expect(root.get("byte_order") == "LittleEndian", f"{path}: byte_order {root.get('byte_order')}")
    expect(root.get("header_type") == "UInt64", f"{path}: header_type {root.get('header_type')}")
    poly = root.find("PolyData")
    pieces = poly.findall("Piece")
    expect(len(pieces) == 1, f"{path}: {len(pieces)} pieces")
    piece = pieces[0]

    used = []  # (offset, end) of every array in the block

    def decode(element):
        expect(element.get("format") == "appended", f"{path}: array {element.get('Name')} not appended")
        offset = block + int(element.get("offset"))
        (nbytes,) = np.frombuffer(raw[offset:offset + 8], "<u8")
        data = raw[offset + 8:offset + 8 + int(nbytes)]
        expect(len(data) == nbytes, f"{path}: array {element.get('Name')} runs past the end of the file")
        used.append((offset, offset + 8 + int(nbytes)))
        dtype = np.dtype(TYPES[element.get("type")])
        expect(nbytes % dtype.itemsize == 0, f"{path}: array {element.get('Name')}: {nbytes} bytes")
        values = np.frombuffer(data, dtype)
        components = int(element.get("NumberOfComponents", "1"))
        expect(values.size % components == 0, f"{path}: array {element.get('Name')}: not whole tuples")
        if element.get("NumberOfTuples") is not None:
            expect(int(element.get("NumberOfTuples")) * components == values.size,
                   f"{path}: array {element.get('Name')}: NumberOfTuples {element.get('NumberOfTuples')}, "
                   f"{values.size} values")
        return values.reshape(-1, components) if components > 1 else values

    def section(parent, name):
        node = parent.find(name)
        if node is None:
            return {}
        arrays = {}
        for a in node.findall("DataArray"):
            expect(a.get("Name") not in arrays, f"{path}: {name}: array {a.get('Name')} repeated")
            arrays[a.get("Name")] = decode(a)
        return arrays

    out = {"piece": dict(piece.attrib), "FieldData": section(poly, "FieldData"),
           "PointData": section(piece, "PointData"), "CellData": section(piece, "CellData")}
    out["active"] = dict(piece.find("PointData").attrib) if piece.find("PointData") is not None else {}
    points = piece.find("Points").findall("DataArray")
    expect(len(points) == 1, f"{path}: {len(points)} Points arrays")
    out["Points"] = decode(points[0])
    for cells in ("Verts", "Lines", "Strips", "Polys"):
        out[cells] = section(piece, cells)
    n_points = int(piece.get("NumberOfPoints"))
    expect(out["Points"].shape == (n_points, 3), f"{path}: Points shape {out['Points'].shape}, {n_points} points")
    n_cells = 0
    for cells in ("Verts", "Lines", "Strips", "Polys"):
        count = int(piece.get("NumberOf" + cells, "0"))
        n_cells += count
        if count == 0 and not out[cells]:
            continue
        conn, offsets = out[cells]["connectivity"], out[cells]["offsets"]
        expect(len(offsets) == count, f"{path}: {cells}: {len(offsets)} offsets for {count} cells")
        expect(np.all(np.diff(np.concatenate([[0], offsets])) >= 0), f"{path}: {cells}: offsets decrease")
        expect(len(offsets) == 0 or offsets[-1] == len(conn), f"{path}: {cells}: offsets do not end at the "
               "connectivity size")
        expect(np.all((conn >= 0) & (conn < n_points)), f"{path}: {cells}: point index out of range")
    for name, a in out["PointData"].items():
        expect(len(a) == n_points, f"{path}: PointData {name}: {len(a)} tuples for {n_points} points")
    for name, a in out["CellData"].items():
        expect(len(a) == n_cells, f"{path}: CellData {name}: {len(a)} tuples for {n_cells} cells")
    # The arrays tile the block exactly, and the file ends right after it.
    used.sort()
    position = block
    for begin, end in used:
        expect(begin == position, f"{path}: gap or overlap in the appended block at byte {position}")
        position = end
    tail = raw[position:]
    expect(tail.split() == [b"</AppendedData>", b"</VTKFile>"], f"{path}: unexpected bytes after the block: {tail[:80]!r}")
    return out


def same(a, b):
    """Bit-exact equality of dtype and values (so -0.0 and NaN payloads count)."""
    a, b = np.ascontiguousarray(a), np.ascontiguousarray(b)
    return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()


def read_pvd(path):
    root = ET.parse(path).getroot()
    expect(root.get("type") == "Collection", f"{path}: not a Collection")
    return [(float(d.get("timestep")), d.get("file")) for d in root.find("Collection").findall("DataSet")]


def check_run(out, radius):
    vtk = os.path.join(out, "vtk")
    snapshots = np.load(os.path.join(out, "snapshots.npy"))
    bodies = np.load(os.path.join(out, "bodies.npy"))
    hidden = [n for n in os.listdir(vtk) if n.startswith(".")]
    expect(not hidden, f"{vtk}: leftover temporaries {hidden}")
    for kind in ("particles", "bodies"):
        entries = read_pvd(os.path.join(vtk, kind + ".pvd"))
        expect(len(entries) == len(snapshots), f"{kind}.pvd lists {len(entries)} files for {len(snapshots)} snapshots")
        for (t, name), s in zip(entries, snapshots):
            expect(name == f"{kind}_{s['index']:06d}.vtp", f"{kind}.pvd: file {name} for snapshot {s['index']}")
            expect(float(t).hex() == float(s["t"]).hex(), f"{kind}.pvd: time {t!r} for snapshot time {s['t']!r}")
            expect(os.path.isfile(os.path.join(vtk, name)), f"{kind}.pvd lists {name}, which does not exist")
    matched = []
    for s in snapshots:
        index = int(s["index"])
        npy = np.load(os.path.join(out, "snapshots", f"particles_{index:06d}.npy"))
        path = os.path.join(vtk, f"particles_{index:06d}.vtp")
        v = read_vtp(path)
        expect(same(v["FieldData"]["TimeValue"], np.array([s["t"]], "<f8")), f"{path}: TimeValue")
        expect(same(v["FieldData"]["Step"], np.array([s["step"]], "<i8")), f"{path}: Step")
        n = len(npy)
        expect(same(v["Points"][:, 0], npy["x"]) and same(v["Points"][:, 1], npy["y"]), f"{path}: Points x, y")
        expect(same(v["Points"][:, 2], np.zeros(n)), f"{path}: Points z is not 0")
        for name in ("id", "kind", "owner", "rho", "p"):
            expect(same(v["PointData"][name], npy[name]), f"{path}: PointData {name} differs from the .npy")
        vel = v["PointData"]["velocity"]
        expect(vel.shape == (n, 3), f"{path}: velocity shape {vel.shape}")
        expect(same(vel[:, 0], npy["vx"]) and same(vel[:, 1], npy["vy"]) and same(vel[:, 2], np.zeros(n)),
               f"{path}: velocity differs from the .npy vx, vy")
        expect(set(v["PointData"]) == {"id", "kind", "owner", "velocity", "rho", "p"},
               f"{path}: PointData arrays {sorted(v['PointData'])}")
        expect(same(v["Verts"]["connectivity"], np.arange(n, dtype="<i8")) and
               same(v["Verts"]["offsets"], np.arange(1, n + 1, dtype="<i8")), f"{path}: not one vertex per point")
        expect(v["active"].get("Scalars") == "p" and v["active"].get("Vectors") == "velocity", f"{path}: active arrays")

        path = os.path.join(vtk, f"bodies_{index:06d}.vtp")
        b = read_vtp(path)
        expect(same(b["FieldData"]["TimeValue"], np.array([s["t"]], "<f8")), f"{path}: TimeValue")
        rows = bodies[bodies["t"] == s["t"]]
        n_bodies = len(np.unique(bodies["body"]))
        expect(int(b["piece"]["NumberOfLines"]) == n_bodies, f"{path}: {b['piece']['NumberOfLines']} lines")
        conn, offsets = b["Lines"]["connectivity"], b["Lines"]["offsets"]
        begin = 0
        for k in range(n_bodies):
            cell = conn[begin:offsets[k]]
            begin = offsets[k]
            expect(len(cell) > 3 and cell[0] == cell[-1], f"{path}: body {k}: outline not a closed polyline")
            expect(np.all(b["PointData"]["body"][cell] == k), f"{path}: body {k}: point body index")
            c = b["CellData"]["centre"][k]
            vc = b["CellData"]["velocity"][k]
            omega = b["CellData"]["omega"][k]
            r = b["Points"][cell] - c
            if radius is not None:
                dist = np.hypot(r[:, 0], r[:, 1])
                expect(np.max(np.abs(dist - radius)) < 1e-12 * radius + 1e-15,
                       f"{path}: body {k}: outline off the circle by {np.max(np.abs(dist - radius))}")
            expect(np.all(b["Points"][cell][:, 2] == 0), f"{path}: body {k}: z is not 0")
            rigid = np.stack([vc[0] - omega * r[:, 1], vc[1] + omega * r[:, 0], np.zeros(len(r))], axis=1)
            vp = b["PointData"]["velocity"][cell]
            scale = np.max(np.abs(rigid)) + 1e-300
            expect(np.max(np.abs(vp - rigid)) <= 1e-12 * scale, f"{path}: body {k}: point velocity is not V + omega x r")
            row = rows[rows["body"] == k]
            if len(row) == 1:  # a body record at the snapshot's time: every value must be the same
                row = row[0]
                z = np.float64(0)
                for name, expected in (("centre", [row["x"], row["y"], z]), ("velocity", [row["vx"], row["vy"], z]),
                                       ("theta", row["theta"]), ("omega", row["omega"]),
                                       ("force", [row["fx"], row["fy"], z]), ("torque", row["torque"]),
                                       ("contact_force", [row["contact_fx"], row["contact_fy"], z])):
                    expect(same(b["CellData"][name][k], np.array(expected, "<f8")),
                           f"{path}: body {k}: {name} differs from bodies.npy at t = {s['t']}")
                expect(b["CellData"]["body"][k] == k, f"{path}: body index")
                matched.append(index)
    expect(0 in matched and int(snapshots["index"][-1]) in matched,
           f"the first and last snapshots must have a body record at their time (matched {matched})")
    print(f"{out}: {len(snapshots)} particle and body snapshots match the .npy output "
          f"(body rows compared at snapshots {sorted(set(matched))})")


def check_arrays(path, directory):
    v = read_vtp(path)
    expected = {}
    for name in os.listdir(directory):
        if name.endswith(".npy"):
            section, array = name[:-4].split(".", 1)
            expected[(section, array)] = np.load(os.path.join(directory, name))
    found = {("Points", "Points"): v["Points"]}
    for section in ("PointData", "CellData", "FieldData", "Verts", "Lines"):
        for array, values in v[section].items():
            found[(section, array)] = values
    # Empty cell sections are written with empty arrays; they need no expectation file.
    found = {k: a for k, a in found.items() if k in expected or a.size > 0}
    expect(set(found) == set(expected), f"{path}: arrays {sorted(found)}, expected {sorted(expected)}")
    for key, values in expected.items():
        expect(same(found[key], values), f"{path}: {key[0]} {key[1]}: {found[key]!r} != {values!r}")
    print(f"{path}: {len(expected)} arrays equal")


def main():
    if len(sys.argv) >= 3 and sys.argv[1] == "run":
        radius = None
        if len(sys.argv) == 5 and sys.argv[3] == "--radius":
            radius = float(sys.argv[4])
        elif os.path.isfile(os.path.join(sys.argv[2], "run.json")):
            with open(os.path.join(sys.argv[2], "run.json")) as f:
                bodies = json.load(f).get("case", {}).get("bodies", [])
                radius = bodies[0]["shape"].get("radius_m") if bodies else None
        check_run(sys.argv[2], radius)
    elif len(sys.argv) == 4 and sys.argv[1] == "arrays":
        check_arrays(sys.argv[2], sys.argv[3])
    else:
        fail(__doc__)


if __name__ == "__main__":
    main()
