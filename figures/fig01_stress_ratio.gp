# Fig. 1: S/N vs packing fraction, simulation (symbols with error bars) and kinetic theory
# Eq. (SoverP) with the measured g0,m (symbols on dashed lines).
#   gnuplot -c fig01_stress_ratio.gp STYLE DATADIR OUTBASE "E1 E2 ..."
# Tables: sim_e<E>.dat (nu stress_ratio stress_ratio_err), kt_e<E>.dat (edmd theory --from).
STYLE = ARG1; DATA = ARG2; OUT = ARG3; ELIST = ARG4
load STYLE

S(e) = sprintf("%s/sim_e%s.dat", DATA, e)
K(e) = sprintf("%s/kt_e%s.dat", DATA, e)
do for [e in ELIST] { eval require(S(e), "nu stress_ratio stress_ratio_err"); eval require(K(e), "nu S_over_N_T") }
E1 = word(ELIST, 1)
cnu = col(S(E1), "nu"); cv = col(S(E1), "stress_ratio"); ce = col(S(E1), "stress_ratio_err")
knu = col(K(E1), "nu"); kv = col(K(E1), "S_over_N_T")

# Room below the data for the key (one row per e), so that it covers no point.
YMIN = 1e300; YMAX = -1e300
do for [e in ELIST] {
  stats S(e) u (column(cv)) nooutput
  YMIN = STATS_min < YMIN ? STATS_min : YMIN; YMAX = STATS_max > YMAX ? STATS_max : YMAX
  stats K(e) u (column(kv)) nooutput
  YMIN = STATS_min < YMIN ? STATS_min : YMIN; YMAX = STATS_max > YMAX ? STATS_max : YMAX
}
KEYF = 0.07 * words(ELIST) + 0.06  # the key's share of the plot height
SPAN = YMAX - YMIN
YLO = YMIN - SPAN * KEYF / (1.0 - KEYF) - 0.02 * SPAN; YHI = YMAX + 0.05 * SPAN

do for [FMT in "pdf png"] {
  eval term_cmd(FMT, 3.6, 3.0)
  set xlabel L_NU
  set ylabel "S/N"
  set xrange [0:0.65]
  set yrange [YLO:YHI]
  set key bottom left maxrows words(ELIST) width 0
  plot for [e in ELIST] S(e) u (column(cnu)):(column(cv)):(column(ce)) w yerrorbars \
         pt pt_sim(e + 0) ps PS lc rgb lc_e(e + 0) t sprintf("e = %s", e), \
       for [e in ELIST] K(e) u (column(knu)):(column(kv)) w lp dt 2 \
         pt pt_th(e + 0) ps PS lc rgb lc_e(e + 0) t "theory (g_{0,m})"
  unset output
}
