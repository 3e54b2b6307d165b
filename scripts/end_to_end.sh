#!/usr/bin/env bash
# Image-to-navigation on lfbo_approach, measured (docs/end_to_end.md): Monte
# Carlo campaigns of `hybridnav montecarlo` with the same seeds,
#  - images:    GNSS, baro and video from rendered frames through the detector
#               (--video images: 4x MSAA frames, the shipped detector parameters);
#  - geometry:  GNSS, baro and video from the geometry, its white noise set to
#               the detector's measured error (RMS per axis of the image
#               campaign's first run, from its video.csv);
#  - geometry_model: the same with the detector's error model fitted to that
#               video.csv (scripts/corner_error_model.py: by range, phase,
#               line and axis, correlated in time and between corners), drawn
#               afresh in every run, and model_1 .. model_R: one draw of it
#               shared by the 20 runs, as the image runs share their frames;
#  - gnss_baro: GNSS and baro alone;
#  - cat1, cat2, cat3: the image campaign at the RVR of each ICAO category, and
#    GNSS and baro alone for the same seeds;
# the detector scored on its own on the default approach (every 10th frame,
# cold start, `detect`'s default parameters); and one markdown report of the
# figures against what they are required to be.
#
#   scripts/end_to_end.sh [-n RUNS] [-c CAT_RUNS] [-r DRAWS] [-o DIR] [-b HYBRIDNAV] [-B DEG] [-f] [-a]
#
# Defaults: 20 runs (5 per visibility category; -c 0: none), 12 draws of the detector's
# error model (a geometry campaign takes seconds), DIR = results/end_to_end,
# HYBRIDNAV = build/bin/hybridnav. A campaign whose summary.json exists and that ran with
# the same arguments, the same binary (its --version) and the same content of the files
# they name (DIR/NAME.args; a folder of an older script has none or another, so all run
# again) is kept (-f: run every campaign again); the report shows only this invocation's
# campaigns. DIR may not contain white space. -a only assembles DIR/report.md. -B DEG
# gives every campaign a camera misalignment drawn per run (one sigma per
# axis, video.boresight_sigma_deg, estimated by the filter): each image run
# then sees its own frames, not the same ones. An image run
# renders about 1900 frames (from 10 km in); on an idle 2-core machine a run
# takes a few minutes. Needs bash and python3 (standard library only).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
runs=20
cat_runs=5
draws=12
out="$root/results/end_to_end"
bin="$root/build/bin/hybridnav"
force=0
assemble_only=0
boresight=""
invocation="scripts/end_to_end.sh $*"
usage() { sed -n '2,34p' "$0" | sed 's/^# \{0,1\}//'; }
while getopts "n:c:r:o:b:B:fah" opt; do
  case "$opt" in
    n) runs="$OPTARG" ;;
    c) cat_runs="$OPTARG" ;;
    r) draws="$OPTARG" ;;
    o) out="$OPTARG" ;;
    b) bin="$OPTARG" ;;
    B) boresight="$OPTARG" ;;
    f) force=1 ;;
    a) assemble_only=1 ;;
    h) usage; exit 0 ;;
    *) usage >&2; exit 2 ;;
  esac
done
for v in "$runs" "$draws"; do
  [[ "$v" =~ ^[1-9][0-9]*$ ]] || { echo "end_to_end.sh: run count '$v': accepted an integer >= 1" >&2; exit 2; }
done
[[ "$cat_runs" =~ ^(0|[1-9][0-9]*)$ ]] || { echo "end_to_end.sh: -c '$cat_runs': accepted an integer >= 0 without leading zeros (0: no fog campaigns)" >&2; exit 2; }
[[ "$assemble_only" == 1 || -x "$bin" ]] || { echo "end_to_end.sh: $bin: not an executable (build first)" >&2; exit 2; }
command -v python3 >/dev/null || { echo "end_to_end.sh: python3 is needed" >&2; exit 2; }
[[ -z "$boresight" || "$boresight" =~ ^[0-9]+(\.[0-9]+)?$ ]] ||
  { echo "end_to_end.sh: -B '$boresight': accepted a camera misalignment in degrees, e.g. 0.05" >&2; exit 2; }
