#!/usr/bin/env bash
# JAX-LDPM's explicit step and ours on the same mesostructure, one after the other.
# Usage: scripts/jax_side_by_side.sh [ARGS of scripts/jax_side_by_side.py]
#   with no ARGS: --ours (cargo run --release --example run_throughput -- 1, then JAX-LDPM
#   f64 and f32 on the Workbench files it wrote under target/run-throughput/workbench).
# Needs: python3 with jax and numpy ("python3 -m pip install 'jax[cpu]' numpy"), and
#   JAX_LDPM=/path/to/a/clone/of/github.com/tianjuxue/jax-ldpm. PYTHON overrides python3.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [ "$#" -eq 0 ]; then
    set -- --ours
fi
exec "${PYTHON:-python3}" "$root/scripts/jax_side_by_side.py" --repo "$root" "$@"
