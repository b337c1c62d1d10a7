# Parameters of the reproduction (schema: workflow/schemas/config.schema.json; choices: docs/reproduction-notes.md)
# Units: lengths m, pressures Pa, times ms (keys ending _ms), clearance Delta_e in m^3/N (= Delta*1e12/p0).
material: {lam: 8.0e+10, mu: 8.0e+10, wave_speed: 5000.0}
load:
  p0: 1.0e+6          # Pa; every output is scaled by p0 (Ue = u*1e12/p0, P2e = p2/p0)
  alpha: 0.0         # 1/s, p1 = p0*exp(alpha*t)*H(t)
geometries:
  main: {a1: 0.2, b1: 0.4, b2: 0.6}
  small: {a1: 0.2, b1: 0.3, b2: 0.4}
numerics:
  solvers: [modal, wave]        # every figure and the report under each (figNN.png: the first; figNN_wave.png)
  N: 200                        # modes per cylinder (inner, outer and total each)
  n: 100                        # dt = ((b2 - a1)/C)/n
  detection: refined            # refined | paper
  impact_requires_closing: true # paper mode only: an impact also needs dg/dt < 0
  max_events_per_ms: 400        # chatter guard: stop the run with a warning beyond this rate
  runs_per_job: 50              # at most this many runs of a sweep in one Snakemake job ...
  job_seconds: 30               # ... and about this much work (the cost model's typical run): long runs get a job each
  wave:                         # the wave solver (exact transport at CFL 1, energy-conserving contact)
    h_um: 200                   # cell width (um); a sweep's `wave: {h_um: ...}` overrides it (reproduction notes A25)
    max_events_per_ms: 10000    # the continuum chatters: up to ~3000 events/ms at h = 200 um
analysis:
  cluster_gap_fraction: 0.25    # contacts separated by less than this x (1/f_T) form one cluster
  transient_ms: 5.0             # earliest start of spectra and embeddings (the settling criterion may start later)
  embedding_tau_ms: 0.0864
  embedding_dim: 3
  dimension_points: 300000
  settling: {window_ms: 50.0, rate_tol: 0.3, energy_tol: 3.0, energy_floor: 0.01, max_fraction: 0.5}   # end of the transient (docs/methods/analysis-decisions.md §5)
  dimension: {n_offsets: 8, min_occupancy: 5.0, plateau_tol: 0.1, plateau_decades: 0.5, n_ref: 4000, theiler_ms: 1.0, min_pairs: 2000, nolds_points: 4000, noise_factor: 22.0, noise_f_lo_hz: 3000.0}
  # the chaos stage (docs/methods/analysis-decisions.md §7): twins perturbed at t_perturb_ms, renormalised every
  # t_renorm_ms to min(t_end, t_max_ms) (ms); d0 in (J/m)^(1/2); lam_min in 1/s; K thresholds of the 0-1 test
  chaos: {t_perturb_ms: 5.0, t_max_ms: 100.0, t_renorm_ms: 0.2, d0: 1.0e-9, n_discard: 10, n_batches: 10, lam_min: 10.0, lam_sigmas: 3.0, conv_sigmas: 3.0, K_chaotic: 0.8, K_regular: 0.2, map_max_period: 64, map_rtol: 1.0e-3, zero_one_input: impacts, seed: 0}
  # the dynamics stage (docs/methods/dynamics.md §7): lambda(delta) of pairs_per_start pairs per initial separation of each run's twin, started
  # over t_first_ms .. the sweep's t_end_ms, each until the top of the ladder delta_min .. delta_max ((J/m)^(1/2)) or
  # t_cap_ms; levels read when visited by min_visits pairs (and above delta_q, the wave solver's quantisation scale);
  # convergence: the resolutions of `snakemake dynamics` (the convergence study, not in the default run; wave h = 0.1 mm,
  # the issue's finest, is left out: ~9 x 200 s CPU, the study would exceed 40 min on 2 cores; docs/methods/dynamics.md §7);
  # the study's modal chatter guard (N = 400's transient peaks at 472 events/ms, §9), the wave solver's sub-step switch as a
  # variant, and its pairs' settings (each resolution of a clearance starts at starts_delta_q x the largest delta_q of them;
  # the Benettin exponent over benettin_ms after the pairs)
  dynamics: {t_first_ms: 300.0, pairs_per_start: 10, t_cap_ms: 10.0, delta_min: 1.0e-8, delta_max: 0.5, ratio: 2.0, starts: [1.0e-8, 1.0e-6, 1.0e-4, 1.0e-2], starts_delta_q: [3.0, 30.0, 300.0], n_batches: 5, min_visits: 10, n_sigma: 3.0, rtol: 0.25, min_decades: 1.0, regular_bound_per_s: 100.0, dq_window_ms: 10.0, dq_dirs: 2, dq_spacing_ms: 5.0, conv_sigmas: 2.0, seed: 0, convergence: {N: [25, 50, 100, 200, 400], max_events_per_ms: 1000, wave: {h_um: [1000, 500, 250]}, variants: [{wave: {switch: substep}, delta_e: [0.5, 1.0, 1.9]}], settings: {starts_delta_q: [2.0, 4.0, 8.0, 16.0], benettin_ms: 100.0, benettin_renorm_ms: 0.2, benettin_d0: 1.0e-9}}}
  # D2 and D1 against m and the IAAFT surrogate test (docs/methods/dynamics.md §8)
  embedding_scan: {m_min: 2, m_max: 8, points: 20000, n_ref: 2000, min_pairs: 2000, with_d1: true, n_surrogates: 19, surrogate_points: 4096, alpha: 0.05, k: 10, n_test: 2000, seed: 0}
