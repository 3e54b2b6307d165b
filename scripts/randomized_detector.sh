#!/usr/bin/env bash
# The runway detector on domain-randomized worlds (docs/detector.md, "Randomized
# worlds"): for each seed, renders the default scenario's approach to 14R one
# frame in 10 with render.domain_randomization=SEED (docs/renderer.md: ground
# cover, shoulders, blast pad, exposure, white balance, vignetting, blur, noise,
# JPEG, haze, cockpit occluder, drawn once per sequence), scores the detector
# cold with its shipped parameters (or those of -p PARAMS, a detector
# parameters YAML as `eval-detector --params` reads), and writes one markdown table,
# a row per draw, to DIR/report.md.
#
#   scripts/randomized_detector.sh [-o DIR] [-b HYBRIDNAV] [-p PARAMS] [-c CAMERA] [-n N] [-s FIRST]
#                                  [-j JOBS] [-h]
#
# Defaults: DIR = results/randomized_detector, HYBRIDNAV = build/bin/hybridnav,
# N = 5 draws with seeds FIRST, FIRST + 1, ... (FIRST = 101: seeds 101 to 105,
# never used to tune anything), JOBS = 1 eval-detector thread per core (the
# default of eval-detector when empty), CAMERA = the scenario's (a camera asset
# for `render --camera`, e.g. assets/cameras/cockpit_1080p.yaml). Frames already
# in DIR are reused; the evaluations are redone. About 1 min per draw on 2 cores.
# Columns: the drawn world in short; detection rate of the eligible corners
# (visible, not behind the occluder, runway >= 20 px wide), of those within 4 km,
# and while the threshold is ahead; RMS error below 4 km; gross errors (> 5 px)
# among the reported corners; NEES per degree of freedom; confident false
# fixes (reported corners more than 5 px off, or where that corner is not
# visible, with a normalised squared error over 9.21, the 99 % gate of 2 dof);
# frames with a detection among the frames without a visible corner; the
# detector's time per frame, mean / p95 / max (with -j 1: one core).
# Needs bash and python3 (standard library only).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="$root/results/randomized_detector"
bin="$root/build/bin/hybridnav"
count=5
first=101
threads=""
params=""
camera=""
usage() { sed -n '2,28p' "$0" | sed 's/^# \{0,1\}//'; }
while getopts "o:b:p:c:n:s:j:h" opt; do
  case "$opt" in
    o) out="$OPTARG" ;;
    b) bin="$OPTARG" ;;
    p) params="$OPTARG" ;;
    c) camera="$OPTARG" ;;
    n) count="$OPTARG" ;;
    s) first="$OPTARG" ;;
    j) threads="$OPTARG" ;;
    h) usage; exit 0 ;;
    *) usage >&2; exit 2 ;;
  esac
done
[[ "$count" =~ ^[1-9][0-9]*$ ]] || { echo "randomized_detector.sh: -n '$count': accepted an integer >= 1" >&2; exit 2; }
[[ "$first" =~ ^[1-9][0-9]*$ ]] || { echo "randomized_detector.sh: -s '$first': accepted an integer >= 1 (0 is no randomization)" >&2; exit 2; }
[[ -z "$threads" || "$threads" =~ ^[1-9][0-9]*$ ]] || { echo "randomized_detector.sh: -j '$threads': accepted an integer >= 1" >&2; exit 2; }
[ -z "$params" ] || [ -f "$params" ] || { echo "randomized_detector.sh: -p '$params': no such file (accepted: a detector parameters YAML)" >&2; exit 2; }
[ -z "$camera" ] || [ -f "$camera" ] || { echo "randomized_detector.sh: -c '$camera': no such file (accepted: a camera asset YAML)" >&2; exit 2; }
[ -x "$bin" ] || { echo "randomized_detector.sh: $bin: not an executable (build first: scripts/setup.sh)" >&2; exit 2; }
mkdir -p "$out"

