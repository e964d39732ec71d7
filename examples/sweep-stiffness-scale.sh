#!/bin/sh
# SPDX-License-Identifier: GPL-3.0-or-later
# sweep-stiffness-scale.sh: mesh-stiffness scale 0.05..1 on the paper's backlash case: where single-sided impacts begin
# usage: sh examples/sweep-stiffness-scale.sh [OUTDIR] [extra geardyn sweep options]
# The paper's single-sided impacts need k_m about 14x below the potential-energy value
# (scale ~0.07: doc/paper-reproduction.md, "Paper-fit"); the response is steep there. Each
# point runs the case's 19.8 s with the steady state from 9.9 s; continuation up and down
# shows coexisting branches.
# Multi-core: all cores by default; across machines: mpirun -n R geardyn sweep ... (doc/sweeps.md).
set -e
here=$(dirname "$0")
out=${1:-results/sweep-stiffness-scale}
[ $# -gt 0 ] && shift
exec "${GEARDYN:-geardyn}" sweep "$here/cobem2023-backlash.yaml" \
  --param mesh.stiffness_scale --values 0.05:1:96 \
  --continuation both \
  -o "$out" --force "$@"
