# dualspin configuration: the science of every run lives here.
#
# Every physical value is {value, unit, provenance, source}:
#   provenance  paper   - printed in Chen, Wang & Yang (2025), Table 1 unless `source` says otherwise
#               fitted  - recomputed by the calibration study against the paper's Table 3
#               assumed - not in the paper; chosen and documented here
# Units are fixed per key (SI, CF spelling); angles of the initial state may be deg or rad.
# See config/README.md for how to add a case or a feature point.

# Airframe: shared by every feature point (a feature point may override any of these).
rocket:
  inertia_transverse: {value: 30.627, unit: kg m2, provenance: paper, source: "Table 1, A"}
  inertia_axial: {value: 0.117, unit: kg m2, provenance: paper, source: "Table 1, C_a"}
  mass: {value: 45.91, unit: kg, provenance: fitted, source: "not in paper; least squares on Table 3 (+-0.15 from its rounding)"}
  length: {value: 2.910, unit: m, provenance: fitted, source: "not in paper; least squares on Table 3 (+-0.001)"}
  diameter: {value: 0.122, unit: m, provenance: assumed, source: "122-mm class rocket; a free fit to Table 3 gives 0.1220 +- 0.0004"}
  canard_spin_momentum: {value: 0.0, unit: kg m2 s-1, provenance: fitted, source: "C_f*omega_f; a fit to Table 3 gives ~0"}

# Model options (docs/model.md, 'Damping arm' and 'Lift wind terms').
options:
  damping_length: length        # length (L = l, default) | length_times_diameter (eq. 17 as printed, L = l*d)
  lift_wind: axial              # axial (K_y = K_z = v_r_xi, default) | as_printed (K_y = v_r_eta, K_z = v_r_zeta)

feature_points:
  FP1:
    description: end of the boost phase, altitude about 1 km
    speed: {value: 995.1, unit: m s-1, provenance: paper, source: "Table 1, v"}
    spin_rate: {value: 78.18, unit: rad s-1, provenance: paper, source: "Table 1, omega_a_xi"}
    cd: {value: 0.36, unit: "1", provenance: paper, source: "Table 1, c_x"}
    cl_alpha: {value: 8.29, unit: rad-1, provenance: paper, source: "Table 1, c_y"}
    density: {value: 1.1, unit: kg m-3, provenance: paper, source: "Table 1, rho"}
    cm_alpha: {value: -1.84, unit: rad-1, provenance: paper, source: "Table 1, m_z"}
    cm_q: {value: 0.46, unit: "1", provenance: paper, source: "Table 1, m_zz"}
    cm_magnus: {value: -5.8, unit: "1", provenance: fitted, source: "Table 1 prints -1.8; Table 3 is consistent only with -5.8 (free fit -5.80 +- 0.02)"}
  FP2:
    description: trajectory apex, altitude about 13 km
    speed: {value: 328.8, unit: m s-1, provenance: paper, source: "Table 1, v"}
    spin_rate: {value: 40.22, unit: rad s-1, provenance: paper, source: "Table 1, omega_a_xi"}
    cd: {value: 0.55, unit: "1", provenance: paper, source: "Table 1, c_x"}
    cl_alpha: {value: 11.6394, unit: rad-1, provenance: paper, source: "Table 1, c_y"}
    density: {value: 0.26, unit: kg m-3, provenance: paper, source: "Table 1, rho"}
    cm_alpha: {value: -4.51, unit: rad-1, provenance: paper, source: "Table 1, m_z"}
    cm_q: {value: 1.0, unit: "1", provenance: paper, source: "Table 1, m_zz"}
    cm_magnus: {value: -5.8, unit: "1", provenance: paper, source: "Table 1, m_y"}

