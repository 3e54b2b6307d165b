#!/usr/bin/python3
"""Ground truth for frames rendered by FlightGear (docs/detector.md, "An independent
image source: FlightGear"); driven by scripts/flightgear_approach.sh.

Subcommands:
  runway  --apt apt.dat.gz --airport ICAO --runway DES --out runway.json
          the runway's two ends from FlightGear's apt.dat (row code 100)
  plan    --runway runway.json --frames N --from-m D0 --to-m D1 --glide-deg G --aim-m A
          --hfov-deg F --out plan.csv: camera poses on the centreline and glide path
  measure --runway runway.json --port P --display :N --out runway_measured.json
          the rendered ground's height over both ends (FlightGear's /position/ground-elev-m)
  drive   --plan plan.csv --port P --display :N --out DIR [--settle-s S --max-wait-s S]
          places FlightGear's camera per frame (props telnet), waits for a stable image,
          grabs the X display (xwd) into DIR/images/NNNNNN.png, writes DIR/poses.csv
  label   --runway runway.json --out DIR [--width W --height H]
          projects the four threshold corners into each frame (pinhole matching FlightGear's
          view): DIR/labelme/NNNNNN.json, DIR/truth.csv, DIR/camera.yaml, DIR/overlay/
  score   --out DIR: figures of DIR/eval (eval-detector --images) by corner range
  sheet   --out DIR --frames a,b,c,d --file F: a contact sheet with the labels drawn

Frames and conventions: WGS-84 geodetic positions (NIMA TR8350.2: a = 6378137 m,
f = 1/298.257223563), local NED, Euler angles heading-pitch-roll (z-y-x) from NED to the
body axes (x forward, y right, z down), as FlightGear's /orientation/* properties are
defined (FlightGear "getstart" manual, property tree; SimGear SGQuat::fromYawPitchRoll).
Pixels: u right, v down, the top-left pixel's centre is (0, 0) (docs/formats.md); LabelMe
points are written from the top-left pixel's corner (x = u + 0.5).
Needs numpy and OpenCV for python3 (Debian python3-numpy, python3-opencv).
"""
import argparse
import csv
import gzip
import json
import math
import os
import socket
import struct
import subprocess
import sys
import time

import numpy as np

A_WGS84 = 6378137.0
F_WGS84 = 1.0 / 298.257223563
E2_WGS84 = F_WGS84 * (2.0 - F_WGS84)
FT = 0.3048  # international foot, m
CORNERS = ["near_left", "near_right", "far_left", "far_right"]


# ---------------------------------------------------------------- WGS-84 geometry
def geodetic_to_ecef(lat_deg, lon_deg, h_m):
    lat, lon = math.radians(lat_deg), math.radians(lon_deg)
    n = A_WGS84 / math.sqrt(1.0 - E2_WGS84 * math.sin(lat) ** 2)
    return np.array([(n + h_m) * math.cos(lat) * math.cos(lon),
                     (n + h_m) * math.cos(lat) * math.sin(lon),
                     (n * (1.0 - E2_WGS84) + h_m) * math.sin(lat)])


def ecef_to_geodetic(p):
    """Iterated latitude (Heiskanen and Moritz); converges to < 1e-12 rad in a few steps."""
    x, y, z = p
    lon = math.atan2(y, x)
    r = math.hypot(x, y)
    lat = math.atan2(z, r * (1.0 - E2_WGS84))
    h = 0.0
    for _ in range(10):
        n = A_WGS84 / math.sqrt(1.0 - E2_WGS84 * math.sin(lat) ** 2)
        h = r / math.cos(lat) - n
        lat = math.atan2(z, r * (1.0 - E2_WGS84 * n / (n + h)))
    return math.degrees(lat), math.degrees(lon), h


def C_e2n(lat_deg, lon_deg):
    """Rotation from ECEF to the local NED frame at (lat, lon)."""
    lat, lon = math.radians(lat_deg), math.radians(lon_deg)
    sl, cl, so, co = math.sin(lat), math.cos(lat), math.sin(lon), math.cos(lon)
    return np.array([[-sl * co, -sl * so, cl], [-so, co, 0.0], [-cl * co, -cl * so, -sl]])


