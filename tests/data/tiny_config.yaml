# A configuration small enough for the workflow test: one short case per study.
rocket:
  inertia_transverse: {value: 30.627, unit: kg m2, provenance: paper, source: "Table 1"}
  inertia_axial: {value: 0.117, unit: kg m2, provenance: paper, source: "Table 1"}
  mass: {value: 45.91, unit: kg, provenance: fitted, source: "calibration"}
  length: {value: 2.910, unit: m, provenance: fitted, source: "calibration"}
  diameter: {value: 0.122, unit: m, provenance: assumed, source: "122-mm class"}
options: {damping_length: length, lift_wind: axial}
feature_points:
  FP2:
    description: trajectory apex
    speed: {value: 328.8, unit: m s-1, provenance: paper, source: "Table 1"}
    spin_rate: {value: 40.22, unit: rad s-1, provenance: paper, source: "Table 1"}
    cd: {value: 0.55, unit: "1", provenance: paper, source: "Table 1"}
    cl_alpha: {value: 11.6394, unit: rad-1, provenance: paper, source: "Table 1"}
    density: {value: 0.26, unit: kg m-3, provenance: paper, source: "Table 1"}
    cm_alpha: {value: -4.51, unit: rad-1, provenance: paper, source: "Table 1"}
    cm_q: {value: 1.0, unit: "1", provenance: paper, source: "Table 1"}
    cm_magnus: {value: -5.8, unit: "1", provenance: paper, source: "Table 1"}
initial_state:
  delta1: {value: -1.0, unit: deg, provenance: assumed, source: "docs/model.md, 'Initial state'"}
  delta2: {value: 1.0, unit: deg, provenance: assumed, source: "docs/model.md, 'Initial state'"}
  omega_eta: {value: 0.5, unit: rad s-1, provenance: assumed, source: "docs/model.md, 'Initial state'"}
  omega_zeta: {value: -0.5, unit: rad s-1, provenance: assumed, source: "docs/model.md, 'Initial state'"}
divergence_bound: {value: 90.0, unit: deg, provenance: assumed, source: "docs/protocols.md, 'Divergence'"}
studies:
  phase_trajectories:
    duration: {value: 0.5, unit: s}
    sample_interval: {value: 0.01, unit: s}
    cases:
      tiny: {feature_point: FP2, winds: [{wy2: 20, wz2: 0}]}
  equilibrium_branch:
    cases:
      tiny: {feature_point: FP2, component: wz2, max: {value: 10.0, unit: m s-1}, step: {value: 5.0, unit: m s-1}}
  eigenvalues:
    cases:
      fp2_wy40: {feature_point: FP2, wy2: 40, wz2: 0}
  calibration:
    cases:
      tiny: {fit: [mass], exclude: [], rounding: 0.005, perturbations: 5, seed: 1}
  projection_sequence:
    duration: {value: 1.0, unit: s}
    transient: {value: 0.5, unit: s}
    sample_interval: {value: 0.05, unit: s}
    settle_tolerance: {value: 0.01, unit: deg}
    cases:
      tiny_mz2: {feature_point: FP2, figure: fig10, panel: a, component: delta1,
                 fixed: {wy2: {value: 60.0, unit: m s-1}}, claims: {divergence: thr.mz2.wy60.sequence},
                 sweep: {parameter: cm_alpha3, start: 10.0, stop: 40.0, step: 10.0, refine: 2.0, unit: rad-3}}
  threshold:
    end_time: {value: 1.0, unit: s}
    max_end_time: {value: 2.0, unit: s}
    convergence: 0.01
    cases:
      tiny_mz2:
        feature_point: FP2
        figure: fig10
        variants:
          - {claim: thr.mz2.wy60, panel: a, fixed: {wy2: {value: 60.0, unit: m s-1}},
             sweep: {parameter: cm_alpha3, lower: 0.0, upper: 80.0, tolerance: 0.5, unit: rad-3}}
  hopf:
    branch: {start: 0.4, stop: 0.05, step: 0.05, unit: kg m-3}
    portrait_density: {value: 0.2, unit: kg m-3}
    protocol_duration: {value: 1.0, unit: s}
    protocol_transient: {value: 0.5, unit: s}
    protocol_sample_interval: {value: 0.05, unit: s}
    long_duration: {value: 2.0, unit: s}
    cycle_steps: 2
    cases:
      tiny: {feature_point: FP2, claims: {hopf_point: hopf.rho}}
  critical_trajectory:
    cases:
      tiny: {feature_point: FP2, figure: fig12, fixed: {cm_alpha3: {value: 22.7, unit: rad-3}, wy2: {value: 60.0, unit: m s-1}},
             duration: {value: 1.0, unit: s}, sample_interval: {value: 0.01, unit: s}}
