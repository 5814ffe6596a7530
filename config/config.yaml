# seatvib default configuration: the paper's replication. Every key is described in config/README.md
# and validated against workflow/schemas/config.schema.yaml before anything runs.

data:
  boileau: resources/boileau/table1.csv

audit:
  rel_tol: 0.05            # flag points deviating more than 5 %
  low_freq_hz: 1.0         # frequencies counted as "f -> 0"
  supported_mass_kg: 60.98 # Eq 16's body mass

models:
  paper: resources/models/paper_6dof.yaml
  wan: resources/models/wan_schimmels_4dof.yaml

fit:
  model: paper
  total_mass_kg: 60.98     # Eq 16
  bounds:
    mass_kg: [0.5, 40.0]
    stiffness_n_per_m: [100.0, 1.0e+6]
    damping_n_s_per_m: [10.0, 1.0e+4]
    log_scale: true
    overrides:
      m6: [3.0, 8.0]       # head & neck: anthropometric prior (head+neck ~ 7-8 % of body mass), estimated

  ga:
    pop_size: 100
    n_gen: 300
    seed: 1
    polish: true
  # The seeds besides the main one (fit.converged.seed for the converged fits, fit.ga.seed for the
  # GA): with it, six seeds. The converged fit runs on both bound sets (the paper's, fit.bounds, and
  # the physical one, fit.bounds + fit.physical) with each seed, the GA with each seed; the
  # convergence table (results/tables/fit_convergence.csv) says whether the six agree within 1 %.
  # The body the rides use is the physical fit at the main seed: these seeds only check it.
  seed_spread:
    seeds: [2, 3, 4, 5, 6]
  pareto:
    pop_size: 120
    n_gen: 250
    seed: 7

  # Converged fit (seatvib.fit.fit_converged): the same objectives (Eqs 12-16) minimised by
  # a multistart of batched Levenberg-Marquardt runs (analytic FRF Jacobian; bounds and the exact
  # mass sum by construction), parallel basin hopping and a final polish. The GA above stays the
  # paper's documented procedure.
  converged:
    n_starts: 300          # random starts per objective
    seed: 1                # one seed; each objective's search gets an independent stream
    max_iter: 150          # LM iterations per local run
    hop_chains: 40         # basin-hopping chains (Metropolis over local minima)
    hop_children: 5        # perturbed copies per chain and round, each polished by LM
    hop_rounds: 60         # rounds at most
    hop_coords: 6          # coordinates perturbed per child
    hop_sigma: 0.5         # Gaussian kick in u (u spans [-pi/2, pi/2] per parameter)
    hop_temperature: 0.05  # on ln(merit): a child 5 % worse is taken with probability 1/e
    hop_islands: 8         # the chains are dealt into this many islands (5 chains each) that search independently
    hop_replace: 0.25      # each round the worst quarter of an island's chains restart from copies of its best quarter
    stall_rounds: 12       # an island this many rounds without improvement, > 1 % above the best, restarts afresh
    hop_confirm: 8         # stop once this many islands (here: all) have each reached the best basin (within 1 %)
    polish_top: 10         # best distinct end points run to convergence at the end
    polish_iter: 1500
    slsqp_top: 5           # ... of which the best are polished by SLSQP with the constraints held exactly
    n_eq15_seeds: 10       # best end points of each J_i search given to the Eq 15 search (to island 0 only)
    lm_chunks: 2           # fixed chunks of every batch of local runs (what worker processes share; the result depends on this, not on the workers)

  # Physically plausible bodies (issue 9, item 2). Used by the physical refit; the fit on the
  # paper's own bounds above ignores this block. null switches a rule off.
  physical:
    # Static deflection of every link, body on a rigid seat under 1 g (K z = -g m), m.
    # A seated body settles by centimetres: the principal resonance near 4-5 Hz (Table 1: APM
    # peak at 4 Hz, STHT at 5 Hz) is that of a one-mass body with a static sag g/(2 pi f)^2 =
    # 1.0-1.6 cm; the published Table 2 body sags at most 1.8 cm in a link, Wan & Schimmels'
    # 1.2 cm (computed with seatvib.models.LumpedModel.static_deflection). 5 cm (estimated)
    # is three times that and would alone mean a 2.2 Hz resonance, below every measured peak.
    max_static_deflection_m: 0.05
    band_max_hz: 20.0      # highest measured frequency (Table 1), Hz
    # Every oscillatory mode above band_max_hz must have at least this damping ratio. The data
    # cannot see such a mode; damped like the literature bodies' high modes (Wan & Schimmels
    # 33 Hz: 0.25; published Table 2, 35 Hz: 0.30; seatvib.frf.modes) it does no harm, but a
    # sharp one (the GA refit's 31.5 Hz mode at 0.08, resonance gain 1/(2 zeta) = 6) dominates
    # every response between 20 and 50 Hz (Table 6). 0.2 (gain <= 2.5): estimated.
    min_damping_ratio_above_band: 0.2
    # The same for the modes inside the band: a resonance narrower than the one-third-octave
    # spacing of the data (half-power bandwidth 2 zeta f_n against 26 % steps) or with too
    # little modal mass to show in STHT and APM is just as invisible, and just as harmful to the
    # per-segment transmissibilities. 0.2, the same limit (estimated).
    min_damping_ratio_in_band: 0.2
    # Weight of the penalty residuals w max(c, 0) with which the LM search feels the two rules
    # above (c normalised; the end points are then polished by SLSQP with the rules held
    # exactly, and only feasible ones count). Too stiff a penalty traps LM at an active limit:
    # with 1e3 the physical J3 search of seed 6 ended 3.7 % above the basin 30 reaches
    # (60.57 against 58.40 kg^2). Tuning, not physics.
    penalty_weight: 30
    # Segment masses as fractions of fit.total_mass_kg (60.98 kg, what the seat carries: APM at
    # 0.5 Hz = 61.2 kg; the paper treats it as the body mass, Eq 16). Anatomical fractions of
    # body mass: de Leva (1996, J Biomech 29:1223, Table 4; female / male) and Dempster (1955,
    # via Winter, Biomechanics and Motor Control of Human Movement, Table 4.1). The paper's six
    # segments are not anatomical segments: the mapping is ours (estimated) and the ranges are
    # wide where it is a judgement.
    mass_fraction_ranges:
      m1:   # Pelvis: lower trunk (de Leva 12.47 / 11.17 %, Dempster pelvis 14.2 %) plus the
            # share of the thighs (de Leva 29.6 / 28.3 %, Dempster 20 % for both) that the seat
            # carries and that moves with the pelvis (estimated)
        range: [0.10, 0.45]
      m2:   # Abdomen & diaphragm: middle trunk (de Leva 14.65 / 16.33 %, Dempster abdomen 13.9 %),
            # lowered to 7 % because the paper's "back" takes the posterior share of each trunk slice (estimated)
        range: [0.07, 0.18]
      m3:   # Chest: upper trunk (de Leva 15.45 / 15.96 %, Dempster thorax 21.6 %), lowered likewise (estimated)
        range: [0.07, 0.24]
      m4:   # Torso: shoulders and arms (de Leva 8.98 / 9.88 % for both arms, Dempster 10.0 %)
            # with some of the upper trunk; no anatomical counterpart (estimated)
        range: [0.05, 0.20]
      m5:   # Back: spine and back muscles, the posterior part of every trunk slice; no
            # anatomical counterpart (estimated)
        range: [0.03, 0.20]
      m6:   # Head & neck: de Leva head incl. neck 6.68 / 6.94 %, Dempster head & neck 8.1 %,
            # widened by about 10 % each way for inter-individual spread
        range: [0.06, 0.09]

  # Ensemble of bodies that fit about equally well (seatvib.fit.ensemble): emcee posterior.
  # Prior uniform within the bounds (log-uniform k, c) and the physical rules; likelihood of
  # log residuals of STHT and APM, one noise level per response marginalised (Jeffreys).
  # DPMI is left out: at and above 2 Hz it is APM x 2 pi f in the data (the same measurement),
  # below 2 Hz the two disagree by up to 32 %, which no body can produce.
  ensemble:
    n_walkers: 48
    n_burn: 1000
    n_steps: 2000
    thin: 10
    seed: 1
    responses: [stht, apm]
    n_prior: 1000          # prior draws, for the prior widths (identifiability)

