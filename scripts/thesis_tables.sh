#!/usr/bin/env bash
# Reproduces thesis Tables 10 to 15 (Vezinet 2014, 6.4) on lfbo_approach, each
# configuration a Monte Carlo campaign of `hybridnav montecarlo`, and writes one
# markdown report next to the thesis' figures with pass/fail against the
# required accuracy of thesis Table 4:
#  - Tables 10 and 11 (GNSS/baro-INS): the receiver modes gps-l1, gps-l1l5 and
#    gps+gal-dual with class A, and the classes A, B+ and B- with gps+gal-dual;
#  - Tables 12 to 15: wheel speeds with class A and B- on the runway, video (the
#    thesis' far-end corners at 3 px, 10 Hz) over the video window, wheel
#    speeds and video on the runway;
#  - the thesis' own video configuration run as it was (open loop, its
#    spherical model and simulator, 3 px, far corners, a camera along the body
#    axes) and its variants, to find where its velocity degradation comes from;
#  - hybridnav's video (four corners, 0.5 px and 3 px), its latency with and
#    without the capture-time stamp, and GNSS lost 120 s before touchdown.
#
#   scripts/thesis_tables.sh [-n RUNS] [-o DIR] [-b HYBRIDNAV] [-s SCENARIO] [-a]
#
# -a only assembles DIR/report.md from the campaigns already in DIR.
# Defaults: 100 runs per campaign (as the thesis, 6.3), DIR =
# results/thesis_tables, HYBRIDNAV = build/bin/hybridnav. The campaigns go to
# DIR/<name>/ (summary.json, report.md, ...); the tables to DIR/report.md.
# Needs bash and python3 (standard library only).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
runs=100
out="$root/results/thesis_tables"
bin="$root/build/bin/hybridnav"
scenario=""

assemble_only=0
invocation="scripts/thesis_tables.sh $*"
usage() { sed -n '2,18p' "$0" | sed 's/^# \{0,1\}//'; }
while getopts "n:o:b:s:ah" opt; do
  case "$opt" in
    n) runs="$OPTARG" ;;
    o) out="$OPTARG" ;;
    b) bin="$OPTARG" ;;
    s) scenario="$OPTARG" ;;
    a) assemble_only=1 ;;
    h) usage; exit 0 ;;
    *) usage >&2; exit 2 ;;
  esac
done
if ! [[ "$runs" =~ ^[1-9][0-9]*$ ]]; then
  echo "thesis_tables.sh: -n '$runs': accepted a run count >= 1" >&2
  exit 2
fi
if [[ "$assemble_only" == 0 && ! -x "$bin" ]]; then
  echo "thesis_tables.sh: '$bin' is not an executable hybridnav (build first, or pass -b)" >&2
  exit 2
fi
command -v python3 >/dev/null || { echo "thesis_tables.sh: python3 is needed to assemble the report" >&2; exit 2; }
mkdir -p "$out"

scenario_args=()
[[ -n "$scenario" ]] && scenario_args=(--scenario "$scenario")

