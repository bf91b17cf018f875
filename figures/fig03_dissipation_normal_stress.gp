# Fig. 3: (a) energy dissipation rate Gamma and (b) normal stress N = (N_x+N_y+N_z)/3 vs nu.
# Simulation: symbols with error bars; kinetic theory Gamma(nu,T), N(nu,T) with g0,m: symbols on
# dashed lines; Gamma(nu,T_coll), N(nu,T_coll) with g0,m(nu;T_coll,omega0): solid lines.
#   gnuplot -c fig03_dissipation_normal_stress.gp STYLE DATADIR OUTBASE "E1 E2 ..."
# Tables: sim_e<E>.dat (nu dissipation_rate(_err) normal_stress(_err) ...), kt_e<E>.dat.
STYLE = ARG1; DATA = ARG2; OUT = ARG3; ELIST = ARG4
load STYLE

S(e) = sprintf("%s/sim_e%s.dat", DATA, e)
K(e) = sprintf("%s/kt_e%s.dat", DATA, e)
do for [e in ELIST] {
  eval require(S(e), "nu dissipation_rate dissipation_rate_err normal_stress normal_stress_err")
  eval require(K(e), "nu Gamma_T Gamma_Tcoll N_T N_Tcoll")
}
E1 = word(ELIST, 1)
cnu = col(S(E1), "nu")
cg = col(S(E1), "dissipation_rate"); cge = col(S(E1), "dissipation_rate_err")
cn = col(S(E1), "normal_stress"); cne = col(S(E1), "normal_stress_err")
knu = col(K(E1), "nu"); kg = col(K(E1), "Gamma_T"); kgc = col(K(E1), "Gamma_Tcoll")
kn = col(K(E1), "N_T"); knc = col(K(E1), "N_Tcoll")

do for [FMT in "pdf png"] {
  eval term_cmd(FMT, 7.0, 3.0)
  set multiplot layout 1, 2
  F7 = fs(7)
  set xlabel L_NU
  set logscale y
  set format y "10^{%T}"
  set xrange [0:0.65]
  set key top left maxrows words(ELIST) width -1 font F7
  set title "(a)"
  set ylabel "Γ ".U_GAMMA
  plot for [e in ELIST] S(e) u (column(cnu)):(column(cg)):(column(cge)) w yerrorbars \
         pt pt_sim(e + 0) ps PS lc rgb lc_e(e + 0) t sprintf("e = %s", e), \
       for [e in ELIST] K(e) u (column(knu)):(column(kg)) w lp dt 2 \
         pt pt_th(e + 0) ps PS lc rgb lc_e(e + 0) t "Γ(ν,T)", \
       for [e in ELIST] K(e) u (column(knu)):(column(kgc)) w l dt 1 \
         lc rgb lc_e(e + 0) t "Γ(ν,T_{coll})"
  set title "(b)"
  set ylabel "N ".U_STRESS
  plot for [e in ELIST] S(e) u (column(cnu)):(column(cn)):(column(cne)) w yerrorbars \
         pt pt_sim(e + 0) ps PS lc rgb lc_e(e + 0) t sprintf("e = %s", e), \
       for [e in ELIST] K(e) u (column(knu)):(column(kn)) w lp dt 2 \
         pt pt_th(e + 0) ps PS lc rgb lc_e(e + 0) t "N(ν,T)", \
       for [e in ELIST] K(e) u (column(knu)):(column(knc)) w l dt 1 \
         lc rgb lc_e(e + 0) t "N(ν,T_{coll})"
  unset multiplot
  unset output
}
