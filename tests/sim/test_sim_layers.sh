#!/usr/bin/env bash
# host_sim's layers (host_sim/README.md): a layer includes only the layers below it
# (loop < sumo < experiments, hmi < cli; experiments and hmi not each other), no host_sim source
# includes Eigen, and SUMO's headers only in sumo/'s two modules. Prints each offending include; exit 1 when there is one.
set -u
root=${1:?usage: test_sim_layers.sh SOURCE_DIR}
fail=0
forbid() {  # forbid LAYER PATTERN WHY
  local hits
  hits=$(grep -rnE "#include [<\"]($2)" "$root/host_sim/$1" 2>/dev/null)
  if [ -n "$hits" ]; then
    echo "FAIL: host_sim/$1 includes $3:"
    echo "$hits"
    fail=1
  else
    echo "ok: host_sim/$1 includes no $3"
  fi
}
forbid loop "host_sim/(sumo|experiments|hmi|cli)/" "higher layer"
forbid sumo "host_sim/(experiments|hmi|cli)/" "higher layer"
forbid experiments "host_sim/(hmi|cli)/" "hmi or cli"
forbid hmi "host_sim/(experiments|cli)/" "experiments or cli"
forbid . "Eigen/|eigen3/" "Eigen"
forbid loop "SDL2/|nlopt" "SDL or NLopt"
for layer in loop experiments hmi cli; do forbid "$layer" "libsumo/" "SUMO's headers (only host_sim/sumo's modules)"; done
exit $fail
