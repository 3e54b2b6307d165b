#!/usr/bin/env python3
"""Fits a corner error model (video.noise_model, fusion/corner_error_model.hpp,
docs/formats.md) to the detections of an image run.

    scripts/corner_error_model.py VIDEO_CSV OUT_YAML [--edges 1000,2000,4000,8000] [--touchdown-s T]

VIDEO_CSV is the video.csv of `hybridnav run|montecarlo --video images` (its
detections against the renderer's truth). In the air and on the ground (after
touchdown: the roll-out's grazing view is another regime), per threshold line
(near, far) and axis of the corner's edge frame (along the runway edge in the
image, taken as the reported ellipse's major axis, and across it): the
detector's reported sigma and its error relative to it per range bin; the
left-right correlation within a frame; and the autocorrelation of each
corner's normalised error over 0.1 to 10 s, fitted by two first-order
Gauss-Markov components and a white rest; all of these about the error's mean
per range bin, which the model carries as the detector's systematic part.
Standard library only.
"""
import argparse
import csv
import json
import math
import os
import sys

LINES = ("near", "far")
AXES = ("along", "across")  # the corner's runway edge in the image
LAGS = (1, 2, 3, 5, 7, 10, 15, 20, 30, 50, 70, 100)  # frames


def fail(message):
    print(f"corner_error_model.py: {message}", file=sys.stderr)
    sys.exit(2)


