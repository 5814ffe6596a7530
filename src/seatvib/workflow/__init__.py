"""The workflow layer: everything between a Snakemake rule and the numerics.

* :mod:`seatvib.workflow.registry` — the literal table rule name -> step function, and
  :func:`~seatvib.workflow.registry.run_step`, which ``workflow/scripts/step.py`` calls for every rule;
* :mod:`seatvib.workflow.steps` — one module per part of the workflow (biodynamics, ride, comfort,
  discovery, report), one function per rule, each writing exactly the outputs its rule declares;
* :mod:`seatvib.workflow.config` — config validation (schema plus cross-field checks), before any job;
* :mod:`seatvib.workflow.parse` — the light helpers rule files may import at parse time;
* :mod:`seatvib.workflow.sweep` — configs that sweep roads x speeds x seeds (x bodies), ``seatvib sweep``;
* :mod:`seatvib.workflow.provenance` — the sidecar record of every output;
* :mod:`seatvib.workflow.tablediff` — CI's per-column-tolerance diff of the committed tables;
* :mod:`seatvib.workflow.jobenv` — the environment every job starts with (threads, SIMD kernels), set before numpy loads.

Nothing here reads Snakemake globals: the bridge script passes the rule name, its wildcards, inputs,
outputs and params explicitly.
"""
