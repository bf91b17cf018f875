# Fig. 8: shear stress S vs packing fraction, simulation (symbols with error bars) and kinetic
# theory S(nu, T) with the measured g0,m (symbols on dashed lines).
#   gnuplot -c fig08_shear_stress.gp STYLE DATADIR OUTBASE "E1 E2 ..."
# Tables: sim_e<E>.dat (nu shear_stress shear_stress_err), kt_e<E>.dat (edmd theory --from).
STYLE = ARG1; DATA = ARG2; OUT = ARG3; ELIST = ARG4
load STYLE

S(e) = sprintf("%s/sim_e%s.dat", DATA, e)
K(e) = sprintf("%s/kt_e%s.dat", DATA, e)
do for [e in ELIST] { eval require(S(e), "nu shear_stress shear_stress_err"); eval require(K(e), "nu S_T") }
E1 = word(ELIST, 1)
cnu = col(S(E1), "nu"); cv = col(S(E1), "shear_stress"); ce = col(S(E1), "shear_stress_err")
knu = col(K(E1), "nu"); kv = col(K(E1), "S_T")

do for [FMT in "pdf png"] {
  eval term_cmd(FMT, 3.6, 3.0)
  set xlabel L_NU
  set ylabel "S ".U_STRESS
  set logscale y
  set format y "10^{%T}"
  set xrange [0:0.65]
  set key top left maxrows words(ELIST) width 0
  plot for [e in ELIST] S(e) u (column(cnu)):(column(cv)):(column(ce)) w yerrorbars \
         pt pt_sim(e + 0) ps PS lc rgb lc_e(e + 0) t sprintf("e = %s", e), \
       for [e in ELIST] K(e) u (column(knu)):(column(kv)) w lp dt 2 \
         pt pt_th(e + 0) ps PS lc rgb lc_e(e + 0) t "S(ν,T)"
  unset output
}
