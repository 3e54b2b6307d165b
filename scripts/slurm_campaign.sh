#!/usr/bin/env bash
# A hybridnav Monte Carlo campaign as one Slurm job (docs/campaigns.md): one
# MPI task (rank) per --ntasks, each running its share of the seeds on its
# --cpus-per-task cores; rank 0 pools the runs and writes the result folder.
# Submitting the same command again completes a campaign that was cancelled,
# timed out or crashed: when DIR.partial holds an unfinished campaign, --resume
# is added and only the missing runs are run.
#
#   sbatch [sbatch options] scripts/slurm_campaign.sh --out DIR [montecarlo options]
#   e.g. sbatch --ntasks=64 --cpus-per-task=2 --time=12:00:00 scripts/slurm_campaign.sh \
#          --out results/mc_images --runs 256 --sensors gnss,baro,video --video images
#
# The options after the script are those of `hybridnav montecarlo` (its
# --help); --threads defaults to the task's cores. DIR must be on a file
# system every node of the job sees (home or scratch): each rank writes its
# runs' records there. Environment:
#   HYBRIDNAV         the program (default: build/bin/hybridnav of the submit directory)
#   HYBRIDNAV_LAUNCH  srun or mpirun (default: srun when it offers --mpi=pmix, else mpirun)
#   HYBRIDNAV_MPIRUN_FLAGS  extra mpirun flags (e.g. --allow-run-as-root --oversubscribe)
# Exit code: the campaign's (0 complete, 1 runs failed, 2 bad input).
#
#SBATCH --job-name=hybridnav-montecarlo
#SBATCH --ntasks=4
#SBATCH --cpus-per-task=2
#SBATCH --time=02:00:00
#SBATCH --output=hybridnav-montecarlo-%j.log
set -euo pipefail

submit_dir="${SLURM_SUBMIT_DIR:-$(pwd)}"
cd "$submit_dir"
program="${HYBRIDNAV:-$submit_dir/build/bin/hybridnav}"
tasks="${SLURM_NTASKS:-1}"
threads="${SLURM_CPUS_PER_TASK:-1}"

# The result folder, to see whether an unfinished campaign waits there.
out=""
args=("$@")
for ((i = 0; i < ${#args[@]}; ++i)); do
  if [ "${args[i]}" = "--out" ] && [ $((i + 1)) -lt ${#args[@]} ]; then out="${args[i + 1]}"; fi
done
if [ -z "$out" ]; then
  echo "slurm_campaign.sh: --out DIR is required (the campaign's result folder)" >&2
  exit 2
fi
out="${out%/}"
extra=()
if [ -f "$out.partial/campaign.json" ]; then
  echo "slurm_campaign.sh: $out.partial holds an unfinished campaign: resuming it" >&2
  extra+=(--resume)
fi
case " $* " in *" --threads "*) ;; *) extra+=(--threads "$threads") ;; esac

launch="${HYBRIDNAV_LAUNCH:-}"
if [ -z "$launch" ]; then
  if command -v srun >/dev/null && srun --mpi=list 2>&1 | grep -q pmix; then launch=srun; else launch=mpirun; fi
fi
echo "slurm_campaign.sh: $tasks ranks x $threads threads ($launch), job ${SLURM_JOB_ID:-none}" >&2
status=0
if [ "$launch" = srun ]; then
  srun --mpi=pmix --ntasks="$tasks" --cpus-per-task="$threads" \
    "$program" montecarlo "$@" "${extra[@]}" || status=$?
else
  # shellcheck disable=SC2086 # the extra flags are words
  mpirun -np "$tasks" --bind-to none ${HYBRIDNAV_MPIRUN_FLAGS:-} \
    "$program" montecarlo "$@" "${extra[@]}" || status=$?
fi
if [ "$status" -ne 0 ] && [ -f "$out.partial/campaign.json" ]; then
  echo "slurm_campaign.sh: campaign unfinished (exit $status): submit the same command again to complete it" >&2
fi
exit "$status"
