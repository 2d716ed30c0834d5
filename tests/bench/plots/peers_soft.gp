# lmm-peers: soft shadows, error against time: Embree area-light sampling (N = 1 ... 256),
# LMM over (h, kI), POV-Ray's area_light.
#   gnuplot -e "dir='OUT/lmm-peers'" peers_soft.gp   reads dir/soft_*.csv, povray.csv; writes dir/soft.png
if (!exists("dir")) dir = "."
if (strstrt(GPVAL_TERMINALS, "pngcairo") > 0) {
    set terminal pngcairo size 800,520 font "DejaVu Sans,10"
} else {
    set terminal png size 800,520
}
set output dir."/soft.png"
set termoption noenhanced
set datafile separator ","
set title "Soft shadows on fig1 (light radius 0.5, direct light): error vs frame time"
set xlabel "frame time, ms (log scale; LMM: light-mesh build + render)"
set ylabel "RMSE vs ground truth (linear radiance, log scale)"
set logscale xy
set grid
set key bottom left
plot dir."/soft_embree.csv" using 4:6 skip 1 with linespoints pt 7 lc rgb "#4477aa" title "Embree 16-packet, N = 1, 4, 16, 64, 256", \
     "" using 3:6 skip 1 with linespoints pt 6 lc rgb "#66ccee" title "Embree 1-ray", \
     "" using 4:6:(sprintf("N=%d", $1)) skip 1 with labels offset 1.5,0.6 notitle, \
     dir."/soft_lmm.csv" using 5:6 skip 1 with points pt 5 ps 1.2 lc rgb "#228833" title "lmm LMM, labelled h/kI", \
     "" using 5:6:(sprintf("%.2f/%d", $1, $2)) skip 1 with labels left offset 0.8,0 font ",7" notitle, \
     dir."/povray.csv" using (strcol(1) eq "at lmm's RMSE" ? 1/0 : $4):5 skip 1 with points pt 9 ps 1.5 lc rgb "#ee6677" title "POV-Ray area_light 2x2, 4x4, 8x8 (own time; 8x8: 1 and 2 threads)", \
     "" using (strcol(1) eq "at lmm's RMSE" ? 1/0 : $4):5:1 skip 1 with labels offset 0,1 font ",8" notitle
