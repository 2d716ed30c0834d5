#!/usr/bin/env bash
# Renders the paper's figures (640x480) from demo/scenes/ into OUTDIR.
#
#   bash demo/render_figures.sh BUILD/lmm-demo OUTDIR        (`make demo` runs this)
#
# OUTDIR/fig1_rrta.png  Fig. 1: RRTA (Whitted, hard shadows) on fig1.nff
# OUTDIR/fig3_lmm.png   Fig. 3: LMM, h = 0.15, kI = 2 on fig1.nff (soft shadows)
# OUTDIR/fig5.png       Fig. 5: RRTA | LMM (h = 0.15, kI = 2) on fig5.nff, side by side
# OUTDIR/fig6.png       Fig. 6: 2x2 sheet on fig1.nff: RRTA, LMM h = 0.05 | h = 0.15, h = 0.3 (kI = 2)
# OUTDIR/fig7.png       Fig. 7: LMM across h = 0.05 0.1 0.15 | 0.2 0.3 0.4 (kI = 2), 3 columns
# OUTDIR/fig8.png       Fig. 8: LMM across kI = 1 1.5 2 | 2.5 3 (h = 0.15), 3 columns
# OUTDIR/small/*.png    the same at half size (2x2 box filter), as in docs/figures/
# OUTDIR/parts/         every single render (PNG for viewing, PFM for comparisons)
# OUTDIR/figures.txt    what each figure and sheet cell shows
#
# Sheets are tiled by lmm-sheet, found beside lmm-demo (or set LMM_SHEET). Renders use every
# core (or set LMM_THREADS).
set -euo pipefail

if [ $# -ne 2 ]; then
    echo "usage: bash demo/render_figures.sh BUILD/lmm-demo OUTDIR" >&2
    exit 2
fi
demo=$1
out=$2
sheet=${LMM_SHEET:-$(dirname "$demo")/lmm-sheet}
threads=${LMM_THREADS:-$(nproc 2>/dev/null || echo 1)}
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
scenes=$here/scenes
W=640
H=480

for tool in "$demo" "$sheet"; do
    if [ ! -x "$tool" ]; then
        echo "render_figures: $tool is not an executable (build it first: make demo)" >&2
        exit 1
    fi
done
for s in fig1 fig5; do
    [ -f "$scenes/$s.nff" ] || { echo "render_figures: missing $scenes/$s.nff" >&2; exit 1; }
done

mkdir -p "$out/parts" "$out/small"
: > "$out/figures.txt"
start=$(date +%s)

# render NAME SCENE ARGS...: one image, OUTDIR/parts/NAME.{png,pfm}
render() {
    local name=$1 scene=$2
    shift 2
    "$demo" "$scenes/$scene.nff" --width "$W" --height "$H" --threads "$threads" --quiet \
        --out "$out/parts/$name" "$@"
}

# figure NAME COLS "CAPTION" PART...: a sheet of parts, at full and at half size
figure() {
    local name=$1 cols=$2 caption=$3
    shift 3
    local inputs=()
    for p in "$@"; do inputs+=("$out/parts/$p.pfm"); done
    "$sheet" "$out/$name.png" "$cols" "${inputs[@]}"
    "$sheet" --scale 2 --gap 2 "$out/small/$name.png" "$cols" "${inputs[@]}"
    printf '%s.png: %s\n' "$name" "$caption" >> "$out/figures.txt"
    echo "render_figures: $name.png  $caption"
}

# Fig. 1 and Fig. 3: RRTA and LMM (h = 0.15, kI = 2) on the first paper scene.
render fig1_rrta fig1 --method rrta
render fig1_lmm_h0.15_k2 fig1 --method lmm --h 0.15 --ki 2
figure fig1_rrta 1 "Fig. 1, RRTA on fig1.nff (hard shadows)" fig1_rrta
figure fig3_lmm 1 "Fig. 3, LMM h=0.15 kI=2 on fig1.nff (soft shadows)" fig1_lmm_h0.15_k2

# Fig. 5: the second paper scene, RRTA left, LMM right.
render fig5_rrta fig5 --method rrta
render fig5_lmm_h0.15_k2 fig5 --method lmm --h 0.15 --ki 2
figure fig5 2 "Fig. 5, fig5.nff: RRTA | LMM h=0.15 kI=2" fig5_rrta fig5_lmm_h0.15_k2

# Fig. 7 (h sweep at kI = 2); Fig. 6 reuses three of its renders.
hs=(0.05 0.1 0.15 0.2 0.3 0.4)
parts=()
for h in "${hs[@]}"; do
    [ "$h" = 0.15 ] || render "fig1_lmm_h${h}_k2" fig1 --method lmm --h "$h" --ki 2
    parts+=("fig1_lmm_h${h}_k2")
done
figure fig6 2 "Fig. 6, fig1.nff: RRTA | LMM h=0.05 / LMM h=0.15 | LMM h=0.3 (kI=2)" \
    fig1_rrta fig1_lmm_h0.05_k2 fig1_lmm_h0.15_k2 fig1_lmm_h0.3_k2
figure fig7 3 "Fig. 7, fig1.nff, LMM kI=2: h=0.05 | 0.1 | 0.15 / h=0.2 | 0.3 | 0.4" "${parts[@]}"

# Fig. 8: kI sweep at h = 0.15.
kis=(1 1.5 2 2.5 3)
parts=()
for k in "${kis[@]}"; do
    [ "$k" = 2 ] || render "fig1_lmm_h0.15_k${k}" fig1 --method lmm --h 0.15 --ki "$k"
    parts+=("fig1_lmm_h0.15_k${k}")
done
figure fig8 3 "Fig. 8, fig1.nff, LMM h=0.15: kI=1 | 1.5 | 2 / kI=2.5 | 3" "${parts[@]}"

echo "render_figures: 6 figures in $(( $(date +%s) - start )) s, $threads threads; captions in $out/figures.txt"
echo "$out"
