#!/usr/bin/python3
"""Check catacal's exports with a real client: OpenCV's cv2.omnidir (and Kalibr's YAML).

Usage: opencv_check.py OPENCV_YAML KALIBR_YAML POINTS [TOL_PX]

POINTS is a catacal correspondence file whose pixels are catacal's own projections of
the pattern points. The OpenCV YAML is loaded with cv2.FileStorage; the Kalibr YAML with
PyYAML, its intrinsics [xi, fu, fv, pu, pv] turned into the same camera matrix. Both must
reproduce every pixel through cv2.omnidir.projectPoints within TOL_PX (default 1e-6),
with positive focal lengths: the exported pose is that of the mirrored pattern, whose
object points are (X_w, -Y_w, Z_w) (catacal/export.h). Kalibr's camchain conventions are
checked too: the keys Kalibr reads for a camera, intrinsics [xi, fu, fv, pu, pv] with
0 < xi < 1, fu, fv > 0, four radtan coefficients.
Prints the worst differences; exits 0 on success, 1 on a mismatch, 2 on bad input.
"""
import sys

import cv2
import numpy as np
import yaml


def read_points(path):
    pw, px = [], []
    with open(path) as f:
        for line in f:
            line = line.split("#", 1)[0].strip()
            if not line.startswith("point"):
                continue
            v = line.split("=", 1)[1].split()
            if len(v) == 8 and v[7] == "0":
                continue  # a renderer truth file's invisible point
            pw.append([float(x) for x in v[2:5]])
            px.append([float(x) for x in v[5:7]])
    return np.array(pw, dtype=np.float64), np.array(px, dtype=np.float64)


def project(pw, rvec, tvec, K, xi, D):
    img, _ = cv2.omnidir.projectPoints(pw.reshape(-1, 1, 3), rvec, tvec, K, float(xi), D)
    return img.reshape(-1, 2)


def main():
    if len(sys.argv) not in (4, 5):
        print(__doc__)
        return 2
    tol = float(sys.argv[4]) if len(sys.argv) == 5 else 1e-6
    pw, px = read_points(sys.argv[3])
    if len(pw) == 0:
        print("no points in", sys.argv[3])
        return 2
    pw = pw * np.array([1.0, -1.0, 1.0])  # the mirrored pattern

    fs = cv2.FileStorage(sys.argv[1], cv2.FILE_STORAGE_READ)
    if not fs.isOpened():
        print("cv2.FileStorage cannot open", sys.argv[1])
        return 2
    K = fs.getNode("camera_matrix").mat()
    D = fs.getNode("distortion_coefficients").mat()
    xi = fs.getNode("xi").mat()
    rvec = fs.getNode("rvec").mat()
    tvec = fs.getNode("tvec").mat()
    width = int(fs.getNode("image_width").real())
    height = int(fs.getNode("image_height").real())
    fs.release()
    if K is None or D is None or xi is None or rvec is None or tvec is None:
        print("a node is missing from", sys.argv[1])
        return 2
    ocv = project(pw, rvec, tvec, K, xi[0, 0], D)
    worst_ocv = float(np.max(np.abs(ocv - px)))

    with open(sys.argv[2]) as f:
        kal = yaml.safe_load(f)["cam0"]
    if kal["camera_model"] != "omni" or kal["distortion_model"] != "radtan":
        print("unexpected Kalibr models", kal["camera_model"], kal["distortion_model"])
        return 2
    for key in ("camera_model", "intrinsics", "distortion_model", "distortion_coeffs",
                "resolution", "rostopic"):
        if key not in kal:
            print("Kalibr camchain: cam0 has no", key)
            return 1
    if len(kal["intrinsics"]) != 4 + 1 or len(kal["distortion_coeffs"]) != 4:
        print("Kalibr camchain: omni needs 5 intrinsics and radtan 4 coefficients")
        return 1
    k_xi, fu, fv, pu, pv = kal["intrinsics"]
    positive = K[0, 0] > 0 and K[1, 1] > 0 and fu > 0 and fv > 0 and 0 < k_xi < 1
    Kk = np.array([[fu, 0.0, pu], [0.0, fv, pv], [0.0, 0.0, 1.0]])
    Dk = np.array(kal["distortion_coeffs"], dtype=np.float64).reshape(1, 4)
    kalibr = project(pw, rvec, tvec, Kk, k_xi, Dk)
    worst_kalibr = float(np.max(np.abs(kalibr - px)))
    same_size = kal["resolution"] == [width, height]

    print("opencv %s: %d points, worst |cv2.omnidir - catacal| = %.3g px"
          % (cv2.__version__, len(pw), worst_ocv))
    print("kalibr intrinsics through cv2.omnidir: worst %.3g px, resolution %s"
          % (worst_kalibr, "matches" if same_size else "DIFFERS"))
    print("focal lengths: fx %.6g fy %.6g fu %.6g fv %.6g (%s)"
          % (K[0, 0], K[1, 1], fu, fv, "positive" if positive else "NOT POSITIVE"))
    ok = worst_ocv <= tol and worst_kalibr <= tol and same_size and positive
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
