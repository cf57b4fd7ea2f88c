# Snakemake 7 profile for a SLURM cluster through generic cluster submission (sbatch):
#   snakemake -s workflow/Snakefile --config sweep=DIR vmflow=$(which vmflow) \
#             minutes=40 mem_mb=300 --profile workflow/slurm
# (Snakemake 7's own --slurm executor needs slurmdbd accounting; this does not.)
# Per-run time and memory: from `make bench` (48 x 14 internal channel ~110 us/step,
# 2e7 steps ~40 min on one core, ~10 MB resident); set minutes and mem_mb to fit.
cluster: "sbatch --parsable --job-name=vmflow-{rule} --cpus-per-task=1 --time={resources.runtime} --mem={resources.mem_mb} --output=slurm-%j.out"
jobs: 500
latency-wait: 60
restart-times: 2
rerun-incomplete: true