plots:
  freq_max_hz: 20.0
  n_points: 400

# ---------------------------------------------------------------- roads, vehicle, passenger (paper section 2.2, 5)
roads:
  method: harmonic          # harmonic | ifft | white_noise_filter (ADAMS-style)
  dx_m: 0.05                # spatial step of generated profiles
  n_min_cyc_per_m: 0.01     # spatial band of generated profiles
  n_max_cyc_per_m: 10.0
  waviness: 2.0             # ISO 8608 w
  envelope_patch_m: 0.2     # tyre contact-patch moving average (0 = off)
  margin_m: 20.0            # extra road beyond speed x duration + wheelbase

vehicle:
  file: resources/vehicles/sandero.yaml
  fs_out_hz: 200.0          # output rate of the seat time histories (resolves 0-50 Hz)
  nonlinear: true           # tyre lift-off, bump stops, asymmetric dampers
  occupant: coupled         # none | rigid | coupled (the body model sits on the seat cushion, two-way)

passenger:
  body: refit               # refit | published: parameters of the 6-DoF driven by the seat
  settle_s: 5.0             # initial time discarded from every analysis
  f_max_hz: 50.0            # spectra and tables 0..f_max (paper: 0-50 Hz)
  nperseg: 1024             # Welch/H1 segment length, samples (5.12 s at 200 Hz)
  min_coherence: 0.9        # H1 bins below this coherence are not used for Table 6 maxima

