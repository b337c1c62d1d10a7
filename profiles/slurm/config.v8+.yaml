# SLURM cluster execution with snakemake-executor-plugin-slurm (pip install snakemake-executor-plugin-slurm).
#
#   snakemake --workflow-profile profiles/slurm            # recommended: replaces profiles/default
#   snakemake --profile profiles/slurm --workflow-profile none
#
# Note: with a plain `--profile profiles/slurm`, Snakemake still loads profiles/default as the
# workflow profile and its keys override these ones key by key (e.g. latency-wait, keep-going).
#
# Edit slurm_partition (and add slurm_account if your site needs one) before use.
executor: slurm
jobs: 100                     # at most this many jobs queued or running at once
latency-wait: 60              # shared file systems can be slow to show finished outputs
printshellcmds: true
rerun-incomplete: true
keep-going: true              # let independent sweeps finish when one job fails
retries: 1
max-jobs-per-second: 5
default-resources:
  slurm_partition: "CHANGE_ME_partition"
  # slurm_account: "CHANGE_ME_account"
  runtime: 120                # minutes of wall time per job
  mem_mb: 4000
  cpus_per_task: 1