common=()
[[ -n "$boresight" ]] && common=(--set "video.boresight_sigma_deg=$boresight")
[[ "$out" =~ [[:space:]] ]] && { echo "end_to_end.sh: -o '$out': accepted a folder path without white space" >&2; exit 2; }
[[ "$assemble_only" == 0 || -f "$out/commands.txt" ]] ||
  { echo "end_to_end.sh: $out/commands.txt: not found (run without -a first)" >&2; exit 2; }
mkdir -p "$out"
commands="$out/commands.txt"

campaign() {  # name, arguments of montecarlo
  local name="$1"
  shift
  set -- "$@" "${common[@]}"
  echo "$bin montecarlo --out $out/$name $*" >>"$commands"  # kept or run, it is what the report shows
  # A campaign is kept only when it ran with these very arguments, this very binary
  # (its --version names the commit) and the same content of every file an argument
  # names (an error model refitted to new detections): DIR/NAME.args. Results of
  # anything else are run again, never relabelled.
  local args="$*" a f
  args+=$'\n'"$("$bin" --version)"
  for a in "$@"; do
    f="${a#*=}"
    [[ -f "$f" ]] && args+=$'\n'"$(sha256sum "$f")"
  done
  if [[ "$force" == 0 && -f "$out/$name/summary.json" && -f "$out/$name.args" && "$(cat "$out/$name.args")" == "$args" ]]; then
    echo "== $name: kept" >&2
    return 0
  fi
  rm -rf "$out/$name" "$out/$name.args"
  echo "== $name: $bin montecarlo --out $out/$name $*" >&2
  "$bin" montecarlo --out "$out/$name" "$@" >"$out/$name.log" 2>&1 ||
    { echo "end_to_end.sh: campaign $name failed, see $out/$name.log" >&2; exit 1; }
  printf '%s\n' "$args" >"$out/$name.args"
}

if [[ "$assemble_only" == 0 ]]; then
  echo "# $invocation" >"$commands"
  campaign images --runs "$runs" --sensors gnss,baro,video --video images --quiet
  # The detector's measured error, per axis, over the first image run.
  noise=$(python3 - "$out/images/video.csv" <<'PY'
import csv, math, sys
e2, n = 0.0, 0
for r in csv.DictReader(open(sys.argv[1])):
    if "nan" in (r["det_u_px"], r["truth_u_px"]):
        continue
    e2 += (float(r["det_u_px"]) - float(r["truth_u_px"])) ** 2 + (float(r["det_v_px"]) - float(r["truth_v_px"])) ** 2
    n += 2
print(f"{math.sqrt(e2 / n):.3f}")
PY
)
  echo "$noise" >"$out/detector_noise_px.txt"
  campaign geometry --runs "$runs" --sensors gnss,baro,video --set "video.noise_px=$noise" --quiet
  # The detector's error model, fitted to the first image run; the image
  # runs' filter settings (the corner bias states) for the reference.
  echo "python3 scripts/corner_error_model.py $out/images/video.csv $out/detector_error_model.yaml" >>"$commands"
  python3 "$root/scripts/corner_error_model.py" "$out/images/video.csv" "$out/detector_error_model.yaml"
  model_sets=(--set "video.noise_model=$out/detector_error_model.yaml" --set video.bias_sigma_px=0.07)
  campaign geometry_model --runs "$runs" --sensors gnss,baro,video "${model_sets[@]}" --quiet
  for k in $(seq 1 "$draws"); do
    campaign "model_$k" --runs "$runs" --sensors gnss,baro,video "${model_sets[@]}" \
      --set "video.noise_model_seed=$((1000 + k))" --quiet
  done
  campaign gnss_baro --runs "$runs" --sensors gnss,baro --quiet
  for v in $([[ "$cat_runs" != 0 ]] && echo cat1 cat2 cat3); do
    campaign "$v" --runs "$cat_runs" --sensors gnss,baro,video --video images --set "render.visibility=$v" --quiet
    campaign "${v}_gnss_baro" --runs "$cat_runs" --sensors gnss,baro --set "render.visibility=$v" --quiet
  done
  # The detector on its own: the default approach, every 10th frame, cold start, default parameters.
  echo "$bin render --out $out/frames_every10 --every 10" >>"$commands"
  echo "$bin eval-detector --frames $out/frames_every10 --out $out/eval_every10 --mode cold" >>"$commands"
  if [[ "$force" == 1 || ! -f "$out/eval_every10/detector_summary.json" ]]; then
    rm -rf "$out/frames_every10" "$out/eval_every10"
    "$bin" render --out "$out/frames_every10" --every 10 --quiet
    "$bin" eval-detector --frames "$out/frames_every10" --out "$out/eval_every10" --mode cold --quiet
  fi
