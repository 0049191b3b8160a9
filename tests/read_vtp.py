"""An independent reader of ryushi's .pvd/.vtp output (Python's xml, base64 and struct only).

Usage: python3 read_vtp.py RUN_DIR. Parses the .pvd, then its last .vtp frame, and prints one
JSON object: the frame count, the point count, each point-data array's name, type, component
count and tuple count, and the raw 64-bit patterns of the points, velocity and pressure (so a
test can compare them bit for bit), the kind, id and body values (and a solid frame's clamped flags and
displacements).
"""
import base64, glob, json, os, struct, sys
import xml.etree.ElementTree as ET

FORMATS = {"Float64": ("d", 8), "Float32": ("f", 4), "Int64": ("q", 8), "Int32": ("i", 4),
           "UInt8": ("B", 1), "UInt64": ("Q", 8)}


def values(array, header):
    raw = base64.b64decode(array.text.strip())
    (nbytes,) = struct.unpack("<Q" if header == "UInt64" else "<I", raw[:8 if header == "UInt64" else 4])
    body = raw[8 if header == "UInt64" else 4:]
    assert len(body) == nbytes, (array.get("Name"), len(body), nbytes)
    code, size = FORMATS[array.get("type")]
    return list(struct.unpack("<%d%s" % (nbytes // size, code), body)), body


def bits(body):
    return list(struct.unpack("<%dQ" % (len(body) // 8), body))


def main(run_dir):
    (pvd,) = glob.glob(os.path.join(run_dir, "*.pvd"))
    sets = ET.parse(pvd).getroot().find("Collection").findall("DataSet")
    last = os.path.join(run_dir, sets[-1].get("file"))
    root = ET.parse(last).getroot()
    assert root.get("type") == "PolyData"
    header = root.get("header_type")
    piece = root.find("PolyData").find("Piece")
    n = int(piece.get("NumberOfPoints"))
    out = {"frames": len(sets), "points": n, "times": [float(s.get("timestep")) for s in sets],
           "arrays": {}}
    for a in piece.find("PointData").findall("DataArray"):
        v, body = values(a, header)
        comps = int(a.get("NumberOfComponents", "1"))
        out["arrays"][a.get("Name")] = {"type": a.get("type"), "components": comps,
                                        "tuples": len(v) // comps}
        if a.get("Name") in ("velocity", "pressure"):
            out[a.get("Name") + "_bits"] = bits(body)
        if a.get("Name") in ("kind", "id", "body", "material", "clamped", "displacement"):
            out[a.get("Name")] = v
    pts, body = values(piece.find("Points").find("DataArray"), header)
    out["points_bits"] = bits(body)
    conn, _ = values(piece.find("Verts").findall("DataArray")[0], header)
    out["verts"] = len(conn)
    print(json.dumps(out))


main(sys.argv[1])
