# Local execution (Snakemake >= 8 reads config.v8+.yaml). Snakemake uses profiles/default/ as the
# *workflow profile* automatically whenever it runs this Snakefile; override a key on the command
# line (e.g. --cores 8), or switch the profile off with --workflow-profile none.
cores: 2
printshellcmds: true
rerun-incomplete: true
# No directory lock: a run killed with SIGKILL would otherwise leave a stale lock that makes the
# next plain `snakemake` fail until `snakemake --unlock`. Every output is written under a temporary
# name and renamed when complete (cylimpact.io.atomic), so a second, concurrent run cannot leave a
# half-written file either; it can only duplicate work. Remove this line to get the lock back.
nolock: true
keep-going: false
latency-wait: 5
show-failed-logs: true
# rerun a job when its code, params, inputs or outputs' metadata change (Snakemake's default set)
rerun-triggers: [mtime, params, input, software-env, code]
default-resources:
  mem_mb: 2000
  runtime: 60
