# lmm-sweep chart b: soft shadows against the area-light ground truth, one panel per radius:
# LMM over h at its best kI beside area-light sampling with N shadow rays per point.
# Variables: data (soft_shadows.csv), out (PNG), radii (e.g. "0.25 0.5 1"), bestki and
# besterr (per radius: LMM's best kI and its RMSE, the level of the equal-error comparison).
# Columns: 1 R, 2 method (LMM | area), 3 h, 4 kI, 5 N, 6 time ms, 7 RMSE, 8 PSNR dB.
if (!exists("radii")) radii = "0.25 0.5 1"
n = words(radii)
if (!exists("bestki")) bestki = ""
if (!exists("besterr")) besterr = ""
if (exists("GPVAL_TERMINALS") && strstrt(GPVAL_TERMINALS, "pngcairo") > 0) {
    set terminal pngcairo size (n > 1 ? 520 * n : 700),520 font "DejaVu Sans,10"
} else {
    set terminal png size (n > 1 ? 520 * n : 700),520
}
set output out
set datafile separator ","
set logscale xy
set format y "10^{%T}"
set grid xtics ytics mxtics mytics lc rgb "#dddddd"
set key top right box opaque font ",9"
set xlabel "frame time, 1 thread (ms, log)"
set ylabel "RMSE against the area-light truth (log)"
rad(i) = real(word(radii, i))
lmm(c, i) = (strcol(2) eq "LMM" && abs(column(1) - rad(i)) < 1e-6) ? column(c) : 1/0
area(c, i) = (strcol(2) eq "area" && abs(column(1) - rad(i)) < 1e-6) ? column(c) : 1/0
set multiplot layout 1,n title "Soft shadows, fig1.nff: LMM (over h, at its best kI) vs area-light sampling" font ",12"
do for [i=1:n] {
    set title sprintf("light radius R = %g", rad(i))
    unset arrow 1
    unset label 1
    if (words(besterr) >= i) {
        set arrow 1 from graph 0, first real(word(besterr, i)) to graph 1, first real(word(besterr, i)) nohead dt 3 lc rgb "#1f77b4"
        set label 1 "LMM's best error" at graph 0.98, first real(word(besterr, i)) right offset 0,-0.7 font ",8" tc rgb "#1f77b4"
    }
    lmm_title = words(bestki) >= i ? sprintf("LMM, kI = %s (build + render)", word(bestki, i)) : "LMM (build + render)"
    plot data using (lmm(6, i)):(lmm(7, i)) with linespoints lw 2 pt 7 lc rgb "#1f77b4" title lmm_title, \
         data using (lmm(6, i)):(lmm(7, i)):(sprintf("h=%g", column(3))) with labels offset 0,1 font ",8" tc rgb "#1f77b4" notitle, \
         data using (area(6, i)):(area(7, i)) with linespoints lw 2 pt 5 lc rgb "#d62728" title "area-light sampling (render)", \
         data using (area(6, i)):(area(7, i)):(sprintf("N=%d", int(column(5)))) with labels offset 0,-1 font ",8" tc rgb "#d62728" notitle
}
unset multiplot
