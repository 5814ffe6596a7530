$schema: "https://json-schema.org/draft/2020-12/schema"
title: seatvib workflow configuration
description: >-
  Validated before any rule runs (seatvib.workflow.config.validate_config), together with checks a schema
  cannot express: every number must be finite (a key marked `x-nonfinite: true` may be NaN or +-inf; none is),
  every path must exist, and the cross-field rules. See config/README.md.
type: object
required: [data, audit, models, fit, plots]
additionalProperties: false
$defs:
  positive: {type: number, exclusiveMinimum: 0}
  interval:
    type: array
    items: {type: number, exclusiveMinimum: 0}
    minItems: 2
    maxItems: 2
  path: {type: string, minLength: 1}
properties:
  data:
    type: object
    description: measured biodynamic data sets, name -> CSV path
    required: [boileau]
    additionalProperties: {$ref: "#/$defs/path"}
  audit:
    type: object
    additionalProperties: false
    required: [rel_tol, low_freq_hz]
    properties:
      rel_tol: {type: number, exclusiveMinimum: 0, maximum: 1}
      low_freq_hz: {$ref: "#/$defs/positive"}
      supported_mass_kg: {type: number, exclusiveMinimum: 0, maximum: 1000}
  models:
    type: object
    description: body models, name -> YAML path
    required: [paper, wan]
    additionalProperties: {$ref: "#/$defs/path"}
  fit:
    type: object
    additionalProperties: false
    required: [model, total_mass_kg, bounds, ga, seed_spread, pareto]
    properties:
      model: {type: string, description: "the body the fits and rides use: 'paper' (checked by seatvib.workflow.config)"}
      total_mass_kg: {$ref: "#/$defs/positive"}
      bounds:
        type: object
        additionalProperties: false
        required: [mass_kg, stiffness_n_per_m, damping_n_s_per_m]
        properties:
          mass_kg: {$ref: "#/$defs/interval"}
          stiffness_n_per_m: {$ref: "#/$defs/interval"}
          damping_n_s_per_m: {$ref: "#/$defs/interval"}
          log_scale: {type: boolean}
          overrides:
            type: object
            additionalProperties: {$ref: "#/$defs/interval"}
      ga:
        type: object
        additionalProperties: false
        required: [pop_size, n_gen, seed]
        properties:
          pop_size: {type: integer, minimum: 2}
          n_gen: {type: integer, minimum: 1}
          seed: {type: integer, minimum: 0}
          polish: {type: boolean}
      seed_spread:
        type: object
        additionalProperties: false
        required: [seeds]
        properties:
          seeds: {type: array, items: {type: integer, minimum: 0}, minItems: 1, uniqueItems: true}
      pareto:
        type: object
        additionalProperties: false
        required: [pop_size, n_gen, seed]
        properties:
          pop_size: {type: integer, minimum: 4}
          n_gen: {type: integer, minimum: 1}
          seed: {type: integer, minimum: 0}
      converged:
        type: object
        additionalProperties: false
        properties:
          n_starts: {type: integer, minimum: 1}
          seed: {type: integer, minimum: 0}
          max_iter: {type: integer, minimum: 1}
          hop_chains: {type: integer, minimum: 1}
          hop_children: {type: integer, minimum: 1}
          hop_rounds: {type: integer, minimum: 0}
          hop_coords: {type: integer, minimum: 1}
          hop_sigma: {$ref: "#/$defs/positive"}
          hop_temperature: {$ref: "#/$defs/positive"}
          stall_rounds: {type: integer, minimum: 1}
          stall_tol: {$ref: "#/$defs/positive"}
          hop_confirm: {type: integer, minimum: 1}
          hop_replace: {type: number, minimum: 0, exclusiveMaximum: 1}
          hop_islands: {type: integer, minimum: 1}
          polish_top: {type: integer, minimum: 1}
          polish_iter: {type: integer, minimum: 1}
          slsqp_top: {type: integer, minimum: 0}
          n_eq15_seeds: {type: integer, minimum: 1}
          lm_chunks: {type: integer, minimum: 1}
      physical:
        type: object
        additionalProperties: false
        properties:
          max_static_deflection_m: {oneOf: [{$ref: "#/$defs/positive"}, {type: "null"}]}
          band_max_hz: {$ref: "#/$defs/positive"}
          min_damping_ratio_above_band: {oneOf: [{$ref: "#/$defs/positive"}, {type: "null"}]}
          min_damping_ratio_in_band: {oneOf: [{$ref: "#/$defs/positive"}, {type: "null"}]}
          g_m_per_s2: {$ref: "#/$defs/positive"}
          penalty_weight: {$ref: "#/$defs/positive"}
          mass_fraction_ranges:
            type: object
            additionalProperties:
              type: object
              additionalProperties: false
              required: [range]
              properties:
                range: {type: array, items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}, minItems: 2, maxItems: 2}
      ensemble:
        type: object
        additionalProperties: false
        properties:
          n_walkers: {type: integer, minimum: 2}
          n_burn: {type: integer, minimum: 0}
          n_steps: {type: integer, minimum: 1}
          thin: {type: integer, minimum: 1}
          seed: {type: integer, minimum: 0}
          responses: {type: array, items: {enum: [stht, dpmi, apm]}, minItems: 1, uniqueItems: true}
          n_prior: {type: integer, minimum: 10}
          map_iter: {type: integer, minimum: 1}
  plots:
    type: object
    additionalProperties: false
    required: [freq_max_hz, n_points]
    properties:
      freq_max_hz: {$ref: "#/$defs/positive"}
      n_points: {type: integer, minimum: 10}
