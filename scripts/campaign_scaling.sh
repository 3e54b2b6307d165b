#!/usr/bin/env bash
# How a Monte Carlo campaign scales over MPI ranks on this machine
# (docs/campaigns.md, "Scaling"): the same campaign run by 1 rank and by 2
# ranks of one thread each (mpirun), and by one process of 2 threads, each
# REPEATS times, in turn; prints the median of each phase's wall time and CPU
# time (campaign.json) and the speed-up of the whole command over 1 rank.
# The CPU times hold on a machine loaded by other work; the wall times do not.
#
#   scripts/campaign_scaling.sh [-n RUNS] [-r REPEATS] [-b HYBRIDNAV] [-- montecarlo options]
#
# Defaults: 16 runs of the default scenario (GNSS and baro, 390 s), 3 repeats,
# build/bin/hybridnav. Needs mpirun (openmpi-bin) and python3.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
runs=16
repeats=3
bin="$root/build/bin/hybridnav"
while getopts "n:r:b:" option; do
  case "$option" in
    n) runs="$OPTARG" ;;
    r) repeats="$OPTARG" ;;
    b) bin="$OPTARG" ;;
    *) echo "usage: $0 [-n RUNS] [-r REPEATS] [-b HYBRIDNAV] [-- montecarlo options]" >&2; exit 2 ;;
  esac
done
shift $((OPTIND - 1))
mpirun_flags=(--oversubscribe)
[ "$(id -u)" = 0 ] && mpirun_flags+=(--allow-run-as-root)

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
echo "campaign_scaling: $runs runs, $repeats repeats, load $(cut -d' ' -f1-3 /proc/loadavg) on $(nproc) cores" >&2
for repeat in $(seq 1 "$repeats"); do
  for config in ranks1 ranks2 threads2; do
    out="$work/$config-$repeat"
    case "$config" in
      ranks1) command=(mpirun "${mpirun_flags[@]}" -np 1 "$bin" montecarlo --threads 1) ;;
      ranks2) command=(mpirun "${mpirun_flags[@]}" -np 2 "$bin" montecarlo --threads 1) ;;
      threads2) command=("$bin" montecarlo --threads 2) ;;
    esac
    start=$(date +%s.%N)
    "${command[@]}" --out "$out" --runs "$runs" --quiet "$@"
    end=$(date +%s.%N)
    echo "$config $repeat $start $end $out/campaign.json" >> "$work/index"
    echo "campaign_scaling: $config, repeat $repeat: $(python3 -c "print(f'{$end - $start:.1f}')") s" >&2
  done
done

python3 - "$work/index" <<'EOF'
import json, statistics, sys
rows = {}
for line in open(sys.argv[1]):
    config, repeat, start, end, path = line.split()
    m = json.load(open(path))
    ranks = m["phases"]
    slowest = lambda key: max(r.get(key, 0.0) for r in ranks)
    total = lambda key: sum(r.get(key, 0.0) for r in ranks)
    p = m["pooling"]
    rows.setdefault(config, []).append({
        "command": float(end) - float(start),
        "startup": slowest("startup_s"), "startup_cpu": slowest("startup_cpu_s"),
        "trajectory": slowest("trajectory_s"), "trajectory_cpu": slowest("trajectory_cpu_s"),
        "runs": slowest("runs_s"), "runs_cpu": total("runs_cpu_s"),
        "wait": ranks[0].get("wait_s", 0.0),
        "read": p["read_records_s"], "read_cpu": p["read_records_cpu_s"],
        "write": p["statistics_and_write_s"], "write_cpu": p["statistics_and_write_cpu_s"],
    })
names = {"ranks1": "1 rank x 1 thread", "ranks2": "2 ranks x 1 thread", "threads2": "1 process x 2 threads"}
keys = ["command", "startup", "startup_cpu", "trajectory", "trajectory_cpu", "runs", "runs_cpu", "wait",
        "read", "read_cpu", "write", "write_cpu"]
median = {c: {k: statistics.median(r[k] for r in rs) for k in keys} for c, rs in rows.items()}
print("| configuration | command (s) | start-up wall / CPU (s) | trajectory wall / CPU (s) | runs wall / CPU (s) "
      "| rank 0 waits (s) | read records wall / CPU (s) | statistics and files wall / CPU (s) | speed-up |")
print("|---|---|---|---|---|---|---|---|---|")
for c in ["ranks1", "ranks2", "threads2"]:
    if c not in median:
        continue
    m = median[c]
    speedup = median["ranks1"]["command"] / m["command"]
    print(f"| {names[c]} | {m['command']:.2f} | {m['startup']:.2f} / {m['startup_cpu']:.2f} | "
          f"{m['trajectory']:.2f} / {m['trajectory_cpu']:.2f} | {m['runs']:.2f} / {m['runs_cpu']:.2f} | "
          f"{m['wait']:.2f} | {m['read']:.3f} / {m['read_cpu']:.3f} | {m['write']:.2f} / {m['write_cpu']:.2f} | "
          f"{speedup:.2f} |")
print(f"\nMedians of {len(rows['ranks1'])} repeats; runs CPU is summed over the ranks, the other phases are the "
      "slowest rank's (start-up and trajectory) or rank 0's.")
EOF
