"""Genetic-algorithm fit of a lumped body model to measured biodynamic data (paper Eqs 12-16).

* J1, J2, J3: sums of squared differences of STHT, DPMI (N s/m) and APM (kg) magnitudes over
  the measured frequencies (Eqs 12-14).
* J_i*: the minimum of J_i alone (the ideal point of the three objectives), found by one
  single-objective GA run per objective. This is our reading of Eq 15, whose J_i* the paper
  does not define; with it, J = sum(((J_i* - J_i) / J_i*)^2) is the classical global criterion
  of multi-objective optimisation (distance to the ideal point, normalised per objective).
* The total-mass constraint sum(m) = M (Eq 16) is held exactly: every individual is repaired
  by :func:`project_masses` (a bounded projection onto the constraint plane) before it is
  evaluated, so no penalty is needed and no evaluated individual violates it.
* Stiffnesses and dampings are searched in log10 space (they span decades); masses linearly.

The GA is pymoo's real-coded GA (SBX crossover, polynomial mutation, tournament selection),
seeded. An optional local polish (SLSQP with the same bounds and the exact mass equality)
refines each GA result; it is on by default and reported separately. :func:`fit_paper` is the
paper's documented procedure.

Converged fit and uncertainty (issue 9):

* :func:`fit_converged` -- the same objectives minimised to convergence: multistart batched
  Levenberg-Marquardt (:func:`lm_batched`; analytic Jacobian from
  :func:`seatvib.frf.body_frf_jacobian`; bounds and the exact mass sum by the parametrisation
  :class:`ParamMap`), parallel basin hopping, LM and SLSQP polish. Returns :class:`ConvergedFit`
  with the per-objective convergence diagnostics (how many end points within 1 % of the best).
* :class:`PhysicalConstraints` (config ``fit.physical``): static deflection, anthropometric
  mass ranges, minimum damping ratios of the modes; :func:`check_physical` (a table, one row per
  constraint and item) and :func:`is_physical`.
* :func:`ensemble` -- emcee posterior draws (:class:`Ensemble`: intervals, identifiable
  combinations vs prior widths, frequency bands of STHT/DPMI/APM and of every segment, CSV).
* :func:`body_summary` -- modal frequencies and damping ratios, effective modal masses, static
  stiffness of the whole body, seat-link stiffness and damping, per body.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
import pandas as pd

from .frf import body_frf
from .models import LumpedModel

RESPONSES = ("stht", "dpmi", "apm")
DATA_COLUMNS = {"stht": "stht", "dpmi": "dpmi_n_s_per_m", "apm": "apm_kg"}


@dataclass(frozen=True)
class MeasuredData:
    """Measured biodynamic magnitudes on a frequency grid (any subset of the three responses)."""

    freq_hz: np.ndarray
    values: dict[str, np.ndarray]
    sd: dict[str, np.ndarray] = field(default_factory=dict)
    name: str = ""

    @classmethod
    def from_frame(cls, df: pd.DataFrame, name: str = "") -> "MeasuredData":
        """Measured data from a table: ``frequency_hz`` and any of ``stht``, ``dpmi_n_s_per_m`` (or
        ``dpmi``), ``apm_kg`` (or ``apm``), each optionally with ``<column>_sd``.

        Raises :class:`seatvib.io.DataError` (naming ``name``) for a response given twice (``dpmi``
        beside ``dpmi_n_s_per_m``), an ``_sd`` column without its value column or named after the
        other spelling, no response at all, or no rows.
        """
        from .io import DataError

        where = name or "data"
        cols = list(df.columns)
        dup = sorted({c for c in cols if cols.count(c) > 1})
        if dup:
            raise DataError(f"{where}: duplicate column(s) {dup}")
        values, sd = {}, {}
        for key, col in DATA_COLUMNS.items():
            both = [c for c in dict.fromkeys((col, key)) if c in cols]
            if len(both) > 1:
                raise DataError(f"{where}: columns {both} both give the {key.upper()} magnitude; keep one "
                                f"(preferably '{col}', the name with its unit)")
            used = both[0] if both else None
            for c in dict.fromkeys((col, key)):
                if f"{c}_sd" in cols and c != used:
                    raise DataError(f"{where}: column '{c}_sd' is the standard deviation of '{c}', but "
                                    + (f"the {key.upper()} column is '{used}'; name it '{used}_sd'" if used
                                       else f"there is no column '{c}'"))
            if used is not None:
                values[key] = df[used].to_numpy(float)
                if f"{used}_sd" in cols:
                    sd[key] = df[f"{used}_sd"].to_numpy(float)
        if not values:
            raise DataError(f"{where}: none of the columns {list(DATA_COLUMNS.values())} present")
        if "frequency_hz" not in cols:
            raise DataError(f"{where}: missing column 'frequency_hz'")
        if len(df) == 0:
            raise DataError(f"{where}: no data rows")
        return cls(df["frequency_hz"].to_numpy(float), values, sd, name)


#: Physical ranges of measured magnitudes accepted by :func:`read_measured`: column -> (low, high, unit).
#: Generous limits (a value outside is a wrong unit or a typing error, not a body): whole-body
#: vibration is measured at about 0.1-100 Hz; a seated body's seat-to-head transmissibility peaks at
#: 1.2-2.5 (Boileau: 1.45); its apparent mass is at most about twice a static mass of 20-250 kg
#: (Boileau: 61 kg, peak 79 kg), its driving-point impedance |Z| = 2 pi f |APM| a few thousand N s/m
#: (Boileau: peak 2346 N s/m; 1e5 N s/m would need 160 kg moving at 100 Hz).
MEASURED_RANGES: dict[str, tuple[float, float, str]] = {
    "frequency_hz": (0.0, 1000.0, "Hz"),
    "stht": (0.0, 10.0, "(dimensionless)"),
    "dpmi": (0.0, 1.0e5, "N s/m"),
    "apm": (0.0, 1000.0, "kg"),
}

#: Fewest measured values (data rows x responses present) per use of a data file, and why.
#: The fit's minimum depends on the model: see :func:`read_measured`.
MIN_MEASURED_VALUES: dict[str, tuple[int, str]] = {
    "audit": (1, "the audit checks each frequency on its own; without a row there is nothing to check"),
    "discover": (8, "the largest candidate effect adds 4 parameters and each of up to 3 responses has its "
                    "own noise sd: the evidence needs more values than these 7 free quantities"),
}
#: uses :func:`read_measured` knows (``None``: only "at least one row")
MEASURED_USES = ("audit", "fit", "discover")


def read_measured(path, use: str | None = None, n_params: int | None = None) -> MeasuredData:
    """Read and validate a measured-data CSV (``frequency_hz`` + any of stht, dpmi, apm).

    Parameters
    ----------
    path : the CSV file (UTF-8, a byte-order mark is fine, ``#`` comments).
    use : ``"audit"``, ``"fit"`` or ``"discover"``: also require the fewest measured values
        (rows x responses) that use needs -- audit 1, discover 8 (:data:`MIN_MEASURED_VALUES`), fit
        ``n_params`` (more values than the ``n_params - 1`` free parameters of the model: the total
        mass is fixed; with fewer, parameters the data do not determine can reach J = 0).
        ``None``: at least one data row.
    n_params : number of model parameters (required with ``use="fit"``).

    Raises
    ------
    DataError naming the file: see :func:`seatvib.io.read_table` (format, duplicate columns, decimal
    comma, header only ...); a response given twice or a stray ``_sd`` column
    (:meth:`MeasuredData.from_frame`); a column whose name is a near miss of a known one (``STHT``,
    ``dpmi_n_s_m``); values outside :data:`MEASURED_RANGES`; too few rows for ``use``.
    """
    import difflib
    import math

    from .io import DataError, read_table

    if use is not None and use not in MEASURED_USES:
        raise ValueError(f"use: expected one of {MEASURED_USES} or None, got {use!r}")
    if use == "fit" and (isinstance(n_params, bool) or not isinstance(n_params, int) or n_params < 1):
        raise ValueError(f"n_params: the fit's minimum needs the model's parameter count, got {n_params!r}")
    known = ["frequency_hz"] + [c for key, col in DATA_COLUMNS.items() for c in (col, key, f"{col}_sd", f"{key}_sd")]
    ranges = {"frequency_hz": MEASURED_RANGES["frequency_hz"]}
    for key, col in DATA_COLUMNS.items():
        for c in (col, key, f"{col}_sd", f"{key}_sd"):
            ranges[c] = MEASURED_RANGES[key]
    df = read_table(path, required=["frequency_hz"], increasing="frequency_hz",
                    optional=[c for c in known if c != "frequency_hz"], ranges=ranges)
    for c in df.columns:
        if c in known:
            continue
        near = [k for k in known if k.lower() == c.lower().replace(" ", "_")] or difflib.get_close_matches(c, known, 1, 0.8)
        if near:
            raise DataError(f"{path}: column '{c}' is not a known column; did you mean '{near[0]}'? "
                            f"(known: frequency_hz, {', '.join(DATA_COLUMNS.values())}, the short names "
                            f"{', '.join(k for k in DATA_COLUMNS if k != DATA_COLUMNS[k])}, and <column>_sd)")
    if not any(c in df.columns for key, col in DATA_COLUMNS.items() for c in (col, key)):
        raise DataError(f"{path}: needs at least one of the columns {list(DATA_COLUMNS.values())}")
    if (df["frequency_hz"] <= 0).any():
        raise DataError(f"{path}: column 'frequency_hz' must be positive")
    data = MeasuredData.from_frame(df, str(path))
    if use is not None:
        k = len(data.values)
        rows = data.freq_hz.size
        if use == "fit":
            need = int(n_params)
            why = (f"the fit of a {n_params}-parameter model has {n_params - 1} free parameters (the total mass is "
                   f"fixed) and needs more values than that; with fewer, parameters the data do not determine "
                   f"can reach J = 0")
        else:
            need, why = MIN_MEASURED_VALUES[use]
        if rows * k < need:
            resp = ", ".join(data.values)
            raise DataError(f"{path}: {rows} data row{'s' * (rows != 1)} x {k} response{'s' * (k != 1)} ({resp}) "
                            f"= {rows * k} measured value{'s' * (rows * k != 1)}; the {use} needs at least {need}, "
                            f"i.e. at least {math.ceil(need / k)} rows with these responses ({why})")
    return data


def objectives(model: LumpedModel, theta: np.ndarray, data: MeasuredData) -> np.ndarray:
    """J1, J2, J3 (Eqs 12-14) for a population: (N, 3). Missing responses give NaN."""
    r = body_frf(model, theta, data.freq_hz).magnitudes()
    out = np.full((r["stht"].shape[0], 3), np.nan)
    for i, key in enumerate(RESPONSES):
        if key in data.values:
            out[:, i] = np.sum((data.values[key][None, :] - r[key]) ** 2, axis=1)
    return out


def global_criterion(J: np.ndarray, J_star: np.ndarray) -> np.ndarray:
    """Eq 15: sum_i ((J_i* - J_i) / J_i*)^2 over the available objectives."""
    J = np.atleast_2d(J)
    ok = np.isfinite(J_star)
    return np.sum(((J_star[ok] - J[:, ok]) / J_star[ok]) ** 2, axis=1)


# ----------------------------------------------------------------- encoding
@dataclass(frozen=True)
class Bounds:
    """Physical bounds per parameter (SI), and which parameters are searched in log10 space."""

    lower: np.ndarray
    upper: np.ndarray
    log: np.ndarray  # bool

    @classmethod
    def from_config(cls, model: LumpedModel, cfg: dict) -> "Bounds":
        """``cfg`` = {'mass_kg': [lo, hi], 'stiffness_n_per_m': [lo, hi], 'damping_n_s_per_m': [lo, hi],
        'overrides': {name: [lo, hi]}, 'log_scale': bool}."""
        kinds = {"m": "mass_kg", "k": "stiffness_n_per_m", "c": "damping_n_s_per_m"}
        over = cfg.get("overrides", {}) or {}
        lo, hi, lg = [], [], []
        for p in model.params:
            b = over.get(p.name, cfg[kinds[p.kind]])
            lo.append(float(b[0]))
            hi.append(float(b[1]))
            lg.append(bool(cfg.get("log_scale", True)) and p.kind != "m")
        lo, hi = np.array(lo), np.array(hi)
        if np.any(lo <= 0) or np.any(hi <= lo):
            bad = [model.param_names[i] for i in np.flatnonzero((lo <= 0) | (hi <= lo))]
            raise ValueError(f"fit bounds: need 0 < lower < upper for {bad}")
        return cls(lo, hi, np.array(lg))

    def encode(self, theta: np.ndarray) -> np.ndarray:
        theta = np.asarray(theta, dtype=float)
        return np.where(self.log, np.log10(theta), theta)

    def decode(self, x: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        return np.where(self.log, 10.0 ** x, x)

    @property
    def x_lower(self) -> np.ndarray:
        return self.encode(self.lower)

    @property
    def x_upper(self) -> np.ndarray:
        return self.encode(self.upper)


def project_masses(m: np.ndarray, total: float, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Move each row of masses ``m`` (N, n) onto {sum = total, lo <= m <= hi} exactly.

    Free masses are scaled proportionally; any that leave their bounds are clamped and the
    rest rescaled, until none does (at most n rounds). Raises if the constraint cannot be met.
    """
    m = np.array(np.atleast_2d(m), dtype=float)
    if lo.sum() > total or hi.sum() < total:
        raise ValueError(f"total mass {total} kg cannot be reached within mass bounds "
                         f"[{lo.sum():.3g}, {hi.sum():.3g}] kg")
    m = np.clip(m, lo, hi)
    fixed = np.zeros_like(m, dtype=bool)
    for _ in range(m.shape[1] + 1):
        free_sum = np.where(fixed, 0.0, m).sum(axis=1)
        fixed_sum = np.where(fixed, m, 0.0).sum(axis=1)
        scale = (total - fixed_sum) / np.where(free_sum > 0, free_sum, 1.0)
        m = np.where(fixed, m, m * scale[:, None])
        over = ~fixed & (m > hi)
        under = ~fixed & (m < lo)
        if not (over.any() or under.any()):
            break
        m = np.where(over, hi, np.where(under, lo, m))
        fixed |= over | under
    # exactness: put the last rounding residue on the largest free mass
    resid = total - m.sum(axis=1)
    j = np.argmax(np.where(fixed, -np.inf, m), axis=1)
    m[np.arange(m.shape[0]), j] += resid
    return m


# ----------------------------------------------------------------- GA
@dataclass(frozen=True)
class GASettings:
    pop_size: int = 120
    n_gen: int = 250
    seed: int = 1
    polish: bool = True

    @classmethod
    def from_config(cls, cfg: dict, where: str = "fit.ga") -> "GASettings":
        """Validated settings: pop_size >= 2 and n_gen >= 1 (integers), seed >= 0, polish a bool."""
        if not isinstance(cfg, dict):
            raise ValueError(f"{where}: expected a mapping with pop_size, n_gen, seed, got {cfg!r}")
        known = {"pop_size", "n_gen", "seed", "polish"}
        bad = sorted(set(cfg) - known)
        if bad:
            raise ValueError(f"{where}: unknown key(s) {bad}; known: {sorted(known)}")
        out = {}
        for key, least in (("pop_size", 2), ("n_gen", 1), ("seed", 0)):
            if key not in cfg:
                raise ValueError(f"{where}.{key}: missing (an integer >= {least})")
            v = cfg[key]
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < least:
                raise ValueError(f"{where}.{key}: expected an integer >= {least}, got {v!r}")
            out[key] = int(v)
        polish = cfg.get("polish", True)
        if not isinstance(polish, bool):
            raise ValueError(f"{where}.polish: expected true or false, got {polish!r}")
        return cls(out["pop_size"], out["n_gen"], out["seed"], polish)


class _Objective:
    """Scalar objective over encoded populations with exact mass repair."""

    def __init__(self, model, data, bounds, total_mass, which):
        self.model, self.data, self.bounds, self.total, self.which = model, data, bounds, total_mass, which
        self.ms = model.mass_slice

    def repair(self, x: np.ndarray) -> np.ndarray:
        x = np.array(np.atleast_2d(x), dtype=float)
        x[:, self.ms] = project_masses(x[:, self.ms], self.total, self.bounds.lower[self.ms], self.bounds.upper[self.ms])
        return x

    def __call__(self, x: np.ndarray) -> np.ndarray:
        theta = self.bounds.decode(np.atleast_2d(x))
        J = objectives(self.model, theta, self.data)
        return self.which(J)


def _run_ga(obj: _Objective, settings: GASettings, seed: int) -> tuple[np.ndarray, float, list[float]]:
    from pymoo.algorithms.soo.nonconvex.ga import GA
    from pymoo.core.problem import Problem
    from pymoo.core.repair import Repair
    from pymoo.optimize import minimize

    class _Problem(Problem):
        def __init__(self):
            super().__init__(n_var=len(obj.bounds.lower), n_obj=1, xl=obj.bounds.x_lower, xu=obj.bounds.x_upper)

        def _evaluate(self, x, out, *args, **kwargs):
            out["F"] = obj(x)[:, None]

    class _MassRepair(Repair):
        def _do(self, problem, X, **kwargs):
            return obj.repair(X)

    history: list[float] = []

    def callback(algorithm):
        history.append(float(algorithm.opt.get("F").min()))

    algorithm = GA(pop_size=settings.pop_size, repair=_MassRepair(), eliminate_duplicates=True)
    res = minimize(_Problem(), algorithm, ("n_gen", settings.n_gen), seed=seed, verbose=False, callback=callback)
    x = obj.repair(np.atleast_2d(res.X))[0]
    return x, float(obj(x)[0]), history


def _polish(obj: _Objective, x0: np.ndarray, maxiter: int = 300) -> tuple[np.ndarray, float]:
    """SLSQP refinement in encoded space with the exact mass equality; kept only if it improves.

    The gradient is a forward difference evaluated as one population (one batched FRF call for
    all P perturbed points), which is what makes the polish cheap.
    """
    from scipy.optimize import minimize

    ms = obj.ms
    lo, hi = obj.bounds.x_lower, obj.bounds.x_upper
    f0 = float(obj(x0)[0])
    scale = max(abs(f0), 1e-300)
    P = x0.size
    step = 1e-7 * np.maximum(1.0, np.abs(x0))

    def fun(x):
        return float(obj(x)[0]) / scale

    def jac(x):
        h = np.where(x + step > hi, -step, step)  # stay inside the bounds
        X = x[None, :] + np.diag(h)
        f = obj(np.vstack([x[None, :], X])) / scale
        return (f[1:] - f[0]) / h

    cons = [{"type": "eq", "fun": lambda x: (x[ms].sum() - obj.total) / obj.total,
             "jac": lambda x: np.where(np.arange(P) < ms.stop, 1.0 / obj.total, 0.0)}]
    res = minimize(fun, x0, jac=jac, method="SLSQP", bounds=list(zip(lo, hi)),
                   constraints=cons, options={"maxiter": maxiter, "ftol": 1e-12})
    x = obj.repair(np.clip(res.x, lo, hi))[0]
    f = float(obj(x)[0])
    return (x, f) if f < f0 else (x0, f0)


@dataclass
class FitResult:
    """Outcome of the paper's fitting procedure."""

    model: LumpedModel
    theta: np.ndarray              # refit parameters, SI
    J: np.ndarray                  # (3,) J1, J2, J3 of the refit
    J_star: np.ndarray             # (3,) ideal point
    theta_star: np.ndarray         # (3, P) the single-objective optima
    criterion: float               # Eq 15 of the refit
    criterion_ga: float            # Eq 15 straight from the GA (before polish)
    history: dict[str, list[float]]
    settings: GASettings
    total_mass_kg: float

    def parameters_frame(self) -> pd.DataFrame:
        return pd.DataFrame({"parameter": self.model.param_names, "value": self.theta})


def fit_single(model: LumpedModel, data: MeasuredData, bounds: Bounds, total_mass: float,
               settings: GASettings, which, seed: int | None = None):
    """Minimise one scalar function ``which(J)`` of (J1, J2, J3); returns (theta, value, history)."""
    obj = _Objective(model, data, bounds, total_mass, which)
    x, f, hist = _run_ga(obj, settings, settings.seed if seed is None else seed)
    if settings.polish:
        x, f = _polish(obj, x)
    return bounds.decode(x), f, hist


def fit_paper(model: LumpedModel, data: MeasuredData, bounds: Bounds, total_mass: float,
              settings: GASettings) -> FitResult:
    """The paper's procedure: three single-objective runs for J_i*, then the global criterion (Eq 15).

    Each run gets its own seed derived from ``settings.seed`` so the four runs are independent
    and the whole fit is reproducible bit for bit.
    """
    history: dict[str, list[float]] = {}
    J_star = np.full(3, np.nan)
    theta_star = np.full((3, len(model.params)), np.nan)
    seeds = np.random.SeedSequence(settings.seed).generate_state(4)
    for i, key in enumerate(RESPONSES):
        if key not in data.values:
            continue
        th, f, hist = fit_single(model, data, bounds, total_mass, settings, lambda J, i=i: J[:, i], int(seeds[i]))
        J_star[i], theta_star[i] = f, th
        history[f"J{i + 1}*"] = hist
    which = lambda J: global_criterion(J, J_star)  # noqa: E731
    obj = _Objective(model, data, bounds, total_mass, which)
    x, f_ga, hist = _run_ga(obj, settings, int(seeds[3]))
    history["J"] = hist
    f = f_ga
    if settings.polish:
        x, f = _polish(obj, x)
    theta = bounds.decode(x)
    J = objectives(model, theta, data)[0]
    return FitResult(model, theta, J, J_star, theta_star, float(f), float(f_ga), history, settings, total_mass)


# ----------------------------------------------------------------- Pareto front
def pareto_front(model: LumpedModel, data: MeasuredData, bounds: Bounds, total_mass: float,
                 pop_size: int, n_gen: int, seed: int,
                 initial: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Non-dominated set of (J1, J2, J3) from NSGA-II with the same exact mass repair.

    ``initial`` (K, P): known parameter sets (e.g. the single-objective optima and the refit)
    placed in the otherwise random initial population, so the front spans the ideal point.
    Returns (theta (K, P), J (K, 3)), sorted by J1.
    """
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.core.problem import Problem
    from pymoo.core.repair import Repair
    from pymoo.optimize import minimize

    obj = _Objective(model, data, bounds, total_mass, lambda J: J)

    class _Problem(Problem):
        def __init__(self):
            super().__init__(n_var=len(bounds.lower), n_obj=3, xl=bounds.x_lower, xu=bounds.x_upper)

        def _evaluate(self, x, out, *args, **kwargs):
            out["F"] = obj(x)

    class _MassRepair(Repair):
        def _do(self, problem, X, **kwargs):
            return obj.repair(X)

    rng = np.random.default_rng(seed)
    X0 = rng.uniform(bounds.x_lower, bounds.x_upper, size=(pop_size, len(bounds.lower)))
    if initial is not None:
        known = bounds.encode(np.clip(np.atleast_2d(initial), bounds.lower, bounds.upper))[:pop_size]
        X0[: len(known)] = known
    X0 = obj.repair(X0)
    res = minimize(_Problem(), NSGA2(pop_size=pop_size, sampling=X0, repair=_MassRepair(), eliminate_duplicates=True),
                   ("n_gen", n_gen), seed=seed, verbose=False)
    X = obj.repair(np.atleast_2d(res.X))
    J = obj(X)
    order = np.argsort(J[:, 0])
    return bounds.decode(X[order]), J[order]


def dominates(a: np.ndarray, b: np.ndarray) -> bool:
    """True when objective vector ``a`` Pareto-dominates ``b`` (minimisation)."""
    return bool(np.all(a <= b) and np.any(a < b))


# ----------------------------------------------------------------- identifiability
def residual_vector(model: LumpedModel, theta: np.ndarray, data: MeasuredData) -> np.ndarray:
    """Residuals (model - data) of every response, each normalised by the RMS of its data."""
    r = body_frf(model, theta, data.freq_hz).magnitudes()
    parts = []
    for key in RESPONSES:
        if key in data.values:
            y = data.values[key]
            parts.append((r[key][0] - y) / np.sqrt(np.mean(y**2)))
    return np.concatenate(parts)


def identifiability(model: LumpedModel, theta: np.ndarray, data: MeasuredData, bounds: Bounds,
                    total_mass: float, rel_step: float = 1e-4) -> pd.DataFrame:
    """How well the data pin each parameter at ``theta``.

    Linearised least-squares analysis in log-parameter space: the Jacobian J of the normalised
    residual vector w.r.t. ln(theta) (central differences), the masses kept on the constraint
    plane by projecting the mass directions onto sum(dm) = 0. With the residual variance
    s^2 = |r|^2 / (n_res - n_free), cov(ln theta) ~ s^2 (J^T J)^+; ``rel_sd`` is its square root
    (a relative 1-sigma), ``sensitivity`` the column norm of J. Poorly determined directions show
    as a huge ``rel_sd``; a parameter along a direction the data do not see at all (an
    eigenvalue of J^T J below 1e-12 of the largest, dropped by the pseudo-inverse) as inf.
    ``at_bound`` flags parameters within 1 % (in encoded space) of a bound.
    """
    theta = np.asarray(theta, dtype=float)
    P = theta.size
    ms = model.mass_slice
    n = model.n_dof
    # directions: non-mass parameters one by one; masses through an orthonormal basis of sum = 0
    m = theta[ms]
    basis = np.linalg.svd(np.ones((1, n)))[2][1:]  # (n-1, n), orthonormal, each sums to 0
    dirs = []
    for b in basis:
        d = np.zeros(P)
        d[ms] = b * m  # d ln m_i = b_i -> d m_i = b_i m_i ... rescaled below to keep sum exactly 0
        d[ms] -= d[ms].sum() / n
        dirs.append(d)
    for i in range(n, P):
        d = np.zeros(P)
        d[i] = theta[i]
        dirs.append(d)
    D = np.array(dirs)  # (P-1, P) absolute-step directions, ~ one unit of ln(theta)
    r0 = residual_vector(model, theta, data)
    Jac = np.empty((r0.size, D.shape[0]))
    for q, d in enumerate(D):
        rp = residual_vector(model, theta + rel_step * d, data)
        rm = residual_vector(model, theta - rel_step * d, data)
        Jac[:, q] = (rp - rm) / (2 * rel_step)
    dof = max(r0.size - D.shape[0], 1)
    s2 = float(r0 @ r0) / dof
    JtJ = Jac.T @ Jac
    JtJ_pinv = np.linalg.pinv(JtJ, rcond=1e-12)
    cov_dir = s2 * JtJ_pinv
    # back to per-parameter ln(theta): d ln theta_i = (D_q,i / theta_i) * u_q
    T = (D / theta[None, :]).T  # (P, P-1)
    cov = T @ cov_dir @ T.T
    rel_sd = np.sqrt(np.clip(np.diag(cov), 0, None))
    # directions the pseudo-inverse drops (eigenvalues of J^T J below 1e-12 of the largest) are
    # not determined by the data at all: a parameter with a share of them has rel_sd = inf (the
    # pseudo-inverse alone would give them zero variance). The projector I - A+ A onto them is
    # 0 or 1 in every direction up to round-off (cond(A) eps <= 2e-4), hence the 1 % share.
    null = np.eye(JtJ.shape[0]) - JtJ_pinv @ JtJ
    share = np.linalg.norm(T @ null, axis=1) / np.maximum(np.linalg.norm(T, axis=1), 1e-300)
    rel_sd = np.where(share > 0.01, np.inf, rel_sd)
    # unconstrained one-at-a-time sensitivity |d r / d ln theta_i|
    sens = np.empty(P)
    for i in range(P):
        d = np.zeros(P)
        d[i] = rel_step * theta[i]
        sens[i] = np.linalg.norm(residual_vector(model, theta + d, data) - residual_vector(model, theta - d, data)) / (2 * rel_step)
    x = bounds.encode(theta)
    span = bounds.x_upper - bounds.x_lower
    at_lo = (x - bounds.x_lower) < 0.01 * span
    at_hi = (bounds.x_upper - x) < 0.01 * span
    sv = np.linalg.svd(Jac, compute_uv=False)
    df = pd.DataFrame({
        "parameter": model.param_names,
        "unit": model.param_units,
        "value": theta,
        "lower_bound": bounds.lower,
        "upper_bound": bounds.upper,
        "at_bound": np.where(at_lo, "lower", np.where(at_hi, "upper", "")),
        "rel_sd_linearised": rel_sd,
        "sensitivity": sens,
    })
    df.attrs["jacobian_condition_number"] = float(sv[0] / sv[-1]) if sv[-1] > 0 else np.inf
    df.attrs["n_residuals"] = int(r0.size)
    return df


# ================================================================= converged fit (issue 9)
# Many starts of a Levenberg-Marquardt iteration, all advancing together: one batched FRF and
# its analytic Jacobian (seatvib.frf.body_frf_jacobian) per iteration for every live start.
#
# Parametrisation (unconstrained u -> theta, smooth, bounds and the mass sum exact by
# construction):
# * each stiffness / damping: log theta = log lo + (log hi - log lo) s(u), s(u) = (1 + sin u)/2
#   (the MINUIT transform: a parameter reaches its bound at a finite u, where the objective is
#   quadratic in u, so optima on a bound are reached at the LM's usual rate);
# * masses: sequential "stick breaking" within bounds -- m_i = a_i + (b_i - a_i) s(u_i) for
#   i < n, where [a_i, b_i] is the range of m_i that still lets the remaining masses meet their
#   bounds and the total, and m_n = total - sum(m_1..m_{n-1}). Every u gives a mass vector with
#   sum exactly ``total`` and every mass within bounds, and every such vector has a u.

def _s_of_u(u):
    return 0.5 * (1.0 + np.sin(u)), 0.5 * np.cos(u)


def _u_of_s(s):
    return np.arcsin(np.clip(2.0 * np.asarray(s, dtype=float) - 1.0, -1.0, 1.0))


class ParamMap:
    """Map between unconstrained coordinates u (S, P-1) and parameter vectors theta (S, P).

    ``theta, jac = pmap(u)`` with ``jac`` = dtheta/du (S, P, P-1); ``pmap.to_u(theta)`` is the
    inverse (theta must satisfy the bounds and the mass sum); ``pmap.random(rng, S)`` draws
    starts uniform in log k, log c and uniform (Dirichlet(1)) on the mass constraint set.
    ``method``: the masses by the compiled kernel ('auto', 'kernel') or by numpy ('numpy').
    """

    method = "auto"

    def __init__(self, model: LumpedModel, bounds: Bounds, total_mass: float):
        self.model, self.bounds, self.total = model, bounds, float(total_mass)
        ms = model.mass_slice
        self.n = model.n_dof
        self.P = len(model.params)
        self.U = self.P - 1
        self.m_lo = bounds.lower[ms].astype(float)
        self.m_hi = bounds.upper[ms].astype(float)
        if np.any(bounds.log[ms]):
            raise ValueError("fit bounds: masses are searched linearly (log_scale applies to k and c only)")
        if self.m_lo.sum() > self.total or self.m_hi.sum() < self.total:
            raise ValueError(f"total mass {self.total} kg cannot be reached within mass bounds "
                             f"[{self.m_lo.sum():.4g}, {self.m_hi.sum():.4g}] kg")
        self.rest_lo = np.array([self.m_lo[i + 1:].sum() for i in range(self.n)])
        self.rest_hi = np.array([self.m_hi[i + 1:].sum() for i in range(self.n)])
        self.o = slice(self.n, self.P)  # the other (k, c) parameters
        lo, hi, lg = bounds.lower[self.o], bounds.upper[self.o], bounds.log[self.o]
        self.x_lo = np.where(lg, np.log(lo), lo)
        self.x_hi = np.where(lg, np.log(hi), hi)
        self.lg = lg

    def __call__(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        theta, jac_s, ds, _ = self.full(u)
        return theta, jac_s * ds[:, None, :]

    def full(self, u: np.ndarray):
        """theta (S, P), dtheta/ds (S, P, U), ds/du and d2s/du2 (S, U) with s = (1 + sin u)/2."""
        u = np.atleast_2d(u)
        s, ds = _s_of_u(u)
        theta, jac = self.of_s(s)
        return theta, jac, ds, -0.5 * np.sin(u)

    def of_s(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """theta (S, P) and dtheta/ds (S, P, U) for s in [0, 1]^U."""
        S = s.shape[0]
        n = self.n
        theta = np.empty((S, self.P))
        jac = np.zeros((S, self.P, self.U))
        # masses (compiled: the same operations, bit-identical)
        kern = _kernel_for(self.method)
        if kern is not None:
            kern.mass_map(np.ascontiguousarray(s, dtype=float), self.total, self.m_lo, self.m_hi, self.rest_lo,
                          self.rest_hi, theta, jac)
        else:
            R = np.full(S, self.total)
            dR = np.zeros((S, self.U))
            for i in range(n - 1):
                ra = R - self.rest_hi[i]
                rb = R - self.rest_lo[i]
                a = np.maximum(self.m_lo[i], ra)
                b = np.minimum(self.m_hi[i], rb)
                da = np.where(ra > self.m_lo[i], 1.0, 0.0)[:, None] * dR
                db = np.where(rb < self.m_hi[i], 1.0, 0.0)[:, None] * dR
                mi = a + (b - a) * s[:, i]
                dmi = da + (db - da) * s[:, i, None]
                dmi[:, i] += b - a
                theta[:, i] = mi
                jac[:, i] = dmi
                R = R - mi
                dR = dR - dmi
            theta[:, n - 1] = R
            jac[:, n - 1] = dR
        # stiffness and damping
        so = s[:, n - 1:]
        x = self.x_lo + (self.x_hi - self.x_lo) * so
        th = np.where(self.lg, np.exp(x), x)
        theta[:, self.o] = th
        dth = np.where(self.lg, th, 1.0) * (self.x_hi - self.x_lo)
        idx = np.arange(self.P - n)
        jac[:, n + idx, n - 1 + idx] = dth
        return theta, jac

    def to_u(self, theta: np.ndarray) -> np.ndarray:
        theta = np.atleast_2d(np.asarray(theta, dtype=float))
        S = theta.shape[0]
        n = self.n
        s = np.empty((S, self.U))
        R = np.full(S, self.total)
        m = theta[:, :n]
        for i in range(n - 1):
            a = np.maximum(self.m_lo[i], R - self.rest_hi[i])
            b = np.minimum(self.m_hi[i], R - self.rest_lo[i])
            span = b - a
            s[:, i] = np.where(span > 0, (m[:, i] - a) / np.where(span > 0, span, 1.0), 0.5)
            mi = a + span * np.clip(s[:, i], 0, 1)
            R = R - mi
        x = np.where(self.lg, np.log(theta[:, self.o]), theta[:, self.o])
        s[:, n - 1:] = (x - self.x_lo) / (self.x_hi - self.x_lo)
        return _u_of_s(np.clip(s, 0.0, 1.0))

    def random(self, rng: np.random.Generator, S: int) -> np.ndarray:
        n = self.n
        th = np.empty((S, self.P))
        w = rng.dirichlet(np.ones(n), size=S) * self.total
        th[:, :n] = project_masses(w, self.total, self.m_lo, self.m_hi)
        so = rng.uniform(size=(S, self.P - n))
        x = self.x_lo + (self.x_hi - self.x_lo) * so
        th[:, self.o] = np.where(self.lg, np.exp(x), x)
        return self.to_u(th)


# ----------------------------------------------------------------- physical constraints
G_STANDARD = 9.80665  # m/s^2


@dataclass(frozen=True)
class PhysicalConstraints:
    """Physical plausibility of a body (issue 9, item 2); every limit SI, ``None`` = not applied.

    * ``max_static_deflection_m``: no link's static deflection (body on a rigid seat under its
      own weight, ``LumpedModel.static_deflection``) may exceed this.
    * ``mass_ranges_kg``: {mass name: (lo, hi)} anthropometric ranges; enforced as bounds
      (intersected with the fit bounds), so they hold exactly.
    * ``min_damping_ratio_above_band``: every oscillatory mode whose undamped natural frequency
      is above ``band_max_hz`` (the highest measured frequency) must have at least this damping
      ratio: a mode the data cannot see may exist, but not as a sharp resonance that then
      dominates the responses outside the fitted band.
    * ``penalty_weight``: weight w of the penalty residuals w max(c, 0) the LM search adds for
      the constraints (c normalised: 1 = the limit exceeded by its own size). The end points are
      then polished by SLSQP with the constraints held exactly, and only feasible ones count, so
      w sets how the search moves, not what it accepts. A stiff penalty (1e3) trapped LM at an
      active limit: from 100 random starts the median J3 after 600 iterations was 558 with
      w = 1e3 and 174 with w = 30, and the physical J3 search of seed 6 ended 3.7 % above the
      best basin that w = 30 reaches (measured with the earlier LM step, which modelled only
      the active hinges; the step of :func:`lm_batched` now linearises every hinge).
    """

    max_static_deflection_m: float | None = 0.05
    mass_ranges_kg: dict | None = None
    band_max_hz: float = 20.0
    min_damping_ratio_above_band: float | None = 0.2
    min_damping_ratio_in_band: float | None = None
    g: float = G_STANDARD
    # the solver aims this far inside every limit (relative), so its answer meets the limit
    # itself despite the finite penalty weight; the check uses the limit as stated
    margin: float = 1e-3
    penalty_weight: float = 30.0

    @classmethod
    def from_config(cls, cfg: dict, total_mass: float, where: str = "fit.physical") -> "PhysicalConstraints":
        """From ``fit.physical``: ``max_static_deflection_m``, ``min_damping_ratio_above_band``,
        ``band_max_hz``, ``mass_fraction_ranges: {mass: {range: [lo, hi], ...}}`` (fractions of
        ``total_mass``)."""
        if not isinstance(cfg, dict):
            raise ValueError(f"{where}: expected a mapping, got {type(cfg).__name__}")
        ranges = {}
        for name, spec in (cfg.get("mass_fraction_ranges") or {}).items():
            r = spec.get("range") if isinstance(spec, dict) else spec
            if not (isinstance(r, (list, tuple)) and len(r) == 2 and 0 < float(r[0]) < float(r[1]) < 1):
                raise ValueError(f"{where}.mass_fraction_ranges.{name}: expected [lo, hi] with 0 < lo < hi < 1, got {r!r}")
            ranges[str(name)] = (float(r[0]) * total_mass, float(r[1]) * total_mass)

        def opt(key, default):
            v = cfg.get(key, default)
            if v is None:
                return None
            v = float(v)
            if not v > 0:
                raise ValueError(f"{where}.{key}: must be positive (or null to switch it off), got {v}")
            return v

        pw = opt("penalty_weight", 30.0)
        if pw is None:
            raise ValueError(f"{where}.penalty_weight: must be a positive number, got null")
        return cls(max_static_deflection_m=opt("max_static_deflection_m", 0.05), mass_ranges_kg=ranges or None,
                   band_max_hz=opt("band_max_hz", 20.0), min_damping_ratio_above_band=opt("min_damping_ratio_above_band", 0.2),
                   min_damping_ratio_in_band=opt("min_damping_ratio_in_band", None),
                   g=float(cfg.get("g_m_per_s2", G_STANDARD)), penalty_weight=pw)

    def apply_to_bounds(self, model: LumpedModel, bounds: Bounds) -> Bounds:
        """``bounds`` with the mass ranges intersected in (raises if a range and a bound do not overlap)."""
        if not self.mass_ranges_kg:
            return bounds
        lo, hi = bounds.lower.copy(), bounds.upper.copy()
        for name, (a, b) in self.mass_ranges_kg.items():
            i = model.index(name)
            if model.params[i].kind != "m":
                raise ValueError(f"fit.physical.mass_fraction_ranges.{name}: {name} is not a mass of model {model.name!r}")
            lo[i], hi[i] = max(lo[i], a), min(hi[i], b)
            if lo[i] >= hi[i]:
                raise ValueError(f"fit.physical.mass_fraction_ranges.{name}: [{a:.4g}, {b:.4g}] kg does not overlap "
                                 f"the fit bounds [{bounds.lower[i]:.4g}, {bounds.upper[i]:.4g}] kg")
        return Bounds(lo, hi, bounds.log.copy())

    def violations(self, model: LumpedModel, theta: np.ndarray, jac: bool = False, margin: float = 0.0,
                   all_jac: bool = False, method: str = "auto"):
        """Normalised constraint values c (S, Q) and optionally dc/dtheta (S, Q, P).

        c includes ``+ margin``: a body meets every limit with the margin to spare when c <= 0.

        Static deflection: |ext_l| / limit - 1 per link. Modes: (zeta_min - zeta) / zeta_min per
        root above the band (-1 for roots at or below it). Mass ranges are bounds, not listed.
        ``method``: with ``jac``, the static deflections with their derivatives and the
        derivatives of the damping ratios by the compiled kernel (``'kernel'``; ``'auto'``: when
        numba is installed) or by numpy (``'numpy'``); the roots by the compiled eigenvalues of
        :func:`seatvib.frf.eigen` unless ``'numpy'``.
        """
        theta = np.atleast_2d(theta)
        S, P = theta.shape
        cs, js = [], []
        kern = _kernel_for(method) if jac else None
        if self.max_static_deflection_m is not None and kern is not None:
            D, _ = model.incidence()
            c = np.empty((S, model.n_links))
            d = np.empty((S, model.n_links, P))
            kern.static_terms(np.ascontiguousarray(theta, dtype=float), np.ascontiguousarray(D), float(self.g),
                              float(self.max_static_deflection_m), float(margin), c, d)
            cs.append(c)
            js.append(d)
        elif self.max_static_deflection_m is not None:
            z, ext = model.static_deflection(theta, self.g)
            c = np.abs(ext) / self.max_static_deflection_m - 1.0 + margin
            cs.append(c)
            if jac:
                M, _, K, _, _ = model.matrices(theta)
                D, _ = model.incidence()
                Kinv = np.linalg.inv(K)
                dz = np.zeros((S, model.n_dof, P))
                dz[:, :, model.mass_slice] = -self.g * Kinv                     # dz/dm_i = -g K^-1 e_i
                KD = Kinv @ D.T                                                  # (S, n, L)
                dz[:, :, model.k_slice] = -KD * ext[:, None, :]                 # dz/dk_l = -K^-1 D_l^T ext_l
                dext = np.einsum("ln,snp->slp", D, dz)
                js.append(np.sign(ext)[..., None] * dext / self.max_static_deflection_m)
        if self.min_damping_ratio_above_band is not None or self.min_damping_ratio_in_band is not None:
            from .frf import eigen

            def rule(e):
                zeta = e.damping_ratio
                osc = np.abs(e.lam.imag) > 1e-9 * np.abs(e.lam)
                above = e.natural_frequency_hz > self.band_max_hz
                za, zb = self.min_damping_ratio_above_band, self.min_damping_ratio_in_band
                zmin = np.where(above, np.nan if za is None else za, np.nan if zb is None else zb)
                ruled = osc & np.isfinite(zmin)
                zmin = np.where(ruled, zmin, 1.0)
                return np.where(ruled, (zmin - zeta) / zmin + margin, -1.0), zmin, ruled

            # eigenvalues of every body (no vectors); the eigenvectors the derivatives need, of
            # the active roots only (few), by inverse iteration (frf.root_vectors)
            e = eigen(model, theta, vectors=False, sort=False, method="numpy" if method == "numpy" else "auto")
            c, zmin, ruled = rule(e)
            if jac:
                dc = np.zeros(c.shape + (P,))
                sa, ra = np.nonzero(ruled if all_jac else c > 0)
                if sa.size and kern is not None:
                    lam = e.lam[sa, ra]
                    dzeta = np.empty((lam.size, P))
                    kern.damping_terms(np.ascontiguousarray(lam), sa, e.M, e.C, e.K,
                                       np.ascontiguousarray(model.incidence()[0], dtype=float), dzeta)
                elif sa.size:
                    from .frf import root_vectors

                    lam = e.lam[sa, ra]
                    M_, C_, K_ = e.M[sa], e.C[sa], e.K[sa]
                    sub = type(e)(lam[:, None], root_vectors(M_, C_, K_, lam)[:, None], M_, C_, K_)
                    dl = sub.d_lambda(model)[:, 0]                       # (k, P)
                    lam = lam[:, None]
                    a = np.abs(lam)
                    da = (np.conj(lam) * dl).real / a
                    dzeta = -(dl.real * a - lam.real * da) / a**2
                if sa.size:
                    # a root without a rule has c = -1 and no derivative; a ruled root damped
                    # more than twice its limit also has c <= -1, and keeps its derivative
                    dc[sa, ra] = -dzeta / zmin[sa, ra][:, None]
                js.append(dc)
            cs.append(c)
        if not cs:
            c = np.full((S, 0), -1.0)
            return (c, np.zeros((S, 0, P))) if jac else c
        c = np.concatenate(cs, axis=1)
        return (c, np.concatenate(js, axis=1)) if jac else c


def check_physical(model: LumpedModel, theta: np.ndarray, constraints: PhysicalConstraints) -> pd.DataFrame:
    """Every physical constraint of one body: ``constraint, item, value, limit, unit, ok``.

    Rows: the static deflection of every link (m), the mass of every mass with a range (kg,
    both ends), and the damping ratio of every oscillatory mode above ``band_max_hz``.
    """
    from .frf import modes as _modes

    theta = np.asarray(theta, dtype=float).ravel()
    rows = []
    if constraints.max_static_deflection_m is not None:
        _, ext = model.static_deflection(theta, constraints.g)
        ks = model.params[model.k_slice]
        for l, (i, j) in enumerate(model.links):
            a = "seat" if i < 0 else model.mass_names[i]
            b = "seat" if j < 0 else model.mass_names[j]
            v = abs(float(ext[0, l]))
            rows.append({"constraint": "static_deflection", "item": f"{ks[l].name} ({a}-{b})", "value": v,
                         "limit": constraints.max_static_deflection_m, "unit": "m",
                         "ok": bool(v <= constraints.max_static_deflection_m)})
    for name, (lo, hi) in (constraints.mass_ranges_kg or {}).items():
        v = float(theta[model.index(name)])
        rows.append({"constraint": "mass_min", "item": name, "value": v, "limit": lo, "unit": "kg", "ok": bool(v >= lo)})
        rows.append({"constraint": "mass_max", "item": name, "value": v, "limit": hi, "unit": "kg", "ok": bool(v <= hi)})
    md = _modes(model, theta)
    for name, lim, above in (("damping_ratio_above_band", constraints.min_damping_ratio_above_band, True),
                             ("damping_ratio_in_band", constraints.min_damping_ratio_in_band, False)):
        if lim is None:
            continue
        sel = md[(md["kind"] == "oscillatory") & ((md["natural_frequency_hz"] > constraints.band_max_hz) == above)]
        for r in sel.itertuples():
            rows.append({"constraint": name,
                         "item": f"mode {r.mode} ({r.natural_frequency_hz:.4g} Hz, {r.dominant_segment})",
                         "value": float(r.damping_ratio), "limit": lim,
                         "unit": "-", "ok": bool(r.damping_ratio >= lim)})
    return pd.DataFrame(rows, columns=["constraint", "item", "value", "limit", "unit", "ok"])


def is_physical(model: LumpedModel, theta: np.ndarray, constraints: PhysicalConstraints | None,
                bounds: Bounds | None = None, method: str = "auto") -> np.ndarray:
    """(S,) bool: every constraint met (strictly, no margin) and, if given, every bound.

    ``method``: the static deflections and the roots in one compiled pass
    (``_fit_kernel.physical_ok``; ``'auto'`` when numba is installed) or by numpy (``'numpy'``)."""
    theta = np.atleast_2d(theta)
    ok = np.ones(theta.shape[0], dtype=bool)
    if constraints is not None:
        za, zb = constraints.min_damping_ratio_above_band, constraints.min_damping_ratio_in_band
        kern = _kernel_for(method)
        if kern is not None:
            conv = np.empty(theta.shape[0], dtype=bool)
            lim = constraints.max_static_deflection_m
            kern.physical_ok(np.ascontiguousarray(theta, dtype=float),
                             np.ascontiguousarray(model.incidence()[0], dtype=float), float(constraints.g),
                             -1.0 if lim is None else float(lim), float(constraints.band_max_hz),
                             np.nan if za is None else float(za), np.nan if zb is None else float(zb), ok, conv)
            if not conv.all():   # roots the compiled QR did not converge on: those bodies by numpy
                bad = np.flatnonzero(~conv)
                ok[bad] = is_physical(model, theta[bad], replace(constraints, mass_ranges_kg=None), method="numpy")
        else:
            # cheap checks first; the eigenvalues (no vectors) only for what is left
            if constraints.max_static_deflection_m is not None:
                _, ext = model.static_deflection(theta, constraints.g)
                ok &= np.all(np.abs(ext) <= constraints.max_static_deflection_m, axis=1)
            idx = np.flatnonzero(ok)
            if idx.size and (za is not None or zb is not None):
                from .frf import eigen

                lam = eigen(model, theta[idx], vectors=False, method="numpy").lam
                osc = np.abs(lam.imag) > 1e-9 * np.abs(lam)
                above = np.abs(lam) / (2 * np.pi) > constraints.band_max_hz
                zeta = -lam.real / np.abs(lam)
                bad = np.zeros(lam.shape, dtype=bool)
                if za is not None:
                    bad |= osc & above & (zeta < za)
                if zb is not None:
                    bad |= osc & ~above & (zeta < zb)
                ok[idx] = ~bad.any(axis=1)
        if constraints.mass_ranges_kg:
            for name, (lo, hi) in constraints.mass_ranges_kg.items():
                v = theta[:, model.index(name)]
                ok &= (v >= lo * (1 - 1e-12)) & (v <= hi * (1 + 1e-12))
    if bounds is not None:
        ok &= np.all((theta >= bounds.lower * (1 - 1e-12)) & (theta <= bounds.upper * (1 + 1e-12)), axis=1)
    return ok


# ----------------------------------------------------------------- residuals and merit functions
def _kernel():
    """The compiled merit kernel (:mod:`seatvib._fit_kernel`), or None without numba."""
    try:
        from . import _fit_kernel
    except ImportError:  # pragma: no cover - numba is a dependency; kept for a bare install
        return None
    return _fit_kernel


def _kernel_for(method: str):
    """The compiled kernel for ``method`` 'auto' or 'kernel' (None without numba), None for 'numpy'."""
    return _kernel() if method in ("auto", "kernel") else None


class _Residuals:
    """Residuals of the measured magnitudes and their Jacobians for a population.

    ``scale='abs'``: model - data (the paper's Eqs 12-14); ``scale='log'``: ln(model / data).
    Returns {key: (r (S, F), dr/dtheta (S, F, P))} for the responses present in ``data``.
    """

    def __init__(self, model: LumpedModel, data: MeasuredData, scale: str = "abs", keys=RESPONSES):
        self.model, self.data, self.scale = model, data, scale
        self.keys = [k for k in keys if k in data.values]
        self.w = 2 * np.pi * data.freq_hz
        self._tables = None

    def terms(self, theta: np.ndarray, Jt: np.ndarray, keys=None, method: str = "auto") -> dict:
        """{response index: (J (S,), gradient (S, U), Gauss-Newton Hessian (S, U, U), n_freq)} in the
        search coordinates s, for ``Jt`` = dtheta/ds of :meth:`ParamMap.of_s`.

        ``method='kernel'``: the compiled one-pass kernel (:mod:`seatvib._fit_kernel`);
        ``'numpy'``: from :meth:`__call__`'s residual Jacobians; ``'auto'``: the kernel when numba
        is installed."""
        use = self.keys if keys is None else [k for k in keys if k in self.keys]
        if method == "auto":
            method = "kernel" if _kernel() is not None else "numpy"
        if method == "numpy":
            r = self(theta, keys=use)
            out = {}
            for i, key in enumerate(RESPONSES):
                if key in r:
                    ri, dri = r[key]
                    dru = dri @ Jt
                    druT = np.swapaxes(dru, 1, 2)
                    out[i] = (np.sum(ri**2, axis=1), 2 * (druT @ ri[..., None])[..., 0], 2 * (druT @ dru),
                              ri.shape[1])
            return out
        Jo, Go, Ho, used = self._raw_terms(_kernel(), theta, Jt, use)
        F = self.w.size
        return {i: (Jo[:, i], Go[:, i], Ho[:, i], F) for i in range(3) if used[i]}

    def _raw_terms(self, kern, theta, Jt, use):
        """J (S, 3), G (S, 3, U), H (S, 3, U, U) of the compiled kernel and the responses used (3,)."""
        model = self.model
        n, L = model.n_dof, model.n_links
        theta = np.ascontiguousarray(np.atleast_2d(theta), dtype=float)
        S, U = theta.shape[0], Jt.shape[2]
        if U != n - 1 + 2 * L:
            raise ValueError("Jt: expected the Jacobian of ParamMap.of_s")
        idx = np.arange(2 * L)
        Jm = np.ascontiguousarray(Jt[:, :n, :n - 1])
        dkc = np.ascontiguousarray(Jt[:, n + idx, n - 1 + idx])
        y, ia, ib, seat = self._kernel_tables(kern)
        used = np.array([key in use for key in RESPONSES])
        Jo = np.empty((S, 3))
        Go = np.empty((S, 3, U))
        Ho = np.empty((S, 3, U, U))
        kern.data_terms(theta, Jm, dkc, self.w, y, used, self.scale == "log", int(model.stht_output),
                        ia, ib, seat, Jo, Go, Ho)
        return Jo, Go, Ho, used

    def _kernel_tables(self, kern):
        """The data (3, F) (ones for a response not measured) and the link tables of the kernel."""
        if self._tables is None:
            y = np.ones((3, self.w.size))
            for i, key in enumerate(RESPONSES):
                if key in self.data.values:
                    y[i] = self.data.values[key]
            self._tables = (y,) + kern.link_tables(self.model.links, self.model.n_dof)
        return self._tables

    def values(self, theta: np.ndarray, keys=None, method: str = "auto") -> dict:
        """{response index: J (S,)}: the sums of squared residuals alone (no derivatives), by the
        compiled kernel (``'auto'`` when numba is installed, ``'kernel'``) or numpy (``'numpy'``)."""
        use = self.keys if keys is None else [k for k in keys if k in self.keys]
        theta = np.ascontiguousarray(np.atleast_2d(theta), dtype=float)
        kern = _kernel_for(method)
        if kern is None:
            r = body_frf(self.model, theta, self.data.freq_hz).magnitudes()
            out = {}
            for i, key in enumerate(RESPONSES):
                if key in use:
                    v, y = r[key], self.data.values[key]
                    out[i] = np.sum((np.log(v / y) if self.scale == "log" else v - y) ** 2, axis=1)
            return out
        y, ia, ib, seat = self._kernel_tables(kern)
        used = np.array([key in use for key in RESPONSES])
        J = np.empty((theta.shape[0], 3))
        kern.data_values(theta, self.w, y, used, self.scale == "log", int(self.model.stht_output), ia, ib, seat, J)
        return {i: J[:, i] for i in range(3) if used[i]}

    def __call__(self, theta: np.ndarray, jac: bool = True, keys=None):
        from .frf import body_frf_jacobian

        use = self.keys if keys is None else [k for k in keys if k in self.keys]
        bj = body_frf_jacobian(self.model, theta, self.data.freq_hz,
                               outputs=(self.model.stht_output,) if "stht" in use else ())
        out = {}
        T = bj.transmissibility[..., self.model.stht_output]
        F, dF = bj.force_per_disp, bj.d_force_per_disp
        aT, aF = np.abs(T), np.abs(F)
        for key in use:
            if key == "stht":
                v = aT
                dT = bj.d_transmissibility[:, :, 0, :]
                dv = (np.conj(T)[..., None] * dT).real / aT[..., None]
            else:
                p = 1 if key == "dpmi" else 2
                v = aF / self.w**p
                dv = (np.conj(F)[..., None] * dF).real / (aF * self.w**p)[..., None]
            y = self.data.values[key]
            if self.scale == "log":
                out[key] = (np.log(v / y), dv / v[..., None])
            else:
                out[key] = (v - y, dv)
        return out


@dataclass
class _Merit:
    """A scalar merit over u for many starts at once: value (S,), gradient (S, U), GN Hessian (S, U, U).

    kind 'J1' / 'J2' / 'J3': ln J_i (one of Eqs 12-14);
    'eq15': ln of Eq 15 with ideal point ``J_star``;
    'loglik': sum_j (n_j / 2) ln sum_f e_jf^2 over the log-residual responses (the negative
    log-likelihood with a per-response noise level marginalised under a Jeffreys prior).
    Penalty residuals rho = w max(0, c) of the physical constraints are added as squares.
    """

    pmap: ParamMap
    res: _Residuals
    kind: str
    J_star: np.ndarray | None = None
    constraints: PhysicalConstraints | None = None
    method: str = "auto"   # merit terms: 'kernel' (compiled), 'numpy', 'auto' (kernel if numba is there)
    _ctables: tuple | None = field(default=None, init=False, repr=False, compare=False)
    _nq: int = field(default=0, init=False, repr=False, compare=False)

    def objectives(self, theta: np.ndarray) -> np.ndarray:
        """(S, 3) J1, J2, J3 with the residual scale of this merit."""
        r = self.res(theta)
        out = np.full((np.atleast_2d(theta).shape[0], 3), np.nan)
        for i, key in enumerate(RESPONSES):
            if key in r:
                out[:, i] = np.sum(r[key][0] ** 2, axis=1)
        return out

    def __call__(self, u: np.ndarray, with_derivatives: bool = True):
        """Merit, gradient and Hessian model in u (the penalty as squared hinges of its active
        residuals: the local model a plain Gauss-Newton method would use).

        Everything is first formed in s (s = (1 + sin u)/2 in [0, 1]) and then mapped to u with
        the chain rule *including* the curvature of s(u): H_u = s' H_s s' + diag(g_s s''), the
        second term kept where positive. At a bound s' = 0, so the Gauss-Newton part vanishes;
        the curvature term is what makes the merit locally quadratic there and lets LM
        converge to optima on bounds at its usual rate rather than crawl.
        """
        if self.constraints is None:
            theta, Jt, ds, d2s = self.pmap.full(u)
            kern = _kernel_for(self.method)
            if kern is not None:
                return self._merit_in_u(kern, theta, Jt, ds, d2s, np.zeros_like(ds), np.zeros(len(ds)))
            f, g, H = self._data_in_s(theta, Jt, u.shape)
            return (f,) + self._to_u(g, H, g, ds, d2s)
        f, g, H, r, R = self.local_model(u)
        act = r > 0
        Ra = np.where(act[..., None], R, 0.0)
        g = g + 2 * np.einsum("squ,sq->su", Ra, np.where(act, r, 0.0))
        H = H + 2 * np.matmul(Ra.transpose(0, 2, 1), Ra)
        return f, g, H

    def local_model(self, u: np.ndarray):
        """The merit with its penalty split off, for the constrained LM step of :func:`lm_batched`.

        Returns f (S,) the penalised merit; g (S, U) and H (S, U, U) the gradient and Hessian
        model of the data part alone (in u, as in :meth:`__call__`; the curvature of s(u) is
        taken with the whole gradient); r (S, Q) the penalty residuals w c of every constraint,
        active (c > 0) or not, and R (S, Q, U) their derivatives in u. The penalty is
        sum_q max(0, r_q)^2, so the LM step can model it piecewise (each hinge linearised).
        """
        theta, Jt, ds, d2s = self.pmap.full(u)
        kern = _kernel_for(self.method)
        if kern is not None:
            r, R, gpen, fpen, ok = self._constraints_kernel(kern, theta, Jt, ds)
            for b in np.flatnonzero(~ok):   # roots the compiled QR did not converge on: by numpy,
                sl = slice(b, b + 1)          # one body at a time (its result then owes nothing to the others)
                r[sl], R[sl], gpen[sl], fpen[sl] = self._constraints_numpy(theta[sl], Jt[sl], ds[sl], "numpy")
            return self._merit_in_u(kern, theta, Jt, ds, d2s, gpen, fpen) + (r, R)
        f, g, H = self._data_in_s(theta, Jt, u.shape)
        r, R, gpen, fpen = self._constraints_numpy(theta, Jt, ds, self.method)
        gu, Hu = self._to_u(g, H, g + gpen, ds, d2s)
        return f + fpen, gu, Hu, r, R

    _KINDS = {"J1": (0, 0), "J2": (0, 1), "J3": (0, 2), "eq15": (1, 0), "loglik": (2, 0)}

    def _kernel_spec(self):
        """What the compiled merit needs of this merit's kind: its code and response index
        (``_KINDS``), the responses it uses (names, and a (3,) mask) and the ideal point."""
        if self.kind not in self._KINDS:
            raise ValueError(f"unknown merit kind {self.kind!r}")
        code, which = self._KINDS[self.kind]
        use = [k for k in ([RESPONSES[which]] if code == 0 else RESPONSES) if k in self.res.keys]
        used = np.array([key in use for key in RESPONSES])
        if code == 0 and not used[which]:
            raise KeyError(f"merit {self.kind}: response {RESPONSES[which]!r} is not in the data")
        J_star = np.ones(3) if self.J_star is None else np.asarray(self.J_star, dtype=float)
        return code, which, use, used, J_star

    def _merit_in_u(self, kern, theta, Jt, ds, d2s, gpen, fpen):
        """f, g and H in u by the compiled kernel (``_fit_kernel.merit_in_u``): what
        :meth:`_data_in_s` and :meth:`_to_u` do, with the penalty's gpen and fpen."""
        code, which, use, _, J_star = self._kernel_spec()
        Jo, Go, Ho, used = self.res._raw_terms(kern, theta, Jt, use)
        S, U = ds.shape
        f = np.empty(S)
        gu = np.empty((S, U))
        Hu = np.empty((S, U, U))
        kern.merit_in_u(code, which, Jo, Go, Ho, used, J_star, float(self.res.w.size), np.ascontiguousarray(ds),
                        np.ascontiguousarray(d2s), gpen, fpen, f, gu, Hu)
        return f, gu, Hu

    def _constraints_numpy(self, theta, Jt, ds, method):
        """r, R (in u), the penalty gradient in s and the penalty of :meth:`local_model`, from
        :meth:`PhysicalConstraints.violations`."""
        cons = self.constraints
        model = self.pmap.model
        c, dc = cons.violations(model, theta, jac=True, margin=cons.margin, all_jac=True, method=method)
        w = cons.penalty_weight
        n = model.n_dof
        # dtheta/ds is sparse: the masses depend on the first n - 1 coordinates, each link
        # parameter on its own one
        idx = np.arange(Jt.shape[2] - (n - 1))
        R = np.concatenate([dc[:, :, :n] @ Jt[:, :n, :n - 1],
                            dc[:, :, n + idx] * Jt[:, n + idx, n - 1 + idx][:, None, :]], axis=2)
        R *= w
        r = w * c
        rp = np.maximum(r, 0.0)
        return r, R * ds[:, None, :], 2 * np.einsum("squ,sq->su", R, rp), np.sum(rp**2, axis=1)

    def _constraints_kernel(self, kern, theta, Jt, ds):
        """The same as :meth:`_constraints_numpy` in one compiled pass (``_fit_kernel.constraint_model``)."""
        model = self.pmap.model
        n, L = model.n_dof, model.n_links
        S, U = ds.shape
        self._constraint_tables()
        Q = self._nq
        idx = np.arange(2 * L)
        Jm = np.ascontiguousarray(Jt[:, :n, :n - 1])
        dkc = np.ascontiguousarray(Jt[:, n + idx, n - 1 + idx])
        r = np.empty((S, Q))
        R = np.empty((S, Q, U))
        gpen = np.empty((S, U))
        fpen = np.empty(S)
        ok = np.empty(S, dtype=bool)
        kern.constraint_model(np.ascontiguousarray(theta, dtype=float), Jm, dkc, np.ascontiguousarray(ds),
                              *self._ctables, r, R, gpen, fpen, ok)
        return r, R, gpen, fpen, ok

    def _constraint_tables(self):
        """The rule tables of ``_fit_kernel.constraint_model`` (cached) and the number Q of its
        penalty residuals (``_nq``)."""
        if self._ctables is None:
            cons = self.constraints
            model = self.pmap.model
            n, L = model.n_dof, model.n_links
            nan = float("nan")
            D = np.ascontiguousarray(model.incidence()[0], dtype=float)
            za, zb = cons.min_damping_ratio_above_band, cons.min_damping_ratio_in_band
            self._ctables = (D, float(cons.g), -1.0 if cons.max_static_deflection_m is None else
                             float(cons.max_static_deflection_m), float(cons.margin), float(cons.band_max_hz),
                             nan if za is None else float(za), nan if zb is None else float(zb),
                             float(cons.penalty_weight))
            self._nq = (0 if cons.max_static_deflection_m is None else L) + (0 if za is None and zb is None else 2 * n)
        return self._ctables

    def _lm_tables(self, kern):
        """The arguments of the compiled LM driver (``_fit_kernel.lm_rows``) for this merit:
        the tables of the parameter map, the data, the rules and the merit, and Q."""
        code, which, _, used, J_star = self._kernel_spec()
        pm, res, model = self.pmap, self.res, self.pmap.model
        y, ia, ib, seat = res._kernel_tables(kern)
        f64 = np.ascontiguousarray
        pmap = (float(pm.total), f64(pm.m_lo, dtype=float), f64(pm.m_hi, dtype=float), f64(pm.rest_lo, dtype=float),
                f64(pm.rest_hi, dtype=float), f64(pm.x_lo, dtype=float), f64(pm.x_hi, dtype=float),
                f64(pm.lg, dtype=np.bool_))
        data = (f64(res.w, dtype=float), y, used, res.scale == "log", int(model.stht_output), ia, ib, seat)
        if self.constraints is not None:
            cons, Q = (True,) + self._constraint_tables(), self._nq
        else:
            nan = float("nan")
            cons, Q = (False, np.zeros((model.n_links, model.n_dof)), 0.0, -1.0, 0.0, 0.0, nan, nan, 0.0), 0
        return (pmap, data, cons, (code, which, J_star, float(res.w.size))), Q

    @staticmethod
    def _to_u(g, H, g_curv, ds, d2s):
        gu = g * ds
        Hu = H * ds[:, :, None] * ds[:, None, :]
        idx = np.arange(g.shape[1])
        Hu[:, idx, idx] += np.maximum(g_curv * d2s, 0.0)
        return gu, Hu

    def _data_in_s(self, theta, Jt, shape):
        """Merit, gradient and Gauss-Newton Hessian in s of the data part (no penalty)."""
        S, U = shape
        parts = self.res.terms(theta, Jt, keys=[RESPONSES[int(self.kind[1]) - 1]]
                               if self.kind in ("J1", "J2", "J3") else None, method=self.method)
        if self.kind in ("J1", "J2", "J3"):
            i = int(self.kind[1]) - 1
            Ji, gi, Hi, _ = parts[i]
            f = np.log(Ji)
            g = gi / Ji[:, None]
            H = Hi / Ji[:, None, None]
        elif self.kind == "eq15":
            O = np.zeros(S)
            gO = np.zeros((S, U))
            HO = np.zeros((S, U, U))
            for i, (Ji, gi, Hi, _) in parts.items():
                Js = self.J_star[i]
                d = (Ji - Js) / Js
                O += d**2
                gO += (2 * d / Js)[:, None] * gi
                HO += (2 * np.maximum(d, 0.0) / Js)[:, None, None] * Hi + (2 / Js**2) * gi[:, :, None] * gi[:, None, :]
            O = np.maximum(O, 1e-300)
            f = np.log(O)
            g = gO / O[:, None]
            H = HO / O[:, None, None]
        elif self.kind == "loglik":
            f = np.zeros(S)
            g = np.zeros((S, U))
            H = np.zeros((S, U, U))
            for i, (Ji, gi, Hi, nf) in parts.items():
                f += 0.5 * nf * np.log(Ji)
                g += (0.5 * nf / Ji)[:, None] * gi
                H += (0.5 * nf / Ji)[:, None, None] * Hi
        else:
            raise ValueError(f"unknown merit kind {self.kind!r}")
        return f, g, H


@dataclass
class LMTrace:
    """Outcome of one batched LM run: end points and per-start status."""

    u: np.ndarray          # (S, U)
    merit: np.ndarray      # (S,)
    n_iter: np.ndarray     # (S,) accepted + rejected iterations
    converged: np.ndarray  # (S,) bool: stopped on the tolerance (not on max_iter)


LM_DAMPING = {"floor": 1e-2}
# semi-smooth Newton iterations (at most) of the constrained LM step: the active set of the
# linearised hinges of a convex piecewise quadratic
LM_ACTIVE_SET_ITER = 8


def _solve_steps(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """-A^-1 b for every row (least squares for a singular A)."""
    try:
        return -np.linalg.solve(A, b[..., None])[..., 0]
    except np.linalg.LinAlgError:
        return np.stack([-np.linalg.lstsq(a, v, rcond=None)[0] for a, v in zip(A, b)])


def _lm_steps(g, A, r=None, R=None):
    """LM steps for rows of the damped model: minimise g du + du^T A du / 2 (A = H + damping)
    plus, with penalty residuals r (S, Q) and their derivatives R (S, Q, U), the hinges
    sum_q max(0, r_q + R_q du)^2, each linearised (not only those active at du = 0).

    The penalised model is a convex piecewise quadratic; its minimiser is found by semi-smooth
    Newton on the active set (start: r > 0; solve with the active hinges as squares; recompute
    which are active at the step; repeat until it settles, at most ``LM_ACTIVE_SET_ITER``
    times). A step from inside a limit thus stops where the hinge it crosses balances the data
    part, instead of running past the limit and being rejected (which made LM crawl along an
    active constraint). Numpy; the compiled LM proposal (``_fit_kernel.lm_propose``) does the
    same per row with Cholesky.
    """
    if r is None or r.shape[1] == 0:
        return _solve_steps(A, g)
    act = r > 0
    step = np.zeros_like(g)
    todo = np.arange(len(g))
    for _ in range(LM_ACTIVE_SET_ITER):
        Ra = np.where(act[todo][..., None], R[todo], 0.0)
        M = A[todo] + 2 * np.matmul(Ra.transpose(0, 2, 1), Ra)
        b = g[todo] + 2 * np.einsum("squ,sq->su", Ra, np.where(act[todo], r[todo], 0.0))
        step[todo] = _solve_steps(M, b)
        new = (r[todo] + np.einsum("squ,su->sq", R[todo], step[todo])) > 0
        changed = np.any(new != act[todo], axis=1)
        act[todo] = new
        todo = todo[changed]
        if not todo.size:
            break
    return step


def _lm_propose(H, g, r, R, idx, lam, max_step):
    """LM steps of the live rows ``idx`` and their predicted reductions (numpy; the compiled
    twin is ``_fit_kernel.lm_propose``). Updates lam[idx] in place. ``r``, ``R``: the penalty
    residuals of a split merit (or None)."""
    Hl, gl = H[idx], g[idx]
    rl, Rl = (r[idx], R[idx]) if r is not None else (None, None)
    U = gl.shape[1]
    eye = np.eye(U)
    d = np.einsum("sii->si", Hl)
    # Marquardt damping (the diagonal, floored at a fraction of its mean so that directions
    # without curvature are damped too); the step is kept within a trust radius in u by
    # raising lambda (not by shortening a Gauss-Newton step, which in the near-null
    # directions of a rank-deficient H would leave nothing of the useful part)
    dd = np.maximum(d, LM_DAMPING["floor"] * d.mean(axis=1, keepdims=True)) + 1e-300
    lam_i = lam[idx].copy()
    step = np.zeros_like(gl)
    todo = np.arange(idx.size)
    for _ in range(40):
        A = Hl[todo] + (lam_i[todo, None] * dd[todo])[:, :, None] * eye
        st_ = _lm_steps(gl[todo], A, *((rl[todo], Rl[todo]) if rl is not None else ()))
        step[todo] = st_
        too_big = np.max(np.abs(st_), axis=1) > max_step
        if not too_big.any():
            break
        todo = todo[too_big]
        lam_i[todo] = np.maximum(lam_i[todo] * 4.0, 1e-8)
    lam[idx] = lam_i
    pred = -(np.einsum("si,si->s", gl, step) + 0.5 * np.einsum("si,sij,sj->s", step, Hl, step))
    if rl is not None:
        lin = rl + np.einsum("squ,su->sq", Rl, step)
        pred -= np.sum(np.maximum(lin, 0.0) ** 2 - np.maximum(rl, 0.0) ** 2, axis=1)
    return step, pred


def lm_batched(merit: _Merit, u0: np.ndarray, max_iter: int = 400, ftol: float = 1e-10,
               xtol: float = 1e-10, max_step: float = 0.5, compiled_loop: bool = True) -> LMTrace:
    """Levenberg-Marquardt for every row of ``u0`` at once (Nielsen's damping update).

    Each iteration solves (H + lambda (diag H + eps)) du = -g for every live start in one batched
    call and evaluates all trial points with one merit call. A start stops when an accepted step
    improves its merit by less than ``ftol`` (the merits are logarithms: a relative change) or
    moves u by less than ``xtol``; or when lambda exceeds 1e16.

    A merit with physical constraints gives its penalty residuals apart
    (:meth:`_Merit.local_model`); the step then minimises the data model plus the piecewise
    linearised hinges (:func:`_lm_steps`), and the predicted reduction is that of the same
    piecewise model. Other merits (no constraints, or any callable returning f, g, H) take the
    plain step. The proposal is compiled (``_fit_kernel.lm_propose``, Cholesky per row; for a
    :class:`_Merit` without constraints with no hinge rows) unless the merit's ``method`` is
    ``'numpy'``; a row whose system is not positive definite is redone by numpy (LU or lstsq).

    With a compiled :class:`_Merit` (and ``compiled_loop``) the whole loop runs compiled, one
    row after the other (``_fit_kernel.lm_rows``: the rows do not interact, so this is the same
    run to the last bit, tested); a row that needs a numpy fallback is handed back where it
    stands and goes on in the batched loop here.
    """
    u = np.array(u0, dtype=float)
    S, U = u.shape
    split = getattr(merit, "constraints", None) is not None and hasattr(merit, "local_model")
    method = getattr(merit, "method", "auto")
    kern = _kernel_for(method) if split or isinstance(merit, _Merit) else None
    if compiled_loop and kern is not None and isinstance(merit, _Merit):
        return _lm_compiled(merit, kern, u, int(max_iter), float(ftol), float(xtol), float(max_step), split)
    evaluate = _lm_evaluator(merit, split)
    f, g, H, r, R = evaluate(u)
    live = np.isfinite(f)
    f = np.where(live, f, np.inf)
    n_iter = np.zeros(S, dtype=int)
    conv = np.zeros(S, dtype=bool)
    _lm_loop(evaluate, kern, split, u, f, g, H, r, R, np.full(S, 1e-3), np.full(S, 2.0), n_iter, conv, live,
             max_iter, ftol, xtol, max_step)
    return LMTrace(u, f, n_iter, conv)


def _lm_evaluator(merit, split):
    """The batched loop's evaluation: f, g, H and the penalty residuals r, R (None without a split merit)."""
    if split:
        return merit.local_model
    return lambda x: (*merit(x), None, None)


def _lm_compiled(merit, kern, u, max_iter, ftol, xtol, max_step, split, hand_at=-1):
    """:func:`lm_batched` by the compiled driver; the rows it hands back finish in :func:`_lm_loop`."""
    S, U = u.shape
    tables, Q = merit._lm_tables(kern)
    f = np.empty(S)
    n_iter = np.zeros(S, dtype=np.int64)
    conv = np.zeros(S, dtype=bool)
    g, H = np.empty((S, U)), np.empty((S, U, U))
    r, R = np.empty((S, Q)), np.empty((S, Q, U))
    lam, nu = np.empty(S), np.empty(S)
    hand = np.zeros(S, dtype=np.int64)
    kern.lm_rows(u, max_iter, ftol, xtol, max_step, LM_DAMPING["floor"], LM_ACTIVE_SET_ITER, *tables,
                 f, n_iter, conv, g, H, r, R, lam, nu, hand, hand_at)
    n_iter = n_iter.astype(int)
    h1 = np.flatnonzero(hand == 1)
    if h1.size:   # roots not converged at the start: the whole run in numpy's loop
        tr = lm_batched(merit, u[h1], max_iter, ftol, xtol, max_step, compiled_loop=False)
        u[h1], f[h1], n_iter[h1], conv[h1] = tr.u, tr.merit, tr.n_iter, tr.converged
    h2 = np.flatnonzero(hand == 2)
    if h2.size:   # a fallback on the way: numpy's loop goes on from where the row stands
        sub = [a[h2].copy() for a in (u, f, g, H, r, R, lam, nu, n_iter, conv)]
        uu, ff, gg, HH, rr, RR, ll, nn, it, cv = sub
        if not split:
            rr = RR = None
        _lm_loop(_lm_evaluator(merit, split), kern, split, uu, ff, gg, HH, rr, RR, ll, nn, it, cv,
                 np.ones(h2.size, dtype=bool),
                 max_iter, ftol, xtol, max_step)
        u[h2], f[h2], n_iter[h2], conv[h2] = uu, ff, it, cv
    return LMTrace(u, f, n_iter, conv)


def _lm_loop(evaluate, kern, split, u, f, g, H, r, R, lam, nu, n_iter, conv, live, max_iter, ftol, xtol, max_step):
    """The batched LM loop of :func:`lm_batched` from a given state (every array updated in place):
    each live row iterates until it stops or has made ``max_iter`` iterations in all (``n_iter``)."""
    S, U = u.shape
    if kern is not None and not split:      # the compiled proposal without hinges (no rows of r)
        r0, R0 = np.zeros((S, 0)), np.zeros((S, 0, U))
    while True:
        live &= n_iter < max_iter
        idx = np.flatnonzero(live)
        if idx.size == 0:
            break
        if kern is not None:
            step = np.empty((idx.size, U))
            pred = np.empty(idx.size)
            lam0 = lam[idx]
            rr, RR = (r, R) if split else (r0, R0)
            good = kern.lm_propose(H, g, rr, RR, idx, lam, LM_DAMPING["floor"], float(max_step), LM_ACTIVE_SET_ITER,
                                   step, pred)
            for b in np.flatnonzero(~good):   # a system not positive definite: by numpy (lstsq), row by row
                lam[idx[b]] = lam0[b]
                step[b:b + 1], pred[b:b + 1] = _lm_propose(H, g, r, R, idx[b:b + 1], lam, max_step)
        else:
            step, pred = _lm_propose(H, g, r, R, idx, lam, max_step)
        ut = u[idx] + step
        ft, gt, Ht, rt, Rt = evaluate(ut)
        ft = np.where(np.isfinite(ft), ft, np.inf)
        actual = f[idx] - ft
        rho = actual / np.where(pred > 0, pred, 1e-300)
        ok = (actual > 0) & np.isfinite(ft)
        n_iter[idx] += 1
        # accepted
        a = idx[ok]
        small = (actual[ok] < ftol) | (np.max(np.abs(step[ok]), axis=1) < xtol)
        u[a], f[a], g[a], H[a] = ut[ok], ft[ok], gt[ok], Ht[ok]
        if split:
            r[a], R[a] = rt[ok], Rt[ok]
        # (rho clipped at 2: the factor is 1/3 for every rho >= 1; a tiny predicted reduction
        # would overflow the cube)
        lam[a] *= np.maximum(1 / 3, 1 - (2 * np.minimum(rho[ok], 2.0) - 1) ** 3)
        nu[a] = 2.0
        done = a[small]
        conv[done] = True
        live[done] = False
        # rejected
        r_ = idx[~ok]
        lam[r_] *= nu[r_]
        nu[r_] *= 2.0
        stuck = r_[lam[r_] > 1e16]
        conv[stuck] = True
        live[stuck] = False


# ----------------------------------------------------------------- global search
@dataclass(frozen=True)
class ConvergedSettings:
    """Settings of :func:`fit_converged` (config ``fit.converged``).

    n_starts : random starts per objective (uniform in log k, log c; Dirichlet masses).
    seed : the one seed; every objective's search gets an independent stream derived from it.
    max_iter : LM iterations per local run.
    hop_chains : basin-hopping chains, started from the distinct best multistart end points.
    hop_children : perturbed copies of each chain's current minimum per round, each polished by LM.
    hop_rounds : rounds of basin hopping (at most).
    hop_coords : coordinates perturbed per child (half the children: a Gaussian kick of
        ``hop_sigma`` in u; the other half: those coordinates drawn afresh over their range).
    hop_sigma : kick size in u (u spans [-pi/2, pi/2] per parameter).
    hop_temperature : Metropolis temperature of a chain on the log merit: a child a relative
        0.05 worse is taken with probability 1/e at 0.05 (keeps chains moving between basins).
    stall_rounds : an island whose best merit has not improved by ``stall_tol`` (relative) for
        this many rounds, while it is more than 1 % above the best of all islands, restarts from
        new random starts (``n_starts / hop_islands`` of them).
    hop_islands : the chains (the distinct best end points of the random starts) are dealt
        into this many islands (chain i to island i mod hop_islands) that search independently.
        Starts handed over from another search (the Eq 15 search's seeds) go to island 0 only.
    hop_replace : within an island, the fraction of its chains, the worst, moved each round to a
        copy of one of its best quarter ("go with the winners": the effort goes where the low
        basins are; a copy then leaves by its own kicks). 0 keeps every chain independent.
    hop_confirm : stop when this many islands have each reached the best basin (their bests
        within 1 % of the best of all): the best found independently several times (not before
        ``stall_rounds`` rounds).
    polish_top, polish_iter : the best ``polish_top`` distinct end points are finally run to
        convergence with up to ``polish_iter`` LM iterations.
    slsqp_top : of those, the best ``slsqp_top`` distinct ones are polished by SLSQP with the bounds
        and the physical constraints as exact constraints (with a finite penalty weight the LM end
        point sits a little past an active limit; SLSQP puts it on the limit).
    n_eq15_seeds : best distinct end points of each single-objective search given to the Eq 15
        search as extra starts.
    lm_chunks : every batch of local runs is split into this many fixed chunks of rows, each run
        by its own :func:`lm_batched` call; the chunks are what parallel workers share out
        (``fit_converged(workers=...)``). The result depends on the chunks, never on the number
        of workers.
    """

    n_starts: int = 300
    seed: int = 1
    max_iter: int = 150
    hop_chains: int = 40
    hop_children: int = 5
    hop_rounds: int = 60
    hop_coords: int = 6
    hop_sigma: float = 0.5
    hop_temperature: float = 0.05
    stall_rounds: int = 12
    stall_tol: float = 1e-6
    hop_confirm: int = 8
    hop_replace: float = 0.25
    hop_islands: int = 8
    polish_top: int = 10
    polish_iter: int = 1500
    slsqp_top: int = 5
    n_eq15_seeds: int = 10
    lm_chunks: int = 2

    @classmethod
    def from_config(cls, cfg: dict | None, where: str = "fit.converged") -> "ConvergedSettings":
        cfg = dict(cfg or {})
        known = {f.name: f.type for f in cls.__dataclass_fields__.values()}
        bad = sorted(set(cfg) - set(known))
        if bad:
            raise ValueError(f"{where}: unknown key(s) {bad}; known: {sorted(known)}")
        out = {}
        for k, v in cfg.items():
            default = getattr(cls, k)
            try:
                out[k] = type(default)(v)
            except (TypeError, ValueError):
                raise ValueError(f"{where}.{k}: expected a {type(default).__name__}, got {v!r}") from None
            if isinstance(default, (int, float)) and not (out[k] >= 0 if k in ("seed", "slsqp_top", "hop_rounds", "hop_replace") else out[k] > 0):
                raise ValueError(f"{where}.{k}: must be positive, got {v!r}")
            if k == "hop_replace" and not out[k] < 1:
                raise ValueError(f"{where}.{k}: a fraction in [0, 1) of the chains, got {v!r}")
        return cls(**out)


@dataclass
class SearchResult:
    """Every local end point of one objective's search (multistart + basin hopping)."""

    u: np.ndarray            # (R, U)
    merit: np.ndarray        # (R,)
    origin: np.ndarray       # (R,) 0 = random start, 1 = given start, 2 = basin-hopping child
    n_rounds: int
    n_lm_iterations: int     # sum over local runs of LM iterations (one merit call per start each)


def _distinct_best(merit: np.ndarray, k: int, tol: float = 1e-3) -> np.ndarray:
    """Indices of the ``k`` best entries whose merits differ pairwise by more than ``tol``
    (the merits are logarithms: a relative tolerance). Ties are one basin."""
    if k <= 0:
        return np.zeros(0, dtype=int)
    order = np.argsort(merit, kind="stable")
    chosen = []
    last = -np.inf
    for i in order:
        if not np.isfinite(merit[i]):
            break
        if merit[i] - last > tol:
            chosen.append(i)
            last = merit[i]
            if len(chosen) == k:
                break
    return np.array(chosen, dtype=int)


def _deal_islands(merit: np.ndarray, origin: np.ndarray, n_islands: int, n_chains: int):
    """Start chains of the islands from the multistart end points ``merit`` (R,).

    The ``n_chains`` distinct best end points of the random starts (``origin == 0``) are dealt
    round robin, chain j to island j mod n_islands. Given starts (``origin == 1``: seeds handed
    over from another search, e.g. the single-objective optima given to the Eq 15 search) go to
    island 0 alone: its chains are the distinct best of its own share and of the given starts.
    The other islands thus reach their basins from random starts only, and an island confirming
    the best basin is evidence independent of the hand-over.
    Returns (chain start indices into ``merit``, [chain indices of each island]).
    """
    origin = np.asarray(origin)
    rand = np.flatnonzero(origin != 1)
    el = rand[_distinct_best(merit[rand], n_chains)]
    n_c = len(el)
    n_isl = max(1, min(int(n_islands), n_c))
    islands = [np.arange(i, n_c, n_isl) for i in range(n_isl)]
    given = np.flatnonzero(origin == 1)
    if given.size and n_c:
        g0 = islands[0]
        cand = np.concatenate([el[g0], given])
        pick = cand[_distinct_best(merit[cand], len(g0))]
        el[g0[:len(pick)]] = pick
    return el, islands


def _lm_chunk(job):
    merit, u, max_iter, compiled_loop = job
    return lm_batched(merit, u, max_iter=max_iter, compiled_loop=compiled_loop)


@dataclass
class _LocalRuns:
    """Batches of local LM runs, split into ``chunks`` fixed chunks of rows (contiguous, in
    order): chunk 0 in this process, the others on ``pool`` (a process pool of ``workers - 1``
    processes) when given, else here (with the compiled merit all in one batch, else one chunk
    after the other). With the compiled merit a row's run depends only on its own start, not on
    the other rows of its batch; with numpy's it depends only on its chunk. Either way the result
    is the same with or without the pool."""

    chunks: int = 1
    pool: object = None
    workers: int = 1     # the processes: this one and the pool's
    compiled_loop: bool = True   # lm_batched's compiled driver (False: its batched loop; the same runs)

    def __call__(self, merit: _Merit, u: np.ndarray, max_iter: int) -> LMTrace:
        parts = [p for p in np.array_split(np.arange(len(u)), max(1, self.chunks)) if p.size]
        cl = self.compiled_loop
        if len(parts) <= 1 or (self.pool is None and _kernel_for(getattr(merit, "method", "auto")) is not None):
            # no pool, compiled merit: the chunks as one batch (the per-iteration overhead once);
            # a row's run then does not depend on the other rows of its batch, to the last bit
            # (tested); numpy's batched merit may round a row differently in another batch
            return lm_batched(merit, u, max_iter=max_iter, compiled_loop=cl)
        if self.pool is None:
            out = [lm_batched(merit, u[p], max_iter=max_iter, compiled_loop=cl) for p in parts]
        else:
            futures = [self.pool.submit(_lm_chunk, (merit, u[p], max_iter, cl)) for p in parts[1:]]
            out = [lm_batched(merit, u[parts[0]], max_iter=max_iter, compiled_loop=cl)] + [f.result() for f in futures]
        return LMTrace(*(np.concatenate([getattr(t, k) for t in out]) for k in ("u", "merit", "n_iter", "converged")))

    def polish(self, merit: _Merit, u: np.ndarray) -> list[tuple[np.ndarray, float]]:
        """:func:`_slsqp_polish` of every row of ``u`` (each on its own; shared out with the pool)."""
        slots = self.workers if self.pool is not None else 1
        futures = {j: self.pool.submit(_slsqp_polish, merit, u[j]) for j in range(len(u)) if j % slots}
        here = {j: _slsqp_polish(merit, u[j]) for j in range(len(u)) if j not in futures}
        return [futures[j].result() if j in futures else here[j] for j in range(len(u))]


def _worker_pool(workers: int, start_method: str | None = None):
    """A process pool of ``workers - 1`` processes (the caller is the other worker), or None.

    Started by fork on Linux (the workers inherit the compiled kernels), else by spawn (fork is
    unsafe on macOS); ``start_method`` overrides."""
    if workers <= 1:
        return None
    import multiprocessing as mp
    import sys
    from concurrent.futures import ProcessPoolExecutor

    method = start_method or ("fork" if sys.platform.startswith("linux") else "spawn")
    return ProcessPoolExecutor(max_workers=workers - 1, mp_context=mp.get_context(method))


def _search(merit: _Merit, rng: np.random.Generator, st: ConvergedSettings,
            extra_u: np.ndarray | None = None, runs: _LocalRuns | None = None) -> SearchResult:
    """Multistart LM, then parallel basin hopping (Metropolis chains over local minima) in islands.

    The distinct best end points of the random starts are dealt into ``st.hop_islands``
    islands; the given starts ``extra_u`` go to island 0 alone (:func:`_deal_islands`). Within
    an island, each round the worst ``hop_replace`` of the chains restart from copies of its
    best quarter (go with the winners);
    an island whose best has not improved for ``stall_rounds`` rounds while it sits more than 1 %
    above the best of all islands starts afresh from new random starts. The search stops when
    ``hop_confirm`` islands, searching independently, have each reached the best basin (their
    bests within 1 % of the overall best), or after ``hop_rounds`` rounds.
    ``runs`` runs the local LM batches (default: ``st.lm_chunks`` chunks in this process).
    """
    runs = runs or _LocalRuns(st.lm_chunks)
    pm = merit.pmap
    U = pm.U
    u0 = pm.random(rng, st.n_starts)
    origin = np.zeros(st.n_starts, dtype=int)
    if extra_u is not None and len(extra_u):
        u0 = np.vstack([u0, extra_u])
        origin = np.concatenate([origin, np.ones(len(extra_u), dtype=int)])
    tr = runs(merit, u0, st.max_iter)
    U_all, F_all, O_all = [tr.u], [tr.merit], [origin]
    n_it = int(tr.n_iter.sum())
    el, islands = _deal_islands(tr.merit, origin, st.hop_islands, st.hop_chains)
    cu, cf = tr.u[el].copy(), tr.merit[el].copy()
    n_c, k = len(cu), st.hop_children
    n_pert = min(st.hop_coords, U)
    n_isl = len(islands)
    fin = np.where(np.isfinite(cf), cf, np.inf)
    ibest = np.array([fin[g].min() for g in islands])       # best merit each island has reached
    istall = np.zeros(n_isl, dtype=int)
    confirm = min(st.hop_confirm, n_isl)
    log101 = np.log(1.01)
    rounds = 0
    for rounds in range(1, st.hop_rounds + 1):
        kids = np.repeat(cu, k, axis=0)
        pick = np.argsort(rng.uniform(size=kids.shape), axis=1)[:, :n_pert]
        rows = np.arange(len(kids))[:, None]
        jump = (rng.uniform(size=len(kids)) < 0.5)[:, None]
        kick = kids[rows, pick] + rng.normal(0.0, st.hop_sigma, size=pick.shape)
        kids[rows, pick] = np.where(jump, _u_of_s(rng.uniform(size=pick.shape)), kick)
        # two stages: a short polish of every child, the rest only for children that are by
        # then within a factor e of their parent's merit (most children fall back into a
        # worse basin and are dropped early)
        short = max(1, st.max_iter // 4)
        tr = runs(merit, kids, short)
        n_it += int(tr.n_iter.sum())
        go = np.flatnonzero((tr.merit < np.repeat(cf, k) + 1.0) & ~tr.converged)
        if go.size:
            tr2 = runs(merit, tr.u[go], st.max_iter - short)
            n_it += int(tr2.n_iter.sum())
            tr.u[go], tr.merit[go] = tr2.u, tr2.merit
        U_all.append(tr.u)
        F_all.append(tr.merit)
        O_all.append(np.full(len(kids), 2))
        f = tr.merit.reshape(n_c, k)
        j = np.argmin(np.where(np.isfinite(f), f, np.inf), axis=1)
        fb = f[np.arange(n_c), j]
        ub = tr.u.reshape(n_c, k, U)[np.arange(n_c), j]
        accept = np.isfinite(fb) & ((fb < cf) | (rng.uniform(size=n_c) < np.exp(np.minimum(-(fb - cf) / st.hop_temperature, 0.0))))
        cu[accept], cf[accept] = ub[accept], fb[accept]
        fin = np.where(np.isfinite(cf), cf, np.inf)
        fbf = np.where(np.isfinite(fb), fb, np.inf)
        for i, g in enumerate(islands):
            new = min(ibest[i], float(fbf[g].min()))
            istall[i] = 0 if ibest[i] - new > st.stall_tol else istall[i] + 1
            ibest[i] = new
            n_r = int(st.hop_replace * len(g))
            if n_r:   # go with the winners, within the island
                order = g[np.argsort(fin[g], kind="stable")]
                src = order[rng.integers(0, max(1, len(g) // 4), size=n_r)]
                cu[order[-n_r:]], cf[order[-n_r:]] = cu[src], cf[src]
        best = float(ibest.min())
        if rounds >= st.stall_rounds and np.sum(ibest <= best + log101) >= confirm:
            break
        for i, g in enumerate(islands):
            if istall[i] >= st.stall_rounds and ibest[i] > best + log101:
                # a stalled island away from the best basin: afresh, from new random starts
                tr = runs(merit, pm.random(rng, max(len(g), st.n_starts // n_isl)), st.max_iter)
                n_it += int(tr.n_iter.sum())
                U_all.append(tr.u)
                F_all.append(tr.merit)
                O_all.append(np.zeros(len(tr.u), dtype=int))
                el = _distinct_best(tr.merit, len(g))
                el = np.resize(el, len(g)) if el.size else np.zeros(len(g), dtype=int)
                cu[g], cf[g] = tr.u[el], tr.merit[el]
                ibest[i] = float(np.nanmin(np.where(np.isfinite(cf[g]), cf[g], np.inf)))
                istall[i] = 0
    # final polish of the best distinct end points (removes false convergence of short runs),
    # then an SLSQP polish with the bounds and the physical constraints held exactly
    Uc, Fc = np.vstack(U_all), np.concatenate(F_all)
    top = _distinct_best(Fc, st.polish_top)
    tr = runs(merit, Uc[top], st.polish_iter)
    n_it += int(tr.n_iter.sum())
    Uc[top], Fc[top] = tr.u, tr.merit
    top = _distinct_best(Fc, st.slsqp_top)
    if merit.constraints is not None and top.size:
        th_top, _ = pm(Uc[top])
        feasible = is_physical(pm.model, th_top, merit.constraints, pm.bounds)
    else:
        feasible = np.ones(top.size, dtype=bool)
    for i, ok, (u_new, f_new) in zip(top, feasible, runs.polish(merit, Uc[top])):
        # a feasible polish replaces an infeasible end point even if its merit is higher: the
        # penalised merit of a point just past a limit can be below every feasible merit
        if f_new < Fc[i] or (np.isfinite(f_new) and not ok):
            Uc[i], Fc[i] = u_new, f_new
    return SearchResult(Uc, Fc, np.concatenate(O_all), rounds, n_it)


def _slsqp_polish(merit: _Merit, u: np.ndarray, maxiter: int = 200) -> tuple[np.ndarray, float]:
    """SLSQP on s in [0, 1]^U (s = (1 + sin u)/2): the merit without penalties, the bounds as
    bounds and every physical constraint as an exact inequality (aimed a hair inside:
    c <= -1e-6). Returns (u, merit without penalties), or (u, inf) if the result breaks a
    constraint; the caller keeps it only if it improved."""
    from scipy.optimize import minimize

    pm = merit.pmap
    cons_obj = merit.constraints
    s0 = np.clip(_s_of_u(u[None])[0][0], 0.0, 1.0)

    def f_and_g(s):
        th, Js = pm.of_s(s[None])
        f, g, _ = merit._data_in_s(th, Js, (1, pm.U))
        return float(f[0]), g[0]

    cache = {}

    def fun(s):
        key = s.tobytes()
        if key not in cache:
            cache.clear()
            cache[key] = f_and_g(s)
        return cache[key]

    constraints = []
    if cons_obj is not None:
        def c_val(s):
            th, _ = pm.of_s(s[None])
            return -(cons_obj.violations(pm.model, th)[0] + 1e-6)

        def c_jac(s):
            th, Js = pm.of_s(s[None])
            _, dc = cons_obj.violations(pm.model, th, jac=True, all_jac=True)
            return -(dc @ Js)[0]

        constraints = [{"type": "ineq", "fun": c_val, "jac": c_jac}]
    try:
        with np.errstate(all="ignore"):
            res = minimize(lambda s: fun(s)[0], s0, jac=lambda s: fun(s)[1], method="SLSQP",
                           bounds=[(0.0, 1.0)] * pm.U, constraints=constraints,
                           options={"maxiter": maxiter, "ftol": 1e-14})
        s1 = np.clip(res.x, 0.0, 1.0)
    except (ValueError, np.linalg.LinAlgError):
        return u, np.inf
    u1 = _u_of_s(s1)[None]
    th1, _ = pm(u1)
    if not is_physical(pm.model, th1, cons_obj, pm.bounds)[0]:
        return u, np.inf
    f1 = fun(s1)[0]
    return u1[0], float(f1) if np.isfinite(f1) else np.inf


# ----------------------------------------------------------------- the converged fit
@dataclass
class ConvergedFit:
    """Outcome of :func:`fit_converged`.

    theta : refit parameters (SI), the best Eq 15 point over all runs.
    J : (3,) J1, J2, J3 of the refit (Eqs 12-14).
    J_star : (3,) ideal point, the best J_i over every end point of every run.
    theta_star : (3, P) the parameter vectors attaining J_star.
    criterion : Eq 15 of the refit with J_star.
    diagnostics : per objective ('J1', 'J2', 'J3', 'eq15'): n_starts (local LM runs: random
        starts, given starts and basin-hopping children), n_random_starts, n_feasible,
        n_within_1pct (feasible end points within 1 % of the best value), best, n_rounds,
        n_lm_iterations.
    constraints : the physical constraints the fit was held to (None: only the bounds).
    """

    model: LumpedModel
    theta: np.ndarray
    J: np.ndarray
    J_star: np.ndarray
    theta_star: np.ndarray
    criterion: float
    diagnostics: dict
    bounds: Bounds
    total_mass_kg: float
    settings: ConvergedSettings
    constraints: PhysicalConstraints | None = None
    endpoints: dict = field(default_factory=dict, repr=False)  # objective -> (theta (R, P), value (R,), feasible (R,))

    def parameters_frame(self) -> pd.DataFrame:
        return pd.DataFrame({"parameter": self.model.param_names, "value": self.theta})

    def summary(self) -> dict:
        """JSON-able summary (the shape of ``results/fit/fit_summary.json`` plus the diagnostics)."""
        names = self.model.param_names
        return {
            "method": "converged",
            "model": self.model.name,
            "J": dict(zip(["J1", "J2", "J3"], map(float, self.J))),
            "J_star": dict(zip(["J1", "J2", "J3"], map(float, self.J_star))),
            "criterion_eq15": float(self.criterion),
            "total_mass_kg": float(self.theta[self.model.mass_slice].sum()),
            "single_objective_optima": {f"J{i + 1}*": dict(zip(names, map(float, self.theta_star[i])))
                                        for i in range(3) if np.all(np.isfinite(self.theta_star[i]))},
            "convergence": {k: {kk: (float(vv) if isinstance(vv, (float, np.floating)) else int(vv))
                                for kk, vv in d.items()} for k, d in self.diagnostics.items()},
            "physical_constraints": None if self.constraints is None else {
                "max_static_deflection_m": self.constraints.max_static_deflection_m,
                "band_max_hz": self.constraints.band_max_hz,
                "min_damping_ratio_above_band": self.constraints.min_damping_ratio_above_band,
                "min_damping_ratio_in_band": self.constraints.min_damping_ratio_in_band,
                "penalty_weight": self.constraints.penalty_weight,
                "mass_ranges_kg": {k: list(v) for k, v in (self.constraints.mass_ranges_kg or {}).items()}},
            "settings": {k: getattr(self.settings, k) for k in self.settings.__dataclass_fields__},
        }


def _endpoints(merit: _Merit, res: SearchResult, constraints, bounds):
    theta, _ = merit.pmap(res.u)
    J = objectives(merit.pmap.model, theta, merit.res.data)
    feas = is_physical(merit.pmap.model, theta, constraints, bounds) & np.all(np.isfinite(J[:, [i for i, k in enumerate(RESPONSES) if k in merit.res.data.values]]), axis=1)
    return theta, J, feas


def fit_converged(model: LumpedModel, data: MeasuredData, bounds: Bounds, total_mass: float,
                  settings: ConvergedSettings | None = None,
                  constraints: PhysicalConstraints | None = None, workers: int = 1) -> ConvergedFit:
    """The paper's objectives (Eqs 12-16) minimised to convergence.

    1. For each J_i alone: a multistart of batched Levenberg-Marquardt runs on ln J_i (analytic
       Jacobian, bounds and the exact mass sum by construction, see :class:`ParamMap`), then
       parallel basin hopping, then a long polish of the best end points.
    2. The ideal point J_i* = the lowest J_i over every feasible end point of all three runs.
    3. Eq 15 with that J*, searched the same way, with the best end points of step 1 added as
       starts; the refit is its best feasible end point. If an Eq 15 end point has a J_i below
       J_i*, J* is lowered and step 3 repeated (at most twice).

    ``constraints`` (optional) holds every end point to :class:`PhysicalConstraints` (mass
    ranges as bounds, the others as exact-zero-when-feasible penalty residuals; only end points
    meeting every constraint exactly count). Reproducible for a given ``settings.seed``.

    ``workers``: processes that share the chunks of every batch of local runs
    (``settings.lm_chunks``); the result is the same for any number of workers.
    """
    st = settings or ConvergedSettings()
    workers = max(1, min(int(workers), st.lm_chunks))
    pool = _worker_pool(workers)
    try:
        return _fit_converged(model, data, bounds, total_mass, st, constraints, _LocalRuns(st.lm_chunks, pool, workers))
    finally:
        if pool is not None:
            pool.shutdown()


def _fit_converged(model, data, bounds, total_mass, st, constraints, runs):
    if constraints is not None:
        bounds = constraints.apply_to_bounds(model, bounds)
    pm = ParamMap(model, bounds, total_mass)
    res_abs = _Residuals(model, data, "abs")
    streams = [np.random.default_rng(s) for s in np.random.SeedSequence(st.seed).spawn(6)]
    diag: dict[str, dict] = {}
    ends: dict[str, tuple] = {}
    seeds_u = []
    allJ, allT, allF = [], [], []
    for i, key in enumerate(RESPONSES):
        if key not in data.values:
            continue
        mer = _Merit(pm, res_abs, f"J{i + 1}", constraints=constraints)
        sr = _search(mer, streams[i], st, runs=runs)
        th, J, feas = _endpoints(mer, sr, constraints, bounds)
        val = np.where(feas, J[:, i], np.inf)
        best = float(np.min(val))
        diag[f"J{i + 1}"] = {"n_starts": len(val), "n_random_starts": int(np.sum(sr.origin == 0)),
                             "n_feasible": int(feas.sum()), "n_within_1pct": int(np.sum(val <= 1.01 * best)),
                             "best": best, "n_rounds": sr.n_rounds, "n_lm_iterations": sr.n_lm_iterations}
        ends[f"J{i + 1}"] = (th, J[:, i], feas)
        seeds_u.append(sr.u[_distinct_best(np.where(feas, sr.merit, np.inf), st.n_eq15_seeds)])
        allJ.append(J), allT.append(th), allF.append(feas)
    if not seeds_u:
        raise ValueError(f"{data.name or 'data'}: no response to fit")
    Jall, Tall, Fall = np.vstack(allJ), np.vstack(allT), np.concatenate(allF)

    def ideal(Jm, Tm, Fm):
        Js = np.full(3, np.nan)
        Ts = np.full((3, pm.P), np.nan)
        for i, key in enumerate(RESPONSES):
            if key in data.values:
                v = np.where(Fm, Jm[:, i], np.inf)
                j = int(np.argmin(v))
                Js[i], Ts[i] = v[j], Tm[j]
        return Js, Ts

    J_star, theta_star = ideal(Jall, Tall, Fall)
    extra = np.vstack(seeds_u)
    for attempt in range(3):
        mer = _Merit(pm, res_abs, "eq15", J_star=J_star, constraints=constraints)
        sr = _search(mer, streams[3 + attempt], st, extra_u=extra, runs=runs)
        th, J, feas = _endpoints(mer, sr, constraints, bounds)
        crit = np.where(feas, global_criterion(J, J_star), np.inf)
        Jall, Tall, Fall = np.vstack([Jall, J]), np.vstack([Tall, th]), np.concatenate([Fall, feas])
        J_new, T_new = ideal(Jall, Tall, Fall)
        if np.all((J_new >= J_star * (1 - 1e-9)) | ~np.isfinite(J_star)):
            break
        J_star, theta_star = J_new, T_new
        extra = sr.u[_distinct_best(np.where(feas, sr.merit, np.inf), st.n_eq15_seeds)]
    j = int(np.argmin(crit))
    best = float(crit[j])
    diag["eq15"] = {"n_starts": len(crit), "n_random_starts": int(np.sum(sr.origin == 0)),
                    "n_feasible": int(feas.sum()), "n_within_1pct": int(np.sum(crit <= 1.01 * best)),
                    "best": best, "n_rounds": sr.n_rounds, "n_lm_iterations": sr.n_lm_iterations,
                    "ideal_point_updates": attempt}
    ends["eq15"] = (th, crit, feas)
    theta = th[j]
    return ConvergedFit(model, theta, J[j], J_star, theta_star, best, diag, bounds, float(total_mass), st,
                        constraints, ends)


# ================================================================= ensemble (issue 9, item 3)
@dataclass(frozen=True)
class EnsembleSettings:
    """Settings of :func:`ensemble` (config ``fit.ensemble``).

    n_walkers : emcee walkers (>= 2 x the 19 free parameters).
    n_burn : steps discarded as burn-in.
    n_steps : steps kept per walker after burn-in.
    thin : keep every ``thin``-th step.
    seed : seed of the sampler and of the walkers' initial scatter.
    responses : measured responses in the likelihood (log residuals, one noise level each).
    n_prior : prior draws for the prior widths of :meth:`Ensemble.identifiable`.
    map_iter : LM iterations of the search for the posterior mode the walkers start from.
    """

    n_walkers: int = 48
    n_burn: int = 2000
    n_steps: int = 3000
    thin: int = 10
    seed: int = 1
    responses: tuple = ("stht", "apm")
    n_prior: int = 2000
    map_iter: int = 400

    @classmethod
    def from_config(cls, cfg: dict | None, where: str = "fit.ensemble") -> "EnsembleSettings":
        cfg = dict(cfg or {})
        known = set(cls.__dataclass_fields__)
        bad = sorted(set(cfg) - known)
        if bad:
            raise ValueError(f"{where}: unknown key(s) {bad}; known: {sorted(known)}")
        out = {}
        for k, v in cfg.items():
            if k == "responses":
                if not (isinstance(v, (list, tuple)) and v and all(x in RESPONSES for x in v)):
                    raise ValueError(f"{where}.responses: expected a non-empty list of {list(RESPONSES)}, got {v!r}")
                out[k] = tuple(v)
            else:
                try:
                    out[k] = int(v)
                except (TypeError, ValueError):
                    raise ValueError(f"{where}.{k}: expected an integer, got {v!r}") from None
                if out[k] < (0 if k == "seed" else 1):
                    raise ValueError(f"{where}.{k}: must be {'>= 0' if k == 'seed' else 'positive'}, got {v!r}")
        return cls(**out)


#: rounds of draws for the walkers' initial ball (:func:`ensemble`): it gives up after the first
#: number of rounds if no draw at all was inside the prior, and after the second in any case (a
#: posterior mode on the edge of the rules can accept ~0.2 % of the draws: ~130 rounds)
ENSEMBLE_START_ROUNDS = (100, 20000)


class _Posterior:
    """Log posterior on x = (the n-1 free masses in kg, ln k, ln c) -- the mass with the widest
    range is eliminated by the exact sum, not m_n: uniform prior within the bounds
    (log-uniform for k and c; uniform on the mass-sum plane) and the physical constraints; the
    likelihood of log residuals with one unknown noise level per response, marginalised under a
    Jeffreys prior: ln L = -sum_j (n_j / 2) ln sum_f ln(model_jf / data_jf)^2."""

    def __init__(self, model, data, bounds, total_mass, constraints, responses, method="auto"):
        self.model, self.data, self.bounds, self.total = model, data, bounds, float(total_mass)
        self.constraints = constraints
        self.keys = [k for k in responses if k in data.values]
        if not self.keys:
            raise ValueError(f"ensemble responses {responses} not in the data ({list(data.values)})")
        self.method = method     # the likelihood by the compiled kernel ('auto') or numpy ('numpy')
        self._res = _Residuals(model, data, "log", keys=self.keys)
        self.n = n = model.n_dof
        # the mass with the widest range is the one eliminated by the sum (best acceptance)
        self.j = int(np.argmax(bounds.upper[:n] - bounds.lower[:n]))
        self.free = np.array([i for i in range(n) if i != self.j], dtype=int)
        self.x_lo = np.concatenate([bounds.lower[self.free], np.log(bounds.lower[n:])])
        self.x_hi = np.concatenate([bounds.upper[self.free], np.log(bounds.upper[n:])])

    def theta(self, x: np.ndarray) -> np.ndarray:
        x = np.atleast_2d(x)
        n = self.n
        th = np.empty((x.shape[0], n + x.shape[1] - (n - 1)))
        th[:, self.free] = x[:, : n - 1]
        th[:, self.j] = self.total - x[:, : n - 1].sum(axis=1)
        th[:, n:] = np.exp(x[:, n - 1:])
        return th

    def x(self, theta: np.ndarray) -> np.ndarray:
        theta = np.atleast_2d(theta)
        return np.hstack([theta[:, self.free], np.log(theta[:, self.n:])])

    def in_prior(self, x: np.ndarray) -> np.ndarray:
        x = np.atleast_2d(x)
        th = self.theta(x)
        ok = np.all((x >= self.x_lo) & (x <= self.x_hi), axis=1)
        ok &= (th[:, self.j] >= self.bounds.lower[self.j]) & (th[:, self.j] <= self.bounds.upper[self.j])
        if self.constraints is not None and ok.any():
            idx = np.flatnonzero(ok)
            ok[idx] = is_physical(self.model, th[idx], self.constraints)
        return ok

    def log_like(self, theta: np.ndarray) -> np.ndarray:
        F = self.data.freq_hz.size
        J = self._res.values(theta, method=self.method)
        out = np.zeros(np.atleast_2d(theta).shape[0])
        for i in sorted(J):
            out -= 0.5 * F * np.log(J[i])
        return out

    def __call__(self, x: np.ndarray) -> np.ndarray:
        x = np.atleast_2d(x)
        lp = np.full(x.shape[0], -np.inf)
        ok = self.in_prior(x)
        if ok.any():
            lp[ok] = self.log_like(self.theta(x[ok]))
        return lp

    def sample_prior(self, rng: np.random.Generator, n: int, max_tries: int = 200) -> np.ndarray:
        """``n`` prior draws (rejection from the box; the physical constraints are part of the prior)."""
        out = []
        got = 0
        for _ in range(max_tries):
            x = rng.uniform(self.x_lo, self.x_hi, size=(max(4 * n, 1000), self.x_lo.size))
            ok = self.in_prior(x)
            out.append(x[ok])
            got += int(ok.sum())
            if got >= n:
                break
        x = np.vstack(out)[:n]
        if len(x) < n:
            raise RuntimeError(f"prior sampling: only {len(x)} of {n} draws met the bounds and constraints "
                               f"(acceptance {got / (max_tries * max(4 * n, 1000)):.2g})")
        return x


def body_summary(model: LumpedModel, theta: np.ndarray, g: float = G_STANDARD) -> pd.DataFrame:
    """Combinations of the parameters that the data can pin better than the parameters, per body.

    Columns (one row per parameter vector): for each oscillatory mode r (sorted by frequency)
    ``f{r}_hz`` (undamped natural frequency |lambda|/2 pi) and ``zeta{r}``; for each undamped
    normal mode of (K, M) ``fu{r}_hz`` and ``meff{r}_kg`` (effective modal mass for seat motion,
    (phi^T M 1)^2 / phi^T M phi; they add up to the total mass); ``static_stiffness_n_per_m``
    (total weight over the mass-weighted static sag, the stiffness of the one-mass body with
    the same sag); ``seat_stiffness_n_per_m`` and ``seat_damping_n_s_per_m`` (sums over the
    links to the seat); ``max_static_deflection_m``.
    """
    from .frf import eigen

    theta = np.atleast_2d(theta)
    N = theta.shape[0]
    n = model.n_dof
    e = eigen(model, theta)
    osc = e.lam.imag > 1e-9 * np.abs(e.lam)
    cols = {}
    for p in range(N):
        lp = e.lam[p, osc[p]]
        for r, lam in enumerate(lp[:n]):
            cols.setdefault(f"f{r + 1}_hz", np.full(N, np.nan))[p] = abs(lam) / (2 * np.pi)
            cols.setdefault(f"zeta{r + 1}", np.full(N, np.nan))[p] = -lam.real / abs(lam)
    M, C, K, _, _ = model.matrices(theta)
    m = np.einsum("nii->ni", M)
    # undamped normal modes: K phi = w^2 M phi -> symmetric form with M^-1/2
    sq = 1.0 / np.sqrt(m)
    Ks = K * sq[:, :, None] * sq[:, None, :]
    w2, V = np.linalg.eigh(Ks)
    phi = V * sq[:, :, None]                           # M-orthonormal mode shapes (columns)
    part = np.einsum("ni,nir->nr", m, phi)             # phi^T M 1
    for r in range(n):
        cols[f"fu{r + 1}_hz"] = np.sqrt(np.maximum(w2[:, r], 0)) / (2 * np.pi)
        cols[f"meff{r + 1}_kg"] = part[:, r] ** 2
    z, ext = model.static_deflection(theta, g)
    Mt = m.sum(axis=1)
    cols["static_stiffness_n_per_m"] = Mt * g / (np.sum(m * np.abs(z), axis=1) / Mt)
    _, sgn = model.incidence()
    seat = sgn != 0
    cols["seat_stiffness_n_per_m"] = theta[:, model.k_slice][:, seat].sum(axis=1)
    cols["seat_damping_n_s_per_m"] = theta[:, model.c_slice][:, seat].sum(axis=1)
    cols["max_static_deflection_m"] = np.abs(ext).max(axis=1)
    return pd.DataFrame(cols)


@dataclass
class Ensemble:
    """Parameter sets that fit the data about equally well: draws from the posterior.

    draws : (D, P) parameter vectors, SI, in ``model.param_names`` order.
    log_prob : (D,) log posterior (up to a constant) of each draw.
    prior_draws : (Q, P) draws from the prior (for prior widths).
    diagnostics : acceptance fraction, autocorrelation times, effective sample size, the MAP.
    """

    model: LumpedModel
    draws: np.ndarray
    log_prob: np.ndarray
    prior_draws: np.ndarray
    diagnostics: dict
    settings: EnsembleSettings

    @property
    def param_names(self) -> list[str]:
        return self.model.param_names

    def intervals(self, q=(0.025, 0.5, 0.975)) -> pd.DataFrame:
        """Per parameter: quantiles ``q`` of the draws (columns ``q025`` ...), unit, prior range."""
        qs = np.quantile(self.draws, q, axis=0)
        df = pd.DataFrame({"parameter": self.param_names, "unit": self.model.param_units})
        for qi, row in zip(q, qs):
            df[f"q{int(round(qi * 1000)):03d}"] = row
        df["prior_min"] = self.prior_draws.min(axis=0)
        df["prior_max"] = self.prior_draws.max(axis=0)
        return df

    def derived(self, which: str = "posterior") -> pd.DataFrame:
        return body_summary(self.model, self.draws if which == "posterior" else self.prior_draws)

    def identifiable(self, contraction: float = 0.5) -> pd.DataFrame:
        """Which parameters and combinations the data pin: posterior 95 % width vs prior 95 % width.

        Widths are of ln(value) (every quantity here is positive), 2.5-97.5 %. ``ratio`` =
        posterior / prior width; ``pinned`` = ratio <= 1 - ``contraction`` (by default: the data
        halve the prior range at least). Rows: the parameters, then :func:`body_summary`.
        """
        post = pd.concat([pd.DataFrame(self.draws, columns=self.param_names), self.derived("posterior")], axis=1)
        prior = pd.concat([pd.DataFrame(self.prior_draws, columns=self.param_names), self.derived("prior")], axis=1)
        rows = []
        for col in post.columns:
            a = post[col].to_numpy(float)
            b = prior[col].to_numpy(float) if col in prior else np.full(1, np.nan)
            a, b = a[np.isfinite(a) & (a > 0)], b[np.isfinite(b) & (b > 0)]
            if a.size < 10:
                continue
            qa = np.quantile(a, [0.025, 0.5, 0.975])
            wa = np.log(qa[2] / qa[0])
            wb = np.log(np.quantile(b, 0.975) / np.quantile(b, 0.025)) if b.size >= 10 else np.nan
            kind = "parameter" if col in self.param_names else "combination"
            rows.append({"quantity": col, "kind": kind, "q025": qa[0], "q500": qa[1], "q975": qa[2],
                         "posterior_width_ln": wa, "prior_width_ln": wb, "ratio": wa / wb if wb > 0 else np.nan,
                         "n_posterior": int(a.size), "n_prior": int(b.size)})
        df = pd.DataFrame(rows)
        df["pinned"] = df["ratio"] <= 1 - contraction
        return df

    def bands(self, freq_hz: np.ndarray, q=(0.025, 0.5, 0.975), segments: bool = False,
              max_draws: int | None = None) -> pd.DataFrame:
        """Quantiles over the ensemble of |STHT|, |DPMI| (N s/m), |APM| (kg) at ``freq_hz``
        (and, with ``segments``, of every mass's |transmissibility|): columns
        ``stht_q025``, ``stht_q500``, ... ``T_<mass>_q025``, ..."""
        f = np.atleast_1d(np.asarray(freq_hz, dtype=float))
        th = self.draws if max_draws is None else self.draws[:: max(1, len(self.draws) // max_draws)]
        out = {"frequency_hz": f}
        chunks = [body_frf(self.model, th[i:i + 200], f) for i in range(0, len(th), 200)]
        series = {"stht": np.vstack([c.stht for c in chunks]), "dpmi_n_s_per_m": np.vstack([c.dpmi for c in chunks]),
                  "apm_kg": np.vstack([c.apm for c in chunks])}
        if segments:
            T = np.vstack([np.abs(c.transmissibility) for c in chunks])
            for i, name in enumerate(self.model.mass_names):
                series[f"T_{name}"] = T[..., i]
        for key, v in series.items():
            for qi, row in zip(q, np.quantile(v, q, axis=0)):
                out[f"{key}_q{int(round(qi * 1000)):03d}"] = row
        return pd.DataFrame(out)

    def to_csv(self, path) -> None:
        """One row per draw, columns = parameter names (SI), readable by :func:`read_ensemble_csv`."""
        pd.DataFrame(self.draws, columns=self.param_names).to_csv(path, index=False, float_format="%.10g")


def read_ensemble_csv(model: LumpedModel, path) -> np.ndarray:
    """The draws (D, P) of an ensemble CSV written by :meth:`Ensemble.to_csv`."""
    from .io import DataError

    df = pd.read_csv(path)
    missing = [n for n in model.param_names if n not in df.columns]
    if missing:
        raise DataError(f"{path}: ensemble CSV lacks parameter columns {missing}")
    th = df[model.param_names].to_numpy(float)
    if not np.all(np.isfinite(th)) or np.any(th <= 0):
        raise DataError(f"{path}: every parameter value must be positive and finite")
    return th


#: penalty weight of the ensemble's MAP search (see :func:`ensemble`)
MAP_PENALTY_WEIGHT = 1e3


def ensemble(model: LumpedModel, data: MeasuredData, bounds: Bounds, total_mass: float,
             start: np.ndarray, settings: EnsembleSettings | None = None,
             constraints: PhysicalConstraints | None = None) -> Ensemble:
    """Posterior draws of the body parameters by emcee (affine-invariant ensemble sampler).

    Prior: uniform within ``bounds`` (log-uniform for k and c, uniform on the plane
    sum(m) = ``total_mass``) and, if given, the physical constraints. Likelihood: see
    :class:`_Posterior` -- log residuals of ``settings.responses`` (default STHT and APM: DPMI is
    APM times 2 pi f at and above 2 Hz in the data, the same measurement, and below 2 Hz the two
    disagree by up to 32 %, which no body can produce), each with its own noise level
    marginalised. The walkers start in a small ball around the posterior mode, found by LM from
    ``start`` (e.g. the refit); an ensemble therefore describes the basin of ``start``.
    """
    import emcee

    st = settings or EnsembleSettings()
    if constraints is not None:
        bounds = constraints.apply_to_bounds(model, bounds)
    post = _Posterior(model, data, bounds, total_mass, constraints, st.responses)
    rng = np.random.default_rng(st.seed)
    # posterior mode (MAP) by LM on the same log likelihood, from the start and a few neighbours
    pm = ParamMap(model, bounds, total_mass)
    # the MAP search starts at a feasible body and must stay feasible: it keeps a stiff penalty
    # (the log likelihood is nf/2 ln J per response, far steeper than the ln J_i of the search,
    # against which fit.physical.penalty_weight is set)
    stiff = None if constraints is None else replace(constraints, penalty_weight=max(constraints.penalty_weight,
                                                                                      MAP_PENALTY_WEIGHT))
    mer = _Merit(pm, _Residuals(model, data, "log", keys=st.responses), "loglik", constraints=stiff)
    u0 = pm.to_u(np.clip(np.atleast_2d(start), bounds.lower, bounds.upper))
    u0 = np.vstack([u0, u0[:1] + rng.normal(0, 0.05, size=(15, pm.U))])
    tr = lm_batched(mer, u0, max_iter=st.map_iter)
    th0, _ = pm(tr.u)
    ok = is_physical(model, th0, constraints, bounds)
    if not ok.any():
        raise RuntimeError("ensemble: no feasible posterior mode found from the start")
    lpk = np.where(ok, post.log_like(th0), -np.inf)
    x_map = post.x(th0[int(np.argmax(lpk))])[0]
    lp_map = float(lpk.max())
    ndim = x_map.size
    if st.n_walkers < 2 * ndim:
        raise ValueError(f"fit.ensemble.n_walkers: need at least {2 * ndim} walkers for {ndim} free parameters")
    # initial ball: small relative scatter, kept inside the prior
    span = post.x_hi - post.x_lo
    p0 = []
    n_rounds = 0
    while len(p0) < st.n_walkers:
        if n_rounds >= ENSEMBLE_START_ROUNDS[1] or (n_rounds >= ENSEMBLE_START_ROUNDS[0] and not p0):
            raise RuntimeError(f"ensemble: only {len(p0)} of {st.n_walkers} walkers could be started inside the "
                               f"prior and the physical rules near the posterior mode ({n_rounds} x "
                               f"{4 * st.n_walkers} draws, scatter 1e-3 of each range)")
        cand = x_map + rng.normal(0, 1e-3, size=(4 * st.n_walkers, ndim)) * span
        p0.extend(cand[post.in_prior(cand)])
        n_rounds += 1
    p0 = np.array(p0[: st.n_walkers])
    sampler = emcee.EnsembleSampler(st.n_walkers, ndim, post, vectorize=True)
    sampler.random_state = np.random.RandomState(st.seed).get_state()
    sampler.run_mcmc(p0, st.n_burn + st.n_steps, progress=False)
    chain = sampler.get_chain(discard=st.n_burn, thin=st.thin, flat=True)
    lp = sampler.get_log_prob(discard=st.n_burn, thin=st.thin, flat=True)
    try:
        tau = sampler.get_autocorr_time(discard=st.n_burn, quiet=True)
    except Exception:  # noqa: BLE001 - emcee raises on too-short chains; quiet=True returns estimates
        tau = np.full(ndim, np.nan)
    prior = post.theta(post.sample_prior(rng, st.n_prior))
    tmax = float(np.max(tau)) if np.all(np.isfinite(tau)) else float("nan")
    diag = {"acceptance_fraction": float(np.mean(sampler.acceptance_fraction)),
            "autocorr_time_max_steps": tmax,
            "n_effective": st.n_walkers * st.n_steps / tmax,
            "n_steps_over_tau": st.n_steps / tmax,
            "log_like_map": lp_map,
            "log_like_median_draw": float(np.median(lp)),
            "responses": list(st.responses),
            "theta_map": dict(zip(model.param_names, map(float, post.theta(x_map)[0])))}
    return Ensemble(model, post.theta(chain), lp, prior, diag, st)
