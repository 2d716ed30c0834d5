# lmm-stability: frame-to-frame flicker (mean |change| of the shadow factor over the shadow and
# penumbra pixels) per frame pair, RRTA vs LMM, camera orbit and moving light.
#   gnuplot -e "data='flicker_chart.csv'; out='flicker_chart.png'" stability_flicker.gp
# data: two blocks "camera(1|0) pair rrta lmm", camera first.
if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) { set terminal pngcairo size 640,300 font 'sans,9' } else { set terminal png size 640,300 }
set output out
set multiplot layout 1,2
set xlabel 'frame pair k -> k+1'
set ylabel 'flicker (mean |delta s|, shadow factor 0..1)'
set grid
set key top left font ',8'
set title 'camera orbits, 0.25 deg per frame'
plot data index 0 using 2:3 with lines lw 1.5 title 'RRTA', '' index 0 using 2:4 with lines lw 1.5 title 'LMM h = 0.15, kI = 2'
set title 'light moves, 0.02 units per frame'
plot data index 1 using 2:3 with lines lw 1.5 title 'RRTA', '' index 1 using 2:4 with lines lw 1.5 title 'LMM h = 0.15, kI = 2'
unset multiplot
