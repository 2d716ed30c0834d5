#!/usr/bin/env bash
# make bench: runs every benchmark program into one folder and draws its charts.
#   run_bench.sh BUILD_DIR OUT_DIR [--quick]
# Each program writes OUT_DIR/<program>/ (CSV, PNG charts) and a Markdown section
# OUT_DIR/<program>.md; OUT_DIR/summary.md joins the sections in order.
set -euo pipefail
build=${1:?build dir}
out=${2:?output dir}
shift 2
mkdir -p "$out"
export LMM_SOURCE_DIR=${LMM_SOURCE_DIR:-$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)}

run() {  # run NAME ARGS...: one program, its Markdown on stdout and in OUT/NAME.md
    local name=$1
    shift
    echo "== bench: $name" >&2
    mkdir -p "$out/$name"
    "$build/$name" "$@" | tee "$out/$name.md"
}

run lmm-bench --csv "$out/lmm-bench" "$@"
run lmm-sweep --csv "$out/lmm-sweep" "$@"
run lmm-scaling --out "$out/lmm-scaling" "$@"
run lmm-stability --out "$out/lmm-stability" "$@"

sections=(lmm-bench lmm-sweep lmm-scaling lmm-stability)
# Peers (Embree 3, POV-Ray): built only where Embree is installed.
if [ -x "$build/lmm-peers" ]; then
    run lmm-peers --out "$out/lmm-peers" "$@"
    sections+=(lmm-peers)
fi

{
    for s in "${sections[@]}"; do cat "$out/$s.md"; echo; done
} >"$out/summary.md"
echo "bench: results in $out/ (summary.md, CSV and PNG per program)" >&2