def C_n2b(heading_deg, pitch_deg, roll_deg):
    """NED to body (x forward, y right, z down): R_x(roll) R_y(pitch) R_z(heading)."""
    y, p, r = (math.radians(a) for a in (heading_deg, pitch_deg, roll_deg))
    rz = np.array([[math.cos(y), math.sin(y), 0], [-math.sin(y), math.cos(y), 0], [0, 0, 1]])
    ry = np.array([[math.cos(p), 0, -math.sin(p)], [0, 1, 0], [math.sin(p), 0, math.cos(p)]])
    rx = np.array([[1, 0, 0], [0, math.cos(r), math.sin(r)], [0, -math.sin(r), math.cos(r)]])
    return rx @ ry @ rz


def focal_px(width_px, hfov_deg):
    """OpenGL's frustum spans the whole viewport: half the width at tan(hfov / 2)."""
    return 0.5 * width_px / math.tan(math.radians(hfov_deg) / 2.0)


# ---------------------------------------------------------------- runway
def cmd_runway(a):
    """apt.dat 1000+ row code 100 (X-Plane apt.dat 1000 specification): width (m),
    surface, shoulder, smoothness, centre-line lights, edge lights, signs, then per end:
    designator, lat, lon, displaced threshold (m), overrun/blast pad (m), markings,
    approach lights, touchdown lights, REIL."""
    current = None
    with gzip.open(a.apt, "rt", encoding="latin-1") as f:
        for line in f:
            parts = line.split()
            if not parts:
                continue
            if parts[0] in ("1", "16", "17"):
                current = parts[4] if len(parts) > 4 else None
                continue
            if current != a.airport or parts[0] != "100":
                continue
            ends = [parts[8:17], parts[17:26]]
            for i, e in enumerate(ends):
                if e[0] != a.runway:
                    continue
                other = ends[1 - i]
                rw = {"airport": a.airport, "width_m": float(parts[1]),
                      "landing": {"designator": e[0], "lat_deg": float(e[1]), "lon_deg": float(e[2]),
                                  "displaced_m": float(e[3]), "overrun_m": float(e[4])},
                      "far": {"designator": other[0], "lat_deg": float(other[1]), "lon_deg": float(other[2]),
                              "displaced_m": float(other[3]), "overrun_m": float(other[4])}}
                with open(a.out, "w") as o:
                    json.dump(rw, o, indent=1)
                print(json.dumps(rw))
                return 0
    sys.exit(f"flightgear_truth.py runway: no runway {a.runway} at {a.airport} in {a.apt}")


def runway_geometry(rw):
    """ECEF of the landing threshold T1, the far end T2 and the four corners, and the
    unit direction of the runway in T1's NED frame. The corners are the edge points at each
    end: the end point +- half the width along the horizontal perpendicular."""
    l, f = rw["landing"], rw["far"]
    h1, h2 = l.get("elevation_m", 0.0), f.get("elevation_m", 0.0)
    t1 = geodetic_to_ecef(l["lat_deg"], l["lon_deg"], h1)
    t2 = geodetic_to_ecef(f["lat_deg"], f["lon_deg"], h2)
    C = C_e2n(l["lat_deg"], l["lon_deg"])
    d_n = C @ (t2 - t1)
    d_n[2] = 0.0
    length = np.linalg.norm(d_n)
    d_n /= length
    left_n = np.array([d_n[1], -d_n[0], 0.0])  # north-east-down: left of the direction of travel
    half = 0.5 * rw["width_m"]
    corners = {}
    for name, base, h in (("near", t1, h1), ("far", t2, h2)):
        for side, s in (("left", 1.0), ("right", -1.0)):
            p = base + C.T @ (s * half * left_n)
            lat, lon, _ = ecef_to_geodetic(p)
            corners[f"{name}_{side}"] = geodetic_to_ecef(lat, lon, h)  # on the end's elevation
    return t1, t2, C, d_n, length, corners