scenarios:                  # add an entry to add its outputs; it reruns only the chunk it joins (config/README.md)
  - {name: C70, road_class: C, speed_kmh: 70, duration_s: 60, seed: 101, coherence: coherent, chunk: paper}
  - {name: D50, road_class: D, speed_kmh: 50, duration_s: 60, seed: 102, coherence: coherent, chunk: paper}
  - {name: G20, road_class: G, speed_kmh: 20, duration_s: 60, seed: 103, coherence: coherent, chunk: paper}

ride:                       # beyond one random road and one body (issue 9; config/README.md)
  n_road_realisations: 5    # roads per generated scenario: realisation 0 = its seed (files, figures), r >= 1 seed from (seed, r)
  transmissibility_df_hz: 0.01  # frequency step of the body-ensemble transmissibilities (Table 6 bands, Figs 27-32)
  ensemble_draws: 400       # body-ensemble draws used (of fit.ensemble's 9600; about its effective sample size), spread over the file
  ensemble_coupled_check: 10    # of those, draws re-simulated two-way coupled on each paper road (check of the one-way a_w)

paper_scenarios:            # which scenarios stand for the paper's roads (Tables 3-6, Figs 2-32)
  C: C70
  D: D50
  G: G20

measured_roads:
  files: [resources/roads/measured/profile_1.txt]
  segment_m: 100.0

chunks:                     # rides per job: a scenario without `chunk:` goes to chunk b<crc32(name) mod scenario_buckets>
  scenario_buckets: 8       # (the paper's three share chunk `paper`: adding a scenario never reruns them)
  map_buckets: 4            # comfort-map points: chunk m<crc32(name) mod map_buckets> (24 points: ~6 per job)

# ---------------------------------------------------------------- comfort (ISO 2631-1; beyond the paper, issue 6)
comfort:
  weighting: fft            # fft (exact analogue Wk) | iir (causal second-order sections, fs >= 200 Hz)
  mtvv_tau_s: 1.0           # MTVV running r.m.s. window, s (ISO 2631-1 6.3.1: 1 s)
  exposure_s: 14400.0       # daily exposure for the Annex B health caution zone, s (4 h; estimated)
  health_equation: B.1      # caution-zone time dependence for a_w: B.1 (r.m.s.) | B.2 (fourth power)
  map:                      # comfort map: one ride per class x speed, named map_<class>_<speed> (map_C_070)
    road_classes: [B, C, D, E]
    speeds_kmh: [20, 40, 60, 80, 100, 120]
    duration_s: 60          # s per ride (the paper's rides are 60 s)
    seed: 2631              # base seed; each point's road seed derives from (seed, class, speed) only
    coherence: coherent
  seat_whatif:              # seat what-ifs on the paper's roads (scenarios: default paper_scenarios C, D, G)
    cushion_stiffness_n_m: [25000, 50000, 100000]   # grid x damping; baseline seat: 50 kN/m, 800 N s/m
    cushion_damping_n_s_m: [400, 800, 1600]
    suspensions:            # seat suspension between floor and seat frame, in series with the cushion
      - {name: susp_1p5hz, stiffness_n_m: 7000.0, damping_n_s_m: 450.0, frame_mass_kg: 8.0, stroke_m: 0.1}
      - {name: susp_2hz, stiffness_n_m: 12500.0, damping_n_s_m: 600.0, frame_mass_kg: 8.0, stroke_m: 0.1}

