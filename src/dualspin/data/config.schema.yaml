$schema: "https://json-schema.org/draft/2020-12/schema"
title: dualspin configuration
description: >
  Feature points, model options, the initial state and the studies with their cases.
  Ranges checked here are structural (types, signs, known keys); dualspin.config adds
  finiteness checks, unit checks and cross-references, with messages that name the key.
type: object
additionalProperties: false
required: [rocket, options, feature_points, initial_state, divergence_bound, studies]

$defs:
  provenance: {enum: [paper, fitted, assumed]}
  quantity:
    type: object
    additionalProperties: false
    required: [value, unit, provenance, source]
    properties:
      value: {type: number}
      unit: {type: string}
      provenance: {$ref: "#/$defs/provenance"}
      source: {type: string}
  positive_quantity:
    allOf:
      - $ref: "#/$defs/quantity"
      - properties: {value: {exclusiveMinimum: 0}}
  setting:   # a number with a unit but no provenance (study settings)
    type: object
    additionalProperties: false
    required: [value, unit]
    properties:
      value: {type: number}
      unit: {type: string}
  positive_setting:
    allOf:
      - $ref: "#/$defs/setting"
      - properties: {value: {exclusiveMinimum: 0}}
  airframe_properties: &airframe
    inertia_transverse: {$ref: "#/$defs/positive_quantity"}
    inertia_axial: {$ref: "#/$defs/positive_quantity"}
    mass: {$ref: "#/$defs/positive_quantity"}
    length: {$ref: "#/$defs/positive_quantity"}
    diameter: {$ref: "#/$defs/positive_quantity"}
    canard_spin_momentum: {$ref: "#/$defs/quantity"}
    canard_force: {$ref: "#/$defs/quantity"}
    canard_moment: {$ref: "#/$defs/quantity"}
    canard_roll: {$ref: "#/$defs/quantity"}
    cm_alpha3: {$ref: "#/$defs/quantity"}
    cm_q3: {$ref: "#/$defs/quantity"}
  feature_point:
    type: object
    additionalProperties: false
    required: [description, speed, spin_rate, cd, cl_alpha, density, cm_alpha, cm_q, cm_magnus]
    properties:
      description: {type: string}
      speed: {$ref: "#/$defs/positive_quantity"}
      spin_rate: {$ref: "#/$defs/quantity"}
      cd: {$ref: "#/$defs/quantity"}
      cl_alpha: {$ref: "#/$defs/quantity"}
      density: {$ref: "#/$defs/positive_quantity"}
      cm_alpha: {$ref: "#/$defs/quantity"}
      cm_q: {$ref: "#/$defs/quantity"}
      cm_magnus: {$ref: "#/$defs/quantity"}
      <<: *airframe
  wind_pair:
    type: object
    additionalProperties: false
    required: [wy2, wz2]
    properties:
      wx2: {type: number}
      wy2: {type: number}
      wz2: {type: number}
  case_name: {type: string, pattern: "^[A-Za-z0-9][A-Za-z0-9_-]*$"}
  figure_names:   # the figure(s) a case is drawn in
    anyOf:
      - {type: string}
      - {type: array, minItems: 1, items: {type: string}}
  axis_claims:   # claim ids by wind axis: wy (w_y2), wz (w_z2)
    type: object
    additionalProperties: false
    properties: {wy: {type: string}, wz: {type: string}}
  wind_search:   # a bracket of wind speeds and the width it is closed to
    type: object
    additionalProperties: false
    required: [lower, upper, tolerance, unit]
    properties:
      lower: {type: number, minimum: 0}
      upper: {type: number, exclusiveMinimum: 0}
      tolerance: {type: number, exclusiveMinimum: 0}
      unit: {const: m s-1}
  nonnegative_setting:
    allOf:
      - $ref: "#/$defs/setting"
      - properties: {value: {minimum: 0}}
  model_field:
    enum: [speed, spin_rate, cd, cl_alpha, density, inertia_transverse, inertia_axial, cm_alpha,
           cm_q, cm_magnus, mass, length, diameter, cm_alpha3, cm_q3, canard_spin_momentum,
           canard_force, canard_moment, canard_roll, wx2, wy2, wz2]
  overrides:   # parameters of the feature point replaced for a whole case, {value, unit} each
    type: object
    propertyNames: {$ref: "#/$defs/model_field"}
    additionalProperties: {$ref: "#/$defs/setting"}
  parameter_name:   # a parameter of the case's model (checked against it by dualspin.config)
    type: string
    pattern: "^[A-Za-z_][A-Za-z0-9_]*$"
  model_overrides:   # the same for a study that runs any model: names checked by dualspin.config
    type: object
    propertyNames: {$ref: "#/$defs/parameter_name"}
    additionalProperties: {$ref: "#/$defs/setting"}
  model_name: {type: string, pattern: "^[A-Za-z_][A-Za-z0-9_]*$"}
  model_block:   # the inputs of a model other than the rocket (models.<name>)
    type: object
    additionalProperties: false
    required: [parameters, initial_state, divergence_bound]
    properties:
      description: {type: string}
      parameters:
        type: object
        propertyNames: {$ref: "#/$defs/parameter_name"}
        additionalProperties: {$ref: "#/$defs/setting"}
      initial_state:
        type: object
        propertyNames: {$ref: "#/$defs/parameter_name"}
        additionalProperties: {$ref: "#/$defs/setting"}
      divergence_bound: {$ref: "#/$defs/positive_setting"}
  sequence_sweep:
    type: object
    additionalProperties: false
    required: [parameter, start, stop, step, refine, unit]
    properties:
      parameter: {$ref: "#/$defs/parameter_name"}
      start: {type: number}
      stop: {type: number}
      step: {type: number, exclusiveMinimum: 0}
      refine: {type: number, exclusiveMinimum: 0}
      unit: {type: string}
  parameter_grid:   # a rocket field on a grid: start, start + step, ... towards stop
    type: object
    additionalProperties: false
    required: [parameter, start, stop, step, unit]
    properties:
      parameter: {$ref: "#/$defs/model_field"}
      start: {type: number}
      stop: {type: number}
      step: {type: number, exclusiveMinimum: 0}
      unit: {type: string}
  threshold_sweep:
    type: object
    additionalProperties: false
    required: [parameter, lower, upper, tolerance, unit]
    properties:
      parameter: {$ref: "#/$defs/model_field"}
      lower: {type: number}
      upper: {type: number}
      tolerance: {type: number, exclusiveMinimum: 0}
      unit: {type: string}

