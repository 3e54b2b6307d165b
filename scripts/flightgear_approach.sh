#!/usr/bin/env bash
# An approach rendered by FlightGear, a program hybridnav does not contain, with
# ground-truth runway corners and the detector's score on it (docs/detector.md,
# "An independent image source: FlightGear"). Not run in CI: it needs FlightGear
# (Debian 12 package flightgear 2020.3, about 1.8 GB with its data), Xvfb and
# xwd, and takes 5 to 10 min on 2 cores with Mesa's software OpenGL.
#
#   scripts/flightgear_approach.sh [-o DIR] [-a ICAO] [-r RWY] [-n FRAMES] [--from M]
#       [--to M] [--hfov DEG] [-b HYBRIDNAV] [--no-eval] [--keep-running] [--install] [-h]
#
# Defaults: DIR = results/flightgear_approach, ICAO RWY = PHNL 08L (FlightGear's
# bundled scenery covers Hawaii and western Iceland), FRAMES = 12 from --from 4000
# to --to 300 m, --hfov 45 deg (1280x1024), HYBRIDNAV = /work/e2e-bin/hybridnav_fg
# if present, else build/bin/hybridnav. --no-eval: frames and labels only;
# --keep-running: leave Xvfb (display :77) and FlightGear (props port 5401)
# running afterwards; --install: apt-get install the packages below first.
#
# Steps: reads the runway's ends from FlightGear's apt.dat; starts Xvfb and
# FlightGear (null FDM, the sim frozen, noon, no weather fetch, no AI, no random
# objects); measures the rendered ground's height over both runway ends
# (FlightGear's /position/ground-elev-m); plans FRAMES camera poses on the
# centreline and a 3 deg glide path aimed 300 m past the threshold, spaced
# geometrically from --from to --to metres before the threshold; places the
# camera for each frame through
# the property server (--props), waits until two grabs of the display are equal
# (the tiles are in), grabs the X display with xwd into DIR/images/NNNNNN.png and
# logs the pose FlightGear reports into DIR/poses.csv; projects the four threshold
# corners with a pinhole model of FlightGear's view (DIR/labelme/*.json,
# DIR/truth.csv, DIR/camera.yaml, DIR/overlay/*.png with the corners drawn); runs
# `hybridnav eval-detector --images DIR/images --labels DIR/labelme --out DIR/eval`
# and writes DIR/score.md (the figures by corner range). Xvfb and FlightGear are
# stopped on exit, whatever the exit (trap).
# Needs: /usr/games/fgfs (package flightgear), Xvfb (xvfb), xwd
# (x11-apps), /usr/bin/python3 with numpy and OpenCV (python3-numpy,
# python3-opencv). Nothing is installed unless --install is given.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="$root/results/flightgear_approach"
airport=PHNL
runway=08L
frames=12
from_m=4000
to_m=300
hfov=45
bin="/work/e2e-bin/hybridnav_fg"
[[ -x "$bin" ]] || bin="$root/build/bin/hybridnav"
do_eval=1
keep=0
install=0
display_number=77
port=5401
fg_root="${FG_ROOT:-/usr/share/games/flightgear}"
fgfs="${FGFS:-/usr/games/fgfs}"
python=/usr/bin/python3

usage() { sed -n '2,/^set -euo/p' "${BASH_SOURCE[0]}" | sed '$d' | sed 's/^# \{0,1\}//'; }

while [[ $# -gt 0 ]]; do
  case "$1" in
    -o) out="$2"; shift 2 ;;
    -a) airport="$2"; shift 2 ;;
    -r) runway="$2"; shift 2 ;;
    -n) frames="$2"; shift 2 ;;
    --from) from_m="$2"; shift 2 ;;
    --to) to_m="$2"; shift 2 ;;
    --hfov) hfov="$2"; shift 2 ;;
    -b) bin="$2"; shift 2 ;;
    --no-eval) do_eval=0; shift ;;
    --keep-running) keep=1; shift ;;
    --install) install=1; shift ;;
    -h|--help) usage; exit 0 ;;
    *) echo "flightgear_approach.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done

if [[ $install == 1 ]]; then
  apt-get update
  DEBIAN_FRONTEND=noninteractive apt-get install -y flightgear xvfb x11-apps python3-numpy python3-opencv
fi

