#!/usr/bin/env bash
# The runway detector campaign, end to end (docs/detector.md): renders the sequences
# (the default LFBO approach to 14R in clear weather and at CAT I, II and III
# visibility, and the approach to the parallel runway 14L used for tuning),
# tunes the detector on 14L, scores the best parameters on the 14R sequence
# that tuning never saw, evaluates every sequence with them in cold and
# tracking mode, and writes one markdown table of the figures.
#
#   scripts/detector_campaign.sh [-o DIR] [-b HYBRIDNAV] [-r RATE] [-e EVERY] [-m MSAA] [-a] [-w]
#
# Defaults: DIR = results/detector, HYBRIDNAV = build/bin/hybridnav, RATE = 2
# frames per second (sequences are rendered once and reused, and so is the tuning
# unless the binary is newer), EVERY = 1
# (tuning uses every 14L frame; N: one in N), MSAA = 4 samples per pixel: the frames
# integrate over the pixel as a camera does, and the detector is told the
# step in which they resolve an edge (edge_quantisation_px = 1 / MSAA) and
# reads the far end's and the edges' pixel areas (far_end_by_grey and
# area_edges 1); -m 0: point-sampled frames (1, and both 0, the built-in
# defaults). -a only assembles DIR/report.md from what is in
# DIR. -w writes the tuned parameters of 4x MSAA frames to the shipped
# assets/detector/msaa4.yaml (what detect, eval-detector and run --video images
# use by default). The fog sequences start at t = 220 s (8.5 km from the threshold), since
# fog hides the runway beyond. About 17 min on 2 cores (12 with the frames rendered).
# Needs bash and python3 (standard library only).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="$root/results/detector"
bin="$root/build/bin/hybridnav"
rate=2
every=1
msaa=4
assemble_only=0
write_asset=0
usage() { sed -n '2,24p' "$0" | sed 's/^# \{0,1\}//'; }
while getopts "o:b:r:e:m:awh" opt; do
  case "$opt" in
    o) out="$OPTARG" ;;
    b) bin="$OPTARG" ;;
    r) rate="$OPTARG" ;;
    e) every="$OPTARG" ;;
    m) msaa="$OPTARG" ;;
    a) assemble_only=1 ;;
    w) write_asset=1 ;;
    h) usage; exit 0 ;;
    *) usage >&2; exit 2 ;;
  esac
done
[[ "$every" =~ ^[1-9][0-9]*$ ]] || { echo "detector_campaign.sh: -e '$every': accepted an integer >= 1" >&2; exit 2; }
[[ "$msaa" =~ ^(0|1|2|4|8|16)$ ]] || { echo "detector_campaign.sh: -m '$msaa': accepted 0, 1, 2, 4, 8 or 16" >&2; exit 2; }
[ -x "$bin" ] || { echo "detector_campaign.sh: $bin: not an executable (build first: scripts/setup.sh)" >&2; exit 2; }
mkdir -p "$out"