seeds=()
for ((i = 0; i < count; ++i)); do seeds+=($((first + i))); done
for seed in "${seeds[@]}"; do
  frames="$out/frames_$seed"
  [ -d "$frames" ] || "$bin" render --out "$frames" --rate 2 --msaa 4 --every 10 --quiet \
    --set render.domain_randomization="$seed" ${camera:+--camera "$camera"}
  "$bin" eval-detector --frames "$frames" --mode cold --out "$out/eval_$seed" --quiet \
    ${threads:+--threads "$threads"} ${params:+--params "$params"}
done

python3 - "$out" "$("$bin" --version 2>/dev/null || echo unknown)" "${params:-the shipped parameters}" \
  "${camera:-the default camera}" "${seeds[@]}" <<'PY'
import csv, json, math, os, sys
out, version, params, camera, seeds = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4], sys.argv[5:]
GATE = 9.21  # chi-square, 2 dof, 99 %
def confident_false(path):
    n = 0
    for r in csv.DictReader(open(path)):
        if not r["u_px"]:
            continue
        error, nees = float(r["error_px"] or "nan"), float(r["nees"] or "nan")
        # Not visible (no truth): a fix where that corner is not seen.
        if (not math.isfinite(error) or error > 5.0) and not nees <= GATE:
            n += 1
    return n
def pct(x): return "-" if x is None else f"{100 * x:.1f} %"
def px(x): return "-" if x is None else f"{x:.2f}"
def num(x): return "-" if x is None else f"{x:.2f}"
def world(drawn):
    v = {d["key"].removeprefix("render."): d["value"] for d in drawn}
    parts = [v["ground_cover"]]
    parts.append(f"shoulder {float(v['shoulder_m']):.1f} m")
    parts.append("no blast pad" if float(v["blast_pad_m"]) == 0 else f"blast pad {float(v['blast_pad_m']):.0f} m")
    parts.append(f"{float(v['exposure_ev']):+.2f} EV")
    parts.append("WB " + v["white_balance"].strip("[]").replace(",", "/"))
    parts.append(f"vignetting {v['vignetting']}")
    parts.append(f"blur {v['blur_sigma_px']} px")
    parts.append(f"noise {v['noise_sigma_dn']} DN")
    parts.append("no JPEG" if v["jpeg_quality"] == "0" else f"JPEG q{v['jpeg_quality']}")
    parts.append(f"haze {float(v['visibility']) / 1000:.1f} km")
    parts.append(f"occluder {v['occluder']}")
    return ", ".join(parts)
lines = ["# Runway detector on randomized worlds", "",
         f"`scripts/randomized_detector.sh`, {version}: the default scenario's 14R approach, "
         "`render --rate 2 --msaa 4 --every 10 --set render.domain_randomization=SEED`, "
         f"{camera}, then `eval-detector --mode cold` with {params}. Every drawn value is in "
         "`frames_SEED/randomization.json`.", "",
         "| seed | drawn world | detection (eligible / < 4 km / approach) | RMS < 4 km | gross (> 5 px) | NEES/dof "
         "| confident false fixes | false detections | time per frame (ms) |",
         "|---|---|---|---|---|---|---|---|---|"]
for seed in seeds:
    summary = os.path.join(out, f"eval_{seed}", "detector_summary.json")
    drawn = os.path.join(out, f"frames_{seed}", "randomization.json")
    if not (os.path.exists(summary) and os.path.exists(drawn)):
        continue
    d = json.load(open(summary))
    w = json.load(open(drawn))["keys"]
    lines.append(f"| {seed} | {world(w)} | {pct(d['detection_rate'])} / {pct(d['below_4km']['detection_rate'])} / "
                 f"{pct(d['by_phase']['approach']['detection_rate'])} ({d['corners_eligible']} eligible) | "
                 f"{px(d['below_4km']['rms_px'])} px | {pct(d['gross_rate'])} | {num(d['nees_per_dof'])} | "
                 f"{confident_false(os.path.join(out, f'eval_{seed}', 'detections.csv'))} | "
                 f"{d['false_detection_frames']} of {d['frames_without_runway']} | "
                 f"{d['time_ms_mean']:.1f} / {d['time_ms_p95']:.1f} / {d['time_ms_max']:.1f} |")
open(os.path.join(out, "report.md"), "w").write("\n".join(lines) + "\n")
print("\n".join(lines))
PY