# The thesis' video sensor (6.4.3): the far-end corners, 3 px, 10 Hz.
thesis_video="--set video.landmarks=far --set video.noise_px=3"
# ... and its filter and geometry as it was: open loop, the spherical model with
# the simulator using it too (6.2.1.4), a camera along the body axes.
as_it_was="--set filter.closed_loop=off $thesis_video --set video.model=thesis --set video.simulator=thesis"
as_it_was="$as_it_was --set video.camera=../cameras/thesis_boresight.yaml"
ours="--set video.landmarks=corners --set video.noise_px=0.5"
# Touchdown is at 350 s on lfbo_approach: GNSS lost from 120 s before it to the end.
outage="--set gnss.outage_start_s=230 --set gnss.outage_duration_s=1000"
# name | sensors | extra arguments
campaigns=(
  "gps-l1_A|gnss,baro|--set gnss.mode=gps-l1"
  "gps-l1l5_A|gnss,baro|--set gnss.mode=gps-l1l5"
  "gps+gal-dual_A|gnss,baro|"
  "gps+gal-dual_B+|gnss,baro|--set imu.class=B+"
  "gps+gal-dual_B-|gnss,baro|--set imu.class=B-"
  "wss_A|gnss,baro,wss|"
  "wss_B-|gnss,baro,wss|--set imu.class=B-"
  "video_thesis_A|gnss,baro,video|$thesis_video"
  "wss_video_thesis_A|gnss,baro,wss,video|$thesis_video"
  "open_loop_A|gnss,baro|--set filter.closed_loop=off --set video.camera=../cameras/thesis_boresight.yaml"
  "as_it_was|gnss,baro,video|$as_it_was"
  "as_it_was_exact_jacobian|gnss,baro,video|$as_it_was --set video.thesis_jacobian=exact"
  "as_it_was_printed_jacobian|gnss,baro,video|$as_it_was --set video.thesis_jacobian=printed"
  "as_it_was_arrival_0.1s|gnss,baro,video|$as_it_was --set video.latency_s=0.1 --set video.timestamp=arrival"
  "thesis_model_on_geometry|gnss,baro,video|$thesis_video --set video.model=thesis --set video.thesis_jacobian=exact"
  "video_0.5px|gnss,baro,video|$ours"
  "video_3px|gnss,baro,video|--set video.landmarks=corners --set video.noise_px=3"
  "all_0.5px|gnss,baro,wss,video|$ours"
  "video_0.5px_latency_capture|gnss,baro,video|$ours --set video.latency_s=0.05"
  "video_0.5px_latency_arrival|gnss,baro,video|$ours --set video.latency_s=0.05 --set video.timestamp=arrival"
  "outage_gnss_baro|gnss,baro|$outage"
  "outage_all_0.5px|gnss,baro,wss,video|$ours $outage"
)
commands_file="$out/commands.txt"
[[ "$assemble_only" == 1 ]] || echo "# $invocation" >"$commands_file"
for c in "${campaigns[@]}"; do
  [[ "$assemble_only" == 1 ]] && break
  IFS='|' read -r name sensors extra <<<"$c"
  read -r -a extra_args <<<"$extra"
  cmd=("$bin" montecarlo --out "$out/$name" --runs "$runs" "${scenario_args[@]}" --sensors "$sensors"
       "${extra_args[@]}")
  echo "${cmd[*]}" >>"$commands_file"
  if [[ -f "$out/$name/summary.json" && "$out/$name/summary.json" -nt "$bin" ]]; then
    echo "== $name: kept (newer than $bin)" >&2
    continue
  fi
  echo "== $name: ${cmd[*]}" >&2
  "${cmd[@]}" >"$out/$name.log" 2>&1 || { echo "thesis_tables.sh: campaign $name failed, see $out/$name.log" >&2; exit 1; }
done

python3 - "$out" "$commands_file" "$invocation" <<'PY'
import json, os, sys

out, commands_file, invocation = sys.argv[1], sys.argv[2], sys.argv[3]
# Thesis Tables 10 and 11 (6.4.1): 95th percentile over the last 390 s of
# 100 runs (39000 points), GNSS/baro-INS.
thesis = {
    "gps-l1_A":        {"north_m": 13.5, "east_m": 9.09, "alt_m": 3.07, "hvel_mps": 0.41, "vvel_mps": 0.15, "heading_deg": 0.061},
    "gps-l1l5_A":      {"north_m": 9.51, "east_m": 6.61, "alt_m": 3.45, "hvel_mps": 0.56, "vvel_mps": 0.18, "heading_deg": 0.061},
    "gps+gal-dual_A":  {"north_m": 6.34, "east_m": 4.48, "alt_m": 3.41, "hvel_mps": 0.64, "vvel_mps": 0.18, "heading_deg": 0.061},
    "gps+gal-dual_B+": {"north_m": 6.34, "east_m": 4.48, "alt_m": 3.40, "hvel_mps": 1.14, "vvel_mps": 0.19, "heading_deg": 0.23},
    "gps+gal-dual_B-": {"north_m": 6.34, "east_m": 4.49, "alt_m": 3.37, "hvel_mps": 3.16, "vvel_mps": 0.22, "heading_deg": 1.65},
}
receiver_labels = {"gps-l1_A": "GPS single (gps-l1)", "gps-l1l5_A": "GPS dual (gps-l1l5)",
                   "gps+gal-dual_A": "GPS + GAL dual (gps+gal-dual)"}
