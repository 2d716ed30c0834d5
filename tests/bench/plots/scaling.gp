# Charts of lmm-scaling: frame time of RRTA and LMM (per-frame mesh and reused mesh) against
# lights, primitives and image size. Reads DIR/<sweep>.csv, writes DIR/<sweep>.png.
#   gnuplot -e "dir='OUT/lmm-scaling'" tests/bench/plots/scaling.gp
# CSV columns: 1 x, 2 label, 3 threads, 4 rrta_ms, 5 lmm_build_ms, 6 lmm_render_ms,
# 7 lmm_frame_ms, 8 lmm_reused_ms (rows of 1 thread first, then all threads).
if (!exists("dir")) dir = "out/bench/lmm-scaling"
if (strstrt(GPVAL_TERMINALS, "pngcairo") > 0) {
    set terminal pngcairo size 1100,520 font "sans,11" linewidth 1.5
} else {
    set terminal png size 1100,520
}
set datafile separator ","
set key outside right top vertical box samplen 3 spacing 1.2 title "simd path, h = 0.15, kI = 2"
set grid xtics ytics mxtics mytics lc rgb "#dddddd"
set logscale y
set ylabel "frame time (ms, log scale)"
set style line 1 lc rgb "#222222" lw 2 pt 7 ps 0.9
set style line 2 lc rgb "#d62728" lw 2 pt 5 ps 0.9
set style line 3 lc rgb "#1f77b4" lw 2 pt 9 ps 1.1
set style line 4 lc rgb "#222222" lw 1.5 dt 2 pt 6 ps 0.9
set style line 5 lc rgb "#d62728" lw 1.5 dt 2 pt 4 ps 0.9
set style line 6 lc rgb "#1f77b4" lw 1.5 dt 2 pt 8 ps 1.1

# Threads of the all-threads rows (the largest thread count in the file).
all_threads(f) = system(sprintf("awk -F, 'NR > 1 && $3 > m { m = $3 } END { print m }' '%s'", f)) + 0

sel(t, col) = (column(3) == t) ? column(col) : NaN

do for [sweep in "lights primitives_spheres primitives_mesh resolution"] {
    f = dir . "/" . sweep . ".csv"
    n = all_threads(f)
    set output dir . "/" . sweep . ".png"
    unset logscale x
    set logscale x
    set autoscale x
    set xtics auto
    set format x "%g"
    if (sweep eq "lights") {
        set logscale x 2
        set xtics (1, 2, 4, 8, 16, 32, 64)
        set xrange [0.85:75]
        set xlabel "point lights on a ring above fig1.nff (log scale)"
        set title "(a) RRTA vs LMM frame time as lights grow"
    }
    if (sweep eq "primitives_spheres") {
        set xrange [7:150000]
        set format x "10^{%T}"
        set xlabel "random spheres on fig1's floor (+ 6 floor polygons), log scale"
        set title "(b) RRTA vs LMM frame time as primitives grow: spheres"
    }
    if (sweep eq "primitives_mesh") {
        set xrange [7:150000]
        set format x "10^{%T}"
        set xlabel "triangles of the height-field mesh (+ 6 floor polygons), log scale"
        set title "(b) RRTA vs LMM frame time as primitives grow: triangle mesh"
    }
    if (sweep eq "resolution") {
        set xrange [0.014:3]
        set xlabel "image size (million pixels, log scale; 160x120 ... 1920x1080, fig1.nff)"
        set title "(c) RRTA vs LMM frame time as pixels grow"
    }
    # Sweeps timed with 1 thread only have no second set of curves.
    plot f using 1:(sel(1, 4)) skip 1 with linespoints ls 1 title "RRTA, 1 thread", \
         f using 1:(sel(1, 7)) skip 1 with linespoints ls 2 title "LMM, mesh built per frame, 1 thread", \
         f using 1:(sel(1, 8)) skip 1 with linespoints ls 3 title "LMM, mesh reused (static), 1 thread", \
         for [k = 1:(n > 1 ? 1 : 0)] f using 1:(sel(n, 4)) skip 1 with linespoints ls 4 title sprintf("RRTA, %d threads", n), \
         for [k = 1:(n > 1 ? 1 : 0)] f using 1:(sel(n, 7)) skip 1 with linespoints ls 5 title sprintf("LMM per frame, %d threads", n), \
         for [k = 1:(n > 1 ? 1 : 0)] f using 1:(sel(n, 8)) skip 1 with linespoints ls 6 title sprintf("LMM reused, %d threads", n)
    unset output
}
