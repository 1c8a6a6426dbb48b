#!/usr/bin/python3
"""make check-realdata: catacal-planar beside OpenCV's cv2.omnidir and OCamCalib on the
three OCamCalib sample sets of ../shared/realdata (third-party data, read in place; the
converted corner files go to a temporary directory and are deleted).

Per set and tool: views used, RMS, centre, leave-one-view-out prediction error (calibrate
without a view, fit that view's pose on the other views' intrinsics, take the RMS of its
corners), OCamCalib's own mean error (its JSON; it cannot be rerun), and the angle between
the rays that each pair of tools assigns to the same pixels (every corner pixel of the set).
Each tool has its own camera frame (catacal: Z up to the mirror; omnidir: Mei's sphere,
z towards the camera; OCamCalib: rows, columns), so the rays of two tools are compared after
the orthogonal transform (rotation, or rotation and reflection) that best aligns them
(Kabsch); what remains is the difference in the rays' angles, which no choice of frame hides.

usage: compare.py --realdata DIR --build DIR [--json OUT] [--sets VMRImage,...]
"""
import argparse
import ctypes
import json
import os
import subprocess
import sys
import tempfile

SETS = [("VMRImage", "ocamcalib_vmr"), ("KaidanOmni", "ocamcalib_kaidan"),
        ("MiniOmni", "ocamcalib_miniomni")]
REFERENCE = "ocamcalib_reference/CalibData_ALL2.json"  # OCamCalib + sub-pixel corners


def skip(msg):
    print("check-realdata: SKIP: " + msg)
    sys.exit(0)


try:
    import numpy as np
    import cv2
    if not hasattr(cv2, "omnidir"):
        raise ImportError("cv2 has no omnidir (opencv-contrib)")
except ImportError as e:  # a machine without OpenCV: nothing to compare with
    skip("no numpy/OpenCV for %s (%s)" % (sys.executable, e))

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import ocam_to_corners  # noqa: E402


# ---- corner files -----------------------------------------------------------------------

def read_corners(path):
    views, cur, hdr = [], None, {}
    for line in open(path):
        line = line.split("#")[0].strip()
        if not line:
            continue
        k, v = [x.strip() for x in line.split("=", 1)]
        if k == "view":
            cur = []
            views.append((v, cur))
        elif k == "corner":
            f = v.split()
            cur.append((int(f[0]), int(f[1]), float(f[2]), float(f[3])))
        else:
            hdr[k] = v
    return views, float(hdr["square_mm"]), int(hdr["image_width"]), int(hdr["image_height"])


# ---- cv2.omnidir -----------------------------------------------------------------------

CRIT = (cv2.TERM_CRITERIA_COUNT + cv2.TERM_CRITERIA_EPS, 300, 1e-10)


def om_calibrate(obj, img, size):
    rms, K, xi, D, rv, tv, idx = cv2.omnidir.calibrate(obj, img, size, None, None, None, 0,
                                                       CRIT)
    used = [] if idx is None else sorted(int(i) for i in np.array(idx).ravel())
    return rms, K, float(np.array(xi).ravel()[0]), np.array(D).ravel(), used


def om_lift(uv, K, xi, D):
    """Unit rays (Mei frame) of pixels: undistort (radtan, fixed point), then the sphere."""
    fx, s, cx, fy, cy = K[0, 0], K[0, 1], K[0, 2], K[1, 1], K[1, 2]
    y = (uv[:, 1] - cy) / fy
    x = (uv[:, 0] - cx - s * y) / fx
    k1, k2, p1, p2 = D
    xu, yu = x.copy(), y.copy()
    for _ in range(50):
        r2 = xu * xu + yu * yu
        rad = 1 + k1 * r2 + k2 * r2 * r2
        dx = 2 * p1 * xu * yu + p2 * (r2 + 2 * xu * xu)
        dy = p1 * (r2 + 2 * yu * yu) + 2 * p2 * xu * yu
        xu, yu = (x - dx) / rad, (y - dy) / rad
    r2 = xu * xu + yu * yu
    disc = 1 + (1 - xi * xi) * r2
    eta = (xi + np.sqrt(np.maximum(disc, 0))) / (1 + r2)
    rays = np.stack([eta * xu, eta * yu, eta - xi], 1)
    ok = disc > 0
    return rays / np.linalg.norm(rays, axis=1, keepdims=True), ok