# ---------------------------------------------------------------- plan
def cmd_plan(a):
    rw = json.load(open(a.runway))
    t1, _, C, d_n, length, _ = runway_geometry(rw)
    aim_e = t1 + C.T @ (a.aim_m * d_n)
    rows = []
    for k in range(a.frames):
        s = 0.0 if a.frames == 1 else k / (a.frames - 1)
        dist = a.from_m * (a.to_m / a.from_m) ** s  # geometric spacing: more frames near in
        height = (dist + a.aim_m) * math.tan(math.radians(a.glide_deg))
        p_e = t1 + C.T @ np.array([-dist * d_n[0], -dist * d_n[1], -height])
        lat, lon, h = ecef_to_geodetic(p_e)
        v = C_e2n(lat, lon) @ (aim_e - p_e)
        heading = math.degrees(math.atan2(v[1], v[0])) % 360.0
        pitch = math.degrees(math.atan2(-v[2], math.hypot(v[0], v[1])))
        rows.append([k, f"{lat:.9f}", f"{lon:.9f}", f"{h / FT:.3f}", f"{heading:.4f}", f"{pitch:.4f}", "0",
                     f"{a.hfov_deg:.3f}", f"{dist:.1f}"])
    with open(a.out, "w", newline="") as o:
        w = csv.writer(o)
        w.writerow(["frame", "lat_deg", "lon_deg", "alt_ft", "heading_deg", "pitch_deg", "roll_deg", "hfov_deg",
                    "distance_to_threshold_m"])
        w.writerows(rows)
    print(f"plan: {len(rows)} frames from {a.from_m:.0f} m to {a.to_m:.0f} m, runway {length:.0f} m long")
    return 0


# ---------------------------------------------------------------- drive FlightGear
class Props:
    """FlightGear's property server (--props=PORT; FlightGear README.Protocol / docs-mini
    "Telnet usage"): in "data" mode 'get P' answers the value alone, 'set P V' nothing."""

    def __init__(self, port, timeout_s=120.0):
        self.sock = socket.create_connection(("127.0.0.1", port), timeout=timeout_s)
        self.file = self.sock.makefile("rwb", buffering=0)
        self.file.write(b"data\r\n")

    def set(self, path, value):
        self.file.write(f"set {path} {value}\r\n".encode())

    def get(self, path):
        self.file.write(f"get {path}\r\n".encode())
        return self.file.readline().decode().strip()


def grab(display):
    """The X root window (xwd, ZPixmap, 32 bits per pixel, X11 XWDFileHeader) as BGR."""
    data = subprocess.run(["xwd", "-root", "-silent", "-display", display], check=True,
                          capture_output=True).stdout
    h = struct.unpack(">25I", data[:100])
    header, width, height, bpp, bpl, ncolors, byte_order = h[0], h[4], h[5], h[11], h[12], h[19], h[7]
    if bpp != 32:
        raise RuntimeError(f"xwd: {bpp} bits per pixel, expected 32 (Xvfb -screen 0 WxHx24)")
    pix = np.frombuffer(data, np.uint8, count=bpl * height, offset=header + 12 * ncolors)
    pix = pix.reshape(height, bpl)[:, : width * 4].reshape(height, width, 4)
    return np.ascontiguousarray(pix[:, :, :3] if byte_order == 0 else pix[:, :, 3:0:-1])


def place(props, p):
    props.set("/sim/current-view/field-of-view", p["hfov_deg"])
    props.set("/position/latitude-deg", p["lat_deg"])
    props.set("/position/longitude-deg", p["lon_deg"])
    props.set("/position/altitude-ft", p["alt_ft"])
    props.set("/orientation/heading-deg", p["heading_deg"])
    props.set("/orientation/pitch-deg", p["pitch_deg"])
    props.set("/orientation/roll-deg", p["roll_deg"])