class_labels = {"gps+gal-dual_A": "A", "gps+gal-dual_B+": "B+", "gps+gal-dual_B-": "B-"}
params = [("north_m", "N-S horizontal position error (m)"), ("east_m", "E-W horizontal position error (m)"),
          ("alt_m", "Altitude error (m)"), ("hvel_mps", "Horizontal velocity error (m/s)"),
          ("vvel_mps", "Vertical velocity error (m/s)"), ("heading_deg", "Heading error (deg)")]
# Thesis Table 4 ("hybrid" column); the altitude row reads 9 to 60 m in
# Tables 10 and 11, geometric altitude 45 m in Table 4: the report uses 45 m.
required = {"north_m": 130, "east_m": 130, "alt_m": 45, "hvel_mps": 0.5, "vvel_mps": 0.15, "heading_deg": 0.4}

summaries = {}
for name in sorted(os.listdir(out)):
    path = os.path.join(out, name, "summary.json")
    if os.path.isfile(path):
        with open(path) as f:
            summaries[name] = json.load(f)

def window(s):
    # The thesis' 390 s: terminal 120 s + final approach 230 s + roll-out 40 s = the "all" window.
    return s["windows"]["all"]

def fmt(v):
    if v is None or v != v:
        return "-"
    return f"{v:.3g}"

def cell(name, key):
    w = window(summaries[name])
    v = w["p95"][key]
    ours = fmt(v) + (" pass" if v <= required[key] else " **fail**")
    t = thesis[name][key]
    return ours, fmt(t) + (" pass" if t <= required[key] else " **fail**")

with open(commands_file) as f:
    first = f.readline()
if first.startswith("# "):
    invocation = first[2:].strip()
lines = []
a = summaries["gps+gal-dual_A"]
runs = a["runs"]
lines.append("# Thesis Tables 10 to 15 reproduced on lfbo_approach\n")
lines.append(f"{runs} Monte Carlo runs per configuration (the thesis: 100), 95th percentile of the absolute error "
             f"over every 1 Hz sample of the `all` window ({fmt(window(a)['t_start_s'])}-{fmt(window(a)['t_end_s'])} s, "
             f"{window(a)['samples']} samples; the thesis: the last 390 s, 39000 points; 6.3), closed-loop "
             "tightly coupled EKF with the baro-inertial loop. Thesis figures from Tables 10 and 11 (6.4.1); "
             "required accuracy from Table 4 (hybrid), pass when at most the requirement.\n")
lines.append("Reproduce: `" + invocation.strip() + "`, which ran:\n")
lines.append("```")
with open(commands_file) as f:
    lines += [l.rstrip() for l in f if l.strip() and not l.startswith("# ")]
lines.append("```\n")

def table(title, names, column, labels):
    lines.append(f"## {title}\n")
    lines.append(f"| parameter | {column} | hybridnav 95 % | thesis 95 % | required (95 %) |")
    lines.append("|---|---|---|---|---|")
    for key, label in params:
        for i, name in enumerate(names):
            ours, theirs = cell(name, key)
            lines.append(f"| {label if i == 0 else ''} | {labels[name]} | {ours} | {theirs} | {required[key] if i == 0 else ''} |")
    lines.append("")

table("Table 10: GNSS receiver, IMU class A", ["gps-l1_A", "gps-l1l5_A", "gps+gal-dual_A"], "GNSS receiver",
      receiver_labels)
table("Table 11: IMU class, gps+gal-dual", ["gps+gal-dual_A", "gps+gal-dual_B+", "gps+gal-dual_B-"], "INS class",
      class_labels)

# Position ordering: single > dual > dual-constellation, like the thesis (Table 10).
lines.append("## Checks\n")
order_ok = True
for key in ("north_m", "east_m"):
    v = [window(summaries[n])["p95"][key] for n in ("gps-l1_A", "gps-l1l5_A", "gps+gal-dual_A")]
    ok = v[0] > v[1] > v[2]
    order_ok = order_ok and ok
    lines.append(f"- {key}: gps-l1 {fmt(v[0])} > gps-l1l5 {fmt(v[1])} > gps+gal-dual {fmt(v[2])}: "
                 + ("yes, orders like the thesis" if ok else "**no**, does not order like the thesis"))
all_pass = {n: all(window(summaries[n])["p95"][k] <= required[k] for k in required) for n in thesis}
for n in thesis:
    fails = [k for k in required if window(summaries[n])["p95"][k] > required[k]]
    lines.append(f"- {n}: " + ("every Table 4 requirement met" if not fails else "fails " + ", ".join(fails)))
