# lmm-sweep chart a: LMM error against the RRTA image vs time over (h, kI), one scene.
# Variables (gnuplot -e): data (lmm_sweep_<scene>.csv), out (PNG), scene (title), rrta_ms,
# kis (the swept kI values, e.g. "1 1.5 2 2.5 3").
# Columns: 1 h, 2 kI, 3 build ms, 4 render ms, 5 frame ms, 6 RMSE, 7 PSNR dB, ..., 13 pareto,
# 14 paper.
if (!exists("kis")) kis = "1 1.5 2 2.5 3"
if (exists("GPVAL_TERMINALS") && strstrt(GPVAL_TERMINALS, "pngcairo") > 0) {
    set terminal pngcairo size 1240,860 font "DejaVu Sans,9"
} else {
    set terminal png size 1240,860
}
set output out
set datafile separator ","
set datafile missing "nan"
set key autotitle columnhead
set logscale x
set grid xtics ytics lc rgb "#dddddd"
set key outside right top vertical box font ",9" title "kI" samplen 2 width 0
set style line 1 lc rgb "#1f77b4" pt 7 ps 0.9
set style line 2 lc rgb "#ff7f0e" pt 5 ps 0.9
set style line 3 lc rgb "#2ca02c" pt 9 ps 1.0
set style line 4 lc rgb "#d62728" pt 11 ps 1.0
set style line 5 lc rgb "#9467bd" pt 13 ps 1.0
ki(i) = real(word(kis, i))
# Settings where at least 10 % of the shaded points have no usable node (m = 0) take RRTA's
# shadow rays there: their error (about 1e-5) says little about the interpolation and would
# squeeze the other points into a corner, so the charts leave them out and say so.
interp = "(column(11) < 10)"
sel(c, i) = (column(2) == ki(i) && column(11) < 10) ? column(c) : 1/0
paper(c) = (column(14) == 1 && column(11) < 10) ? column(c) : 1/0
front(c) = (column(13) == 1 && column(11) < 10) ? column(c) : 1/0
fallback(c) = (column(11) >= 10) ? column(c) : 1/0
stats data using (fallback(1)) nooutput
n_fallback = STATS_records
stats data using (column(11) < 10 ? column(6) : 1/0) nooutput
rmse_lo = STATS_min / 1.3
rmse_hi = STATS_max * 1.3
stats data using (column(11) < 10 ? column(7) : 1/0) nooutput
psnr_lo = STATS_min - 1
psnr_hi = STATS_max + 1
note = n_fallback > 0 ? sprintf("not shown: %d settings with >= 10 %% m = 0 fallback (mostly RRTA; see CSV)", n_fallback) : ""
# x ranges that hold every point and the RRTA line (a factor 1.5 of margin on the log axis)
stats data using 3 nooutput
build_lo = STATS_min / 1.5
build_hi = STATS_max * 1.5
stats data using 4 nooutput
render_lo = (STATS_min < rrta_ms ? STATS_min : rrta_ms) / 1.5
render_hi = (STATS_max > rrta_ms ? STATS_max : rrta_ms) * 1.5
stats data using 5 nooutput
frame_lo = (STATS_min < rrta_ms ? STATS_min : rrta_ms) / 1.5
frame_hi = (STATS_max > rrta_ms ? STATS_max : rrta_ms) * 1.5
# The front's points, in frame-time order, as their own data: a line through the whole CSV
# would break at every row that is not on the front.
# (Rows off the front are written as "nan", which the front's plot reads as missing, so it
# joins the rows around them; gnuplot 5.4's "with table if" writes no datablock here.)
# A header line first: "autotitle columnhead" takes every data's first line as its header.
set print $front
print "frame ms,RMSE"
unset print
set table $front append separator comma
plot data using (front(5)):(front(6)) with table notitle
unset table
set multiplot layout 2,2 title "LMM against RRTA, ".scene.", simd path, 1 thread (median of runs)" font ",13"

