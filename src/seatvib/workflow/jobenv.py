"""The environment of a workflow job, set before numpy, scipy or numba load (no heavy imports here).

``workflow/scripts/step.py`` calls :func:`pin` first thing in every job:

* one BLAS / OpenMP thread per job: Snakemake runs jobs side by side (``-c2``), and two
  multithreaded BLAS pools on two cores slow each other down (measured 1.6x on the vehicle
  simulation);
* the same SIMD code on every x86-64 host with AVX2 (x86-64-v3). numpy picks its kernels for
  exp, log, power and the reductions by the CPU it runs on, and OpenBLAS picks its own. The
  seeded GA, the chaotic G20 ride and the emcee chain amplify a last-bit difference: the
  workflow's GA of the same code gave J2* = 8940 on an AMD EPYC host (x86-64-v3) and 28 065 on an
  Intel Xeon with AVX-512 (x86-64-v4); on the AMD host alone, numpy without its x86-64-v3
  kernels (``NPY_DISABLE_CPU_FEATURES=X86_V3``) gives 9730, and two BLAS threads instead of one
  9983. So the jobs switch off numpy's AVX-512
  kernels (``NPY_DISABLE_CPU_FEATURES``) and pin OpenBLAS to its Haswell kernels
  (``OPENBLAS_CORETYPE``, what it picks on an x86-64-v3 host anyway). On the AMD host this
  changes nothing (neither is in use there); that it makes an AVX-512 host give the same tables
  is expected but not yet checked on one.

Values already in the environment win (``setdefault``), so a user can set other ones.
"""

from __future__ import annotations

import os
from importlib import metadata

THREAD_VARS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")
# numpy >= 2.4 names its x86 features by level (X86_V2 baseline, X86_V3, X86_V4) plus the later
# AVX-512 groups; earlier releases name each AVX-512 extension
NUMPY_AVX512 = {"new": "X86_V4 AVX512_ICL AVX512_SPR",
                "old": "AVX512F AVX512CD AVX512_KNL AVX512_KNM AVX512_SKX AVX512_CLX AVX512_CNL AVX512_ICL AVX512_SPR"}
OPENBLAS_CORE = "Haswell"


def _numpy_names() -> str:
    try:
        major, minor = (int(p) for p in metadata.version("numpy").split(".")[:2])
    except (metadata.PackageNotFoundError, ValueError):
        return NUMPY_AVX512["new"]
    return NUMPY_AVX512["new" if (major, minor) >= (2, 4) else "old"]


def pin(environ=None) -> dict:
    """Set the job environment in ``environ`` (default ``os.environ``) where it is not set yet.
    Returns what it set. Call it before numpy, scipy or numba are imported: they read it once,
    when they load."""
    env = os.environ if environ is None else environ
    want = {**{v: "1" for v in THREAD_VARS}, "NPY_DISABLE_CPU_FEATURES": _numpy_names(),
            "OPENBLAS_CORETYPE": OPENBLAS_CORE}
    done = {}
    for k, v in want.items():
        if k not in env:
            env[k] = v
            done[k] = v
    return done