# Initial state of every trajectory (the paper's signs were lost; docs/model.md, 'Initial state', explains this choice).
initial_state:
  delta1: {value: -1.0, unit: deg, provenance: assumed, source: "paper prints [1 rad, 1 rad, 0.5, 0.5] with signs lost"}
  delta2: {value: 1.0, unit: deg, provenance: assumed, source: "as above"}
  omega_eta: {value: 0.5, unit: rad s-1, provenance: assumed, source: "as above"}
  omega_zeta: {value: -0.5, unit: rad s-1, provenance: assumed, source: "as above"}

# A trajectory has diverged once its total angle of attack exceeds this bound.
divergence_bound: {value: 90.0, unit: deg, provenance: assumed, source: "docs/protocols.md, 'Divergence'"}

# Models other than the rocket, for the cases that name one (`model: <name>`; docs/models.md).
# The Brusselator (dualspin.model.brusselator) checks the studies against closed forms: its
# equilibrium (a, b/a) has a supercritical Hopf point at b = 1 + a^2 with frequency a.
models:
  brusselator:
    description: "x' = a - (b + 1) x + x^2 y, y' = b x - x^2 y"
    parameters:
      a: {value: 1.0, unit: "1"}
      b: {value: 1.5, unit: "1"}       # swept or branched by the cases below
    initial_state:
      x: {value: 1.2, unit: "1"}
      y: {value: 1.8, unit: "1"}
    divergence_bound: {value: 100.0, unit: "1"}   # on max(|x|, |y|)