missing=()
[[ -x "$fgfs" ]] || missing+=("fgfs ($fgfs): package flightgear")
[[ -f "$fg_root/Airports/apt.dat.gz" ]] || missing+=("FlightGear data ($fg_root/Airports/apt.dat.gz): package flightgear-data-all")
command -v Xvfb >/dev/null || missing+=("Xvfb: package xvfb")
command -v xwd >/dev/null || missing+=("xwd: package x11-apps")
"$python" -c 'import numpy, cv2' 2>/dev/null || missing+=("numpy and cv2 for $python: packages python3-numpy python3-opencv")
if [[ ${#missing[@]} -gt 0 ]]; then
  echo "flightgear_approach.sh: missing:" >&2
  printf '  %s\n' "${missing[@]}" >&2
  echo "install them with: DEBIAN_FRONTEND=noninteractive apt-get install -y flightgear xvfb x11-apps python3-numpy python3-opencv" >&2
  echo "(or run this script with --install)" >&2
  exit 2
fi
if [[ $do_eval == 1 && ! -x "$bin" ]]; then
  echo "flightgear_approach.sh: no hybridnav at '$bin' (-b HYBRIDNAV, or --no-eval)" >&2
  exit 2
fi

export PATH="$PATH:/usr/games"
truth="$root/scripts/flightgear_truth.py"
mkdir -p "$out"
rm -rf "$out/images" "$out/labelme" "$out/overlay" "$out/eval"
start_s=$(date +%s)

"$python" "$truth" runway --apt "$fg_root/Airports/apt.dat.gz" --airport "$airport" --runway "$runway" --out "$out/runway_apt.json"

xvfb_pid=""
fg_pid=""
stop() {
  # FlightGear first (it holds the display), then Xvfb; TERM, then KILL after 20 s.
  for pid in $fg_pid $xvfb_pid; do
    if kill -0 "$pid" 2>/dev/null; then
      kill -TERM "$pid" 2>/dev/null || true
      for _ in $(seq 20); do kill -0 "$pid" 2>/dev/null || break; sleep 1; done
      kill -KILL "$pid" 2>/dev/null || true
    fi
  done
}
[[ $keep == 1 ]] || trap stop EXIT

if [[ -e /tmp/.X11-unix/X$display_number ]]; then
  echo "flightgear_approach.sh: display :$display_number is in use (/tmp/.X11-unix/X$display_number)" >&2
  exit 2
fi
nice -n 10 Xvfb ":$display_number" -screen 0 1280x1024x24 -nolisten tcp >"$out/xvfb.log" 2>&1 &
xvfb_pid=$!
sleep 2
read -r lat lon < <("$python" -c 'import json, sys; r = json.load(open(sys.argv[1]))["landing"]; print(r["lat_deg"], r["lon_deg"])' "$out/runway_apt.json")
# The options: FlightGear's `fgfs --help --verbose` (2020.3). DBUS_FATAL_WARNINGS=0:
# without a session bus libdbus aborts fgfs on a failed assertion. The ALS sky dome
# and shader quality 0 keep a frame near 1 s with llvmpipe; with the defaults the
# first frame had not finished after 10 min.
DISPLAY=":$display_number" DBUS_FATAL_WARNINGS=0 FG_ROOT="$fg_root" nice -n 10 "$fgfs" \
  --fg-root="$fg_root" --launcher=false --aircraft=ufo --fdm=null \
  --lat="$lat" --lon="$lon" --altitude=300 --heading=0 --pitch=-90 --roll=0 \
  --timeofday=noon --disable-real-weather-fetch --disable-terrasync --geometry=1280x1024 \
  --disable-sound --disable-random-objects --disable-random-vegetation --disable-random-buildings \
  --disable-ai-models --disable-ai-traffic --disable-clouds --disable-clouds3d --disable-hud \
  --disable-splash-screen --disable-specular-highlight --disable-distance-attenuation \
  --disable-horizon-effect --disable-rembrandt --visibility=20000 \
  --prop:/sim/rendering/shaders/skydome=false --prop:/sim/rendering/shaders/quality-level=0 \
  --prop:/sim/rendering/particles=false --prop:/sim/menubar/visibility=false \
  --props="$port" >"$out/fgfs.log" 2>&1 &
fg_pid=$!
echo "flightgear_approach.sh: Xvfb $xvfb_pid, fgfs $fg_pid; waiting for the property server on port $port" >&2
for i in $(seq 300); do
  kill -0 "$fg_pid" 2>/dev/null || { echo "flightgear_approach.sh: fgfs exited; see $out/fgfs.log" >&2; exit 1; }
  if "$python" - "$port" <<'EOF' 2>/dev/null; then break; fi
import socket, sys
s = socket.create_connection(("127.0.0.1", int(sys.argv[1])), timeout=60)
s.sendall(b"data\r\nget /sim/sceneryloaded\r\n")
sys.exit(0 if s.makefile().readline().strip() == "true" else 1)
EOF
  sleep 2
  [[ $i == 300 ]] && { echo "flightgear_approach.sh: no scenery after 10 min" >&2; exit 1; }
done
echo "flightgear_approach.sh: FlightGear ready after $(( $(date +%s) - start_s )) s" >&2

"$python" "$truth" measure --runway "$out/runway_apt.json" --port "$port" --display ":$display_number" \
  --out "$out/runway.json"
"$python" "$truth" plan --runway "$out/runway.json" --frames "$frames" --from-m "$from_m" --to-m "$to_m" \
  --hfov-deg "$hfov" --out "$out/plan.csv"
"$python" "$truth" drive --plan "$out/plan.csv" --port "$port" --display ":$display_number" --out "$out"
[[ $keep == 1 ]] || stop
"$python" "$truth" label --runway "$out/runway.json" --out "$out"
if [[ $do_eval == 1 ]]; then
  "$bin" eval-detector --images "$out/images" --labels "$out/labelme" --out "$out/eval" --quiet
  "$python" "$truth" score --out "$out"
fi
echo "flightgear_approach.sh: done in $(( $(date +%s) - start_s )) s: $out" >&2