def wait_stable(a, t0, last):
    """A frozen scene is static once its tiles are in: wait for an image that differs from
    the last frame's (FlightGear has drawn the new pose: while it loads tiles it may draw
    nothing for a while), then for two equal grabs."""
    def changed(x, y):  # fraction of pixels that changed by more than 8 DN in some channel
        return float((np.abs(x.astype(np.int16) - y).max(axis=2) > 8).mean())

    time.sleep(a.settle_s)
    previous = None
    while True:
        image = grab(a.display)
        moved = last is None or changed(image, last) > 0.01
        # a flashing light (approach strobes, beacons) changes a few hundred pixels: allow 0.2 %
        if moved and previous is not None and changed(image, previous) < 0.002:
            return image
        if time.time() - t0 > a.max_wait_s:
            print(f"image still changing after {a.max_wait_s:.0f} s, kept", file=sys.stderr)
            return image
        previous = image.astype(np.int16)
        time.sleep(a.poll_s)


def setup(port):
    """The property server, the sim frozen, the eye at the aircraft's reference point
    looking along its body x axis (no view offsets), the aircraft not drawn."""
    props = Props(port)
    for path, value in (("/sim/freeze/master", "true"), ("/sim/freeze/clock", "true"),
                        ("/sim/rendering/draw-mask/aircraft", "false"), ("/sim/current-view/view-number", "0"),
                        ("/sim/current-view/x-offset-m", "0"), ("/sim/current-view/y-offset-m", "0"),
                        ("/sim/current-view/z-offset-m", "0"), ("/sim/current-view/heading-offset-deg", "0"),
                        ("/sim/current-view/goal-heading-offset-deg", "0"), ("/sim/current-view/pitch-offset-deg", "0"),
                        ("/sim/current-view/goal-pitch-offset-deg", "0"), ("/sim/current-view/roll-offset-deg", "0"),
                        ("/sim/current-view/goal-roll-offset-deg", "0"), ("/sim/menubar/visibility", "false")):
        props.set(path, value)
    return props


def cmd_measure(a):
    """The rendered ground's height at each end, read where FlightGear draws it."""
    props = setup(a.port)
    rw = json.load(open(a.runway))
    image = grab(a.display)
    for k in ("landing", "far"):
        place(props, {"lat_deg": rw[k]["lat_deg"], "lon_deg": rw[k]["lon_deg"], "alt_ft": 300.0, "heading_deg": 0.0,
                      "pitch_deg": -90.0, "roll_deg": 0.0, "hfov_deg": 45.0})
        image = wait_stable(a, time.time(), image)
        rw[k]["elevation_m"] = float(props.get("/position/ground-elev-m"))
        rw[k]["elevation_source"] = "FlightGear /position/ground-elev-m, 300 ft above the end"
    with open(a.out, "w") as o:
        json.dump(rw, o, indent=1)
    print(f"measure: ends at {rw['landing']['elevation_m']:.2f} m and {rw['far']['elevation_m']:.2f} m", file=sys.stderr)
    return 0


def cmd_drive(a):
    import cv2

    os.makedirs(os.path.join(a.out, "images"), exist_ok=True)
    plan = list(csv.DictReader(open(a.plan)))
    props = setup(a.port)
    # what the display shows now (the measurement's view straight down, say): the first
    # frame must differ from it too, or it could be grabbed before FlightGear has moved
    image = grab(a.display)
    rows = []
    for p in plan:
        t0 = time.time()
        place(props, p)
        image = wait_stable(a, t0, image)
        got = {k: props.get(path) for k, path in (
            ("lat_deg", "/position/latitude-deg"), ("lon_deg", "/position/longitude-deg"),
            ("alt_ft", "/position/altitude-ft"), ("heading_deg", "/orientation/heading-deg"),
            ("pitch_deg", "/orientation/pitch-deg"), ("roll_deg", "/orientation/roll-deg"),
            ("hfov_deg", "/sim/current-view/field-of-view"), ("ground_elev_m", "/position/ground-elev-m"))}
        name = f"{int(p['frame']):06d}.png"
        cv2.imwrite(os.path.join(a.out, "images", name), image)
        elapsed = time.time() - t0
        rows.append([p["frame"], got["lat_deg"], got["lon_deg"], got["alt_ft"], got["heading_deg"], got["pitch_deg"],
                     got["roll_deg"], got["hfov_deg"], p["distance_to_threshold_m"], got["ground_elev_m"],
                     f"{elapsed:.1f}"])
        print(f"frame {p['frame']}: {float(p['distance_to_threshold_m']):.0f} m, {elapsed:.1f} s", file=sys.stderr)
    with open(os.path.join(a.out, "poses.csv"), "w", newline="") as o:
        w = csv.writer(o)
        w.writerow(["frame", "lat_deg", "lon_deg", "alt_ft", "heading_deg", "pitch_deg", "roll_deg", "hfov_deg",
                    "distance_to_threshold_m", "ground_elev_m", "capture_s"])
        w.writerows(rows)
    return 0


