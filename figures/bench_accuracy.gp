# Benchmark figure (issue 6; not one of the paper's): run time against statistical error.
# e = 0.92, gammadot = 1; rows nu = 0.40 and 0.58. Left: relative batch-means error of T, N, S,
# Gamma and T_coll against the production length C (20 x 10 x 40: filled, every seed; 40^3:
# open), with A / sqrt(C) (dashed; A fitted at the exponent -1/2 to the runs whose batches are
# nearly uncorrelated: points below the line are underestimated errors). Middle: the same
# (20 x 10 x 40) against the CPU time of the run, with the 1% level. Right: the size drift,
# (40^3 - 20 x 10 x 40) in units of its error, per quantity, with the +-2 band.
#   gnuplot -c figures/bench_accuracy.gp STYLE DATADIR OUTBASE
#   e.g. gnuplot -c figures/bench_accuracy.gp figures/style.gp benchmarks/data build/bench_accuracy
# Input tables (written by benchmarks/accuracy_study.py):
#   DATADIR/accuracy_runs.dat  Lx Ly Lz [sigma], nu, seed, C [collisions per particle], N_particles,
#                              cpu_s [CPU seconds of the run], cpu_per_C [s], and for X in T N S G Tc:
#                              X (T, Tc [m sigma^2 gammadot^2]; N, S [m sigma^-1 gammadot^2];
#                              G [m sigma^-1 gammadot^3]), X_err (same unit), X_rel (dimensionless)
#   DATADIR/accuracy_fit.dat   nu quantity slope slope_points A C_1pct [coll./particle] cpu_per_C [s]
#                              cpu_1pct_s [s] seed_scatter_ratio
#   DATADIR/accuracy_size.dat  nu quantity small small_err big big_err diff_rel diff_in_errors
# Renders OUTBASE.pdf and OUTBASE.png.
STYLE = ARG1; DATA = ARG2; OUT = ARG3
load STYLE

R = DATA."/accuracy_runs.dat"; F = DATA."/accuracy_fit.dat"; Z = DATA."/accuracy_size.dat"
eval require(R, "Lx Lz nu seed C cpu_s T_rel N_rel S_rel G_rel Tc_rel")
eval require(F, "nu quantity A")
eval require(Z, "nu quantity diff_in_errors")
cLx = col(R, "Lx"); cLz = col(R, "Lz"); cnu = col(R, "nu"); cC = col(R, "C"); ccpu = col(R, "cpu_s")
Q = "T N S G Tc"
QL = "T N S Γ T_{coll}"
qc(i) = word("#000000 #0072B2 #D55E00 #009E73 #CC79A7", i)
qp(i) = word("7 5 9 11 13", i) + 0
qo(i) = word("6 4 8 10 12", i) + 0
crel(i) = col(R, word(Q, i)."_rel")
# amplitude A of rel. error = A / sqrt(C) for (nu, quantity) from the fit table
amp(nu, q) = real(system(sprintf("awk '!/^#/ && $%d == \"%s\" && $%d + 0 == %s {print $%d}' '%s'", \
  col(F, "quantity"), q, col(F, "nu"), nu, col(F, "A"), F)))
isnu(x, nu) = abs(x - nu) < 1e-6
small(nu) = isnu(column(cnu), nu) && column(cLx) == 20
big(nu) = isnu(column(cnu), nu) && column(cLx) == 40
zq = col(Z, "quantity"); znu = col(Z, "nu"); zd = col(Z, "diff_in_errors")
qindex(s) = (s eq "T") ? 1 : (s eq "N") ? 2 : (s eq "S") ? 3 : (s eq "G") ? 4 : 5

NUS = "0.40 0.58"
stats Z u (abs(column(zd))) nooutput
ZLIM = (exists("STATS_max") && STATS_max * 1.2 > 3) ? STATS_max * 1.2 : 3
do for [FMT in "pdf png"] {
  eval term_cmd(FMT, 7.2, 5.2)
  F6 = fs(6); F8 = fs(8)
  set multiplot layout 2, 3 margins 0.08, 0.98, 0.08, 0.95 spacing 0.07, 0.13
  do for [k = 1:2] {
    nu = word(NUS, k) + 0
    set logscale xy
    set format y "10^{%L}"
    set ylabel "relative error"
    set xlabel "collisions per particle C"
    set xrange [50:20000]
    set yrange [5e-4:0.2]
    set key top right font F6 maxrows 6 width 1 samplen 1.5
    set title sprintf("ν = %.2f, e = 0.92", nu) font F8
    plot for [i = 1:5] R u (small(nu) ? column(cC) : 1/0):(column(crel(i))) w p pt qp(i) ps 0.8 * PS \
           lc rgb qc(i) t word(QL, i), \
         for [i = 1:5] R u (big(nu) ? column(cC) : 1/0):(column(crel(i))) w p pt qo(i) ps 0.8 * PS \
           lc rgb qc(i) notitle, \
         1/0 w p pt 6 ps 0.8 * PS lc rgb "#000000" t "open: 40^3", \
         for [i = 1:5] amp(word(NUS, k), word(Q, i)) / sqrt(x) w l dt 2 lc rgb qc(i) notitle
    set xlabel "CPU time of the run [s]"
    set xrange [*:*]
    unset ylabel
    set title sprintf("ν = %.2f: 20 × 10 × 40 only", nu) font F8
    plot for [i = 1:5] R u (small(nu) ? column(ccpu) : 1/0):(column(crel(i))) w p pt qp(i) ps 0.8 * PS \
           lc rgb qc(i) notitle, \
         0.01 w l lc rgb "#888888" t "1%"
    unset logscale
    set format y "%g"
    set xrange [0.5:5.5]
    set yrange [-ZLIM:ZLIM]
    set xtics ("T" 1, "N" 2, "S" 3, "Γ" 4, "T_{coll}" 5)
    unset mxtics
    set xlabel "quantity"
    set ylabel "(40^3 − 20×10×40) / error" offset 1, 0
    set title sprintf("ν = %.2f: size drift", nu) font F8
    unset key
    set object 1 rectangle from graph 0, first -2 to graph 1, first 2 behind fc rgb "#e8e8e8" fs solid 1.0 noborder
    plot 0 w l lc rgb "#888888" notitle, \
         Z u (isnu(column(znu), nu) ? qindex(strcol(zq)) : 1/0):(column(zd)) w p pt 7 ps PS lc rgb "#000000" notitle
    unset object 1
    set xtics autofreq
    set mxtics 2
  }
  unset multiplot
  unset output
}
