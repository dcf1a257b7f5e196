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
  delta1: {value: -1.0, unit: deg, provenance: assumed, source: "MODEL.md"}
  delta2: {value: 1.0, unit: deg, provenance: assumed, source: "MODEL.md"}
  omega_eta: {value: 0.5, unit: rad s-1, provenance: assumed, source: "MODEL.md"}
  omega_zeta: {value: -0.5, unit: rad s-1, provenance: assumed, source: "MODEL.md"}
divergence_bound: {value: 90.0, unit: deg, provenance: assumed, source: "MODEL.md"}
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