render() {  # name, extra arguments
  local name="$1"
  shift
  [ -d "$out/frames_$name" ] || "$bin" render --out "$out/frames_$name" --rate "$rate" --msaa "$msaa" --quiet "$@"
}
if [ "$assemble_only" = 0 ]; then
  # The parameters tuning does not vary: how finely the frames resolve an edge.
  # Anti-aliased frames hold each edge's position in its pixels' areas: the
  # partial-area far end (far_end_by_grey) and edges (area_edges) read them;
  # point-sampled frames do not.
  base=$(python3 -c "import sys; m = int(sys.argv[1]); print('edge_quantisation_px:', 1.0 / m if m > 1 else 1.0)
if m > 1: print('far_end_by_grey: 1'); print('area_edges: 1')" "$msaa")
  # Frames and tuning are reused: a DIR made with another -m would mix them.
  if [ -f "$out/base_params.yaml" ] && [ "$(cat "$out/base_params.yaml")" != "$base" ]; then
    echo "detector_campaign.sh: $out was made with other frames ($(cat "$out/base_params.yaml")); accepted: the same -m, or another -o" >&2
    exit 2
  fi
  echo "$base" > "$out/base_params.yaml"
  render 14R_clear
  render 14L_clear --set trajectory.runway=14L
  for v in cat1 cat2 cat3; do render "14R_$v" --from 220 --set render.visibility=$v; done
  # The tuning is redone when the binary is newer than it (a rebuilt
  # detector makes the old choice stale).
  [ "$out/tune/best_params.yaml" -nt "$bin" ] ||
    "$bin" tune --frames "$out/frames_14L_clear" --every "$every" --score-frames "$out/frames_14R_clear" \
      --params "$out/base_params.yaml" --grid "$root/assets/detector/tune_grid.yaml" --out "$out/tune" --quiet
  if [ "$write_asset" = 1 ]; then
    [ "$msaa" = 4 ] || { echo "detector_campaign.sh: -w writes the 4x MSAA parameters: needs -m 4" >&2; exit 2; }
    { echo "# Runway detector parameters for the renderer's default frames (4 samples per pixel,"
      echo "# render.msaa 4), written by scripts/detector_campaign.sh -w: what \`hybridnav tune\` chose"
      echo "# on the 14L approach, with the base parameters for anti-aliased frames; 14R, which they"
      echo "# are scored on, was never used to choose them (docs/detector.md)."
      grep -v '^#' "$out/tune/best_params.yaml"; } > "$root/assets/detector/msaa4.yaml"
    echo "wrote $root/assets/detector/msaa4.yaml" >&2
  fi
  for s in 14R_clear 14R_cat1 14R_cat2 14R_cat3 14L_clear; do
    for mode in cold track; do
      "$bin" eval-detector --frames "$out/frames_$s" --params "$out/tune/best_params.yaml" --mode "$mode" \
        --out "$out/eval_${s}_$mode" --quiet
    done
  done
fi

python3 - "$out" <<'EOF'
import json, os, sys
out = sys.argv[1]
rows = []
def pct(x): return "-" if x is None else f"{100 * x:.1f} %"
def px(x): return "-" if x is None else f"{x:.2f}"
lines = ["# Runway detector campaign", "",
         "`scripts/detector_campaign.sh` (tuned on 14L, `tune/best_params.yaml`; 14R never used for tuning).", "",
         "Frames and the parameters tuning does not vary: `" + (open(os.path.join(out, "base_params.yaml")).read().strip()
          if os.path.exists(os.path.join(out, "base_params.yaml")) else "built-in") + "` (`base_params.yaml`).", "",
         "Eligible corners: visible, runway at least 20 px wide. Approach: while the landing threshold is ahead.", "",
         "| sequence | mode | detection (eligible) | detection (approach) | RMS < 4 km (px) | p95 < 4 km (px) | gross | NEES/dof | 0-1 km det. / RMS | 1-2 km | 2-4 km | 4-8 km | ms/frame |",
         "|---|---|---:|---:|---:|---:|---:|---:|---|---|---|---|---:|"]
for s in ["14R_clear", "14R_cat1", "14R_cat2", "14R_cat3", "14L_clear"]:
    for mode in ["cold", "track"]:
        f = os.path.join(out, f"eval_{s}_{mode}", "detector_summary.json")
        if not os.path.exists(f): continue
        d = json.load(open(f))
        bins = " | ".join(f"{pct(d['by_range'][b]['detection_rate'])} / {px(d['by_range'][b]['rms_px'])}"
                          for b in ["0-1km", "1-2km", "2-4km", "4-8km"])
        lines.append(f"| {s} | {mode} | {pct(d['detection_rate'])} | {pct(d['by_phase']['approach']['detection_rate'])} | "
                     f"{px(d['below_4km']['rms_px'])} | {px(d['below_4km']['p95_px'])} | {pct(d['gross_rate'])} | "
                     f"{px(d['nees_per_dof'])} | {bins} | {d['time_ms_mean']:.1f} |")
open(os.path.join(out, "report.md"), "w").write("\n".join(lines) + "\n")
print("\n".join(lines))
EOF