def rays_homography_pose(rays, pb):
    """Pose (R, t) with rays ~ R pb + t for board points pb (z = 0): DLT on d x (H p) = 0."""
    c = pb[:, :2].mean(0)
    sc = np.mean(np.linalg.norm(pb[:, :2] - c, axis=1))
    p = np.column_stack([(pb[:, :2] - c) / sc, np.ones(len(pb))])
    rows = []
    for d, q in zip(rays, p):
        for a in range(3):
            a1, a2 = (a + 1) % 3, (a + 2) % 3
            row = np.zeros(9)
            row[a2 * 3:a2 * 3 + 3] = d[a1] * q
            row[a1 * 3:a1 * 3 + 3] = -d[a2] * q
            rows.append(row)
    _, _, vt = np.linalg.svd(np.array(rows))
    hn = vt[-1].reshape(3, 3)
    T = np.array([[1 / sc, 0, -c[0] / sc], [0, 1 / sc, -c[1] / sc], [0, 0, 1]])
    h = hn @ T
    q = (h @ np.column_stack([pb[:, :2], np.ones(len(pb))]).T).T
    if np.sum(np.sign(np.sum(q * rays, 1))) < 0:
        h = -h
    lam = 2 / (np.linalg.norm(h[:, 0]) + np.linalg.norm(h[:, 1]))
    r1, r2, t = lam * h[:, 0], lam * h[:, 1], lam * h[:, 2]
    u, _, vt = np.linalg.svd(np.column_stack([r1, r2, np.cross(r1, r2)]))
    R = u @ vt
    if np.linalg.det(R) < 0:
        R = u @ np.diag([1, 1, -1]) @ vt
    return R, t


def om_fit_pose(obj, img, K, xi, D):
    """A view's pose on fixed omnidir intrinsics (rays' homography, then Gauss-Newton /
    Levenberg-Marquardt with a numerical Jacobian through cv2.omnidir.projectPoints).
    Returns the RMS of its corners, px."""
    uv = img.reshape(-1, 2)
    pb = obj.reshape(-1, 3)
    rays, ok = om_lift(uv, K, xi, D)
    if ok.sum() < 4:
        return None
    R, t = rays_homography_pose(rays[ok], pb[ok])
    x = np.concatenate([cv2.Rodrigues(R)[0].ravel(), t])
    Kd, Dd = K.astype(np.float64), D.reshape(1, 4).astype(np.float64)

    def res(xv):
        pr, _ = cv2.omnidir.projectPoints(obj, xv[:3].reshape(3, 1), xv[3:].reshape(3, 1),
                                          Kd, xi, Dd)
        return (uv - pr.reshape(-1, 2)).ravel()

    lam, e = 1e-3, res(x)
    cost = e @ e
    for _ in range(100):
        J = np.empty((e.size, 6))
        for j in range(6):
            h = 1e-7 * max(1.0, abs(x[j]))
            xp, xm = x.copy(), x.copy()
            xp[j] += h
            xm[j] -= h
            J[:, j] = -(res(xp) - res(xm)) / (2 * h)
        A, g = J.T @ J, J.T @ e
        improved = False
        for _ in range(20):
            step = np.linalg.solve(A + lam * np.diag(np.diag(A)), g)
            xn = x + step
            en = res(xn)
            if np.all(np.isfinite(en)) and en @ en <= cost:
                rel = (cost - en @ en) / max(cost, 1e-300)
                x, e, cost, lam = xn, en, en @ en, max(lam * 0.1, 1e-12)
                improved = True
                break
            lam *= 10
        if not improved or rel < 1e-14:
            break
    return float(np.sqrt(cost / len(uv)))


# ---- OCamCalib's Taylor model -----------------------------------------------------------

def ocam_rays(uv, om):
    """cam2world of OCamCalib: m = (row, col) 1-based, m' = A^-1 (m - centre), ray =
    (m'_1, m'_2, ss(|m'|)); ALL1 and ALL2 store xc as the row centre."""
    ss = np.array(om["ss"], float)
    xc, yc = om["xc"][0], om["yc"][0]
    A = np.array([[om["c"][0], om["d"][0]], [om["e"][0], 1.0]])
    m = np.column_stack([uv[:, 1] + 1 - xc, uv[:, 0] + 1 - yc])
    mp = np.linalg.solve(A, m.T).T
    rho = np.linalg.norm(mp, axis=1)
    z = np.polyval(ss[::-1], rho)
    rays = np.column_stack([mp, z])
    return rays / np.linalg.norm(rays, axis=1, keepdims=True)


# ---- catacal, through the shared library ------------------------------------------------

class Model(ctypes.Structure):
    _fields_ = [(n, ctypes.c_double) for n in
                ("u0", "v0", "k", "alpha", "dx", "dy", "dz", "psi", "aspect", "tilt_x",
                 "tilt_y")] + [("lens", ctypes.c_double * 4)]


