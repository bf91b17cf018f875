# Quick configuration: every rule and every figure, small boxes and short runs (CI, tests).
# Same structure and state-point kinds as full.yaml (see there and the schema); its own results
# directory and its own baselines. The physics is NOT converged at this size and length: the
# figures show the shapes only, and claims may fail or be not evaluable (the report says so).
# The checks against figures/baselines/quick are statistical and must pass.

name: quick
results: results/quick

engine:
  binary: build/release/engine/edmd
  build_if_missing: true

defaults:
  shear_rate: 1.0
  seed: 1
  batches: 20
  tc_time: 0.0
  observe: [profile]
  # Start at the kinetic theory's steady temperature, not the paper's hot T0 = 100, whose
  # structure decays over hundreds of strain units (measurements: the comment in full.yaml).
  initial_temperature: theory

run_sets:
  sweep:
    description: "short nu sweeps for e = 0.70, 0.92, 0.98 in a 10 x 5 x 20 box"
    box: [10, 5, 20]
    e: [0.70, 0.92, 0.98]
    nu: [0.10, 0.30, 0.50, 0.58]
    relax: 10
    collisions_per_particle: 2000
    target_error: null
  rdf:
    description: "g(r) at nu = 0.58 (merged with the sweep points)"
    box: [10, 5, 20]
    e: [0.70, 0.92, 0.98]
    nu: [0.58]
    relax: 10
    collisions_per_particle: 2000
    target_error: null
  cn_e092:
    description: "c_n distributions, e = 0.92, nu = 0.40 (extra run) and 0.58 (sweep point)"
    box: [10, 5, 20]
    e: [0.92]
    nu: [0.40, 0.58]
    relax: 10
    collisions_per_particle: 2000
    target_error: null
  cn_e070:
    description: "c_n distributions, e = 0.70, nu = 0.58 (sweep point)"
    box: [10, 5, 20]
    e: [0.70]
    nu: [0.58]
    relax: 10
    collisions_per_particle: 2000
    target_error: null
  corr:
    description: "velocity correlations in a 12^3 box, e = 0.92, nu = 0.55"
    box: [12, 12, 12]
    e: [0.92]
    nu: [0.55]
    relax: 5
    collisions_per_particle: 1000
    target_error: null

overrides:
  - match: {nu_max: 0.15}
    set: {relax: 40}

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
  dnu: 0.01

check:
  baselines: figures/baselines/quick
  k: 3.5
  r: 0.01
  family_alpha: 0.01
  exact_r: 1.0e-6
  histogram_rebin: 20
  derived_r: null

report:
  claims: paper/claims.yaml
  template: paper/report_template.md
