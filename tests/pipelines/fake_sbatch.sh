#!/bin/bash
# A stand-in for Slurm's sbatch, for testing the workflow's Slurm profile on one machine.
# It accepts only the options the profile passes, each well-formed (numbers where Slurm wants
# numbers; the --output folder must exist, as Slurm needs), appends "JOBID ARGS..." to
# $FAKE_SBATCH_LOG, runs the job script in the background with its output in the --output file
# (%j = job id), and prints the job id as `sbatch --parsable` does.
set -u
log="${FAKE_SBATCH_LOG:?FAKE_SBATCH_LOG must be set}"
out="" script="" id="$$$RANDOM"
bad() { echo "sbatch: error: $*" >&2; exit 1; }
for a in "$@"; do
  case "$a" in
    --parsable) ;;
    --job-name=?*) ;;
    --cpus-per-task=*|--mem=*|--time=*) [[ "${a#*=}" =~ ^[0-9]+$ ]] || bad "invalid value in $a" ;;
    --output=?*) out="${a#*=}" ;;
    -*) bad "unrecognized option '$a'" ;;
    *) [ -z "$script" ] || bad "two job scripts: $script $a"; script="$a" ;;
  esac
done
[ -n "$script" ] && [ -f "$script" ] || bad "no job script"
[ -n "$out" ] || bad "no --output"
out="${out//%j/$id}"
[ -d "$(dirname "$out")" ] || bad "--output folder $(dirname "$out") does not exist"
echo "$id $*" >> "$log"
nohup bash "$script" > "$out" 2>&1 < /dev/null &
echo "$id"
