#!/usr/bin/env bash
# A Slurm job array for one large sweep: each task computes one part of the attitude grid
# (`fmfray sweep --shard K/N`), and a last job joins the parts into the whole run's database
# (`fmfray merge`), bit for bit what one `fmfray sweep` would write.
#
#   sbatch --array=1-64 scripts/slurm-sweep.sh            # the parts, 64 tasks
#   sbatch --dependency=afterok:<jobid> --wrap 'fmfray merge parts/part-*.json --out db.csv'
#
# Edit MESH and the options below; every task must use the same ones (merge checks it).
#SBATCH --job-name=fmfray-sweep
#SBATCH --cpus-per-task=8
#SBATCH --time=02:00:00
#SBATCH --output=parts/slurm-%A_%a.log
set -euo pipefail

MESH=${MESH:-meshes/box_wing.obj}
N=${SLURM_ARRAY_TASK_COUNT:?run as a job array: sbatch --array=1-N}
K=${SLURM_ARRAY_TASK_ID:?run as a job array: sbatch --array=1-N}
mkdir -p parts

fmfray sweep "$MESH" --alpha -90:90:1 --beta -45:45:5 --shadow raycast \
    --altitude-km 300 --date 2024-05-10 \
    --shard "$K/$N" --format json --out "parts/part-$K.json" -q