studies:
  # Fig. 3: phase trajectories; each case is one panel, always drawn against the no-wind trajectory.
  phase_trajectories:
    duration: {value: 7.0, unit: s}
    sample_interval: {value: 0.001, unit: s}
    cases:
      fp1_wy:   {feature_point: FP1, winds: [{wy2: 5, wz2: 0}, {wy2: 10, wz2: 0}, {wy2: 15, wz2: 0}]}
      fp1_wz:   {feature_point: FP1, winds: [{wy2: 0, wz2: 5}, {wy2: 0, wz2: 10}, {wy2: 0, wz2: 15}]}
      fp1_mixed: {feature_point: FP1, winds: [{wy2: 0, wz2: 10}, {wy2: 10, wz2: 0}, {wy2: 10, wz2: 10}]}
      fp2_wy:   {feature_point: FP2, winds: [{wy2: 20, wz2: 0}, {wy2: 30, wz2: 0}, {wy2: 40, wz2: 0}]}

  # Fig. 4: the equilibrium followed by Newton continuation in one wind component.
  equilibrium_branch:
    cases:
      fp1_wy: {feature_point: FP1, component: wy2, max: {value: 10.0, unit: m s-1}, step: {value: 0.25, unit: m s-1}}
      fp1_wz: {feature_point: FP1, component: wz2, max: {value: 10.0, unit: m s-1}, step: {value: 0.25, unit: m s-1}}
      fp2_wy: {feature_point: FP2, component: wy2, max: {value: 40.0, unit: m s-1}, step: {value: 1.0, unit: m s-1},
               compare: {feature_point: FP1, claim: equilibrium.fp1_resists_better}}
      fp2_wz: {feature_point: FP2, component: wz2, max: {value: 40.0, unit: m s-1}, step: {value: 1.0, unit: m s-1}}

  # Table 3: eigenvalues of the Jacobian at the equilibrium.
  eigenvalues:
    cases:
      fp1_calm:     {feature_point: FP1, wy2: 0, wz2: 0}
      fp1_wy10:     {feature_point: FP1, wy2: 10, wz2: 0}
      fp1_wz10:     {feature_point: FP1, wy2: 0, wz2: 10}
      fp1_wy10wz10: {feature_point: FP1, wy2: 10, wz2: 10}
      fp2_calm:     {feature_point: FP2, wy2: 0, wz2: 0}
      fp2_wy40:     {feature_point: FP2, wy2: 40, wz2: 0}
      fp2_wz40:     {feature_point: FP2, wy2: 0, wz2: 40}
      fp2_wy40wz40: {feature_point: FP2, wy2: 40, wz2: 40}

  # Recompute the parameters the paper omits from its Table 3.
  calibration:
    cases:
      table3:
        fit: [mass, length]
        # Identifiability checks: refit with one more parameter free; each should land on its default.
        checks:
          - {free: cm_magnus, feature_point: FP1}
          - {free: diameter}
        # docs/model.md, 'The excluded Table 3 row': the FP1 (10, 10) case does not fit the other rows; report it, do not fit it.
        # (Excluding only its frequency 33.54 and keeping its real part gives m = 46.07 kg.)
        exclude: [eig.fp1.wy10wz10.mode1.re, eig.fp1.wy10wz10.mode1.im]
        rounding: 0.005           # half a unit in the last printed digit of Table 3
        perturbations: 200        # refits on uniformly perturbed tables
        seed: 20250728

  # Figs. 6, 8-11: phase trajectory projection sequences (paper 4.2; docs/protocols.md, 'Projection sequences'). For each value of the
  # swept parameter the trajectory from the initial state is integrated, the transient dropped,
  # and the projected angle sampled at a fixed interval (the paper: every 50th of 3000 points
  # over 7 s). Each value is classed settled / oscillating / diverged; where the class changes
  # the step is refined by bisection down to `refine`. Cases may override duration, transient
  # and sample_interval. `fixed` overrides parameters of the feature point for the whole case.
  projection_sequence:
    duration: {value: 7.0, unit: s}
    transient: {value: 3.5, unit: s}
    sample_interval: {value: 0.11666666666666667, unit: s}
    settle_tolerance: {value: 0.01, unit: deg}     # half-range below which the projection is a point
    # The damping-moment cases (Fig. 11) diverge slowly: they run for 896 s, the end time at
    # which their thresholds converge (threshold study), and keep the last 7 s.
    cases:
      fp1_rho:       {feature_point: FP1, figure: [fig6, fig8], component: delta1, claims: {onset: hopf.rho.protocol},
                      sweep: {parameter: density, start: 0.1, stop: 1.2, step: 0.02, refine: 0.001, unit: kg m-3}}
      fp1_rho_wy20:  {feature_point: FP1, figure: fig8, component: delta1, fixed: {wy2: {value: 20.0, unit: m s-1}},
                      sweep: {parameter: density, start: 0.1, stop: 1.2, step: 0.02, refine: 0.001, unit: kg m-3}}
      fp1_rho_wy40:  {feature_point: FP1, figure: fig8, component: delta1, fixed: {wy2: {value: 40.0, unit: m s-1}},
                      sweep: {parameter: density, start: 0.1, stop: 1.2, step: 0.02, refine: 0.001, unit: kg m-3}}
      # The Brusselator through the same study: the onset of its oscillation against the
      # closed-form Hopf point b = 2 (a = 1). Its slowest decay near b = 2 is (b - 2)/2 per
      # unit time, so the window keeps the last 50 of 250 time units.
      brusselator_b: {model: brusselator, figure: closed_form, component: x,
                      duration: {value: 250.0, unit: s}, transient: {value: 200.0, unit: s},
                      sample_interval: {value: 0.25, unit: s},
                      settle_tolerance: {value: 0.001, unit: "1"},
                      claims: {onset: brusselator.sequence.onset},
                      sweep: {parameter: b, start: 1.5, stop: 2.6, step: 0.05, refine: 0.002, unit: "1"}}
      fp1_wy_linear: {feature_point: FP1, figure: fig9, component: delta1, claims: {no_divergence: seq.fp1_wy_linear.no_divergence},
                      sweep: {parameter: wy2, start: 0.0, stop: 60.0, step: 1.0, refine: 0.05, unit: m s-1}}
      fp2_mz2_wy60:  {feature_point: FP2, figure: fig10, panel: a, component: delta1, claims: {divergence: thr.mz2.wy60.sequence}, fixed: {wy2: {value: 60.0, unit: m s-1}},
                      sweep: {parameter: cm_alpha3, start: 0.0, stop: 30.0, step: 0.5, refine: 0.01, unit: rad-3}}
      fp2_mz2_wz60:  {feature_point: FP2, figure: fig10, panel: b, component: delta1, claims: {divergence: thr.mz2.wz60.sequence}, fixed: {wz2: {value: 60.0, unit: m s-1}},
                      sweep: {parameter: cm_alpha3, start: 0.0, stop: 30.0, step: 0.5, refine: 0.01, unit: rad-3}}
      fp2_wy_mz2_30: {feature_point: FP2, figure: fig10, panel: c, component: delta1, claims: {divergence: thr.wy.mz2_30.sequence}, fixed: {cm_alpha3: {value: 30.0, unit: rad-3}},
                      sweep: {parameter: wy2, start: 0.0, stop: 60.0, step: 1.0, refine: 0.05, unit: m s-1}}
      fp2_wz_mz2_30: {feature_point: FP2, figure: fig10, panel: d, component: delta1, claims: {divergence: thr.wz.mz2_30.sequence}, fixed: {cm_alpha3: {value: 30.0, unit: rad-3}},
                      sweep: {parameter: wz2, start: 0.0, stop: 60.0, step: 1.0, refine: 0.05, unit: m s-1}}
      fp2_mzz2_wy60: {feature_point: FP2, figure: fig11, panel: a, component: delta1, claims: {divergence: thr.mzz2.wy60.sequence}, fixed: {wy2: {value: 60.0, unit: m s-1}},
                      duration: {value: 896.0, unit: s}, transient: {value: 889.0, unit: s},
                      sweep: {parameter: cm_q3, start: -30.0, stop: 0.0, step: 0.5, refine: 0.01, unit: rad-2}}
      fp2_mzz2_wz60: {feature_point: FP2, figure: fig11, panel: b, component: delta1, claims: {divergence: thr.mzz2.wz60.sequence}, fixed: {wz2: {value: 60.0, unit: m s-1}},
                      duration: {value: 896.0, unit: s}, transient: {value: 889.0, unit: s},
                      sweep: {parameter: cm_q3, start: -30.0, stop: 0.0, step: 0.5, refine: 0.01, unit: rad-2}}
      fp2_wy_mzz2_m25: {feature_point: FP2, figure: fig11, panel: c, component: delta1, claims: {divergence: thr.wy.mzz2_m25.sequence}, fixed: {cm_q3: {value: -25.0, unit: rad-2}},
                        duration: {value: 896.0, unit: s}, transient: {value: 889.0, unit: s},
                        sweep: {parameter: wy2, start: 0.0, stop: 60.0, step: 1.0, refine: 0.05, unit: m s-1}}
      fp2_wz_mzz2_m25: {feature_point: FP2, figure: fig11, panel: d, component: delta1, claims: {divergence: thr.wz.mzz2_m25.sequence}, fixed: {cm_q3: {value: -25.0, unit: rad-2}},
                        duration: {value: 896.0, unit: s}, transient: {value: 889.0, unit: s},
                        sweep: {parameter: wz2, start: 0.0, stop: 60.0, step: 1.0, refine: 0.05, unit: m s-1}}

  # Section 4.4: the value of one parameter at which the motion diverges (total angle of attack
  # above divergence_bound before the end time), by bisection inside a bracket that is checked
  # first. The end time starts at `end_time` and doubles until the bracket moves by less than
  # `convergence` (relative) or `max_end_time` is reached. Each threshold is also found for the
  # 16 sign combinations of the initial state's magnitudes, at the converged end time.
  threshold:
    end_time: {value: 7.0, unit: s}
    max_end_time: {value: 896.0, unit: s}
    convergence: 0.002
    cases:
      mz2_wind60:
        feature_point: FP2
        order_claim: thr.mz2_wind60.wz_first     # the paper: w_z2 destabilises before w_y2
        figure: fig10
        variants:
          - {claim: thr.mz2.wy60, panel: a, fixed: {wy2: {value: 60.0, unit: m s-1}},
             sweep: {parameter: cm_alpha3, lower: 0.0, upper: 60.0, tolerance: 0.005, unit: rad-3}}
          - {claim: thr.mz2.wz60, panel: b, fixed: {wz2: {value: 60.0, unit: m s-1}},
             sweep: {parameter: cm_alpha3, lower: 0.0, upper: 60.0, tolerance: 0.005, unit: rad-3}}
      wind_mz2_30:
        feature_point: FP2
        order_claim: thr.wind_mz2_30.wz_first     # the paper: w_z2 destabilises before w_y2
        figure: fig10
        variants:
          - {claim: thr.wy.mz2_30, panel: c, fixed: {cm_alpha3: {value: 30.0, unit: rad-3}},
             sweep: {parameter: wy2, lower: 0.0, upper: 120.0, tolerance: 0.01, unit: m s-1}}
          - {claim: thr.wz.mz2_30, panel: d, fixed: {cm_alpha3: {value: 30.0, unit: rad-3}},
             sweep: {parameter: wz2, lower: 0.0, upper: 120.0, tolerance: 0.01, unit: m s-1}}
      mzz2_wind60:
        feature_point: FP2
        order_claim: thr.mzz2_wind60.wz_first     # the paper: w_z2 destabilises before w_y2
        figure: fig11
        variants:
          - {claim: thr.mzz2.wy60, panel: a, fixed: {wy2: {value: 60.0, unit: m s-1}},
             sweep: {parameter: cm_q3, lower: -60.0, upper: 0.0, tolerance: 0.005, unit: rad-2}}
          - {claim: thr.mzz2.wz60, panel: b, fixed: {wz2: {value: 60.0, unit: m s-1}},
             sweep: {parameter: cm_q3, lower: -60.0, upper: 0.0, tolerance: 0.005, unit: rad-2}}
      wind_mzz2_m25:    # the paper prints mzz2 = 25; docs/model.md, 'The sign of m_zz2': Table 5 case 3, i.e. -25
        feature_point: FP2
        order_claim: thr.wind_mzz2_m25.wz_first
        figure: fig11
        variants:
          - {claim: thr.wy.mzz2_m25, panel: c, fixed: {cm_q3: {value: -25.0, unit: rad-2}},
             sweep: {parameter: wy2, lower: 0.0, upper: 120.0, tolerance: 0.01, unit: m s-1}}
          - {claim: thr.wz.mzz2_m25, panel: d, fixed: {cm_q3: {value: -25.0, unit: rad-2}},
             sweep: {parameter: wz2, lower: 0.0, upper: 120.0, tolerance: 0.01, unit: m s-1}}

  # Section 4.3 by rigorous methods: the equilibrium followed in air density with its
  # eigenvalues, the Hopf point (Re lambda = 0, refined by root finding) with its first
  # Lyapunov coefficient, the periodic orbits born there (shooting, Floquet multipliers,
  # pseudo-arclength continuation through folds), and, at the density of the paper's Fig. 7,
  # the paper's protocol (7-s window) beside a long run.
  hopf:
    branch: {start: 1.2, stop: 0.1, step: 0.01, unit: kg m-3}
    portrait_density: {value: 0.35, unit: kg m-3}
    protocol_duration: {value: 7.0, unit: s}
    protocol_transient: {value: 3.5, unit: s}
    protocol_sample_interval: {value: 0.11666666666666667, unit: s}   # the paper's sampling
    long_duration: {value: 600.0, unit: s}
    cycle_steps: 20        # periodic orbits continued from the Hopf point (0: none)
    cases:
      fp1_rho:      {feature_point: FP1,
                     claims: {hopf_point: hopf.rho, cycle_amplitude: hopf.cycle_amplitude,
                              protocol_amplitude: hopf.cycle_amplitude.protocol, lyapunov: hopf.first_lyapunov,
                              fold: hopf.cycle_fold}}
      fp1_rho_wy20: {feature_point: FP1, cycle_steps: 0, fixed: {wy2: {value: 20.0, unit: m s-1}}, claims: {hopf_point: hopf.rho.wy20, wind_shift: hopf.rho.wy20.shift}}
      fp1_rho_wy40: {feature_point: FP1, cycle_steps: 0, fixed: {wy2: {value: 40.0, unit: m s-1}}, claims: {hopf_point: hopf.rho.wy40, wind_shift: hopf.rho.wy40.shift}}
      # The Brusselator through the same study, its Hopf point checked against b = 1 + a^2.
      brusselator_b: {model: brusselator, figure: closed_form,
                      branch: {parameter: b, start: 1.5, stop: 2.6, step: 0.02, unit: "1"},
                      portrait_value: {value: 2.3, unit: "1"},
                      claims: {closed_form: brusselator.hopf.b, lyapunov: brusselator.first_lyapunov}}

  # Beyond the paper: the critical wind speed against the direction phi of the wind
  # W (cos phi, sin phi) in (w_y2, w_z2), with the same end-time ladder as the threshold
  # study, and its band over the 16 sign patterns of the initial state; at 0 and 90 deg
  # it must equal the section 4.4 thresholds (consistency rows). 45-deg steps here (90 deg
  # for m_zz2 = -25, whose brackets need 896-s runs) and the band to 0.1 m/s; config/full.yaml
  # takes 5-deg steps and the band to the curve's 0.01 m/s.
  wind_direction:
    end_time: {value: 7.0, unit: s}
    max_end_time: {value: 896.0, unit: s}
    convergence: 0.002
    cases:
      fp2_mz2_30: {feature_point: FP2, figure: wind_polar,
                   fixed: {cm_alpha3: {value: 30.0, unit: rad-3}},
                   directions: {start: 0.0, stop: 360.0, step: 45.0, unit: deg},
                   speed: {lower: 0.0, upper: 120.0, tolerance: 0.01, band_tolerance: 0.1, unit: m s-1},
                   claims: {wy: consistency.polar.wy.mz2_30, wz: consistency.polar.wz.mz2_30},
                   against: {wy: thr.wy.mz2_30, wz: thr.wz.mz2_30}}
      fp2_mzz2_m25: {feature_point: FP2, figure: wind_polar,
                     fixed: {cm_q3: {value: -25.0, unit: rad-2}},
                     directions: {start: 0.0, stop: 360.0, step: 90.0, unit: deg},
                     speed: {lower: 0.0, upper: 120.0, tolerance: 0.01, band_tolerance: 0.1, unit: m s-1},
                     claims: {wy: consistency.polar.wy.mzz2_m25, wz: consistency.polar.wz.mzz2_m25},
                     against: {wy: thr.wy.mzz2_m25, wz: thr.wz.mzz2_m25}}

  # Beyond the paper: stability boundaries in two parameters, each point a bracket; the
  # paper's paired thresholds checked to lie on one boundary (consistency rows).
  boundary:
    end_time: {value: 7.0, unit: s}
    max_end_time: {value: 896.0, unit: s}
    convergence: 0.002
    cases:
      mz2_vs_wy: {feature_point: FP2, figure: boundaries, panel: a,
                  vary: {parameter: wy2, start: 0.0, stop: 60.0, step: 20.0, unit: m s-1},
                  search: {parameter: cm_alpha3, lower: 0.0, upper: 60.0, tolerance: 0.005, unit: rad-3},
                  claims: {at: {value: 60.0, claim: consistency.boundary.mz2.wy60, against: thr.mz2.wy60},
                           crossing: {level: 30.0, claim: consistency.boundary.wy.mz2_30,
                                      against: thr.wy.mz2_30, tolerance: 0.01}}}
      mz2_vs_wz: {feature_point: FP2, figure: boundaries, panel: a,
                  vary: {parameter: wz2, start: 0.0, stop: 60.0, step: 20.0, unit: m s-1},
                  search: {parameter: cm_alpha3, lower: 0.0, upper: 60.0, tolerance: 0.005, unit: rad-3},
                  claims: {at: {value: 60.0, claim: consistency.boundary.mz2.wz60, against: thr.mz2.wz60},
                           crossing: {level: 30.0, claim: consistency.boundary.wz.mz2_30,
                                      against: thr.wz.mz2_30, tolerance: 0.01}}}
      mzz2_vs_wy: {feature_point: FP2, figure: boundaries, panel: b,
                   vary: {parameter: wy2, start: 0.0, stop: 60.0, step: 20.0, unit: m s-1},
                   search: {parameter: cm_q3, lower: -60.0, upper: 0.0, tolerance: 0.005, unit: rad-2},
                   claims: {at: {value: 60.0, claim: consistency.boundary.mzz2.wy60, against: thr.mzz2.wy60},
                            crossing: {level: -25.0, claim: consistency.boundary.wy.mzz2_m25,
                                       against: thr.wy.mzz2_m25, tolerance: 0.01}}}
      mzz2_vs_wz: {feature_point: FP2, figure: boundaries, panel: b,
                   vary: {parameter: wz2, start: 0.0, stop: 60.0, step: 20.0, unit: m s-1},
                   search: {parameter: cm_q3, lower: -60.0, upper: 0.0, tolerance: 0.005, unit: rad-2},
                   claims: {at: {value: 60.0, claim: consistency.boundary.mzz2.wz60, against: thr.mzz2.wz60},
                            crossing: {level: -25.0, claim: consistency.boundary.wz.mzz2_m25,
                                       against: thr.wz.mzz2_m25, tolerance: 0.01}}}
      plane_wy60: {feature_point: FP2, figure: boundaries, panel: c, fixed: {wy2: {value: 60.0, unit: m s-1}},
                   vary: {parameter: cm_alpha3, start: 0.0, stop: 30.0, step: 10.0, unit: rad-3},
                   search: {parameter: cm_q3, lower: -60.0, upper: 0.0, tolerance: 0.005, unit: rad-2},
                   claims: {at: {value: 0.0, claim: consistency.plane.wy60.mz2_0, against: thr.mzz2.wy60}}}
      plane_wz60: {feature_point: FP2, figure: boundaries, panel: c, fixed: {wz2: {value: 60.0, unit: m s-1}},
                   vary: {parameter: cm_alpha3, start: 0.0, stop: 30.0, step: 10.0, unit: rad-3},
                   search: {parameter: cm_q3, lower: -60.0, upper: 0.0, tolerance: 0.005, unit: rad-2},
                   claims: {at: {value: 0.0, claim: consistency.plane.wz60.mz2_0, against: thr.mzz2.wz60}}}

  # Beyond the paper: how large a disturbance the rocket survives. From the equilibrium
  # displaced in angle by A (rates unchanged) at `phases` phases, the smallest A from which
  # the total angle of attack passes `escape` (divergence, or the large coning cycle).
  disturbance:
    duration: {value: 120.0, unit: s}
    escape: {value: 30.0, unit: deg}
    cases:
      # Across the Hopf point (0.289) and the fold of cycles (0.297), along the mode the
      # cycles grow from; runs of 600 s, since its damping vanishes at the Hopf point.
      fp1_density: {feature_point: FP1, figure: disturbance, panel: a, rates: mode,
                    duration: {value: 600.0, unit: s}, escape: {value: 40.0, unit: deg},
                    vary: {parameter: density, start: 0.28, stop: 0.298, step: 0.006, unit: kg m-3},
                    phases: 2, amplitude: {upper: 38.0, tolerance: 0.02, unit: deg}}
      fp2_wy_mz2_30: {feature_point: FP2, figure: disturbance, panel: b, rates: rest,
                      fixed: {cm_alpha3: {value: 30.0, unit: rad-3}},
                      vary: {parameter: wy2, start: 0.0, stop: 50.0, step: 10.0, unit: m s-1},
                      phases: 2, amplitude: {upper: 25.0, tolerance: 0.02, unit: deg}}
      fp2_wy_mzz2_m25: {feature_point: FP2, figure: disturbance, panel: b, rates: rest,
                        fixed: {cm_q3: {value: -25.0, unit: rad-2}}, duration: {value: 448.0, unit: s},
                        vary: {parameter: wy2, start: 0.0, stop: 50.0, step: 10.0, unit: m s-1},
                        phases: 2, amplitude: {upper: 25.0, tolerance: 0.02, unit: deg}}

  # Beyond the paper: the probability that the motion diverges within end_time in a mean
  # wind plus Dryden turbulence (MIL-F-8785C, docs/turbulence.md), with Wilson 95 %
  # intervals. Per trajectory, the critical mean wind is bracketed by bisection; the
  # trajectories per point follow from target_width (the widest interval allowed), and the
  # runs are split into `chunks` jobs merged by one more (each trajectory's gusts come from
  # (seed, index) alone: the merged result does not depend on the chunking). end_time is the
  # one at which the section 4.4 thresholds of m_z2 = 30 converge (14 s), so that at sigma = 0
  # the critical mean wind is that threshold: the consistency rows. Those of m_zz2 = -25
  # converge only after 224-896 s; within 14 s that rocket does not diverge below 60 m/s.
  # Coarse here (target_width 0.5: 12 trajectories; sigma 0 and severe; brackets of
  # 0.25 m/s); config/full.yaml gives the full resolution.
  monte_carlo:
    end_time: {value: 14.0, unit: s}
    target_width: 0.5
    seed: 20250675
    chunks: 2
    levels: [0.01, 0.5]
    mean_wind: {start: 0.0, stop: 60.0, step: 0.5, unit: m s-1}
    search: {lower: 0.0, upper: 120.0, tolerance: 0.25, unit: m s-1}
    turbulence: {terms: 24, u_min: 0.01, u_max: 30.0}
    cases:
      fp2_mz2_30: {feature_point: FP2, figure: monte_carlo, altitude: {value: 13000.0, unit: m},
                   fixed: {cm_alpha3: {value: 30.0, unit: rad-3}},
                   sigma: {values: [0.0, severe], unit: m s-1},
                   claims: {wy: consistency.monte_carlo.wy.mz2_30, wz: consistency.monte_carlo.wz.mz2_30},
                   against: {wy: thr.wy.mz2_30, wz: thr.wz.mz2_30}}
      fp2_mzz2_m25: {feature_point: FP2, figure: monte_carlo, altitude: {value: 13000.0, unit: m},
                     fixed: {cm_q3: {value: -25.0, unit: rad-2}},
                     sigma: {values: [0.0, severe], unit: m s-1}}

  # Beyond the paper: McCoy's classical stability factors Sg = P^2/(4M) and Sd = 2T/H of the
  # undisturbed flight (no wind) at every feature point and along the density, and the
  # stability boundary 1/Sg = Sd(2 - Sd) against the Hopf point (docs/linear_theory.md).
  stability_factors:
    cases:
      fp1_density: {feature_point: FP1, figure: stability_diagram,
                    sweep: {parameter: density, start: 1.2, stop: 0.1, step: 0.01, unit: kg m-3},
                    claims: {boundary: consistency.mccoy.fp1.hopf}}

  # Fig. 12: the trajectory near the static-moment threshold, with the angle delta_c at which
  # the total static moment changes sign and the oscillation amplitude delta_m.
  critical_trajectory:
    cases:
      fp2_mz2_22p7: {feature_point: FP2, figure: fig12,
                     fixed: {cm_alpha3: {value: 22.7, unit: rad-3}, wy2: {value: 60.0, unit: m s-1}},
                     duration: {value: 7.0, unit: s}, sample_interval: {value: 0.001, unit: s}}