properties:
  rocket:
    type: object
    additionalProperties: false
    required: [inertia_transverse, inertia_axial, mass, length, diameter]
    properties: *airframe
  options:
    type: object
    additionalProperties: false
    required: [damping_length, lift_wind]
    properties:
      damping_length: {enum: [length, length_times_diameter]}
      lift_wind: {enum: [axial, as_printed]}
  feature_points:
    type: object
    minProperties: 1
    propertyNames: {$ref: "#/$defs/case_name"}
    additionalProperties: {$ref: "#/$defs/feature_point"}
  initial_state:
    type: object
    additionalProperties: false
    required: [delta1, delta2, omega_eta, omega_zeta]
    properties:
      delta1: {$ref: "#/$defs/quantity"}
      delta2: {$ref: "#/$defs/quantity"}
      omega_eta: {$ref: "#/$defs/quantity"}
      omega_zeta: {$ref: "#/$defs/quantity"}
  divergence_bound:
    allOf:
      - $ref: "#/$defs/positive_quantity"
      - properties: {value: {maximum: 180}}
  models:   # inputs of the models other than the rocket, by model name (dualspin.model)
    type: object
    propertyNames: {$ref: "#/$defs/model_name"}
    additionalProperties: {$ref: "#/$defs/model_block"}
  budget:   # limits on the cost estimated before any job runs (dualspin.cost); defaults below
    type: object
    additionalProperties: false
    properties:
      max_job_time:     # estimated wall time of one job
        $ref: "#/$defs/positive_setting"
        default: {value: 7200.0, unit: s}
      max_total_time:   # estimated wall time of the whole configuration
        $ref: "#/$defs/positive_setting"
        default: {value: 43200.0, unit: s}
      max_job_memory:   # estimated peak memory of one job, in GiB (2**30 bytes)
        $ref: "#/$defs/positive_setting"
        default: {value: 4.0, unit: GiB}
  studies:
    # One key per study; the schema of each study's block is the one its module declares
    # (STUDY_DECLARATION["schema"] in dualspin/studies/<module>.py), put in place here by
    # dualspin.config.study_schema before a configuration is validated.
    type: object
    additionalProperties: false
    properties: {}