# ---------------------------------------------------------------- discrepancy discovery (beyond the paper, issue 4)
discovery:
  model: paper              # base topology (a key of models)
  settings:                 # the procedure (seatvib.discovery.Settings); every key is optional
    candidates: [backrest_support, visceral_mode, hysteretic_damping, seat_cushion, frequency_dependent_damping]
    ln_bf_decisive: 5.0     # name an effect when ln B vs the base >= 5 (B >= 150: Kass & Raftery's "very strong")
    ln_bf_tie: 3.0          # ... and it leads the runner-up by ln B >= 3 (B >= 20, "strong"); else "cannot tell"
    gap_alpha: 0.01         # gap test: p < 0.01 -> the remaining misfit is above the noise ("partly explained")
    band_z: 3.0             # "where": |ln(model/data)| > band_z x noise
    n_starts: 6             # effect-parameter starts per candidate (batched)
    n_base_starts: 3        # starts of the base fit (prior mean + prior draws)
    max_iter: 60            # Levenberg-Marquardt iterations per stage
    max_effects: 2          # forward selection: at most two effects
    population_sd_log: 0.15 # without a base: log-normal 1 sigma of the population prior around Table 2
    n_null_draws: 2000      # Monte Carlo draws of the gap test's null distribution
  datasets:                 # one `discover` job each -> results/discovery/<name>/
    boileau:                # Boileau's Table 1: no base of this subject exists -> the population prior
      data: resources/boileau/table1.csv
      seed: 1
    hidden_backrest:        # synthetic examples, calibrated mode (base = the true subject, exact)
      synthetic: {effect: backrest_support, strength: 4.0, seed: 101, grid: dense40}
    hidden_visceral:
      synthetic: {effect: visceral_mode, strength: 4.0, seed: 102, grid: table1}
    hidden_hysteretic:
      synthetic: {effect: hysteretic_damping, strength: 4.0, seed: 103, grid: dense40, with_sd: true}
    hidden_cushion:
      synthetic: {effect: seat_cushion, strength: 4.0, seed: 104, grid: table1}
    hidden_freqdamp:
      synthetic: {effect: frequency_dependent_damping, strength: 4.0, seed: 105, grid: dense40}
    hidden_none:
      synthetic: {effect: none, seed: 106, grid: table1}
    hidden_visceral_joint:  # the same kind of data without a base: the population prior
      synthetic: {effect: visceral_mode, strength: 6.0, seed: 107, grid: table1}
      mode: joint
    hidden_visceral_wholebody:  # viscera drawn from the whole body; a base off by 3 %, --base-sd 0.03
      synthetic: {effect: visceral_mode, strength: 6.0, seed: 108, grid: table1, form: whole_body,
                  calibration_error_rel: 0.03}
      base_sd: 0.03
    hidden_backrest_reference:  # two conditions of one subject: --reference (no backrest) then the backrest data
      synthetic: {effect: backrest_support, strength: 3.0, seed: 109, grid: table1}
      mode: reference
  batch:                    # hidden-effect batch behind results/discovery/confusion.csv
    noise_rel: 0.02         # multiplicative log-normal noise sd (2 %)
    perturb_rel: 0.15       # log-normal spread of the true subject around Table 2
    total_mass_kg: 60.98    # body mass of every true subject (Eq 16)
    with_sd: false          # write <column>_sd columns (else the noise is estimated)
    grids:
      table1: {from_csv: resources/boileau/table1.csv}   # Table 1's 17 frequencies
      dense40: {f_min_hz: 0.5, f_max_hz: 20.0, n: 40}    # 40 log-spaced frequencies
    effects: [none, backrest_support, visceral_mode, hysteretic_damping, seat_cushion, frequency_dependent_damping]
    calibrated:             # the true base given, held exactly
      grids: [table1]
      strengths: [3.0]                    # RMS ln-change of the responses, in noise units
      seeds: [1, 2, 3, 4]
      null_seeds: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20]
    miscalibrated:          # a base off by a log-normal calibration error, with the matching prior (--base-sd)
      grids: [table1]
      strengths: [3.0, 6.0]
      seeds: [1, 2, 3]
      null_seeds: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20]
      calibration_errors: [0.03, 0.10]    # per-parameter relative error of the given base = its prior sd
    joint:                  # no base: the population prior
      grids: [table1]
      strengths: [6.0]
      seeds: [1, 2, 3, 4]
      null_seeds: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20]
    reference:              # pairs: the subject without the effect (reference) and with it
      grids: [table1]
      strengths: [3.0]
      seeds: [1, 2, 3, 4]
      null_seeds: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
    variant:                # the effect in its second form (viscera from the whole body, loss factor in the
      grids: [table1]       # seat contact only, power law about another f_ref), matching 3 % prior
      strengths: [6.0]
      seeds: [1, 2, 3, 4]
      null_seeds: [1]
      calibration_errors: [0.03]
