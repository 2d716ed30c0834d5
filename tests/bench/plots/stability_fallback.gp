# lmm-stability: share of shaded points with m = 0 (shadow-ray fallback) against kI, one curve per h.
#   gnuplot -e "data='fallback_chart.csv'; out='fallback_chart.png'" stability_fallback.gp
# data: blocks per (scene, h) of "scene_index h kI share_percent"; scene 0 = sphere_on_floor, 1 = fig1.nff.
if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) { set terminal pngcairo size 640,300 font 'sans,9' } else { set terminal png size 640,300 }
set output out
set multiplot layout 1,2
set xlabel 'interpolation factor kI (r = kI h)'
set ylabel 'fallback share (% of shaded points)'
set logscale y
set yrange [0.001:150]
set grid
set key top right font ',8'
hs = '0.05 0.1 0.15 0.2 0.3 0.4'
do for [s=0:1] {
    set title (s == 0 ? 'sphere on floor' : 'fig1.nff').' (0 % drawn at 0.001)'
    plot for [h in hs] data using ($1 == s && abs($2 - h) < 1e-6 ? $3 : 1/0):($4 > 0 ? $4 : 0.001) \
         with linespoints title 'h = '.h
}
unset multiplot