def fit_components(rho, dt):
    """Least squares of rho[k] = f1 exp(-k dt / t1) + f2 exp(-k dt / t2), f >= 0, f1 + f2 <= 1."""
    lags = sorted(rho)
    best = None
    taus1 = [0.03 * 1.2 ** i for i in range(25)]   # 0.03 to 2.4 s
    taus2 = [0.5 * 1.2 ** i for i in range(30)]    # 0.5 to 99 s
    for t1 in taus1:
        for t2 in taus2:
            if t2 <= t1:
                continue
            a = [(math.exp(-k * dt / t1), math.exp(-k * dt / t2)) for k in lags]
            y = [rho[k] for k in lags]
            candidates = []
            s11 = sum(p * p for p, _ in a)
            s22 = sum(q * q for _, q in a)
            s12 = sum(p * q for p, q in a)
            b1 = sum(p * v for (p, _), v in zip(a, y))
            b2 = sum(q * v for (_, q), v in zip(a, y))
            det = s11 * s22 - s12 * s12
            if det > 1e-12:
                candidates.append(((s22 * b1 - s12 * b2) / det, (s11 * b2 - s12 * b1) / det))
            candidates += [(max(b1 / s11, 0.0), 0.0), (0.0, max(b2 / s22, 0.0))]
            for f1, f2 in candidates:
                if f1 < 0 or f2 < 0:
                    continue
                if f1 + f2 > 1:
                    f1, f2 = f1 / (f1 + f2), f2 / (f1 + f2)
                sse = sum((f1 * p + f2 * q - v) ** 2 for (p, q), v in zip(a, y))
                if best is None or sse < best[0]:
                    best = (sse, f1, t1, f2, t2)
    return best


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("video_csv")
    parser.add_argument("out_yaml")
    parser.add_argument("--edges", default="1000,2000,4000,8000", help="range bin edges, m (ascending)")
    parser.add_argument("--touchdown-s", type=float, default=None,
                        help="time of touchdown, s (default: the roll-out window of summary.json beside VIDEO_CSV)")
    args = parser.parse_args()
    try:
        edges = [float(x) for x in args.edges.split(",")]
    except ValueError:
        fail(f"--edges '{args.edges}': accepted comma-separated numbers (m)")
    if edges != sorted(edges) or len(set(edges)) != len(edges):
        fail(f"--edges '{args.edges}': accepted ascending edges")
    nbins = len(edges) + 1

    def bin_of(r):
        return sum(1 for e in edges if r >= e)

    try:
        reader = csv.DictReader(open(args.video_csv))
        rows = list(reader)
    except OSError as e:
        fail(f"{args.video_csv}: {e.strerror}")
    need = ("frame", "t_s", "corner", "det_u_px", "det_v_px", "truth_u_px", "truth_v_px",
            "det_cov_uu_px2", "det_cov_vv_px2", "range_m")
    if not rows or any(k not in rows[0] for k in need):
        fail(f"{args.video_csv}: not a video.csv with detections (columns {', '.join(need)})")
    samples = []  # (line, side, frame, t, bin, eu, ev, var_u, var_v)
    for r in rows:
        if "nan" in (r["det_u_px"], r["truth_u_px"]) or not r["corner"].startswith(("near_", "far_")):
            continue
        line = 0 if r["corner"].startswith("near") else 1
        side = 0 if r["corner"].endswith("left") else 1
        eu, ev = float(r["det_u_px"]) - float(r["truth_u_px"]), float(r["det_v_px"]) - float(r["truth_v_px"])
        uu, uv, vv = float(r["det_cov_uu_px2"]), float(r["det_cov_uv_px2"]), float(r["det_cov_vv_px2"])
        # The edge frame of fusion::edgeFrame: the reported ellipse's major axis
        # (within 1 to 3 degrees of the projected runway edge), oriented to +u.
        angle = 0.5 * math.atan2(2.0 * uv, uu - vv)
        a = (math.cos(angle), math.sin(angle))
        if a[0] < 0 or (a[0] == 0 and a[1] < 0):
            a = (-a[0], -a[1])
        b = (-a[1], a[0])
        var_a = a[0] * a[0] * uu + 2 * a[0] * a[1] * uv + a[1] * a[1] * vv
        var_b = b[0] * b[0] * uu + 2 * b[0] * b[1] * uv + b[1] * b[1] * vv
        # The physical directions of the systematic part (fusion::CornerErrorProcess):
        # along the edge towards the far end (up the image, v < 0, for a camera
        # above the runway looking along it) and across it outward, the far-end
        # direction turned +90 deg into the runway on the left, out of it on the right.
        to_far = 1.0 if a[1] < 0 else -1.0
        signs = (to_far, (-1.0 if side == 0 else 1.0) * to_far)
        samples.append((line, side, int(r["frame"]), float(r["t_s"]), bin_of(float(r["range_m"])),
                        eu * a[0] + ev * a[1], eu * b[0] + ev * b[1], var_a, var_b, signs))
    if len(samples) < 100:
        fail(f"{args.video_csv}: {len(samples)} detections with a truth; accepted at least 100")
    frames = sorted({s[2]: s[3] for s in samples}.items())
    dt = min((t2 - t1) / (f2 - f1) for (f1, t1), (f2, t2) in zip(frames, frames[1:]) if f2 > f1)

    touchdown = args.touchdown_s
    if touchdown is None:
        summary = os.path.join(os.path.dirname(os.path.abspath(args.video_csv)), "summary.json")
        try:
            touchdown = json.load(open(summary))["windows"]["rollout"]["t_start_s"]
        except (OSError, KeyError, ValueError):
            touchdown = math.inf  # no roll-out known: one phase
    phases = {"air": [x for x in samples if x[3] < touchdown], "ground": [x for x in samples if x[3] >= touchdown]}
    out = [f"# Corner error model fitted by scripts/corner_error_model.py to {len(samples)} detections",
           f"# of {args.video_csv}",
           f"# (frame period {dt:.3f} s; on the ground from {touchdown:g} s: {len(phases['ground'])} of them).",
           "# Per range bin: the error's mean (mean_px: along towards the far end, across",
           "# outward), the detector's reported sigma (reported_px, the same information",
           "# as its reported variances: 1 / sqrt(mean(1 / variance))), the error's sigma",
           "# about its mean (sigma_px: that times the RMS of the error over the reported",
           "# sigma), the left-right correlation of the normalised errors; counts in n.",
           "range_edges_m: [" + ", ".join(f"{e:g}" for e in edges) + "]"]
    fitted = {}
    for phase in ("air", "ground"):
        for line in (0, 1):
            for axis in (0, 1):
                fitted[(phase, line, axis)] = describe(phases[phase], line, axis, nbins, dt)
    if all(fitted[("air", line, 0)] is None for line in (0, 1)):
        fail(f"{args.video_csv}: no detection in the air")
    for phase in ("air", "ground"):
        if phase == "ground" and len(phases["ground"]) < 100:
            break  # the loader then uses the air's figures on the ground
        out.append(f"{phase}:")
        for line in (0, 1):
            out.append(f"  {LINES[line]}:")
            for axis in (0, 1):
                text = fitted[(phase, line, axis)] or fitted[("air", line, axis)]
                if text is None:
                    fail(f"{args.video_csv}: no detection of a {LINES[line]} corner")
                if fitted[(phase, line, axis)] is None:
                    text = [text[0], "      # not seen in this phase: the air's figures"] + text[1:]
                out += text
    tmp = args.out_yaml + ".tmp"
    with open(tmp, "w") as f:
        f.write("\n".join(out) + "\n")
    os.replace(tmp, args.out_yaml)


