#!/usr/bin/python3
"""Write the corners OCamCalib used for one set (../shared/realdata/ocamcalib_reference/
CalibData_ALL*.json, Urban's extraction) as a catacal corner file (catacal/corners.h).

The output is a conversion of third-party data: write it to a temporary directory, never
into the project (../shared/realdata/README.md).

OCamCalib stores the corners as Xp_abs (rows) and Yp_abs (columns), MATLAB 1-based; a
catacal pixel is (u, v) = (Yp - 1, Xp - 1). A corner stored as (0, 0) is missing. Its corner list runs fastest along the
board's n_sq_y + 1 corners, so corner k is (i, j) = (k mod (n_sq_y + 1), k div (n_sq_y + 1)).

usage: ocam_to_corners.py CALIBDATA.json SET OUT.corners
"""
import json
import sys


def convert(ref_path, set_name, out_path):
    with open(ref_path) as f:
        sets = json.load(f)
    e = [s for s in sets if s["calib_name"] == set_name]
    if len(e) != 1:
        raise SystemExit("%s: no set %r (have %s)" % (ref_path, set_name,
                         ", ".join(s["calib_name"] for s in sets)))
    e = e[0]
    cols, rows = e["n_sq_y"] + 1, e["n_sq_x"] + 1
    width, height = int(e["ocam_model"]["width"][0]), int(e["ocam_model"]["height"][0])
    xs, ys = e["corners_Xp_abs_rows_1based"], e["corners_Yp_abs_cols_1based"]
    lines = ["# corners used by OCamCalib (%s, set %s), converted by %s" %
             (ref_path, set_name, sys.argv[0]),
             "catacal_corners = 1", "board_cols = %d" % cols, "board_rows = %d" % rows,
             "square_mm = %.17g" % e["dX_mm"], "image_width = %d" % width,
             "image_height = %d" % height, "views = %d" % len(xs)]
    for v, (xr, yc) in enumerate(zip(xs, ys)):
        xr, yc = xr or [], yc or []
        if len(xr) not in (0, cols * rows) or len(yc) != len(xr):
            raise SystemExit("%s: view %d has %d corners, expected %d" %
                             (set_name, v, len(xr), cols * rows))
        # a corner OCamCalib did not have is stored as (0, 0): leave it out (KaidanOmni has
        # five views stored with none)
        kept = [(k, row, col) for k, (row, col) in enumerate(zip(xr, yc))
                if row >= 0.5 and col >= 0.5]
        lines.append("view = %s-corners-%d" % (set_name, v))
        lines.append("corners = %d" % len(kept))
        for k, row, col in kept:
            lines.append("corner = %d %d %.17g %.17g" % (k % cols, k // cols, col - 1.0, row - 1.0))
    with open(out_path, "w") as f:
        f.write("\n".join(lines) + "\n")
    return e


if __name__ == "__main__":
    if len(sys.argv) != 4:
        raise SystemExit(__doc__)
    convert(sys.argv[1], sys.argv[2], sys.argv[3])