fi

python3 - "$out" "$commands" <<'PY'
import csv, json, math, os, re, sys

out, commands = sys.argv[1], sys.argv[2]
with open(commands) as f:
    cmds = [l.rstrip() for l in f if l.strip()]
# Only the campaigns this invocation ran or kept (commands.txt), with the
# misalignment they ran with: a folder's older results are not reported.
listed = {m.group(1) for l in cmds for m in [re.search(r" montecarlo --out \S*/([^/ ]+) ", l)] if m}
m = re.search(r"video\.boresight_sigma_deg=(\S+)", "\n".join(cmds))
boresight = m.group(1) if m and float(m.group(1)) > 0 else ""
def load(name):
    path = os.path.join(out, name, "summary.json")
    return json.load(open(path)) if name in listed and os.path.isfile(path) else None
S = {n: load(n) for n in ("images", "geometry", "geometry_model", "gnss_baro", "cat1", "cat2", "cat3",
                          "cat1_gnss_baro", "cat2_gnss_baro", "cat3_gnss_baro")}
draws = []
while load(f"model_{len(draws) + 1}"):
    draws.append(load(f"model_{len(draws) + 1}"))
def fmt(v):
    return "-" if v is None or v != v else f"{v:.3g}"
def p95(name, win, key):
    s = S.get(name)
    w = s and s["windows"].get(win)
    return w["p95"][key] if w else float("nan")

lines = ["# Image-to-navigation on lfbo_approach\n"]
if cmds and cmds[0].startswith("# "):
    lines.append(f"Reproduce: `{cmds[0][2:]}`, which ran:\n")
    lines.append("```")
    lines += cmds[1:]
    lines.append("```\n")