lines.append("")

# ---------------------------------------------------------------------------
# Tables 12 to 15: wheel speeds and video (thesis 6.4.2-6.4.4).
thesis_more = {
    "12": ({"north_m": 6.32, "east_m": 4.72, "alt_m": 2.22, "hvel_mps": 0.40, "vvel_mps": 0.16, "heading_deg": 0.060},
           {"north_m": 6.32, "east_m": 4.71, "alt_m": 2.23, "hvel_mps": 0.54, "vvel_mps": 0.16, "heading_deg": 0.076}),
    "13": ({"north_m": 6.34, "east_m": 4.69, "alt_m": 2.37, "hvel_mps": 2.08, "vvel_mps": 0.15, "heading_deg": 1.54},
           {"north_m": 6.34, "east_m": 4.69, "alt_m": 2.39, "hvel_mps": 1.19, "vvel_mps": 0.15, "heading_deg": 1.62}),
    "14": ({"north_m": 6.34, "east_m": 4.48, "alt_m": 3.41, "hvel_mps": 0.64, "vvel_mps": 0.18, "heading_deg": 0.06},
           {"north_m": 6.31, "east_m": 4.50, "alt_m": 3.13, "hvel_mps": 3.61, "vvel_mps": 0.22, "heading_deg": 0.08}),
    "15": ({"north_m": 6.32, "east_m": 4.72, "alt_m": 2.22, "hvel_mps": 0.40, "vvel_mps": 0.16, "heading_deg": 0.060},
           {"north_m": 6.30, "east_m": 4.01, "alt_m": 1.78, "hvel_mps": 3.78, "vvel_mps": 0.19, "heading_deg": 0.063}),
}

def p95(name, win, key):
    w = summaries.get(name, {}).get("windows", {}).get(win)
    return w["p95"][key] if w else float("nan")

def wspan(name, win):
    w = summaries[name]["windows"][win]
    return f"{fmt(w['t_start_s'])}-{fmt(w['t_end_s'])} s, {w['samples']} samples"

def paired(title, number, base, other, win, note):
    if base not in summaries or other not in summaries:
        return
    lines.append(f"## {title}\n")
    lines.append(f"Window `{win}` ({wspan(other, win)}; the thesis: {note}). {note_runs}\n")
    lines.append("| parameter | integration | hybridnav 95 % | thesis 95 % | required (95 %) |")
    lines.append("|---|---|---|---|---|")
    no, yes = thesis_more[number]
    for key, label in params:
        for i, (name, t) in enumerate(((base, no), (other, yes))):
            v = p95(name, win, key)
            lines.append(f"| {label if i == 0 else ''} | {'no' if i == 0 else 'yes'} | {fmt(v)}"
                         f"{' pass' if v <= required[key] else ' **fail**'} | {fmt(t[key])} | "
                         f"{required[key] if i == 0 else ''} |")
    lines.append("")

note_runs = f"{runs} runs each, the same seeds with and without."
paired("Table 12: wheel speeds, class A", "12", "gps+gal-dual_A", "wss_A", "rollout", "the 40 s roll-out, 4000 points")
paired("Table 13: wheel speeds, class B-", "13", "gps+gal-dual_B-", "wss_B-", "rollout", "the 40 s roll-out")
paired("Table 14: video (far-end corners, 3 px, 10 Hz), class A", "14", "gps+gal-dual_A", "video_thesis_A", "video",
       "the 320 s with video, 32000 points")
paired("Table 15: wheel speeds and video on the runway, class A", "15", "gps+gal-dual_A", "wss_video_thesis_A",
       "rollout", "the 40 s roll-out")

# The thesis' video configuration as it was, and what changes it.
variants = [("open_loop_A", "open loop, GNSS and baro only (its reference)"),
            ("as_it_was", "+ video as the thesis: spherical model in simulator and filter, D.40, 3 px, far corners, camera along the body"),
            ("as_it_was_exact_jacobian", "the same, the model's exact Jacobian instead of D.40"),
            ("as_it_was_printed_jacobian", "the same, D.25 and D.26 with their printed signs"),
            ("as_it_was_arrival_0.1s", "the same, delivered 0.1 s late and treated as current"),
            ("thesis_model_on_geometry", "closed loop, the thesis model in the filter, measurements from the true geometry"),
            ("video_thesis_A", "closed loop, pinhole model, the thesis' sensor (far corners, 3 px)")]