# ---------------------------------------------------------------- labels
def project(pose, corners, width, height):
    """Pinhole projection of ECEF points for one FlightGear pose; square pixels, the
    principal point at the image centre ((W - 1) / 2, (H - 1) / 2 in pixel-centre
    coordinates), focal length from the horizontal field of view."""
    lat, lon = float(pose["lat_deg"]), float(pose["lon_deg"])
    eye = geodetic_to_ecef(lat, lon, float(pose["alt_ft"]) * FT)
    C = C_n2b(float(pose["heading_deg"]), float(pose["pitch_deg"]), float(pose["roll_deg"])) @ C_e2n(lat, lon)
    f = focal_px(width, float(pose["hfov_deg"]))
    out = {}
    for name, p in corners.items():
        b = C @ (p - eye)  # body: x forward, y right, z down = camera z, x, y
        rng = float(np.linalg.norm(p - eye))
        if b[0] <= 0.0:
            out[name] = (math.nan, math.nan, rng, False)
            continue
        u = (width - 1) / 2.0 + f * b[1] / b[0]
        v = (height - 1) / 2.0 + f * b[2] / b[0]
        inside = -0.5 <= u <= width - 0.5 and -0.5 <= v <= height - 0.5
        out[name] = (u, v, rng, inside)
    return out


def cmd_label(a):
    rw = json.load(open(a.runway))
    _, _, _, _, _, corners = runway_geometry(rw)
    poses = list(csv.DictReader(open(os.path.join(a.out, "poses.csv"))))
    for d in ("labelme", "overlay"):
        os.makedirs(os.path.join(a.out, d), exist_ok=True)
    truth_rows, kept = [], 0
    hfov = float(poses[0]["hfov_deg"]) if poses else 45.0
    for pose in poses:
        name = f"{int(pose['frame']):06d}"
        uv = project(pose, corners, a.width, a.height)
        for c in CORNERS:
            u, v, rng, inside = uv[c]
            truth_rows.append([pose["frame"], c, f"{u:.3f}", f"{v:.3f}", int(inside), f"{rng:.1f}"])
        visible = sum(1 for c in CORNERS if uv[c][3])
        if visible not in (0, 4):  # a labelled outline is whole (as hybridnav_photo_set)
            print(f"{name}: {visible} of 4 corners inside the image, not labelled", file=sys.stderr)
            lm = os.path.join(a.out, "labelme", name + ".json")
            if os.path.exists(lm):
                os.remove(lm)
            continue
        shapes = []
        if visible == 4:
            order = ["near_left", "near_right", "far_right", "far_left"]  # round the outline
            shapes.append({"label": "runway", "points": [[uv[c][0] + 0.5, uv[c][1] + 0.5] for c in order],
                           "group_id": None, "shape_type": "polygon", "flags": {}})
        with open(os.path.join(a.out, "labelme", name + ".json"), "w") as o:
            json.dump({"version": "5.2.1", "flags": {}, "shapes": shapes, "imagePath": f"../images/{name}.png",
                       "imageData": None, "imageHeight": a.height, "imageWidth": a.width}, o)
        kept += 1
        draw_overlay(os.path.join(a.out, "images", name + ".png"), uv, os.path.join(a.out, "overlay", name + ".png"))
    with open(os.path.join(a.out, "truth.csv"), "w", newline="") as o:
        w = csv.writer(o)
        w.writerow(["frame", "corner", "u_px", "v_px", "inside", "range_m"])
        w.writerows(truth_rows)
    f = focal_px(a.width, hfov)
    with open(os.path.join(a.out, "camera.yaml"), "w") as o:
        o.write(f"# FlightGear's view as a pinhole (scripts/flightgear_truth.py): {hfov:g} deg horizontal\n"
                "# field of view over the whole width, square pixels, centred principal point.\n"
                f"name: flightgear\nintrinsics:\n  width_px: {a.width}\n  height_px: {a.height}\n"
                f"  fx_px: {f:.3f}\n  fy_px: {f:.3f}\n  cx_px: {(a.width - 1) / 2:.1f}\n"
                f"  cy_px: {(a.height - 1) / 2:.1f}\n  k1: 0\n  k2: 0\n"
                "mount:\n  lever_arm_m: [0.0, 0.0, 0.0]\n  roll_deg: 0\n  pitch_deg: 0\n  yaw_deg: 0\n")
    print(f"label: {kept} of {len(poses)} frames labelled in {a.out}/labelme")
    return 0


