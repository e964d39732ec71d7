#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# main-job.sh: the README's first command: set up, build, reproduce the seed paper's cases and
# write the report results/index.html (README, first code block; doc/paper-reproduction.md)
set -euo pipefail
cd "$(dirname "$0")/.."

# install what is missing, then the optimised build
bash scripts/bootstrap.sh
cmake --workflow --preset release
gd="$PWD/build/release/geardyn"

# the paper's two cases and the paper-fit case (doc/paper-reproduction.md)
cases=(cobem2023 cobem2023-backlash cobem2023-backlash-paperfit)
mkdir -p results
for name in "${cases[@]}"; do
  echo "main-job: simulate examples/$name.yaml" >&2
  "$gd" simulate "examples/$name.yaml" -o "results/$name" --force
  echo "main-job: analyze results/$name" >&2
  "$gd" analyze "results/$name"
done

# where the paper's impacts begin: the mesh-stiffness scale swept through the near-resonance of
# the mesh mode with the mesh frequency, up and down from the previous point's state (6 s each)
echo "main-job: sweep mesh.stiffness_scale 0.04 .. 0.12 (backlash case)" >&2
"$gd" sweep examples/cobem2023-backlash.yaml --set solver.duration=6 \
  --param mesh.stiffness_scale --values 0.04:0.12:17 --continuation both \
  -o results/sweep-stiffness-scale --force > /dev/null

# the report: figures of every case, summary tables, the paper's values beside geardyn's; the
# sweep's page (results/sweep-stiffness-scale/index.html) linked from it and linking back
"$gd" report results/cobem2023 results/cobem2023-backlash results/cobem2023-backlash-paperfit \
  results/sweep-stiffness-scale -o results --paper-values examples/paper-values.json > /dev/null
echo "$PWD/results/index.html (the sweep: $PWD/results/sweep-stiffness-scale/index.html)"
