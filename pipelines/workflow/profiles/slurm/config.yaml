# Snakemake 7 profile: every case is one Slurm job; the machine running `labelmesh batch` (or
# snakemake) only submits and waits. Use it with `labelmesh batch ... --profile slurm`, or
# `snakemake --profile pipelines/workflow/profiles/slurm ...`. OUTDIR, the inputs and the
# labelmesh binary must be on a file system the compute nodes share.
#
# Each case's declared resources go to sbatch: threads -> --cpus-per-task, mem_mb -> --mem (MB),
# runtime -> --time (minutes). Slurm's own log of each job goes to OUTDIR/<case>/slurm-<jobid>.log
# (the folder is made before submitting: Slurm does not create it, the job would fail).
# Site options (partition, account, QOS) can be appended to the sbatch line, e.g.
# `--partition=short --account=myproject`.
cluster: "mkdir -p {wildcards.case} && sbatch --parsable --job-name=labelmesh-{wildcards.case} --cpus-per-task={threads} --mem={resources.mem_mb} --time={resources.runtime} --output={wildcards.case}/slurm-%j.log"
cluster-cancel: "scancel"
jobs: 64                    # cases queued or running at once (labelmesh batch --jobs overrides)
local-cores: 1
max-jobs-per-second: 5
latency-wait: 60            # seconds to wait for outputs to appear on the shared file system
keep-going: true
rerun-incomplete: true