def catacal_rays(lib, uv, mj):
    m = Model()
    m.u0, m.v0, m.k, m.alpha = mj["u0_px"], mj["v0_px"], mj["k"], mj["alpha_px"]
    m.aspect = mj["aspect"]
    for i in range(4):
        m.lens[i] = mj["lens"][i]
    out, ok = np.zeros((len(uv), 3)), np.zeros(len(uv), bool)
    ray = (ctypes.c_double * 3)()
    for i, (u, v) in enumerate(uv):
        rc = lib.catacal_model_backproject(ctypes.byref(m), ctypes.c_double(u),
                                           ctypes.c_double(v), ray)
        if rc == 0:
            out[i] = ray[:]
            ok[i] = True
    return out, ok


def aligned_angles(a, b):
    """Angles (deg) between rays b and Q a, Q the orthogonal matrix that best aligns them."""
    u, _, vt = np.linalg.svd(b.T @ a)
    q = u @ vt
    c = np.clip(np.sum((a @ q.T) * b, 1), -1, 1)
    return np.degrees(np.arccos(c))


def run_omnidir(views, sq, W, H):
    """cv2.omnidir on the views with corners: the fit, its leave-one-view-out."""
    nonempty = [i for i, (_, c) in enumerate(views) if c]
    obj = [np.array([[[i * sq, jj * sq, 0.0]] for i, jj, _, _ in views[v][1]])
           for v in nonempty]
    img = [np.array([[[u, vv]] for _, _, u, vv in views[v][1]]) for v in nonempty]
    rms, K, xi, D, used = om_calibrate(obj, img, (W, H))
    lovo = []
    for k in range(len(obj)):
        o2 = [x for i, x in enumerate(obj) if i != k]
        i2 = [x for i, x in enumerate(img) if i != k]
        try:
            _, K2, xi2, D2, _ = om_calibrate(o2, i2, (W, H))
            lovo.append(om_fit_pose(obj[k], img[k], K2, xi2, D2))
        except cv2.error:
            lovo.append(None)
    return {"views_used": len(used), "rms_px": float(rms),
            "centre": [float(K[0, 2]), float(K[1, 2])], "xi": xi,
            "gamma": float(K[0, 0]), "aspect": float(K[1, 1] / K[0, 0]),
            "skew": float(K[0, 1]), "D": [float(d) for d in D],
            "lovo": summary(lovo), "lovo_failed": sum(1 for x in lovo if x is None),
            "_lift": (K, xi, D)}


def catacal_entry(j):
    return {"views_used": j["fit"]["views_used"], "rms_px": j["fit"]["rms_px"],
            "centre": [j["model"]["u0_px"], j["model"]["v0_px"]],
            "xi": j["model"]["xi"], "gamma": j["model"]["gamma_px"],
            "aspect": j["model"]["aspect"], "lens_model": j["model"]["lens"],
            "sd_centre": [j["sd"]["u0_px"], j["sd"]["v0_px"]],
            "lovo": summary([v.get("lovo_px") for v in j["views"]]),
            "model": j["model"]}


# the images of each set and the board as catacal-corners takes it (cols x rows as the
# corner file of ocam_to_corners has them)
IMAGES = {"VMRImage": ("VMRImage%d.jpg", range(0, 10), "7x6"),
          "KaidanOmni": ("KaidanOmni%d.jpg", range(1, 18), "11x7"),
          "MiniOmni": ("MiniOmni%d.jpg", range(1, 16), "11x7")}


def run_catacal(tool, corners, extra):
    out = subprocess.run([tool, "--lovo", "--json", "-"] + extra + [corners],
                         capture_output=True, text=True)
    if out.returncode != 0:
        return {"error": (out.stderr or out.stdout).strip()}
    return json.loads(out.stdout)


def summary(xs):
    xs = [x for x in xs if x is not None and x >= 0]
    if not xs:
        return None
    a = np.array(xs)
    return {"median": float(np.median(a)), "rms": float(np.sqrt(np.mean(a * a))),
            "max": float(a.max()), "folds": len(xs)}


