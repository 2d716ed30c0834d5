# lmm-peers: bar chart of lmm speed / peer speed, one bar per comparison (> 1: lmm faster).
#   gnuplot -e "dir='OUT/lmm-peers'" peers_ratios.gp   reads dir/ratios.dat, writes dir/ratios.png
# ratios.dat: "label" ratio group (1 Embree rays/s, 2 Whitted frame, 3 soft shadows, 4 POV-Ray).
if (!exists("dir")) dir = "."
if (strstrt(GPVAL_TERMINALS, "pngcairo") > 0) {
    set terminal pngcairo size 1000,520 font "DejaVu Sans,10"
} else {
    set terminal png size 1000,520
}
set output dir."/ratios.png"
set termoption noenhanced
set title "lmm against its peers: lmm speed / peer speed (> 1: lmm faster; same machine, same run)"
set ylabel "speed ratio lmm / peer (log scale)"
set logscale y
set yrange [0.1:1000]
set grid ytics
set style fill solid 0.8 border -1
set boxwidth 0.7
set xtics rotate by -35 left noenhanced
set key below
set rmargin 11
set arrow from graph 0, first 1 to graph 1, first 1 nohead lw 2 dt 2 lc rgb "black"
plot dir."/ratios.dat" using 0:($3 == 1 ? $2 : 1/0):xtic(1) with boxes lc rgb "#4477aa" title "eye + shadow rays/s vs Embree", \
     "" using 0:($3 == 2 ? $2 : 1/0) with boxes lc rgb "#66ccee" title "Whitted frame vs Embree", \
     "" using 0:($3 == 3 ? $2 : 1/0) with boxes lc rgb "#228833" title "soft shadows vs Embree: lmm area-light sampling at N = 64; LMM at equal error", \
     "" using 0:($3 == 4 ? $2 : 1/0) with boxes lc rgb "#ee6677" title "LMM soft shadows vs POV-Ray area_light (8x8; cheapest grid at equal error)", \
     "" using 0:($2 * 1.15):(sprintf("%.2f", $2)) with labels notitle