img, geo, base = S["images"], S["geometry"], S["gnss_baro"]
if img and geo and base:
    noise = open(os.path.join(out, "detector_noise_px.txt")).read().strip()
    lines.append(f"{img['runs']} runs each, seeds {img['seed']} to {img['seed'] + img['runs'] - 1}, class A, "
                 f"gps+gal-dual, closed loop. Geometry video: white noise {noise} px per axis, the RMS error of the "
                 "detector in the first image run."
                 + (f" Every campaign with a camera misalignment drawn per run, {boresight} deg per axis (one sigma), "
                    "estimated by the filter: each image run sees its own frames." if boresight else "") + "\n")
    lines.append("| window | parameter | GNSS + baro | geometry video | images | images / geometry | images / GNSS + baro |")
    lines.append("|---|---|---|---|---|---|---|")
    checks = []
    for win in ("last_60s", "rollout", "video", "final_approach", "all"):
        for key in ("cross_track_m", "along_track_m", "alt_m", "north_m", "east_m", "hvel_mps", "vvel_mps", "heading_deg"):
            b, g, i = p95("gnss_baro", win, key), p95("geometry", win, key), p95("images", win, key)
            lines.append(f"| {win} | {key} | {fmt(b)} | {fmt(g)} | {fmt(i)} | {i / g:.2f} | {i / b:.2f} |")
            if win in ("last_60s", "rollout") and key in ("cross_track_m", "alt_m"):
                checks.append((win, key, b, g, i))
    lines.append("\nRequired: over `last_60s` and `rollout`, 95 % cross-track and altitude within 20 % of the "
                 "geometry video and at most half of GNSS and baro alone.\n")
    for win, key, b, g, i in checks:
        ok20 = abs(i / g - 1.0) <= 0.2
        lines.append(f"- {win} {key}: images {fmt(i)} m, geometry {fmt(g)} m ({100 * (i / g - 1):+.0f} %: "
                     + ("within 20 %" if ok20 else ("better than the geometry by more than 20 %" if i < g else "**worse by more than 20 %**"))
                     + f"), {100 * i / b:.0f} % of GNSS and baro (" + ("at most half: yes" if i <= 0.5 * b else "**over half**") + ")")
    if S["geometry_model"] and draws:
        lines.append("\n### Against the detector's error model\n")
        lines.append("The geometry video with the error model fitted to the first image run's detections "
                     "(`detector_error_model.yaml`: by range, in the air and on the ground, per threshold line and "
                     "axis, correlated in time and between the two corners of a line), the image runs' filter "
                     "settings (corner bias states of 0.07 px). Drawn afresh in every run, and in "
                     f"{len(draws)} campaigns each of which shares one draw among its {img['runs']} runs, as the "
                     "image runs share their frames (the like-for-like reference: its spread is how much one image "
                     "campaign's figure can move by the detector's errors alone).\n")
        lines.append("| window | parameter | images | model, afresh per run | images / it | model, one draw per campaign: median (min - max) | images / median | draws below the images |")
        lines.append("|---|---|---|---|---|---|---|---|")
        model_checks = []
        for win in ("last_60s", "rollout", "video"):
            for key in ("cross_track_m", "alt_m", "along_track_m", "hvel_mps", "vvel_mps", "heading_deg"):
                i, g = p95("images", win, key), p95("geometry_model", win, key)
                v = sorted(d["windows"][win]["p95"][key] for d in draws if win in d["windows"])
                med = (v[(len(v) - 1) // 2] + v[len(v) // 2]) / 2
                lines.append(f"| {win} | {key} | {fmt(i)} | {fmt(g)} | {i / g:.2f} | {fmt(med)} ({fmt(v[0])} - {fmt(v[-1])}) | "
                             f"{i / med:.2f} | {sum(x < i for x in v)} of {len(v)} |")
                if win in ("last_60s", "rollout") and key in ("cross_track_m", "alt_m"):
                    model_checks.append((win, key, i, med, v))
        lines.append("\nRequired: within 20 % of the reference (here the median of the one-draw campaigns):\n")
        for win, key, i, med, v in model_checks:
            r = i / med - 1
            lines.append(f"- {win} {key}: images {fmt(i)} m, model {fmt(med)} m ({100 * r:+.0f} %: "
                         + ("within 20 %" if abs(r) <= 0.2 else ("better than the model by more than 20 %" if r < 0 else "**worse by more than 20 %**"))
                         + f"; {sum(x < i for x in v)} of {len(v)} draws below the images)")
    band = 1.96 * (18.0 / img["runs"]) ** 0.5
    for n in ("images", "geometry", "geometry_model", "gnss_baro"):
        if not S[n]:
            continue
        nees = S[n]["consistency"]["nees_mean"]
        lines.append(f"- mean NEES, {n}: {fmt(nees)} (95 % band of one epoch's mean over {S[n]['runs']} runs: "
                     f"[{9 - band:.2f}, {9 + band:.2f}])")
    v = img["sources"]["video"]
    u = img["sensor_updates"]["video"]
    lines.append(f"- video (all image runs): {fmt(v['frames_rendered'])} frames rendered, "
                 f"{fmt(v['frames_with_detection'])} with a detection, {fmt(v['cold_starts'])} cold starts, "
                 f"{fmt(v['corners_detected'])} of {fmt(v['corners_visible'])} visible corners detected, "
                 f"{fmt(v['detected_over_5px'])} detections more than 5 px from the truth, "
                 f"{fmt(v['accepted_over_5px'])} of them fused; {u['accepted']} fused, {u['rejected_gate']} gated; "
                 f"mean NIS per dof {fmt(u['nis_mean_per_dof'])}")
    t = img["timing"]
    lines.append(f"- time per image run: {fmt(img['wall_s'] / img['runs'] * min(2, img['runs']))} s of wall time per run "
                 f"on 2 threads ({fmt(img['wall_s'])} s for {img['runs']}); per run: render "
                 f"{fmt(t['render_s'] / img['runs'])} s, detect {fmt(t['detect_s'] / img['runs'])} s, run loop "
                 f"{fmt(t['run_loop_s_per_run'])} s, of which waiting for frames {fmt(t['waiting_for_frames_s'] / img['runs'])} s")
    lines.append("")

# Visibility: the same runs in fog.
if all(S.get(n) for n in ("cat1", "cat2", "cat3")):
    lines.append("## Fog: CAT I, II and III\n")
    lines.append("| category | worse than GNSS + baro anywhere | frames with a detection | corners detected / visible | gated | fused more than 5 px off |")
    lines.append("|---|---|---|---|---|---|")
    for c in ("cat1", "cat2", "cat3"):
        s, b = S[c], S[c + "_gnss_baro"]
        worse = []
        for win in s["windows"]:
            for key, v in s["windows"][win]["p95"].items():
                a = b["windows"].get(win, {}).get("p95", {}).get(key)
                if a is not None and v > a * 1.02 + 1e-3:
                    worse.append(f"{win} {key} {fmt(a)} -> {fmt(v)}")
        m = s["sources"]["video"]
        lines.append(f"| {c} | {'none' if not worse else '; '.join(worse)} | {fmt(m['frames_with_detection'])} of "
                     f"{fmt(m['frames_rendered'])} | {fmt(m['corners_detected'])} / {fmt(m['corners_visible'])} | "
                     f"{fmt(m['gated'])} | {fmt(m['accepted_over_5px'])} |")
    lines.append("")
    # Detection by range, from the first run's video.csv of each category.
    lines.append("Share of the visible threshold corners detected, by the corner's distance from the camera "
                 "(first run of each category, video.csv):\n")
    bins = [(0, 1000), (1000, 2000), (2000, 4000), (4000, 8000), (8000, 1e9)]
    lines.append("| visibility | " + " | ".join(f"{int(a / 1000)}-{int(b / 1000)} km" if b < 1e9 else f">{int(a / 1000)} km" for a, b in bins) + " |")
    lines.append("|---|" + "---|" * len(bins))
    for c in ("images", "cat1", "cat2", "cat3"):
        path = os.path.join(out, c, "video.csv")
        if not os.path.isfile(path):
            continue
        counts = [[0, 0] for _ in bins]
        for r in csv.DictReader(open(path)):
            if r["truth_u_px"] == "nan" or r["range_m"] == "nan":
                continue
            d = float(r["range_m"])
            for j, (a, b) in enumerate(bins):
                if a <= d < b:
                    counts[j][0] += 1
                    counts[j][1] += r["det_u_px"] != "nan"
        lines.append(f"| {c if c != 'images' else 'clear'} | " + " | ".join(
            (f"{100.0 * k / n:.0f} % of {n}" if n else "-") for n, k in counts) + " |")
    lines.append("")

ev = os.path.join(out, "eval_every10", "detector_summary.json")
if os.path.isfile(ev):
    e = json.load(open(ev))
    gt = [r for r in csv.DictReader(open(os.path.join(out, "frames_every10", "groundtruth.csv")))
          if r["visible"] == "1" and r["corner"] in ("near_left", "near_right", "far_left", "far_right")
          and float(r["range_m"]) < 4000.0]
    det = {(r["frame"], r["corner"]): r for r in csv.DictReader(open(os.path.join(out, "eval_every10", "detections.csv")))}
    errs = [float(det[(r["frame"], r["corner"])]["error_px"]) for r in gt
            if (r["frame"], r["corner"]) in det and det[(r["frame"], r["corner"])]["error_px"] != "nan"]
    rms = math.sqrt(sum(x * x for x in errs) / len(errs)) if errs else float("nan")
    gross = sum(x > 5.0 for x in errs)
    lines.append("## The detector on its own\n")
    lines.append("The default approach rendered with the defaults (4x MSAA), every 10th frame, cold start, "
                 "`detect`'s default parameters (assets/detector/msaa4.yaml). Visible corners within 4 km of the "
                 "camera, roll-out included:\n")
    lines.append("| criterion | required | measured |")
    lines.append("|---|---|---|")
    lines.append(f"| detected | >= 95 % | {100.0 * len(errs) / len(gt):.1f} % ({len(errs)} of {len(gt)}) |")
    lines.append(f"| RMS error | <= 0.7 px | {rms:.2f} px |")
    lines.append(f"| gross (> 5 px) | <= 0.5 % | {100.0 * gross / max(1, len(errs)):.1f} % ({gross}) |")
    lines.append(f"\nThe evaluation's own tables: `{os.path.join(out, 'eval_every10', 'report.md')}`.\n")

with open(os.path.join(out, "report.md"), "w") as f:
    f.write("\n".join(lines))
print(os.path.join(out, "report.md"))
PY