def draw_overlay(image_path, uv, out_path, scale=1.0):
    import cv2

    img = cv2.imread(image_path)
    if img is None:
        return None
    colours = {"near_left": (0, 0, 255), "near_right": (0, 255, 255), "far_left": (255, 0, 0), "far_right": (255, 0, 255)}
    for c in CORNERS:
        u, v, _, inside = uv[c]
        if not math.isfinite(u):
            continue
        p = (int(round(u * 4)), int(round(v * 4)))
        cv2.circle(img, p, 4 * 6, colours[c], 1, cv2.LINE_AA, shift=2)
        cv2.drawMarker(img, (int(round(u)), int(round(v))), colours[c], cv2.MARKER_CROSS, 5, 1)
    if out_path:
        cv2.imwrite(out_path, img)
    return img


# ---------------------------------------------------------------- score
def cmd_score(a):
    truth = {}
    for r in csv.DictReader(open(os.path.join(a.out, "truth.csv"))):
        truth[(f"{int(r['frame']):06d}.png", r["corner"])] = r
    summary = json.load(open(os.path.join(a.out, "eval", "detector_summary.json")))
    detections = list(csv.DictReader(open(os.path.join(a.out, "eval", "detections.csv"))))
    labelled = {os.path.splitext(f)[0] + ".png" for f in os.listdir(os.path.join(a.out, "labelme"))}
    bins = [("all", 0, 1e9), ("< 4 km", 0, 4000), ("0-1 km", 0, 1000), ("1-2 km", 1000, 2000),
            ("2-4 km", 2000, 4000), ("4-8 km", 4000, 8000)]
    lines = ["| corners by range | labelled | eligible | found | detection | RMS (px) | max (px) | gross (> 5 px) |",
             "|---|---:|---:|---:|---:|---:|---:|---:|"]
    def end_width(img, end):
        l, r = truth[(img, end + "_left")], truth[(img, end + "_right")]
        return math.hypot(float(l["u_px"]) - float(r["u_px"]), float(l["v_px"]) - float(r["v_px"]))

    for label, lo, hi in bins:
        n_lab = n_eligible = n_found = 0
        errors = []
        for (img, c), r in truth.items():
            if img not in labelled or r["inside"] != "1" or not lo <= float(r["range_m"]) < hi:
                continue
            n_lab += 1
            # eligible as eval-detector counts it: the labelled runway at least 20 px wide at its wider end
            if max(end_width(img, "near"), end_width(img, "far")) < 20.0:
                continue
            n_eligible += 1
            for d in detections:
                if d["image"] == img and d["corner"] == c and d["eligible"] == "1":
                    n_found += 1
                    errors.append(float(d["error_px"]))
        e = np.array(errors)
        rms = f"{math.sqrt((e ** 2).mean()):.2f}" if e.size else "-"
        mx = f"{e.max():.1f}" if e.size else "-"
        gross = f"{(e > 5).mean() * 100:.0f} %" if e.size else "-"
        lines.append(f"| {label} | {n_lab} | {n_eligible} | {n_found} | "
                     f"{100.0 * n_found / n_eligible if n_eligible else 0:.0f} % | {rms} | "
                     f"{mx} | {gross} |")
    lines.append("")
    lines.append("eval-detector: " + json.dumps({k: summary.get(k) for k in (
        "frames", "corners_visible", "corners_eligible", "detection_rate", "rms_px", "p95_px", "max_px", "gross_rate",
        "confident_false_fixes", "nees_per_dof", "skipped")}))
    text = "\n".join(lines) + "\n"
    with open(os.path.join(a.out, "score.md"), "w") as o:
        o.write(text)
    print(text)
    return 0


