# lmm-sweep chart c: each path's error against the reference path vs its frame time.
# Variables: data (precision.csv), out (PNG).
# Columns: 1 method, 2 path, 3 build ms, 4 render ms, 5 frame ms, 6 frame / reference,
# 7 RMSE vs reference, 8 PSNR dB.
if (exists("GPVAL_TERMINALS") && strstrt(GPVAL_TERMINALS, "pngcairo") > 0) {
    set terminal pngcairo size 900,560 font "DejaVu Sans,10"
} else {
    set terminal png size 900,560
}
set output out
set datafile separator ","
stats data using 5 nooutput
set xrange [STATS_min / 1.5 : STATS_max * 4]
set logscale xy
set format y "10^{%T}"
floor_y = 1e-9
set yrange [floor_y / 3 : 1e-1]
set grid xtics ytics mxtics mytics lc rgb "#dddddd"
set key top left box opaque font ",9"
set xlabel "frame time = light-mesh build + render, fig1.nff, 1 thread (ms, log)"
set ylabel "RMSE against the reference path's image (log)"
set title "Precision: each path against the double reference (reference: error 0, drawn on the bottom line)"
set arrow 1 from graph 0, first floor_y to graph 1, first floor_y nohead dt 3 lc rgb "#888888"
isref(c) = (strstrt(strcol(2), "reference") > 0) ? column(c) : 1/0
isfloat(c) = (strstrt(strcol(2), "simd") > 0) ? column(c) : 1/0
plot data using (isfloat(5)):(isfloat(7)) with points pt 7 ps 1.6 lc rgb "#1f77b4" title "simd (float)", \
     data using (isfloat(5)):(isfloat(7)):1 with labels offset 0,1.2 font ",9" notitle, \
     data using (isref(5)):(isref(5) * 0 + floor_y) with points pt 5 ps 1.6 lc rgb "#d62728" title "reference (double)", \
     data using (isref(5)):(isref(5) * 0 + floor_y):1 with labels offset 0,1.2 rotate by 20 left font ",9" notitle