if all(v in summaries for v, _ in variants):
    lines.append("## The thesis' video configuration, run as it was\n")
    lines.append("Thesis Table 14 reports the horizontal velocity error going from 0.64 to 3.61 m/s with video. "
                 "95th percentiles over the `video` and `rollout` windows, class A, gps+gal-dual:\n")
    lines.append("| configuration | video: hvel (m/s) | video: altitude (m) | video: cross-track (m) | rollout: hvel (m/s) | "
                 "rollout: altitude (m) | video NIS/dof | video gated | mean NEES |")
    lines.append("|---|---|---|---|---|---|---|---|---|")
    for name, label in variants:
        s = summaries[name]
        v = s.get("sensor_updates", {}).get("video", {})
        gated = v.get("rejected_gate", 0)
        total = gated + v.get("accepted", 0)
        lines.append(f"| {label} | {fmt(p95(name, 'video', 'hvel_mps'))} | {fmt(p95(name, 'video', 'alt_m'))} | "
                     f"{fmt(p95(name, 'video', 'cross_track_m'))} | {fmt(p95(name, 'rollout', 'hvel_mps'))} | "
                     f"{fmt(p95(name, 'rollout', 'alt_m'))} | {fmt(v.get('nis_mean_per_dof', float('nan')))} | "
                     f"{(100.0 * gated / total) if total else float('nan'):.1f} % | {fmt(s['consistency']['nees_mean'])} |")
    lines.append("")

# hybridnav's video: four corners at the detector's accuracy.
base = "gps+gal-dual_A"
ours = [("video_0.5px", "video, four corners, 0.5 px"), ("video_3px", "video, four corners, 3 px"),
        ("all_0.5px", "wheel speeds and video, four corners, 0.5 px")]
if base in summaries and all(n in summaries for n, _ in ours):
    lines.append("## hybridnav's video: the four threshold corners\n")
    lines.append("95th percentiles, class A, gps+gal-dual, closed loop, pinhole model; the same seeds as GNSS and "
                 "baro alone. Required of video at 0.5 px: at most half of GNSS and baro alone in cross-track and "
                 "altitude over `last_60s` and `rollout`, and no parameter worse in any window.\n")
    lines.append("| window | parameter | GNSS + baro | " + " | ".join(l for _, l in ours) + " |")
    lines.append("|---|---|---|" + "---|" * len(ours))
    for win in ("last_60s", "rollout", "video"):
        for key in ("cross_track_m", "along_track_m", "alt_m", "hvel_mps", "vvel_mps", "heading_deg"):
            b = p95(base, win, key)
            cells = []
            for n, _ in ours:
                v = p95(n, win, key)
                cells.append(f"{fmt(v)} ({100.0 * v / b:.0f} %)")
            lines.append(f"| {win} | {key} | {fmt(b)} | " + " | ".join(cells) + " |")
    lines.append("")
    lines.append("Checks:\n")
    for n, label in ours:
        worse = []
        for win in summaries[n]["windows"]:
            if win not in summaries[base]["windows"]:
                continue
            for key in summaries[n]["windows"][win]["p95"]:
                a, b = p95(base, win, key), p95(n, win, key)
                # Worse beyond the rounding of the sampling: 2 % and 1 mm / 1 mm/s / 0.0001 deg.
                if b > a * 1.02 + 1e-3:
                    worse.append(f"{win} {key} {fmt(a)} -> {fmt(b)}")
        lines.append(f"- {label}: " + ("no parameter worse in any window" if not worse else "worse: " + "; ".join(worse)))
        for win in ("last_60s", "rollout"):
            for key in ("cross_track_m", "alt_m"):
                r = p95(n, win, key) / p95(base, win, key)
                lines.append(f"  - {win} {key}: {fmt(p95(n, win, key))} m, {100 * r:.0f} % of GNSS and baro "
                             + ("(at most half: yes" if r <= 0.5 else "(at most half: **no**")
                             + ("; under 0.5 m)" if p95(n, win, key) <= 0.5 else "; over 0.5 m)"))
    s = summaries["all_0.5px"]
    lines.append(f"- wall time of {s['runs']} runs with gnss,baro,wss,video (geometry video): {fmt(s['wall_s'])} s")
    lines.append("")