figures:
  fig02:
    title: Sample responses P2e, Ue1 - De, Ue2
    sweeps:
      - {label: a, geometry: small, delta_e: [0.0], t_end_ms: 10, max_events_per_ms: 5000, series: {quantities: [P2e, Ue1, Ue2], every: 2}}
      - {label: b, geometry: small, delta_e: [0.1], t_end_ms: 10, max_events_per_ms: 5000, series: {quantities: [P2e, Ue1, Ue2], every: 2}}
      - {label: c, geometry: main, delta_e: [0.5], N: 150, t_end_ms: 12, series: {quantities: [P2e, Ue1, Ue2], every: 1}}
      - {label: d, geometry: main, delta_e: [1.9], N: 150, t_end_ms: 12, series: {quantities: [P2e, Ue1, Ue2], every: 2}}
  fig03:
    title: The 21st cluster of Fig 2(c)
    options: {cluster: 21}   # 1-based cluster to enlarge (fig03.py docstring lists the options)
    sweeps:
      - {label: c, geometry: main, delta_e: [0.5], N: 150, t_end_ms: 12, series: {quantities: [P2e, Ue1, Ue2], every: 1}}
  fig04:
    title: N_c and N_i against N and n at De = 0.5
    sweeps:
      - {label: N-paper, geometry: main, delta_e: [0.5], N: [1, 2, 5, 10, 20, 50, 100, 150, 180, 200], detection: paper, t_end_ms: 20, wave: {h_um: [2000, 1000, 500, 250, 200, 100]}}
      - {label: n-paper, geometry: main, delta_e: [0.5], n: [10, 20, 50, 100, 200, 500], detection: paper, t_end_ms: 20, wave: {h_um: [2000, 1000, 500, 250, 200, 100]}}
      - {label: N-refined, geometry: main, delta_e: [0.5], N: [1, 2, 5, 10, 20, 50, 100, 150, 180, 200], t_end_ms: 20, wave: {h_um: [2000, 1000, 500, 250, 200, 100]}}
      - {label: n-refined, geometry: main, delta_e: [0.5], n: [10, 20, 50, 100, 200, 500], t_end_ms: 20, wave: {h_um: [2000, 1000, 500, 250, 200, 100]}}
  fig05:
    title: N_c and N_i against De
    sweeps:
      - {label: coarse, geometry: main, delta_e: {start: 0.0, stop: 3.0, num: 301}, N: [50, 200], t_end_ms: 20, wave: {h_um: 1000}}
      - {label: zoom1, geometry: main, delta_e: {start: 0.60, stop: 0.61, num: 51}, t_end_ms: 20, wave: {h_um: 1000}}
      - {label: zoom2, geometry: main, delta_e: {start: 1.90, stop: 1.91, num: 51}, t_end_ms: 20, wave: {h_um: 1000}}
  fig06:
    title: P2e for N = 1, 2, 200 at De = 0.1
    sweeps:
      - {geometry: main, delta_e: [0.1], N: [1, 2, 200], t_end_ms: 10, series: {quantities: [P2e], every: 1}, wave: {h_um: [4000, 1000, 200]}}
  fig07:
    title: Spectra for N = 50, 100, 200 at the chaotic De
    sweeps:
      - {geometry: main, delta_e: [1.9], N: [50, 100, 200], t_end_ms: 100, series: {quantities: [Ue1, Ue2, P2e], every: 10}, wave: {h_um: [1000, 400, 200]}}
  fig08:
    title: Ue2 and P2e as De grows
    sweeps:
      - {geometry: main, delta_e: [0.1, 0.3, 0.5, 0.6, 0.8, 1.2, 1.5, 1.9, 2.4], t_end_ms: 10, series: {quantities: [Ue2, P2e], every: 2}}
  fig09:
    title: Phase portrait at De = 0.1
    sweeps:
      - {geometry: main, delta_e: [0.1], t_end_ms: 50, series: {quantities: [Ue1, V1, Ue2, V2], t0_ms: 5, every: 2}}
  fig10:
    title: Spectra along the route to chaos
    sweeps:
      - {geometry: main, delta_e: [0.1, 0.3, 0.6, 1.0, 1.5, 1.9], t_end_ms: 100, series: {quantities: [Ue1, Ue2], every: 10}}
  fig11:
    title: Intermittency near De = 2.725
    sweeps:
      - {geometry: main, delta_e: [2.70, 2.72, 2.725, 2.73], t_end_ms: 200, series: {quantities: [Ue2], every: 10}}
  fig12:
    title: 3-D delay embedding of Ue2 (shares the run set of fig14)
    options: {show_delta_e: [0.3, 0.6, 0.8, 1.0]}
    sweeps:
      - {geometry: main, delta_e: [0.1, 0.3, 0.5, 0.6, 0.8, 1.0, 1.2, 1.5, 1.9, 2.4], t_end_ms: 2885, series: {quantities: [Ue2], t0_ms: 5, every: 12}, wave: {h_um: 1000, max_events_per_ms: 2000}}
  fig13:
    title: 3-D delay embedding, rotated view (shares the run set of fig14)
    options: {show_delta_e: [0.3, 0.6, 0.8, 1.0]}
    sweeps:
      - {geometry: main, delta_e: [0.1, 0.3, 0.5, 0.6, 0.8, 1.0, 1.2, 1.5, 1.9, 2.4], t_end_ms: 2885, series: {quantities: [Ue2], t0_ms: 5, every: 12}, wave: {h_um: 1000, max_events_per_ms: 2000}}
  fig14:
    title: Information dimension against De
    sweeps:
      - {geometry: main, delta_e: [0.1, 0.3, 0.5, 0.6, 0.8, 1.0, 1.2, 1.5, 1.9, 2.4], t_end_ms: 2885, series: {quantities: [Ue2], t0_ms: 5, every: 12}, wave: {h_um: 1000, max_events_per_ms: 2000}}
  fig15:
    title: Bifurcation diagram - Ue2 at every impact against De, coloured by the largest Lyapunov exponent (beyond the paper)
    sweeps:
      - {geometry: main, delta_e: {start: 0.0, stop: 3.0, num: 601}, t_end_ms: 50, wave: {h_um: 1000}}
  fig16:
    title: Finite-size Lyapunov exponent at the paper's named clearances, per method and resolution (beyond the paper)
    sweeps:
      - {geometry: main, delta_e: [0.3, 0.5, 0.6, 1.0, 1.5, 1.9, 2.4, 2.725, 2.9], t_end_ms: 400, wave: {h_um: 1000}}