def fmt(x, f="%.3f"):
    return "—" if x is None else f % x


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--realdata", required=True)
    ap.add_argument("--build", required=True)
    ap.add_argument("--json")
    ap.add_argument("--sets", default=",".join(s for s, _ in SETS))
    args = ap.parse_args()
    ref_path = os.path.join(args.realdata, REFERENCE)
    if not os.path.isfile(ref_path):
        skip("no %s (the real data sets live outside the project)" % ref_path)
    tool = os.path.join(args.build, "bin", "catacal-planar")
    lib = ctypes.CDLL(os.path.join(args.build, "libcatacal.so"))
    lib.catacal_model_backproject.restype = ctypes.c_int
    # catacal's default (aspect, k1, k2), with p1, p2 as omnidir fits them by default, and
    # the pure hyperbola
    configs = [("catacal", []), ("catacal-tangential", ["--tangential"]),
               ("catacal-nolens", ["--no-radial"])]
    results = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name, folder in SETS:
            if name not in args.sets.split(","):
                continue
            corners = os.path.join(tmp, name + ".corners")
            e = ocam_to_corners.convert(ref_path, name, corners)
            views, sq, W, H = read_corners(corners)
            nonempty = [i for i, (_, c) in enumerate(views) if c]
            R = {"source": os.path.join(folder, "SOURCES.md"), "views_with_corners":
                 len(nonempty), "tools": {}}
            # catacal
            for cname, extra in configs:
                j = run_catacal(tool, corners, extra)
                if "error" in j:
                    R["tools"][cname] = {"error": j["error"]}
                    continue
                R["tools"][cname] = catacal_entry(j)
            R["tools"]["omnidir"] = run_omnidir(views, sq, W, H)
            # the same two on catacal's own corner finder's corners, where it is built
            finder = os.path.join(args.build, "bin", "catacal-corners")
            if os.path.exists(finder) and name in IMAGES:
                pat, idx, board = IMAGES[name]
                own = os.path.join(tmp, name + "-own.corners")
                imgs = [os.path.join(args.realdata, folder, pat % i) for i in idx]
                out = subprocess.run([finder, "--board", board, "--square", "%g" % sq, "-q",
                                      "-o", own] + imgs, capture_output=True, text=True)
                if out.returncode == 0:
                    ov, osq, oW, oH = read_corners(own)
                    R["own_corner_views"] = "%d of %d images" % (
                        sum(1 for _, c in ov if c), len(ov))
                    j = run_catacal(tool, own, ["--tangential"])
                    R["tools"]["catacal-tangential, own corners"] = (
                        {"error": j["error"]} if "error" in j else catacal_entry(j))
                    R["tools"]["omnidir, own corners"] = run_omnidir(ov, osq, oW, oH)
                else:
                    R["own_corner_views"] = "catacal-corners failed: " + out.stderr.strip()
            om = e["ocam_model"]
            R["tools"]["ocamcalib"] = {
                "views_used": len(e["errMean_per_image_px"]),
                "mean_error_px": float(np.mean(e["errMean_per_image_px"])),
                "centre": [om["yc"][0] - 1.0, om["xc"][0] - 1.0]}
            # rays at every corner pixel
            uv = np.array([(u, vv) for v in nonempty for _, _, u, vv in views[v][1]])
            rays = {"ocamcalib": (ocam_rays(uv, om), np.ones(len(uv), bool))}
            for tname, t in R["tools"].items():
                if "model" in t:
                    rays[tname] = catacal_rays(lib, uv, t.pop("model"))
                elif "_lift" in t:
                    rays[tname] = om_lift(uv, *t.pop("_lift"))
            names = list(rays)
            R["ray_angles_deg"] = {}
            for a in range(len(names)):
                for b in range(a + 1, len(names)):
                    ra, oka = rays[names[a]]
                    rb, okb = rays[names[b]]
                    ok = oka & okb
                    ang = aligned_angles(ra[ok], rb[ok])
                    R["ray_angles_deg"]["%s / %s" % (names[a], names[b])] = {
                        "median": float(np.median(ang)), "max": float(ang.max()),
                        "pixels": int(ok.sum())}
            results[name] = R
    # tables
    for name, R in results.items():
        print("\n### %s (%d views with corners; OCamCalib sample set, %s)\n" %
              (name, R["views_with_corners"], R["source"]))
        if "own_corner_views" in R:
            print("catacal-corners found the whole board in %s.\n" % R["own_corner_views"])
        print("| tool | views used | RMS px | centre (u, v) px | xi | LOVO median px | "
              "LOVO RMS px | LOVO worst px |")
        print("|---|---|---|---|---|---|---|---|")
        for t, r in R["tools"].items():
            if "error" in r:
                print("| %s | failed: %s |||||||" % (t, r["error"][:80]))
                continue
            lv = r.get("lovo")
            rms = r.get("rms_px")
            rms_s = fmt(rms) if rms is not None else "%s (mean error)" % fmt(r["mean_error_px"])
            print("| %s | %d | %s | (%.2f, %.2f) | %s | %s | %s | %s |" % (
                t, r["views_used"], rms_s, r["centre"][0], r["centre"][1],
                fmt(r.get("xi"), "%.4f"), fmt(lv and lv["median"]), fmt(lv and lv["rms"]),
                fmt(lv and lv["max"])))
        print("\n| rays of | median angle deg | worst deg | pixels |\n|---|---|---|---|")
        for pair, a in R["ray_angles_deg"].items():
            print("| %s | %.3f | %.3f | %d |" % (pair, a["median"], a["max"], a["pixels"]))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=1)
    print("\ncheck-realdata: done (%d sets)" % len(results))


if __name__ == "__main__":
    main()
