# Full-size reproduction of Mitarai & Nakanishi, PRE 75, 031305 (2007).
# Every key is described in workflow/schemas/config.schema.json (the workflow validates this file
# against it before building the DAG). Paths are relative to the repository root.
#
# How runs are formed: every run set below expands to its state points (e x nu, in its box, with
# its run length). Requests from different sets that agree on every run parameter (box, e, nu,
# seed, relax, run length, accuracy, tc_time, batches, shear rate) are ONE simulation; its
# observers are the union of what the figures using those sets need (added by the workflow:
# tcoll for the sweeps, rdf for Fig. 2a, cn for Figs. 5/6, corr for Fig. 7) plus defaults.observe.
# So here the nu = 0.58 sweep points also carry rdf (and cn for e = 0.70, 0.92), and only the
# e = 0.92, nu = 0.40 cn point and the 40^3 correlation run are extra simulations.

name: full
results: results/full

engine:
  binary: build/release/engine/edmd
  build_if_missing: true

defaults:
  shear_rate: 1.0
  seed: 1
  batches: 50
  tc_time: 0.0
  observe: [profile]
  # Start at the kinetic theory's steady temperature, not the paper's T0 = 100: the hot start
  # first cools almost freely, and the structure that cooling leaves (a z profile of T and u_x)
  # decays over hundreds of strain units. Measured (20x10x40, relax 100 then 10^4 collisions per
  # particle): e = 0.70, nu = 0.45 from T0 = 100 gives T = 0.2447 in the first production and
  # 0.2407 only after ~1000 strain; from the theory's T0 = 0.291 it is 0.2407 right after 100
  # strain. Same at nu = 0.35, 0.40, 0.50, 0.52 (e = 0.70) and 0.45, 0.50 (e = 0.92).
  initial_temperature: theory

# Accuracy per figure (issue 6): every production stops when the relative batch-means errors of
# what its run measures reach target_error (edmd run --target-error: T, N, S, Gamma, omega0 and
# the attached observers' summaries -- tcoll: T_coll, cn: <c_n^2>/4 of P_interval, rdf: the
# contact value of g(r)), with the paper's 10^4 collisions per particle as the longest run.
#   Fig. 4 (e = 0.98 inset): T_coll - T is 0.5-1.3 % of T below nu = 0.45; errors of 0.3 % on
#     both resolve it (measured at 10^4 collisions per particle: 0.1-0.2 %, strongly correlated).
#   Figs. 1, 3, 8: S, N, Gamma on log axes and theory/simulation gaps of 5-40 %: 1 % would do, but
#     they share the sweep runs with Fig. 4, so the sweep runs to Fig. 4's 0.3 %.
#   Fig. 2a: contact peaks of 17-136 compared within 25 %; Figs. 5, 6: <c_n^2>_interval/4 against
#     T and T_coll within 5-10 %. Their state points are sweep points: the same 0.3 % keeps them
#     one simulation each (a different target would make a second run of the same state).
#   Fig. 7: corr's summary is each longitudinal curve's largest error for 0.5 <= R <= 4 relative
#     to its amplitude: 1.8-2.5 % at 10^4 collisions per particle (92269bd); the oscillations of
#     claim C20 are ~25 % of the amplitude, so 4 % still resolves them by > 5 errors.
# Every run measures at least 5000 collisions per particle (min_collisions_per_particle):
# batch-means errors cannot see a drift slower than the run so far. Measured (f57db4e): at
# e = 0.70, nu = 0.45, T drifts from 0.249 to 0.243 over the first 10^4 collisions per particle
# after the 100 strain units of relaxation; a run stopped at 1000 (its errors 0.18 %) reported
# T = 0.2482 +- 0.0004 against 0.2428 +- 0.0006 of the baselines' full-length run, and the
# accuracy study (benchmarks/accuracy_study.py) found error bars trustworthy from 3000-10^4.
run_sets:
  sweep:
    description: "nu sweeps for e = 0.70, 0.92, 0.98 (Figs. 1, 2b, 3, 4, 8); PHYSICS.md grid"
    box: [20, 10, 40]
    e: [0.70, 0.92, 0.98]
    nu: [0.10, 0.15, 0.20, 0.25, 0.30, 0.35, 0.40, 0.45, 0.50, 0.52, 0.54, 0.56, 0.58, 0.60]
    relax: 100
    collisions_per_particle: 10000
    target_error: 0.003
    min_collisions_per_particle: 5000
  rdf:
    description: "g(r) at nu = 0.58 for the three e (Fig. 2a)"
    box: [20, 10, 40]
    e: [0.70, 0.92, 0.98]
    nu: [0.58]
    relax: 100
    collisions_per_particle: 10000
    target_error: 0.003
    min_collisions_per_particle: 5000
  cn_e092:
    description: "pre-collisional c_n distributions, e = 0.92, nu = 0.40 and 0.58 (Fig. 5)"
    box: [20, 10, 40]
    e: [0.92]
    nu: [0.40, 0.58]
    relax: 100
    collisions_per_particle: 10000
    target_error: 0.003
    min_collisions_per_particle: 5000
  cn_e070:
    description: "pre-collisional c_n distributions, e = 0.70, nu = 0.58 (Fig. 6)"
    box: [20, 10, 40]
    e: [0.70]
    nu: [0.58]
    relax: 100
    collisions_per_particle: 10000
    target_error: 0.003
    min_collisions_per_particle: 5000
  corr:
    description: "spatial velocity correlations in the 40^3 box, e = 0.92, nu = 0.55 (Fig. 7)"
    box: [40, 40, 40]
    e: [0.92]
    nu: [0.55]
    relax: 30
    collisions_per_particle: 10000
    target_error: 0.04
    min_collisions_per_particle: 5000

# Dense states relax fast in strain (many collisions per unit strain) and are the expensive
# ones; dilute, nearly elastic states cool slowly. Relaxation strain per region:
overrides:
  - match: {nu_min: 0.495}
    set: {relax: 30}
  # Inelastic-collapse trap (PHYSICS.md): if e = 0.70, nu >= 0.55 collapses (edmd exits 1),
  # enable the TC model here for the affected points only, e.g.
  # - match: {e: [0.70], nu_min: 0.55}
  #   set: {tc_time: 1.0e-6}

figures:
  fig1: {runs: sweep}
  fig2: {rdf_runs: rdf, g0_runs: sweep}
  fig3: {runs: sweep}
  fig4: {runs: sweep, inset_e: [0.98]}
  fig5: {runs: cn_e092}
  fig6: {runs: cn_e070}
  fig7:
    runs: corr
    components: [x:xx, x:xy, x:xz, x:yy, x:yz, x:zz, y:yy, z:zz]
  fig8: {runs: sweep}

theory:
  g0: torquato
  nu_min: 0.10
  nu_max: 0.62
  dnu: 0.005

check:
  baselines: figures/baselines/full
  k: 3.5
  r: 0.01
  family_alpha: 0.01
  exact_r: 1.0e-6
  histogram_rebin: 20
  derived_r: null

report:
  claims: paper/claims.yaml
  template: paper/report_template.md