set logscale y
set format y "%g"
set xlabel "frame time = light-mesh build + render (ms, log)"
set ylabel "RMSE against the RRTA image (linear RGB, log)"
set title "error vs frame time: Pareto front (labelled h/kI), paper settings circled"
set xrange [frame_lo:frame_hi]
set yrange [rmse_lo:rmse_hi]
# Decades are too far apart for this range: tics at 1, 1.5, 2, 3, 5, 7 per decade.
set ytics ("0.001" 0.001, "0.0015" 0.0015, "0.002" 0.002, "0.003" 0.003, "0.005" 0.005, \
           "0.007" 0.007, "0.01" 0.01, "0.015" 0.015, "0.02" 0.02, "0.03" 0.03, "0.05" 0.05, \
           "0.07" 0.07, "0.1" 0.1, "0.15" 0.15)
set label 2 note at graph 0.02, graph 0.03 left font ",8" tc rgb "#aa0000"
set arrow 1 from rrta_ms, graph 0 to rrta_ms, graph 1 nohead dt 2 lc rgb "#555555"
set label 1 "RRTA render" at rrta_ms, graph 0.1 left offset 0.5,0 font ",9" tc rgb "#555555"
plot for [i=1:words(kis)] data using (sel(5, i)):6 with linespoints ls i title word(kis, i), \
     $front using 1:2 smooth unique with lines lw 2.5 lc rgb "#000000" dt 1 title "Pareto front", \
     data using (paper(5)):(paper(6)) with points pt 6 ps 2.6 lw 2 lc rgb "#000000" title "paper setting", \
     data using (paper(5)):(paper(6)):(sprintf("h=%g", column(1))) with labels offset 0,1.4 font ",9" notitle, \
     data using (front(5)):(front(6)):(sprintf("%g/%g", column(1), column(2))) with labels offset 0,-1.1 font ",8" tc rgb "#444444" notitle

set ylabel "PSNR against the RRTA image (dB)"
unset logscale y
set format y "%g"
set ytics autofreq
set yrange [psnr_lo:psnr_hi]
set title "PSNR vs frame time (higher is closer to RRTA)"
plot for [i=1:words(kis)] data using (sel(5, i)):7 with linespoints ls i title word(kis, i), \
     data using (paper(5)):(paper(7)) with points pt 6 ps 2.6 lw 2 lc rgb "#000000" title "paper setting", \
     data using (paper(5)):(paper(7)):(sprintf("h=%g", column(1))) with labels offset 0,-1.4 font ",9" notitle

set logscale y
set format y "%g"
set ytics ("0.001" 0.001, "0.0015" 0.0015, "0.002" 0.002, "0.003" 0.003, "0.005" 0.005, \
           "0.007" 0.007, "0.01" 0.01, "0.015" 0.015, "0.02" 0.02, "0.03" 0.03, "0.05" 0.05, \
           "0.07" 0.07, "0.1" 0.1, "0.15" 0.15)
set yrange [rmse_lo:rmse_hi]
unset arrow 1
unset label 1
set xlabel "light-mesh build time, init + compute (ms, log)"
set ylabel "RMSE against the RRTA image (log)"
set title "error vs light-mesh build time (once per scene and light set)"
set xrange [build_lo:build_hi]
plot for [i=1:words(kis)] data using (sel(3, i)):6 with linespoints ls i title word(kis, i), \
     data using (paper(3)):(paper(6)) with points pt 6 ps 2.6 lw 2 lc rgb "#000000" title "paper setting"

set xlabel "render time with a built light mesh (ms, log)"
set title "error vs render time (the light mesh reused, e.g. a static scene)"
set xrange [render_lo:render_hi]
set arrow 1 from rrta_ms, graph 0 to rrta_ms, graph 1 nohead dt 2 lc rgb "#555555"
set label 1 "RRTA render" at rrta_ms, graph 0.1 left offset 0.5,0 font ",9" tc rgb "#555555"
plot for [i=1:words(kis)] data using (sel(4, i)):6 with linespoints ls i title word(kis, i), \
     data using (paper(4)):(paper(6)) with points pt 6 ps 2.6 lw 2 lc rgb "#000000" title "paper setting"
unset multiplot
