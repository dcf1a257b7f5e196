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

# Model options (MODEL.md).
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

# Initial state of every trajectory (the paper's signs were lost; MODEL.md explains this choice).
initial_state:
  delta1: {value: -1.0, unit: deg, provenance: assumed, source: "paper prints [1 rad, 1 rad, 0.5, 0.5] with signs lost"}
  delta2: {value: 1.0, unit: deg, provenance: assumed, source: "as above"}
  omega_eta: {value: 0.5, unit: rad s-1, provenance: assumed, source: "as above"}
  omega_zeta: {value: -0.5, unit: rad s-1, provenance: assumed, source: "as above"}

# A trajectory has diverged once its total angle of attack exceeds this bound.
divergence_bound: {value: 90.0, unit: deg, provenance: assumed, source: "MODEL.md instability protocol"}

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
      fp2_wy: {feature_point: FP2, component: wy2, max: {value: 40.0, unit: m s-1}, step: {value: 1.0, unit: m s-1}}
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
        # MODEL.md: the FP1 (10, 10) case does not fit the other rows; report it, do not fit it.
        # (Excluding only its frequency 33.54 and keeping its real part gives m = 46.07 kg.)
        exclude: [eig.fp1.wy10wz10.mode1.re, eig.fp1.wy10wz10.mode1.im]
        rounding: 0.005           # half a unit in the last printed digit of Table 3
        perturbations: 200        # refits on uniformly perturbed tables
        seed: 20250728
