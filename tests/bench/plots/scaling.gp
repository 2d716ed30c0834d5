# Charts of lmm-scaling: frame time of RRTA and LMM (per-frame mesh and reused mesh) against
# lights, primitives and image size. Reads DIR/<sweep>.csv, writes DIR/<sweep>.png.
#   gnuplot -e "dir='OUT/lmm-scaling'" tests/bench/plots/scaling.gp
# CSV columns: 1 x, 2 label, 3 threads, 4 rrta_ms, 5 lmm_build_ms, 6 lmm_render_ms,
# 7 lmm_frame_ms, 8 lmm_reused_ms (wall clock), 9 rrta_cpu_ms, 12 lmm_frame_cpu_ms,
# 13 lmm_reused_cpu_ms (CPU time, 1-thread rows only); rows of 1 thread first.
# 1 thread is drawn in CPU time: on the shared 2-vCPU machine the wall clock of one thread
# mostly measures the other work. All threads can only be drawn in wall-clock time.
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
# Largest x in the file (sweep (a) may go past 64 lights), and whether the file exists (a run
# of one sweep writes one CSV).
max_x(f) = system(sprintf("awk -F, 'NR > 1 && $1 > m { m = $1 } END { print m }' '%s'", f)) + 0
exists_file(f) = system(sprintf("test -f '%s' && echo 1 || echo 0", f)) eq "1"

do for [sweep in "lights primitives_spheres primitives_mesh resolution"] {
    f = dir . "/" . sweep . ".csv"
    if (!exists_file(f)) { continue }
    n = all_threads(f)
    set output dir . "/" . sweep . ".png"
    unset logscale x
    set logscale x
    set autoscale x
    set xtics auto
    set format x "%g"
    if (sweep eq "lights") {
        set logscale x 2
        set xtics (1, 2, 4, 8, 16, 32, 64, 128, 256)
        set xrange [0.85:max_x(f) * 1.17]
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
    if (n > 1) {
        plot f using 1:(sel(1, 9)) skip 1 with linespoints ls 1 title "RRTA, 1 thread (CPU time)", \
             f using 1:(sel(1, 12)) skip 1 with linespoints ls 2 title "LMM, mesh built per frame, 1 thread", \
             f using 1:(sel(1, 13)) skip 1 with linespoints ls 3 title "LMM, mesh reused (static), 1 thread", \
             f using 1:(sel(n, 4)) skip 1 with linespoints ls 4 title sprintf("RRTA, %d threads (wall clock)", n), \
             f using 1:(sel(n, 7)) skip 1 with linespoints ls 5 title sprintf("LMM per frame, %d threads", n), \
             f using 1:(sel(n, 8)) skip 1 with linespoints ls 6 title sprintf("LMM reused, %d threads", n)
    } else {  # timed with 1 thread only
        plot f using 1:(sel(1, 9)) skip 1 with linespoints ls 1 title "RRTA, 1 thread (CPU time)", \
             f using 1:(sel(1, 12)) skip 1 with linespoints ls 2 title "LMM, mesh built per frame, 1 thread", \
             f using 1:(sel(1, 13)) skip 1 with linespoints ls 3 title "LMM, mesh reused (static), 1 thread"
    }
    unset output
}

# One summary chart: LMM / RRTA frame-time ratio along each sweep (1 thread); below 1 LMM wins.
# Columns 9, 12, 13: rrta_cpu_ms, lmm_frame_cpu_ms, lmm_reused_cpu_ms.
set output dir . "/ratios.png"
if (strstrt(GPVAL_TERMINALS, "pngcairo") > 0) {
    set terminal pngcairo size 1100,760 font "sans,10" linewidth 1.5
}
unset title
set multiplot layout 2,2 title "LMM frame time / RRTA frame time, 1 thread (below 1: LMM faster)"
set style line 7 lc rgb "#1f77b4" lw 1 dt 3 pt 8 ps 0.8
set key inside top right box opaque samplen 2 spacing 1.0 font ",9" title ""
set ylabel "LMM / RRTA"
set logscale y
set yrange [0.5:50]
set ytics (0.5, 1, 2, 5, 10, 20, 50)
r(num, den) = (column(3) == 1) ? column(num) / column(den) : NaN
do for [sweep in "lights primitives_spheres primitives_mesh resolution"] {
    f = dir . "/" . sweep . ".csv"
    if (!exists_file(f)) { continue }
    set logscale x
    set autoscale x
    set xtics auto
    set format x "%g"
    if (sweep eq "lights") {
        set logscale x 2
        set xrange [0.85:max_x(f) * 1.17]
        set xtics (1, 2, 4, 8, 16, 32, 64, 128, 256)
        set xlabel "(a) point lights on a ring above fig1.nff"
    }
    if (sweep eq "primitives_spheres") {
        set xrange [7:150000]
        set format x "10^{%T}"
        set xlabel "(b) random spheres on the floor"
    }
    if (sweep eq "primitives_mesh") {
        set xrange [7:150000]
        set format x "10^{%T}"
        set xlabel "(b) triangles of the height-field mesh"
    }
    if (sweep eq "resolution") {
        set xrange [0.014:3]
        set xlabel "(c) million pixels, fig1.nff"
    }
    plot 1 with lines lc rgb "#888888" dt 3 notitle, \
         f using 1:(r(12, 9)) skip 1 with linespoints ls 2 title "mesh built per frame (CPU time)", \
         f using 1:(r(13, 9)) skip 1 with linespoints ls 3 title "mesh reused, static (CPU time)", \
         f using 1:(r(8, 4)) skip 1 with linespoints ls 7 title "mesh reused (wall clock)"
}
unset multiplot
unset output
