"""The job environment the bridge sets before numpy loads (seatvib.workflow.jobenv)."""

import json
import subprocess
import sys

from seatvib.workflow import jobenv


def test_pin_sets_what_is_missing_and_keeps_what_the_user_set():
    env = {"OMP_NUM_THREADS": "4"}
    done = jobenv.pin(env)
    assert env["OMP_NUM_THREADS"] == "4" and "OMP_NUM_THREADS" not in done
    assert env["OPENBLAS_NUM_THREADS"] == env["MKL_NUM_THREADS"] == "1"
    assert env["OPENBLAS_CORETYPE"] == "Haswell"
    assert "X86_V4" in env["NPY_DISABLE_CPU_FEATURES"] or "AVX512F" in env["NPY_DISABLE_CPU_FEATURES"]
    assert jobenv.pin(env) == {}                                  # a second call changes nothing


def _job(code, pins):
    import os

    env = {k: v for k, v in os.environ.items() if k not in ("NPY_DISABLE_CPU_FEATURES", "OPENBLAS_CORETYPE")}
    pre = "from seatvib.workflow.jobenv import pin\npin()\n" if pins else ""
    out = subprocess.run([sys.executable, "-c", pre + code], capture_output=True, text=True, env=env, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_a_job_imports_numpy_scipy_and_numba_under_the_pins_and_loses_only_avx512():
    """The names are ones the installed numpy accepts (a name it rejects would fail every job at
    import), importing the jobenv module loads none of the numerics, and of numpy's dispatched
    kernels only the AVX-512 ones go: on an x86-64-v3 host (AVX2) those stay on."""
    code = """
import json, sys
heavy = [m for m in ("numpy", "scipy", "numba") if m in sys.modules]
import numpy, scipy.linalg, numba
from numpy.lib._utils_impl import _opt_info
on = [t[:-1] for t in _opt_info().split() if t.endswith("*")]
print(json.dumps({"heavy": heavy, "on": on}))
"""
    pinned, free = _job(code, True), _job(code, False)
    assert pinned["heavy"] == []
    assert pinned["on"] == [t for t in free["on"] if not (t.startswith("AVX512") or t == "X86_V4")]