def describe(samples, line, axis, nbins, dt):
    """The YAML lines of one line's one axis, or None without a detection."""
    # The systematic part first: the mean error per bin in the physical
    # directions (the same for the left and the right corner), px.
    total = [0.0] * nbins
    n = [0] * nbins
    for s in samples:
        if s[0] == line:
            total[s[4]] += s[5 + axis] * s[9][axis]
            n[s[4]] += 1
    measured = [b for b in range(nbins) if n[b] > 0]
    if not measured:
        return None
    nearest = [min(measured, key=lambda m: abs(m - b)) for b in range(nbins)]  # empty bins: the nearest
    mean = [total[m] / n[m] for m in nearest]

    def error(s):  # the sample's error on this axis about the mean, edge frame
        return s[5 + axis] - mean[s[4]] * s[9][axis]

    # Errors in units of the detector's reported sigma of the same frame: its
    # covariance follows its error (a poor line fit reports a larger one), so
    # the error's size is modelled relative to what was reported.
    norm2 = [0.0] * nbins
    info = [0.0] * nbins
    for s in samples:
        if s[0] == line:
            var = max(s[7 + axis], 1e-12)
            norm2[s[4]] += error(s) ** 2 / var
            info[s[4]] += 1.0 / var
    # The filter's information is the sum of 1 / variance: the constant sigma
    # that carries the same is 1 / sqrt(mean(1 / variance)); the error's
    # sigma is that times the RMS of the normalised error, so that the
    # filter's estimate from the model has the error it has from the images.
    reported = [max(math.sqrt(n[m] / info[m]), 1e-3) for m in nearest]
    sigma = [r * math.sqrt(norm2[m] / n[m]) for r, m in zip(reported, nearest)]
    z = {}  # (side, frame) -> normalised error
    for s in samples:
        if s[0] == line:
            z[(s[1], s[2])] = error(s) / math.sqrt(max(s[7 + axis], 1e-12))
    # Left-right correlation per bin, from the common and differential parts' variances.
    common, diff = [0.0] * nbins, [0.0] * nbins
    for s in samples:
        if s[0] == line and s[1] == 0:
            other = z.get((1, s[2]))
            if other is not None:
                mine = z[(0, s[2])]
                common[s[4]] += (mine + other) ** 2
                diff[s[4]] += (mine - other) ** 2
    pair_bins = [b for b in range(nbins) if common[b] + diff[b] > 0]
    pair_rho = []
    for b in range(nbins):
        m = min(pair_bins, key=lambda m: abs(m - b)) if pair_bins else None
        pair_rho.append(0.0 if m is None else (common[m] - diff[m]) / (common[m] + diff[m]))
    scale = {}  # normalised errors to unit variance per bin, for the autocorrelation
    for b in range(nbins):
        scale[b] = math.sqrt(norm2[nearest[b]] / n[nearest[b]]) or 1.0
    bins_of = {(s[1], s[2]): s[4] for s in samples if s[0] == line}
    z = {k: v / scale[bins_of[k]] for k, v in z.items()}
    rho = {}
    for k in LAGS:
        prods = [v * z[(side, f + k)] for (side, f), v in z.items() if (side, f + k) in z]
        if len(prods) >= 20:
            rho[k] = sum(prods) / len(prods)
    best = fit_components(rho, dt) if len(rho) >= 3 else None
    comps = []
    if best:
        _, f1, t1, f2, t2 = best
        comps = [(f, t) for f, t in ((f1, t1), (f2, t2)) if f > 1e-3]
    return [f"    {AXES[axis]}:",
            "      mean_px: [" + ", ".join(f"{v:+.4f}" for v in mean) + "]",
            "      sigma_px: [" + ", ".join(f"{v:.4f}" for v in sigma) + "]",
            "      reported_px: [" + ", ".join(f"{v:.4f}" for v in reported) + "]",
            "      pair_correlation: [" + ", ".join(f"{max(-1.0, min(1.0, v)):.3f}" for v in pair_rho) + "]",
            "      components: [" + ", ".join(f"{{fraction: {f:.3f}, tau_s: {t:.3f}}}" for f, t in comps) + "]",
            "      # n per bin: " + ", ".join(str(v) for v in n) + "; autocorrelation " +
            ", ".join(f"{k * dt:g} s {rho[k]:.2f}" for k in sorted(rho))]


if __name__ == "__main__":
    main()