def cmd_sheet(a):
    import cv2

    rw = json.load(open(a.runway))
    _, _, _, _, _, corners = runway_geometry(rw)
    poses = {int(p["frame"]): p for p in csv.DictReader(open(os.path.join(a.out, "poses.csv")))}
    tiles = []
    for k in (int(x) for x in a.frames.split(",")):
        uv = project(poses[k], corners, a.width, a.height)
        img = draw_overlay(os.path.join(a.out, "images", f"{k:06d}.png"), uv, None)
        # crop around the runway (1:1 pixels keep the label offsets visible), then label
        us = [uv[c][0] for c in CORNERS if math.isfinite(uv[c][0])]
        vs = [uv[c][1] for c in CORNERS if math.isfinite(uv[c][1])]
        cu, cv_ = int(np.clip(np.mean(us), 200, a.width - 200)), int(np.clip(np.mean(vs), 130, a.height - 130))
        tile = img[cv_ - 130: cv_ + 130, cu - 200: cu + 200].copy()
        cv2.putText(tile, f"{float(poses[k]['distance_to_threshold_m']):.0f} m", (8, 24), cv2.FONT_HERSHEY_SIMPLEX,
                    0.7, (255, 255, 255), 2, cv2.LINE_AA)
        tiles.append(tile)
    while len(tiles) % 2:
        tiles.append(np.zeros_like(tiles[0]))
    rows = [np.hstack(tiles[i:i + 2]) for i in range(0, len(tiles), 2)]
    sheet = np.vstack(rows) & 0xF8  # 5 bits a channel: a small PNG, the labels still legible
    cv2.imwrite(a.file, sheet, [cv2.IMWRITE_PNG_COMPRESSION, 9])
    print(f"sheet: {a.file} ({os.path.getsize(a.file) // 1024} kB)")
    return 0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    p = sub.add_parser("runway")
    p.add_argument("--apt", required=True)
    p.add_argument("--airport", required=True)
    p.add_argument("--runway", required=True)
    p.add_argument("--out", required=True)
    p = sub.add_parser("plan")
    p.add_argument("--runway", required=True)
    p.add_argument("--frames", type=int, default=12)
    p.add_argument("--from-m", type=float, default=4000.0)
    p.add_argument("--to-m", type=float, default=300.0)
    p.add_argument("--glide-deg", type=float, default=3.0)
    p.add_argument("--aim-m", type=float, default=300.0)
    p.add_argument("--hfov-deg", type=float, default=45.0)
    p.add_argument("--out", required=True)
    for name in ("measure", "drive"):
        p = sub.add_parser(name)
        p.add_argument("--plan" if name == "drive" else "--runway", required=True)
        p.add_argument("--port", type=int, default=5401)
        p.add_argument("--display", default=":77")
        p.add_argument("--settle-s", type=float, default=3.0)
        p.add_argument("--poll-s", type=float, default=2.0)
        p.add_argument("--max-wait-s", type=float, default=180.0)
        p.add_argument("--out", required=True)
    for name in ("label", "sheet"):
        p = sub.add_parser(name)
        p.add_argument("--runway", required=True)
        p.add_argument("--out", required=True)
        p.add_argument("--width", type=int, default=1280)
        p.add_argument("--height", type=int, default=1024)
        if name == "sheet":
            p.add_argument("--frames", required=True)
            p.add_argument("--file", required=True)
    p = sub.add_parser("score")
    p.add_argument("--out", required=True)
    a = ap.parse_args()
    return {"runway": cmd_runway, "plan": cmd_plan, "measure": cmd_measure, "drive": cmd_drive, "label": cmd_label, "score": cmd_score,
            "sheet": cmd_sheet}[a.cmd](a)


if __name__ == "__main__":
    sys.exit(main())
