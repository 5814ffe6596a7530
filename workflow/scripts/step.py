"""Bridge from a Snakemake rule to its library step (the only file that reads Snakemake globals).

It passes the rule's name, wildcards, inputs, outputs, params and log explicitly to
:func:`seatvib.workflow.registry.run_step`; the rule name selects the step.
"""
from seatvib.workflow.jobenv import pin

# before numpy loads: one BLAS thread per job, and the same SIMD kernels on every x86-64-v3+ host
pin()

from seatvib.workflow.registry import run_step  # noqa: E402

run_step(
    snakemake.rule,  # noqa: F821
    dict(snakemake.input.items()),  # noqa: F821
    dict(snakemake.output.items()),  # noqa: F821
    dict(snakemake.params.items()),  # noqa: F821
    wildcards=dict(snakemake.wildcards.items()),  # noqa: F821
    log=snakemake.log[0] if snakemake.log else None,  # noqa: F821
)
