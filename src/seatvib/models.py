"""Lumped-parameter body models as data.

A model is a set of point masses moving vertically and linear spring-damper links, each
between two masses or between a mass and the moving seat platform (``"seat"``, displacement
z0). It is read from YAML (``resources/models/*.yaml``); the matrices of

    M z'' + C z' + K z = b_c z0' + b_k z0

are assembled from the links. ``K`` and ``C`` contain the seat links on their diagonals and
``b_k``/``b_c`` are the seat-link stiffness/damping per mass.

A *parameter vector* theta holds, in order, the masses (kg), the link stiffnesses (N/m) and
the link dampings (N s/m): ``model.param_names`` gives that order. Every routine accepts a
single vector ``(P,)`` or a population ``(N, P)``; matrices come back with a leading
population axis.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from .io import positive_number

SEAT = "seat"
_PARAM_UNITS = {"m": "kg", "k": "N/m", "c": "N s/m"}


class ModelError(ValueError):
    """A model file is malformed; the message names the file and the key."""


@dataclass(frozen=True)
class Parameter:
    """One model parameter with its SI unit and provenance."""

    name: str
    kind: str  # "m", "k" or "c"
    value: float
    unit: str
    source: str
    label: str = ""


@dataclass(frozen=True)
class LumpedModel:
    """A linear lumped-parameter model of a seated body.

    Attributes
    ----------
    name : model identifier.
    mass_names : names of the n masses (DoF order).
    mass_labels : anatomical labels of the masses.
    links : tuple of (i, j) with mass indices, ``-1`` meaning the seat platform.
    params : tuple of :class:`Parameter` in vector order (masses, stiffnesses, dampings).
    stht_output : index of the mass whose transmissibility is the seat-to-head transmissibility.
    total_mass_kg : the body mass the model is meant to carry (used as the GA's mass constraint).
    """

    name: str
    mass_names: tuple[str, ...]
    mass_labels: tuple[str, ...]
    links: tuple[tuple[int, int], ...]
    params: tuple[Parameter, ...]
    stht_output: int
    total_mass_kg: float
    description: str = ""
    source: str = ""
    path: str = ""
    _cache: dict = field(default_factory=dict, compare=False, repr=False)

    # ----------------------------------------------------------------- layout
    @property
    def n_dof(self) -> int:
        return len(self.mass_names)

    @property
    def n_links(self) -> int:
        return len(self.links)

    @property
    def param_names(self) -> list[str]:
        return [p.name for p in self.params]

    @property
    def param_units(self) -> list[str]:
        return [p.unit for p in self.params]

    @property
    def defaults(self) -> np.ndarray:
        """The parameter vector stored in the model file."""
        return np.array([p.value for p in self.params], dtype=float)

    @property
    def mass_slice(self) -> slice:
        return slice(0, self.n_dof)

    @property
    def k_slice(self) -> slice:
        return slice(self.n_dof, self.n_dof + self.n_links)

    @property
    def c_slice(self) -> slice:
        return slice(self.n_dof + self.n_links, self.n_dof + 2 * self.n_links)

    def index(self, name: str) -> int:
        """Position of parameter ``name`` in the parameter vector."""
        try:
            return self.param_names.index(name)
        except ValueError:
            raise KeyError(f"model {self.name!r} has no parameter {name!r}; it has {self.param_names}") from None

    def vector(self, values: dict[str, float]) -> np.ndarray:
        """Parameter vector from a ``{name: value}`` mapping (every parameter required)."""
        missing = [n for n in self.param_names if n not in values]
        if missing:
            raise KeyError(f"model {self.name!r}: parameters missing: {missing}")
        return np.array([float(values[n]) for n in self.param_names])

    # -------------------------------------------------------------- matrices
    def _incidence(self) -> tuple[np.ndarray, np.ndarray]:
        """Link incidence D (L x n) with relative displacement D z, and seat-link selector s (L,)."""
        if "D" not in self._cache:
            D = np.zeros((self.n_links, self.n_dof))
            s = np.zeros(self.n_links)
            for l, (i, j) in enumerate(self.links):
                for idx, sign in ((i, 1.0), (j, -1.0)):
                    if idx >= 0:
                        D[l, idx] = sign
                    else:
                        s[l] = 1.0
            self._cache["D"] = D
            self._cache["s"] = s
        return self._cache["D"], self._cache["s"]

    def split(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Split parameter vectors into masses (N, n), stiffnesses (N, L) and dampings (N, L)."""
        theta = np.atleast_2d(np.asarray(theta, dtype=float))
        if theta.shape[-1] != len(self.params):
            raise ValueError(f"model {self.name!r} takes {len(self.params)} parameters "
                             f"({self.param_names}); got {theta.shape[-1]}")
        return theta[:, self.mass_slice], theta[:, self.k_slice], theta[:, self.c_slice]

    def matrices(self, theta: np.ndarray, loss_factor: np.ndarray | float | None = None):
        """Assemble M, C, K (N, n, n) and b_k, b_c (N, n) for a population of parameter vectors.

        ``loss_factor`` (optional, per link or scalar) makes K complex, k -> k (1 + j eta),
        for hysteretic (structural) damping in frequency-domain use.
        """
        m, k, c = self.split(theta)
        if loss_factor is not None:
            k = k * (1.0 + 1j * np.asarray(loss_factor))
        D, s = self._incidence()
        M = m[:, :, None] * np.eye(self.n_dof)[None]
        # D^T diag(k) D for every population member
        K = np.einsum("li,nl,lj->nij", D, k, D)
        C = np.einsum("li,nl,lj->nij", D, c, D)
        # seat links: relative displacement z_i - z0 enters with +1 on mass i
        Bs = np.abs(D) * s[:, None]  # (L, n): 1 where a seat link touches mass i
        b_k = k @ Bs
        b_c = c @ Bs
        return M, C, K, b_k, b_c

    def incidence(self) -> tuple[np.ndarray, np.ndarray]:
        """Link incidence with the seat: ``D`` (L, n) and ``seat_sign`` (L,).

        The extension of link l (end i minus end j) for body displacements z and seat
        displacement z0 is ``D[l] @ z + seat_sign[l] * z0``; ``seat_sign`` is +1 when the seat is
        the link's first end, -1 when it is the second, 0 for a link between two masses.
        """
        if "seat_sign" not in self._cache:
            D, _ = self._incidence()
            sign = np.array([1.0 if i < 0 else (-1.0 if j < 0 else 0.0) for i, j in self.links])
            self._cache["seat_sign"] = sign
        return self._cache["D"], self._cache["seat_sign"]

    def static_deflection(self, theta: np.ndarray, g: float = 9.80665) -> tuple[np.ndarray, np.ndarray]:
        """Static sag of the body on a rigid seat under its own weight (gravity ``g``, m/s^2).

        Solves ``K z = -g m`` (z upward, seat fixed at z0 = 0) for every parameter vector and
        returns ``(z, extension)``: the mass displacements (N, n) in m (negative = down) and
        the link extensions ``D z`` (N, L) in m (the seat end at rest; negative = compressed
        for a link listed as [lower, upper]). ``|extension|`` is the static deflection of each
        link under the weight it carries; with a loop in the topology (the paper's k7) the
        load shares follow from the stiffnesses, which is why the full solve is used.
        """
        M, _, K, _, _ = self.matrices(theta)
        m = np.einsum("nii->ni", M)
        z = np.linalg.solve(K, (-g * m)[..., None])[..., 0]
        D, _ = self.incidence()
        return z, z @ D.T

    def total_mass(self, theta: np.ndarray) -> np.ndarray:
        m, _, _ = self.split(theta)
        return m.sum(axis=1)

    def with_values(self, theta: np.ndarray, source: str | None = None) -> "LumpedModel":
        """A copy of the model whose stored values are ``theta`` (sources replaced by ``source``;
        ``None`` keeps each parameter's own)."""
        theta = np.asarray(theta, dtype=float).ravel()
        params = tuple(Parameter(p.name, p.kind, float(v), p.unit, p.source if source is None else source, p.label)
                       for p, v in zip(self.params, theta))
        return LumpedModel(self.name, self.mass_names, self.mass_labels, self.links, params,
                           self.stht_output, self.total_mass_kg, self.description, self.source, self.path)

    def to_dict(self) -> dict:
        """The YAML-able description of this model (inverse of :func:`model_from_dict`)."""
        names = self.mass_names
        masses = [{"name": p.name, "label": p.label, "value": p.value, "unit": p.unit, "source": p.source}
                  for p in self.params[: self.n_dof]]
        links = []
        ks = self.params[self.k_slice]
        cs = self.params[self.c_slice]
        for (i, j), pk, pc in zip(self.links, ks, cs):
            links.append({"between": [SEAT if i < 0 else names[i], SEAT if j < 0 else names[j]],
                          "k": {"name": pk.name, "value": pk.value, "unit": pk.unit, "source": pk.source},
                          "c": {"name": pc.name, "value": pc.value, "unit": pc.unit, "source": pc.source}})
        return {"name": self.name, "description": self.description, "source": self.source,
                "stht_output": names[self.stht_output], "total_mass_kg": self.total_mass_kg,
                "masses": masses, "links": links}


def _require(d: dict, key: str, where: str, path: str):
    if not isinstance(d, dict) or key not in d:
        raise ModelError(f"{path}: {where}: missing key '{key}'")
    return d[key]


def _number(value, where: str, path: str) -> float:
    return positive_number(value, f"{path}: {where}", error=ModelError)


def model_from_dict(d: dict, path: str = "<dict>") -> LumpedModel:
    """Build and validate a :class:`LumpedModel` from its dictionary form."""
    name = str(_require(d, "name", "top level", path))
    masses = _require(d, "masses", "top level", path)
    links = _require(d, "links", "top level", path)
    if not isinstance(masses, list) or not masses:
        raise ModelError(f"{path}: 'masses' must be a non-empty list")
    if not isinstance(links, list) or not links:
        raise ModelError(f"{path}: 'links' must be a non-empty list")
    params: list[Parameter] = []
    mass_names: list[str] = []
    labels: list[str] = []
    for i, m in enumerate(masses):
        where = f"masses[{i}]"
        mname = str(_require(m, "name", where, path))
        if mname in mass_names or mname == SEAT:
            raise ModelError(f"{path}: {where}: duplicate or reserved mass name {mname!r}")
        value = _number(_require(m, "value", where, path), f"{where}.value", path)
        mass_names.append(mname)
        labels.append(str(m.get("label", mname)))
        params.append(Parameter(mname, "m", value, str(m.get("unit", "kg")), str(m.get("source", "")), labels[-1]))
    link_idx: list[tuple[int, int]] = []
    kparams, cparams = [], []
    seen = set(mass_names)
    for l, link in enumerate(links):
        where = f"links[{l}]"
        between = _require(link, "between", where, path)
        if not isinstance(between, list) or len(between) != 2:
            raise ModelError(f"{path}: {where}.between: expected [a, b], got {between!r}")
        idx = []
        for end in between:
            if end == SEAT:
                idx.append(-1)
            elif end in mass_names:
                idx.append(mass_names.index(end))
            else:
                raise ModelError(f"{path}: {where}.between: unknown mass {end!r} (known: {mass_names} and 'seat')")
        if idx[0] == idx[1]:
            raise ModelError(f"{path}: {where}.between: a link must join two different bodies")
        link_idx.append((idx[0], idx[1]))
        for kind, store in (("k", kparams), ("c", cparams)):
            spec = _require(link, kind, where, path)
            pname = str(_require(spec, "name", f"{where}.{kind}", path))
            if pname in seen:
                raise ModelError(f"{path}: {where}.{kind}.name: duplicate parameter name {pname!r}")
            seen.add(pname)
            value = _number(_require(spec, "value", f"{where}.{kind}", path), f"{where}.{kind}.value", path)
            store.append(Parameter(pname, kind, value, str(spec.get("unit", _PARAM_UNITS[kind])),
                                   str(spec.get("source", "")), pname))
    if not any(-1 in li for li in link_idx):
        raise ModelError(f"{path}: links: no link touches the seat, the model would not be driven")
    out = d.get("stht_output", mass_names[-1])
    if out not in mass_names:
        raise ModelError(f"{path}: stht_output: unknown mass {out!r} (known: {mass_names})")
    total = _number(d.get("total_mass_kg", sum(p.value for p in params)), "total_mass_kg", path)
    return LumpedModel(name=name, mass_names=tuple(mass_names), mass_labels=tuple(labels),
                       links=tuple(link_idx), params=tuple(params + kparams + cparams),
                       stht_output=mass_names.index(out), total_mass_kg=total,
                       description=str(d.get("description", "")).strip(), source=str(d.get("source", "")),
                       path=str(path))


def load_model(path: str | Path) -> LumpedModel:
    """Read a model YAML file (see ``resources/models/README.md`` for the format)."""
    path = Path(path)
    if not path.exists():
        raise ModelError(f"{path}: model file not found")
    try:
        d = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise ModelError(f"{path}: not valid YAML ({exc})") from exc
    return model_from_dict(d, str(path))


def model_with_params_csv(model: LumpedModel, csv_path: str | Path, source: str) -> LumpedModel:
    """Model with values from a ``parameter,value`` CSV (e.g. ``results/fit/refit_parameters.csv``)."""
    import pandas as pd

    df = pd.read_csv(csv_path, comment="#")
    for col in ("parameter", "value"):
        if col not in df.columns:
            raise ModelError(f"{csv_path}: missing column '{col}'")
    values = dict(zip(df["parameter"].astype(str), df["value"].astype(float)))
    try:
        theta = model.vector(values)
    except KeyError as exc:
        raise ModelError(f"{csv_path}: {exc.args[0]}") from None
    if not np.all(np.isfinite(theta)) or np.any(theta <= 0):
        raise ModelError(f"{csv_path}: column 'value' must be positive and finite for every parameter")
    return model.with_values(theta, source)