if "wss_B-" in summaries:
    v0, v1 = p95("gps+gal-dual_B-", "rollout", "hvel_mps"), p95("wss_B-", "rollout", "hvel_mps")
    lines.append(f"Wheel speeds with class B-: horizontal velocity on the runway {fmt(v0)} -> {fmt(v1)} m/s "
                 f"(thesis Table 13: 2.08 -> 1.19); 0.5 m/s " + ("reached." if v1 <= 0.5 else "**not reached**.") + "\n")

lat = ["video_0.5px", "video_0.5px_latency_capture", "video_0.5px_latency_arrival"]
if all(n in summaries for n in lat):
    lines.append("## Video latency (0.05 s)\n")
    lines.append("| window | parameter | no latency | stamped at capture | treated as current |")
    lines.append("|---|---|---|---|---|")
    worst_capture = 0.0
    for win in ("video", "last_60s", "rollout"):
        for key in ("cross_track_m", "along_track_m", "alt_m", "hvel_mps", "heading_deg"):
            a, b, c = (p95(n, win, key) for n in lat)
            worst_capture = max(worst_capture, abs(b / a - 1.0))
            lines.append(f"| {win} | {key} | {fmt(a)} | {fmt(b)} ({100 * (b / a - 1):+.0f} %) | {fmt(c)} ({100 * (c / a - 1):+.0f} %) |")
    lines.append(f"\nStamped at capture, the largest change from zero latency is {100 * worst_capture:.1f} % "
                 + ("(within 10 %)." if worst_capture <= 0.10 else "(**beyond 10 %**).") + "\n")

if "outage_gnss_baro" in summaries and "outage_all_0.5px" in summaries:
    lines.append("## GNSS lost 120 s before touchdown (230 s to the end)\n")
    lines.append("| window | parameter | GNSS (until 230 s) + baro | + wheel speeds and video (0.5 px) |")
    lines.append("|---|---|---|---|")
    for win in ("last_60s", "rollout"):
        for key in ("cross_track_m", "along_track_m", "alt_m", "hvel_mps", "heading_deg"):
            lines.append(f"| {win} | {key} | {fmt(p95('outage_gnss_baro', win, key))} | {fmt(p95('outage_all_0.5px', win, key))} |")
    lines.append("")

lines.append("## Consistency\n")
band = 1.96 * (18.0 / runs) ** 0.5
lines.append(f"Mean 9-dof NEES over all 1 Hz epochs of all runs; a single epoch's mean over {runs} runs has the 95 % "
             f"band [{9 - band:.2f}, {9 + band:.2f}].\n")
lines.append("| campaign | mean NEES | in band | wall (s) |")
lines.append("|---|---|---|---|")
for name, s in summaries.items():
    n = s.get("consistency", {}).get("nees_mean")
    if n is None:
        continue
    lines.append(f"| {name} | {fmt(n)} | {'yes' if abs(n - 9) <= band else 'no'} | {fmt(s['wall_s'])} |")
lines.append("")
lines.append("## Differences from the thesis' setup\n")
lines.append("- Closed loop: the estimated INS errors and sensor biases are fed back into the INS after each GNSS "
             "epoch; the thesis runs open loop (5.1.2).")
lines.append("- Same conservative multipath model as the thesis (eq. 3.22, unsmoothed, 1 s correlation), but the "
             "filter's R is the white-equivalent variance of that 1 s Gauss-Markov noise at 1 Hz, "
             "sigma^2 (1 + a) / (1 - a), a = e^-1, rather than sigma^2.")
lines.append("- One pseudorange bias state per satellite with the elevation-dependent stationary sigma of its "
             "satellite/ephemeris, ionosphere and troposphere errors (thesis 5.4.1.8, 3.2.1).")
lines.append("- The trajectory is the synthetic lfbo_approach (turns, 3 deg glide slope, flare, roll-out), not the "
             "recorded A380 flight of the thesis (6.2.2); the 390 s window is the whole run.")
lines.append("")
with open(os.path.join(out, "report.md"), "w") as f:
    f.write("\n".join(lines))
print(os.path.join(out, "report.md"))
sys.exit(0)
PY
