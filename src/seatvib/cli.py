"""The ``seatvib`` command: ``seatvib VERB [options]``.

Verbs (one argparse parser with sub-parsers; every verb's options, file reading and writing live here,
the numerics are one call into the library each):

``comfort``          ISO 2631-1 evaluation of an acceleration record (:func:`seatvib.comfort.evaluate_record`)
``road classify``    ISO 8608 class and IRI of a measured profile (:mod:`seatvib.roads`)
``road generate``    an ISO 8608 road, as the workflow makes it (:func:`seatvib.roads.road_tracks`)
``fit``              the body model fitted to your own STHT / DPMI / APM data (:func:`seatvib.fit.fit_converged`;
                     ``--method ga``: the paper's GA, :func:`seatvib.fit.fit_paper`)
``ride``             road -> car -> seat -> body segments, with the comfort of the seat record
``discover``         find the effect a body model misses (:func:`seatvib.discovery.discover_file`)
``provenance``       provenance record of a workflow output (:func:`seatvib.workflow.provenance.cli_main`)
``sweep``            a workflow config sweeping roads x speeds x seeds (:func:`seatvib.workflow.sweep.cli_main`)

``discover``, ``provenance`` and ``sweep`` keep their own argument parsing in their modules; this module
adds the example to their ``--help``, checks the options that would otherwise crash deep inside the library,
and turns every bad-input error into one line.

Exit status: 0 ok; 1 a check that was asked for failed (``comfort --fail-above``, ``provenance --check``);
2 bad input or options (a message ``seatvib VERB: ...`` names the file, column or option; never a traceback).

Run-time resources (the default body model, the Sandero vehicle, the config schema) are package data under
``seatvib/data/`` and are found with :mod:`importlib.resources` (:func:`packaged`).
"""

from __future__ import annotations

import argparse
import importlib
import json
import math
import re
import sys
import threading
import warnings
from pathlib import Path

from . import __version__
from .io import packaged, positive_number

EXIT_OK, EXIT_CHECK_FAILED, EXIT_BAD_INPUT = 0, 1, 2
EXIT_STATUS_HELP = ("exit status: 0 ok; 1 a check you asked for failed; 2 bad input or options "
                    "(the message names the file, column or option)")

#: Package data (``seatvib/data/...``): the default body model and vehicle.
DEFAULT_MODEL = ("models", "paper_6dof.yaml")
DEFAULT_VEHICLE = ("vehicles", "sandero.yaml")


class CLIError(ValueError):
    """Bad input found by the command line; the message names the option, file or column."""


# ============================================================================ resources


# ============================================================================ argparse plumbing
class _Formatter(argparse.HelpFormatter):
    """Descriptions wrapped paragraph by paragraph; the epilog (examples, exit status) kept as written."""

    def _fill_text(self, text, width, indent):
        import textwrap

        if text.startswith(("example", "exit status")):
            return "".join(indent + line for line in text.splitlines(keepends=True))
        return "\n\n".join(textwrap.fill(par, width, initial_indent=indent, subsequent_indent=indent)
                            for par in text.split("\n\n"))


class _Parser(argparse.ArgumentParser):
    """argparse with ``seatvib VERB: message`` errors (exit 2) and examples kept as written."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", _Formatter)
        super().__init__(*args, **kwargs)

    def error(self, message):  # noqa: D102 - argparse API
        self.print_usage(sys.stderr)
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: {message}\n")


def _epilog(*examples: str, extra: str = "") -> str:
    lines = ["example:" if len(examples) == 1 else "examples:"] + [f"  {e}" for e in examples]
    if extra:
        lines += ["", extra]
    return "\n".join(lines + ["", EXIT_STATUS_HELP])


def _checked(text, what: str, **kw):
    """``text`` through :func:`seatvib.io.positive_number` (``kw``: allow_zero, integer), or an
    argparse error saying ``what`` was expected (argparse adds the option)."""
    try:
        return positive_number(text, None, **kw)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}") from None


def positive(unit: str, upper: float | None = None):
    """argparse type: a finite number > 0 (and <= ``upper``) in ``unit``."""
    what = f"a positive number in {unit}" + (f" up to {upper:g}" if upper is not None else "")

    def conv(text):
        x = _checked(text, what)
        if upper is not None and x > upper:
            raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}")
        return x

    return conv


def nonnegative(unit: str):
    """argparse type: a finite number >= 0 in ``unit``."""
    what = f"a number >= 0 in {unit}"

    def conv(text):
        return _checked(text, what, allow_zero=True)

    return conv


def integer(minimum: int):
    """argparse type: an integer >= ``minimum`` (>= 0)."""
    what = f"an integer >= {minimum}"

    def conv(text):
        n = _checked(text, what, allow_zero=True, integer=True)
        if n < minimum:
            raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}")
        return n

    return conv


_DURATION_UNITS = {"": 1.0, "s": 1.0, "min": 60.0, "h": 3600.0}


def duration(text: str) -> float:
    """argparse type: a duration ``14400``, ``14400s``, ``240min`` or ``4h`` -> seconds (> 0, <= 24 h)."""
    m = re.fullmatch(r"\s*([0-9.eE+-]+)\s*(s|min|h)?\s*", str(text))
    what = "a duration like 14400, 14400s, 240min or 4h (> 0, at most 24 h)"
    if not m:
        raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}")
    x = _checked(m.group(1), what) * _DURATION_UNITS[m.group(2) or ""]
    if not x <= 86400.0:
        raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}")
    return x


def _quiet(p: argparse.ArgumentParser) -> None:
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar and no notes on stderr")


# ============================================================================ progress
class _Progress:
    """The steps of a verb as a tqdm bar on stderr; off with ``--quiet`` and when stderr is not a terminal.

    While a step runs, a background ticker refreshes the bar so the elapsed time moves even inside one long
    library call (the GA fit).
    """

    def __init__(self, desc: str, steps: list[str], quiet: bool):
        self.enabled = not quiet and hasattr(sys.stderr, "isatty") and sys.stderr.isatty()
        self.steps = steps
        self.bar = None
        if self.enabled:
            from tqdm import tqdm

            self.bar = tqdm(total=len(steps), desc=desc, file=sys.stderr, leave=False, dynamic_ncols=True,
                            bar_format="{desc}: step {n_fmt}/{total_fmt}{postfix} [{elapsed}]")
        self._stop = threading.Event()
        self._thread = None

    def __enter__(self):
        if self.bar is not None:
            self._thread = threading.Thread(target=self._tick, daemon=True)
            self._thread.start()
        return self

    def _tick(self):
        while not self._stop.wait(0.5):
            self.bar.refresh()

    def step(self, name: str) -> None:
        if self.bar is None:
            return
        self.bar.n = self.steps.index(name) + 1 if name in self.steps else self.bar.n
        self.bar.set_postfix_str(name, refresh=True)

    def __exit__(self, *exc):
        self._stop.set()
        if self._thread is not None:
            self._thread.join()
        if self.bar is not None:
            self.bar.n = len(self.steps)
            self.bar.close()
        return False


def _note(args, text: str) -> None:
    if not getattr(args, "quiet", False):
        print(text, file=sys.stderr)


# ============================================================================ small readers
def _check_readable(path: str | Path, what: str) -> Path:
    p = Path(path)
    if not p.exists():
        raise CLIError(f"{p}: {what} not found")
    if not p.is_file():
        raise CLIError(f"{p}: {what} is not a file")
    try:
        with open(p, "rb") as fh:
            fh.read(1)
    except OSError as exc:
        raise CLIError(f"{p}: cannot read the {what} ({exc.strerror or exc})") from None
    return p


def _read_csv(path: Path, what: str):
    """A CSV (``#`` comments, UTF-8 with or without BOM) with stripped header names; duplicate names rejected."""
    import pandas as pd

    _check_readable(path, what)
    try:
        df = pd.read_csv(path, comment="#", skipinitialspace=True, encoding="utf-8-sig")
    except UnicodeDecodeError:
        raise CLIError(f"{path}: the {what} is not a UTF-8 text file") from None
    except Exception as exc:  # pandas raises several types
        raise CLIError(f"{path}: cannot parse the {what} as CSV ({str(exc).strip()})") from None
    names = [str(c).strip() for c in df.columns]
    mangled = [n for n in names if re.fullmatch(r"(.+)\.\d+", n) and re.sub(r"\.\d+$", "", n) in names]
    if mangled:
        base = sorted({re.sub(r"\.\d+$", "", n) for n in mangled})
        raise CLIError(f"{path}: duplicate column(s) {base}")
    df.columns = names
    return df


def _numeric_column(df, path: Path, col: str):
    import numpy as np
    import pandas as pd

    v = pd.to_numeric(df[col], errors="coerce").to_numpy(dtype=float)
    bad = np.flatnonzero(~np.isfinite(v))
    if bad.size:
        rows = (bad[:10] + 1).tolist()
        more = f" (and {bad.size - 10} more)" if bad.size > 10 else ""
        hint = ""
        if df[col].astype(str).str.contains(",").any():
            hint = "; a decimal comma? use a decimal point"
        raise CLIError(f"{path}: column '{col}' has missing or non-numeric values in data rows {rows}{more}{hint}")
    return v


#: Record columns per axis (ISO 2631-1 basicentric axes): accelerations in m/s^2, rotations in rad/s^2.
RECORD_COLUMNS = {"x": ("ax", "ax_m_s2"), "y": ("ay", "ay_m_s2"), "z": ("az", "az_m_s2"),
                  "rx": ("rx", "rx_rad_s2"), "ry": ("ry", "ry_rad_s2"), "rz": ("rz", "rz_rad_s2")}
TIME_COLUMN = "time_s"
#: Largest deviation of a sample time from uniform spacing accepted, as a fraction of the interval
#: (estimated: tolerates times printed with a few digits; anything more is a resampling job).
TIME_JITTER = 0.01


def read_record(path, fs_hz: float | None = None) -> tuple[dict, float, list[str]]:
    """Read an acceleration record CSV: ``time_s`` (s, uniform) or ``fs_hz``, and any of ``ax``, ``ay``, ``az``
    (m/s^2; also ``ax_m_s2`` ...) and, on the seat, ``rx``, ``ry``, ``rz`` (rad/s^2).

    Returns ``({axis: samples}, fs_hz, ignored column names)``. Raises :class:`CLIError` naming the file and
    the column (or ``--fs``).
    """
    import numpy as np

    path = Path(path)
    df = _read_csv(path, "record")
    lower = {c.lower(): c for c in df.columns}
    accel, used = {}, set()
    for axis, names in RECORD_COLUMNS.items():
        found = [lower[n] for n in names if n in lower]
        if len(found) > 1:
            raise CLIError(f"{path}: columns {found} both hold axis {axis}; keep one")
        if found:
            accel[axis] = _numeric_column(df, path, found[0])
            used.add(found[0])
    if not accel:
        raise CLIError(f"{path}: no acceleration column; expected any of ax, ay, az (m/s^2) and on the seat rx, ry, "
                       f"rz (rad/s^2) (columns present: {list(df.columns)})")
    n = len(df)
    if n < 2:
        raise CLIError(f"{path}: {n} data row(s); a record needs at least 2 samples")
    if TIME_COLUMN in lower:
        col = lower[TIME_COLUMN]
        used.add(col)
        if fs_hz is not None:
            raise CLIError(f"--fs: {path} has a '{col}' column; give the sampling rate by one of them, not both")
        t = _numeric_column(df, path, col)
        dt = np.diff(t)
        if np.any(dt <= 0):
            row = int(np.flatnonzero(dt <= 0)[0]) + 2
            raise CLIError(f"{path}: column '{col}' must be strictly increasing; it is not at data row {row}")
        step = (t[-1] - t[0]) / (n - 1)
        dev = np.abs(t - (t[0] + step * np.arange(n)))
        k = int(np.argmax(dev))
        if dev[k] > TIME_JITTER * step:
            raise CLIError(f"{path}: column '{col}' is not uniformly sampled: data row {k + 1} is {dev[k]:.3g} s "
                           f"({100 * dev[k] / step:.0f} % of the mean interval {step:.6g} s) off the uniform grid; "
                           "resample the record (ISO 2631-1 needs a uniform rate)")
        fs = 1.0 / step
    elif fs_hz is None:
        raise CLIError(f"{path}: no column '{TIME_COLUMN}'; add it (s) or give the sampling rate with --fs")
    else:
        fs = float(fs_hz)
    ignored = [c for c in df.columns if c not in used]
    return accel, fs, ignored


def _read_body(model, path):
    """The model with the values of a ``parameter,value`` CSV (every parameter of the model, no others)."""
    from .models import model_with_params_csv

    path = Path(path)
    df = _read_csv(path, "body parameter file")
    for col in ("parameter", "value"):
        if col not in df.columns:
            raise CLIError(f"{path}: missing column '{col}' (columns present: {list(df.columns)})")
    names = df["parameter"].astype(str).str.strip()
    dup = sorted(set(names[names.duplicated()]))
    if dup:
        raise CLIError(f"{path}: parameter(s) {dup} given more than once")
    unknown = sorted(set(names) - set(model.param_names))
    if unknown:
        raise CLIError(f"{path}: unknown parameter(s) {unknown} for model {model.name!r} (it has {model.param_names})")
    missing = [p for p in model.param_names if p not in set(names)]
    if missing:
        raise CLIError(f"{path}: parameter(s) {missing} of model {model.name!r} missing")
    _numeric_column(df, path, "value")
    return model_with_params_csv(model, path, f"{path.name}")


def _load_model(path: str | None):
    from .models import load_model

    p = Path(path) if path else packaged(*DEFAULT_MODEL)
    if path:
        _check_readable(p, "model file")
    return load_model(p), p


def _out_dir(path: str | Path) -> Path:
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise CLIError(f"--out {out}: exists and is not a directory")
    return out


def _fmt(x, digits: int = 3) -> str:
    try:
        xf = float(x)
    except (TypeError, ValueError):
        return str(x)
    if not math.isfinite(xf):
        return "n/a"
    return f"{xf:.{digits}g}"


def _write_json(path: Path, obj) -> None:
    from . import io

    def plain(o):
        if isinstance(o, dict):
            return {str(k): plain(v) for k, v in o.items()}
        if isinstance(o, (list, tuple)):
            return [plain(v) for v in o]
        if hasattr(o, "item") and not isinstance(o, (str, bytes)):
            o = o.item()
        if isinstance(o, float) and not math.isfinite(o):
            return None
        return o

    io.write_text(path, json.dumps(plain(obj), indent=2, sort_keys=True) + "\n")


# ============================================================================ comfort
def comfort_summary(table, name: str) -> str:
    """A readable summary of an :func:`seatvib.comfort.evaluate_record` table."""
    from . import comfort as c

    rows = table[table["axis"] != "combined"]
    comb = table[table["axis"] == "combined"].iloc[0]
    loc = str(comb["location"])
    lines = [f"{name}: ISO 2631-1 at the {loc}, {_fmt(comb['evaluated_s'], 4)} s evaluated"]
    grid = [["axis", "weighting", "a_w", "crest", "MTVV", "VDV", "k a_w", "comfort (Annex C)"]]
    extra = []
    for _, r in rows.iterrows():
        rot = r["axis"] in c.ROTATIONAL_AXES
        unit, vunit = ("rad/s²", "rad/s^1.75") if rot else ("m/s²", "m/s^1.75")
        if r["purpose"] == "motion sickness":
            expo = float(r["msdv_exposure_m_s15"])
            extra.append(f"  motion sickness ({r['axis']}, Wf): a_w {_fmt(r['aw_m_s2'])} m/s², MSDV "
                         f"{_fmt(r['msdv_m_s15'])} m/s^1.5" + (f", over the exposure {_fmt(expo)} m/s^1.5"
                                                               if math.isfinite(expo) else ""))
            continue
        aw = r["aw_rad_s2"] if rot else r["aw_m_s2"]
        mt = r["mtvv_rad_s2"] if rot else r["mtvv_m_s2"]
        vd = r["vdv_rad_s175"] if rot else r["vdv_m_s175"]
        grid.append([r["axis"], r["weighting"], f"{_fmt(aw)} {unit}", _fmt(r["crest_factor"]), f"{_fmt(mt)} {unit}",
                     f"{_fmt(vd)} {vunit}", f"{_fmt(r['comfort_value_m_s2'])} m/s²", str(r["comfort_reaction"])])
    widths = [max(len(row[i]) for row in grid) for i in range(len(grid[0]))]
    for row in grid:
        lines.append("  " + "  ".join(cell.ljust(w) for cell, w in zip(row, widths)).rstrip())
    lines += extra
    lines.append(f"  vibration total value a_v = {_fmt(comb['comfort_value_m_s2'])} m/s² -> {comb['comfort_reaction']}")
    not_ok = [r for _, r in rows.iterrows() if r["basic_method_sufficient"] is False
              or str(r["basic_method_sufficient"]) == "False"]
    if not_ok:
        why = []
        for r in not_ok:
            parts = [f"crest factor {_fmt(r['crest_factor'])} > {c.CREST_FACTOR_LIMIT:g}"] if r["crest_factor_exceeded"] else []
            if r["mtvv_ratio_exceeded"]:
                parts.append(f"MTVV/a_w {_fmt(r['mtvv_ratio'])} > {c.MTVV_RATIO_LIMIT:g}")
            if r["vdv_ratio_exceeded"]:
                parts.append(f"VDV/(a_w T^1/4) {_fmt(r['vdv_ratio'])} > {c.VDV_RATIO_LIMIT:g}")
            why.append(f"{r['axis']}: {', '.join(parts)}")
        lines.append("  the basic r.m.s. method is NOT sufficient (ISO 2631-1 6.3.3), use MTVV / VDV: " + "; ".join(why))
    else:
        lines.append("  the basic r.m.s. method is sufficient (crest factor, MTVV and VDV ratios within ISO 2631-1 6.3.3)")
    if loc == "seat" and str(comb["dominant_axis"]):
        expo = float(comb["exposure_s"])
        head = (f"  health: dominant axis {comb['dominant_axis']}, k a_w = {_fmt(comb['health_value_m_s2'])} m/s² "
                f"(k = 1.4 on x, y)")
        if math.isfinite(expo):
            lines.append(f"{head}; exposure {_fmt(expo / 3600, 3)} h -> {comb['health_zone']} (Annex B: "
                         f"{_fmt(comb['health_lower_m_s2'])} .. {_fmt(comb['health_upper_m_s2'])} m/s²)")
            a8 = float(comb["a8_m_s2"])
            state = ("above the LIMIT value" if comb["a8_limit_exceeded"] else
                     "above the action value" if comb["a8_action_exceeded"] else "below the action value")
            lines.append(f"  A(8) = {_fmt(a8)} m/s² (EU 2002/44/EC action {c.A8_ACTION_M_S2:g}, limit "
                         f"{c.A8_LIMIT_M_S2:g} m/s²): {state}; VDV over the exposure {_fmt(comb['vdv_exposure_m_s175'])} "
                         f"m/s^1.75 (action {c.VDV_ACTION_M_S175:g}, limit {c.VDV_LIMIT_M_S175:g})")
        else:
            lines.append(f"{head}; give --exposure for the health zone and A(8)")
    return "\n".join(lines)


def _third_octave_table(accel, fs, location, settle_s):
    """One-third-octave band r.m.s. per axis (long format), unweighted and weighted (the figure's right panels)."""
    import pandas as pd

    from . import comfort as c

    k0 = int(round(settle_s * fs))
    frames = []
    for axis, (w, _k) in c.COMFORT_FACTORS[location].items():
        if axis not in accel:
            continue
        sp = c.third_octave_spectrum(accel[axis][k0:], fs, weighting=w)
        sp.insert(0, "weighting", w)
        sp.insert(0, "axis", axis)
        sp["unit"] = "rad/s^2" if axis in c.ROTATIONAL_AXES else "m/s^2"
        frames.append(sp.rename(columns={"rms": "band_rms", "weighted_rms": "weighted_band_rms"}))
    return pd.concat(frames, ignore_index=True)


def _evaluate(accel, fs, location, exposure_s, motion_sickness, method, tau_s, settle_s, equation):
    """The numerics of ``seatvib comfort``: one call (swap here if the library's entry point changes)."""
    from . import comfort

    return comfort.evaluate_record(accel, fs_hz=fs, location=location, exposure_s=exposure_s,
                                   motion_sickness=motion_sickness, method=method, tau_s=tau_s, settle_s=settle_s,
                                   equation=equation)


def _comfort_outputs(out: Path, accel, fs, location, table, tau_s, settle_s, method, title) -> list[Path]:
    from . import io
    from .report.figures import records
    from .report.figures.style import close

    bands = _third_octave_table(accel, fs, location, settle_s)
    fig = records.record_figure(accel, fs_hz=fs, location=location, method=method, tau_s=tau_s, settle_s=settle_s,
                                title=title)
    paths = [out / "comfort.csv", out / "third_octave.csv", out / "comfort.png"]
    try:
        io.write_csv(paths[0], table)
        io.write_csv(paths[1], bands)
        io.save_figure(fig, paths[2])
    finally:
        close(fig)
    return paths


def cmd_comfort(a) -> int:
    from . import comfort as c

    accel, fs, ignored = read_record(a.record, a.fs)
    if a.location != "seat":
        rot = [ax for ax in accel if ax in c.ROTATIONAL_AXES]
        if rot:
            raise CLIError(f"{a.record}: column(s) for {rot} (rotations) are evaluated on the seat only; "
                           f"--location {a.location} takes ax, ay, az")
    if a.motion_sickness and "z" not in accel:
        raise CLIError(f"--motion-sickness: {a.record} has no az column (Wf applies to z)")
    if a.fail_above and (a.exposure is None or a.location != "seat"):
        raise CLIError("--fail-above: needs --exposure and --location seat (A(8) and the exposure VDV are seat values)")
    n = next(iter(accel.values())).size
    length = n / fs
    if a.settle >= length:
        raise CLIError(f"--settle {a.settle:g}: not shorter than the record ({a.record} lasts {length:g} s)")
    if a.settle + a.tau > length:
        raise CLIError(f"--settle {a.settle:g}: {a.record} lasts {length:g} s; after settling {length - a.settle:g} s "
                       f"remain, shorter than the MTVV window --tau {a.tau:g} s")
    if a.method == "iir" and fs < min(c.MIN_IIR_FS_BY_WEIGHTING[w] for w in ("Wk", "Wd")):
        raise CLIError(f"--method iir: needs a sampling rate >= {c.MIN_IIR_FS_HZ:g} Hz; {a.record} has {fs:g} Hz "
                       "(use --method fft)")
    if ignored:
        _note(a, f"seatvib comfort: note: ignoring column(s) {ignored} of {a.record}")
    out = _out_dir(a.out or f"{Path(a.record).stem}_comfort")
    with _Progress("seatvib comfort", ["weighting", "figure"], a.quiet) as bar:
        bar.step("weighting")
        table = _evaluate(accel, fs, a.location, a.exposure, a.motion_sickness, a.method, a.tau, a.settle, a.equation)
        bar.step("figure")
        paths = _comfort_outputs(out, accel, fs, a.location, table, a.tau, a.settle, a.method,
                                 f"{Path(a.record).name}: ISO 2631-1 weighted record at the {a.location}")
    print(comfort_summary(table, f"{a.record} ({fs:g} Hz)"))
    print("wrote " + ", ".join(str(p) for p in paths))
    if a.fail_above:
        comb = table[table["axis"] == "combined"].iloc[0]
        a8 = bool(comb[f"a8_{a.fail_above}_exceeded"])
        vdv = bool(comb[f"vdv_{a.fail_above}_exceeded"])
        if a8 or vdv:
            what = " and ".join(w for w, hit in (("A(8)", a8), ("the exposure VDV", vdv)) if hit)
            print(f"seatvib comfort: check failed: {what} above the EU 2002/44/EC {a.fail_above} value", file=sys.stderr)
            return EXIT_CHECK_FAILED
    return EXIT_OK


def _add_comfort(sub) -> None:
    p = sub.add_parser("comfort", help="ISO 2631-1 comfort, health and A(8) of an acceleration record",
                       description=(
                           "ISO 2631-1:1997 evaluation of a measured or simulated acceleration record: per axis the "
                           "frequency weighting (seat: Wk on z, Wd on x and y, We on rotations; backrest: Wc on x, Wd "
                           "on y and z; floor: Wk), a_w, crest factor, MTVV, VDV and the ratios of 6.3.3, the vibration "
                           "total value with the comfort factors (8.2) and the Annex C reaction; on the seat the health "
                           "factors (1.4 on x, y), the Annex B caution zone and the daily exposure A(8) against the EU "
                           "Directive 2002/44/EC action (0.5 m/s²) and limit (1.15 m/s²) values for --exposure.\n\n"
                           "RECORD.csv: a column time_s (s, uniform) or --fs, and any of ax, ay, az (m/s², also "
                           "ax_m_s2 ...); on the seat also rx, ry, rz (rad/s²). Writes DIR/comfort.csv (the table), "
                           "DIR/third_octave.csv and DIR/comfort.png (weighted history with the running r.m.s., "
                           "one-third-octave spectrum beside the weighting)."),
                       epilog=_epilog("seatvib comfort seatpad.csv --exposure 4h -o seatpad_comfort",
                                      "seatvib comfort backrest.csv --location backrest --fs 512",
                                      extra="exit 1 with --fail-above action|limit when A(8) or the exposure VDV is "
                                            "above that Directive value"))
    p.add_argument("record", metavar="RECORD.csv", help="acceleration record (see above)")
    p.add_argument("--fs", type=positive("Hz"), help="sampling rate, Hz, for a record without a time_s column")
    p.add_argument("--location", choices=("seat", "backrest", "floor"), default="seat",
                   help="where the record was measured (default seat)")
    p.add_argument("--exposure", type=duration, help="daily exposure: health zone, A(8), VDV of the exposure "
                                                     "(e.g. 4h, 240min, 14400)")
    p.add_argument("--motion-sickness", action="store_true", help="add the Wf evaluation of z (MSDV, Annex D)")
    p.add_argument("--settle", type=nonnegative("s"), default=0.0, help="initial time left out of the evaluation, s")
    p.add_argument("--tau", type=positive("s", 60.0), default=1.0, help="MTVV window, s (ISO 2631-1: 1 s)")
    p.add_argument("--method", choices=("fft", "iir"), default="fft",
                   help="weighting realisation: exact analogue response (fft, default) or causal IIR (fs >= 200 Hz)")
    p.add_argument("--equation", choices=("B.1", "B.2"), default="B.1", help="caution-zone time dependence (Annex B)")
    p.add_argument("--fail-above", choices=("action", "limit"),
                   help="exit 1 if A(8) or the exposure VDV exceeds this EU 2002/44/EC value (needs --exposure)")
    p.add_argument("-o", "--out", metavar="DIR", help="output directory (default RECORD_comfort)")
    _quiet(p)
    p.set_defaults(func=cmd_comfort, _parser=p)


# ============================================================================ road
def _classify(x, z, segment_m):
    """The numerics of ``seatvib road classify``: the ISO 8608 fits and the IRI (the same calls as
    :func:`seatvib.roads.measured_road_table`, so the workflow's measured-road table and this verb agree)."""
    from . import roads

    cls = roads.classify_profile(x, z)
    res = roads.iri(x, z, segment_m=segment_m)
    return cls, roads.iri_table(res), res


def cmd_road_classify(a) -> int:
    from . import io, roads
    from .report.figures import records
    from .report.figures.style import close

    path = _check_readable(a.profile, "profile")
    x, z = roads.read_profile(path)
    out = _out_dir(a.out or f"{path.stem}_road")
    try:
        with _Progress("seatvib road classify", ["fits", "IRI", "figure"], a.quiet) as bar:
            bar.step("fits")
            cls, seg, res = _classify(x, z, a.segment)
            bar.step("figure")
            fig = records.road_psd_figure(x, z, cls, title=None)
    except ValueError as exc:          # found after reading: name the file
        raise CLIError(f"{path}: {exc}") from None
    fits = roads.fit_table(cls)
    lo, hi = cls["gd_n0_spread_m3"]
    summary = {
        "file": path.name, "length_m": float(x[-1] - x[0]), "n_points": int(x.size), "dx_m": float(x[1] - x[0]),
        "iso_class": cls["iso_class"], "gd_n0_m3": cls["gd_n0_m3"], "waviness_fit": cls["waviness"],
        "classes": dict(zip(["band_w2", "band_free", "line_w2", "line_free"], fits["iso_class"].tolist())),
        "gd_n0_min_m3": lo, "gd_n0_max_m3": hi, "borderline": cls["borderline"],
        "nearest_limit_m3": cls["nearest_limit_m3"], "limit_ratio": cls["limit_ratio"],
        "n_range_used_cyc_per_m": [cls["n_min_used"], cls["n_max_used"]], "rms_m": cls["rms_m"],
        "segment_m": a.segment, "iri_overall_m_per_km": res.overall_m_per_km,
        "n_partial_segments": int(seg["partial_segment"].sum()),
    }
    paths = [out / "fits.csv", out / "iri.csv", out / "classification.json", out / "psd.png"]
    io.write_csv(paths[0], fits)
    io.write_csv(paths[1], seg)
    _write_json(paths[2], summary)
    io.save_figure(fig, paths[3])
    close(fig)
    print(_road_summary(path, x, cls, fits, seg, res, a.segment))
    print("wrote " + ", ".join(str(p) for p in paths))
    return EXIT_OK


def _road_summary(path, x, cls, fits, seg, res, segment_m) -> str:
    from . import roads

    r = cls
    lo, hi = r["gd_n0_spread_m3"]
    limits = {f"{a}/{b}": v for (a, (_, v)), b in zip(list(roads.ISO8608_CLASS_BOUNDS.items())[:-1], "BCDEFGH")}
    near = min(limits, key=lambda k: abs(math.log(limits[k] / r["nearest_limit_m3"])))
    pct = 100 * (r["limit_ratio"] - 1)
    rel = f"{abs(pct):.0f} % {'above' if pct >= 0 else 'below'} the {near} limit {r['nearest_limit_m3'] * 1e6:g}e-6 m³"
    lines = [f"{path}: {x[-1] - x[0]:.1f} m, {x.size} points, dx {x[1] - x[0]:g} m",
             f"ISO 8608 class {r['iso_class']} (band-averaged fit, w = 2: Gd(n0) = {r['gd_n0_m3'] * 1e6:.3g}e-6 m³, {rel})"]
    if r["borderline"]:
        lines.append(f"  BORDERLINE: the four fits give Gd(n0) = {lo * 1e6:.3g}e-6 .. {hi * 1e6:.3g}e-6 m³, across a "
                     f"class limit (classes {', '.join(sorted(set(fits['iso_class'])))})")
    else:
        lines.append(f"  not borderline: the four fits ({lo * 1e6:.3g}e-6 .. {hi * 1e6:.3g}e-6 m³) lie in one class")
    lines.append(f"  {'fit':6s} {'waviness':>14s} {'Gd(n0) (m³)':>12s}  class")
    for f in fits.itertuples(index=False):
        w = f"{f.waviness:g} (fixed)" if f.waviness_fixed else f"{f.waviness:.3f} (fitted)"
        lines.append(f"  {f.method:6s} {w:>14s} {f.gd_n0_m3:12.4g}  {f.iso_class}")
    lines.append(f"  over n = {r['n_min_used']:.3g} .. {r['n_max_used']:.3g} cycles/m; elevation r.m.s. "
                 f"{r['rms_m'] * 1e3:.3g} mm (grade removed)")
    lines.append(f"IRI per {segment_m:g} m segment (m/km):")
    for s in seg.itertuples(index=False):
        tail = (f"   partial segment ({s.seg_length_m:.1f} m): not an IRI over {segment_m:g} m"
                if s.partial_segment else "")
        lines.append(f"  {s.seg_start_m:8.1f} .. {s.seg_end_m:8.1f} m  {s.iri_m_per_km:6.3f}{tail}")
    lines.append(f"  whole profile {res.overall_m_per_km:.3f} m/km")
    return "\n".join(lines)


def _generate(road_class, gd_n0, length_m, seed, dx_m, track_width_m, coherence, n_min, n_max, waviness, method,
              envelope_m):
    """The numerics of ``seatvib road generate``: :func:`seatvib.roads.road_tracks`, what the workflow's
    ``make_road`` calls for a generated road."""
    from . import roads

    return roads.road_tracks(road_class, length_m, seed, dx_m=dx_m, track_width_m=track_width_m, coherence=coherence,
                             n_min=n_min, n_max=n_max, waviness=waviness, method=method, envelope_patch_m=envelope_m,
                             gd_n0=gd_n0)


def cmd_road_generate(a) -> int:
    import numpy as np

    from . import io, roads

    for opt, key in (("dx", "dx_m"), ("coherence", "coherence"), ("envelope", "envelope_patch_m"), ("n_min", "n_min"),
                     ("n_max", "n_max"), ("waviness", "waviness"), ("method", "method")):
        if getattr(a, opt) is None:
            setattr(a, opt, roads.ROAD_DEFAULTS[key])
    if a.road_class is None and a.gd_n0 is None:
        raise CLIError("--class: required (ISO 8608 class A-H), or give --gd-n0")
    cls = None
    if a.road_class is not None:
        cls = a.road_class.strip().upper()
        if cls not in roads.ISO8608_CLASSES:
            raise CLIError(f"--class: unknown ISO 8608 class {a.road_class!r}; expected one of "
                           f"{', '.join(roads.ISO8608_CLASSES)}")
    if a.n_min >= a.n_max:
        raise CLIError(f"--n-min / --n-max: need n_min < n_max, got {a.n_min:g} >= {a.n_max:g} cycles/m")
    if a.n_max > 0.5 / a.dx * (1 + 1e-12):
        raise CLIError(f"--dx {a.dx:g}: the Nyquist wavenumber 1/(2 dx) = {0.5 / a.dx:g} cycles/m is below --n-max "
                       f"{a.n_max:g}; use --dx <= {0.5 / a.n_max:g} m")
    min_len = roads.MIN_WAVELENGTHS / a.n_min
    if a.length < min_len * (1 - 1e-12):
        raise CLIError(f"--length {a.length:g}: shorter than {roads.MIN_WAVELENGTHS:g} / --n-min = {min_len:g} m "
                       "(the longest wavelength must fit a few times)")
    if a.method == "white_noise_filter" and not math.isclose(a.waviness, 2.0):
        raise CLIError(f"--waviness {a.waviness:g}: --method white_noise_filter gives waviness 2 only")
    out = Path(a.output)
    if out.suffix.lower() not in (".csv", ".npz"):
        raise CLIError(f"-o/--output {out}: expected a .csv or .npz file name")
    if out.is_dir():
        raise CLIError(f"-o/--output {out}: is a directory; give a file name")
    track = a.track_width
    track_note = "given"
    if track is None:
        from .vehicle import load_vehicle

        track = load_vehicle(packaged(*DEFAULT_VEHICLE)).track_front_m
        track_note = "the packaged Sandero's front track, as the workflow"
    with _Progress("seatvib road generate", ["generate"], a.quiet) as bar:
        bar.step("generate")
        x, zl, zr = _generate(cls, a.gd_n0, a.length, a.seed, a.dx, track, a.coherence, a.n_min, a.n_max, a.waviness,
                              a.method, a.envelope)
    if out.suffix.lower() == ".npz":
        io.write_npz(out, x_m=x, z_left_m=zl, z_right_m=zr, tracks=np.array(a.coherence))
    else:
        io.write_csv(out, roads.road_frame(x, zl, zr), float_format=None)  # shortest round-trip repr: exact
    what = f"class {cls}" if cls else f"Gd(n0) = {a.gd_n0:g} m³"
    print(f"wrote {out}: {what}, {x.size} points (0 .. {x[-1]:.2f} m, dx {a.dx:g} m), seed {a.seed}, "
          f"tracks {a.coherence} (track width {track:g} m: {track_note}), "
          + (f"tyre enveloping over {a.envelope:g} m" if a.envelope > 0 else "no tyre enveloping")
          + f"; elevation r.m.s. left {np.std(zl) * 1e3:.3g} mm, right {np.std(zr) * 1e3:.3g} mm")
    return EXIT_OK


#: The generation defaults shown in ``road generate --help`` (the parser is built without importing the numerics);
#: the values used are :data:`seatvib.roads.ROAD_DEFAULTS`, and a test checks that the two agree.
ROAD_GENERATE_DEFAULTS = {"dx_m": 0.05, "n_min": 0.01, "n_max": 10.0, "waviness": 2.0, "method": "harmonic",
                          "coherence": "coherent", "envelope_patch_m": 0.2}


def _add_road(sub) -> None:
    d = ROAD_GENERATE_DEFAULTS

    road = sub.add_parser("road", help="ISO 8608 roads: classify a measured profile, or generate one",
                          description="ISO 8608 road profiles: 'road classify' rates a measured profile, 'road "
                                      "generate' writes a random one as the workflow makes it.",
                          epilog=_epilog("seatvib road classify profile.txt --segment 100",
                                         "seatvib road generate --class C --length 1000 --seed 1 -o road.csv"))
    rsub = road.add_subparsers(dest="road_verb", metavar="{classify,generate}", parser_class=_Parser)
    rsub.required = True
    p = rsub.add_parser("classify", help="ISO 8608 class (four fits, borderline flag) and IRI per segment",
                        description=(
                            "ISO 8608 class of a measured longitudinal profile from Gd(n0) at w = 2 and with the "
                            "fitted waviness, each by the band-averaged fit of the standard and per spectral line, "
                            "with the class each gives and a BORDERLINE flag when a class limit lies within their "
                            "spread; the IRI (golden car, 80 km/h) per full segment, a shorter last segment marked "
                            "partial; a figure of the PSD against the class bands.\n\n"
                            "PROFILE: text, one point per line, distance (m) and elevation (m) separated by comma, "
                            "semicolon or blanks; '#' comments; one header line allowed; uniform spacing <= 0.3 m. "
                            "Writes DIR/fits.csv, DIR/iri.csv, DIR/classification.json, DIR/psd.png."),
                        epilog=_epilog("seatvib road classify profile.txt --segment 100 --out profile_road"))
    p.add_argument("profile", metavar="PROFILE", help="measured profile (see above)")
    p.add_argument("--segment", type=positive("m"), default=100.0, help="IRI reporting length, m (default 100)")
    p.add_argument("-o", "--out", metavar="DIR", help="output directory (default PROFILE_road)")
    _quiet(p)
    p.set_defaults(func=cmd_road_classify, verb="road classify", _parser=p)

    g = rsub.add_parser("generate", help="a random ISO 8608 road, two wheel tracks, as the workflow makes it",
                        description=(
                            "Two wheel tracks with the ISO 8608 spectrum Gd(n0) (n/n0)^-w on [n-min, n-max], "
                            "coherent across the track width (isotropic surface) by default, then tyre enveloping: "
                            "exactly what the workflow's make_road step gives for the same settings. Writes a CSV "
                            "(x_m, z_left_m, z_right_m, full precision) or, for a .npz name, the workflow's road file."),
                        epilog=_epilog("seatvib road generate --class C --length 1000 --dx 0.05 --seed 1 -o road.csv"))
    g.add_argument("--class", dest="road_class", metavar="CLASS", help="ISO 8608 class A..H")
    g.add_argument("--gd-n0", type=positive("m^3"), help="Gd(n0) at n0 = 0.1 cycles/m, m^3, instead of --class")
    g.add_argument("--length", type=positive("m"), default=1000.0, help="profile length, m (default 1000; the file "
                                                                       "may be slightly longer, an FFT size)")
    g.add_argument("--dx", type=positive("m"), default=None, help=f"sample spacing, m (default {d['dx_m']:g})")
    g.add_argument("--seed", type=integer(0), default=1, help="random seed (default 1)")
    g.add_argument("--track-width", type=positive("m"), help="distance between the wheel tracks, m (default: the "
                                                            "packaged Sandero's front track, 1.434 m, as the workflow)")
    g.add_argument("--coherence", choices=("coherent", "identical", "independent"), default=None,
                   help=f"relation of the two tracks (default {d['coherence']})")
    g.add_argument("--envelope", type=nonnegative("m"), default=None,
                   help=f"tyre contact-patch length of the enveloping moving average, m (default {d['envelope_patch_m']:g}; "
                        "0 = off)")
    g.add_argument("--n-min", type=positive("cycles/m"), default=None, help=f"default {d['n_min']:g} cycles/m")
    g.add_argument("--n-max", type=positive("cycles/m"), default=None, help=f"default {d['n_max']:g} cycles/m")
    g.add_argument("--waviness", type=positive("(-)"), default=None, help=f"w (default {d['waviness']:g}, ISO 8608)")
    g.add_argument("--method", choices=("harmonic", "ifft", "white_noise_filter"), default=None,
                   help=f"generator (default {d['method']}, as the workflow)")
    g.add_argument("-o", "--output", required=True, metavar="FILE", help="road.csv or road.npz")
    _quiet(g)
    g.set_defaults(func=cmd_road_generate, verb="road generate", _parser=g)


# ============================================================================ fit
#: Default fit bounds: the workflow's ``fit.bounds`` (config/config.yaml), also discovery's joint-mode bounds.
FIT_BOUNDS = {"mass_kg": [0.5, 40.0], "stiffness_n_per_m": [100.0, 1.0e6], "damping_n_s_per_m": [10.0, 1.0e4],
              "log_scale": True, "overrides": {"m6": [3.0, 8.0]}}
#: Fewest frequencies a fit accepts (below this the GA "fits" anything; estimated).
MIN_FIT_FREQUENCIES = 3
_RESPONSE_UNITS = {"stht": "-", "dpmi": "(N s/m)^2", "apm": "kg^2"}


def _fit_bounds(model, path):
    """Bounds from a YAML with the workflow's ``fit.bounds`` keys (or the defaults), validated by name."""
    import yaml

    from .fit import Bounds

    cfg = dict(FIT_BOUNDS)
    cfg["overrides"] = {k: v for k, v in FIT_BOUNDS["overrides"].items() if k in model.param_names}
    if path:
        p = _check_readable(path, "bounds file")
        try:
            doc = yaml.safe_load(p.read_text(encoding="utf-8"))
        except yaml.YAMLError as exc:
            raise CLIError(f"{p}: not valid YAML ({exc})") from None
        if isinstance(doc, dict) and isinstance(doc.get("fit"), dict) and "bounds" in doc["fit"]:
            doc = doc["fit"]["bounds"]
        if not isinstance(doc, dict):
            raise CLIError(f"{p}: expected a mapping with mass_kg, stiffness_n_per_m, damping_n_s_per_m [lo, hi]")
        unknown = sorted(set(doc) - set(FIT_BOUNDS))
        if unknown:
            raise CLIError(f"{p}: unknown key(s) {unknown}; expected {sorted(FIT_BOUNDS)}")
        cfg.update(doc)
        over = cfg.get("overrides") or {}
        if not isinstance(over, dict):
            raise CLIError(f"{p}: key 'overrides' must map parameter names to [lo, hi]")
        bad = sorted(set(over) - set(model.param_names))
        if bad:
            raise CLIError(f"{p}: key 'overrides': unknown parameter(s) {bad} for model {model.name!r}")
        for key in ("mass_kg", "stiffness_n_per_m", "damping_n_s_per_m", *[f"overrides.{k}" for k in over]):
            v = over[key.split(".", 1)[1]] if key.startswith("overrides.") else cfg[key]
            ok = isinstance(v, (list, tuple)) and len(v) == 2 and all(
                isinstance(b, (int, float)) and not isinstance(b, bool) and math.isfinite(b) for b in v)
            if not ok or not 0 < v[0] < v[1]:
                raise CLIError(f"{p}: key '{key}': expected [lower, upper] with 0 < lower < upper, got {v!r}")
    return Bounds.from_config(model, cfg), cfg


def _read_fit_data(path):
    from . import fit as F

    path = _check_readable(path, "data file")
    df = _read_csv(path, "data file")
    for key, col in F.DATA_COLUMNS.items():
        if col != key and col in df.columns and key in df.columns:
            raise CLIError(f"{path}: columns '{key}' and '{col}' both hold {key}; keep one")
    data = F.read_measured(path)
    n = data.freq_hz.size
    if n < MIN_FIT_FREQUENCIES:
        raise CLIError(f"{path}: {n} data row(s); a fit needs at least {MIN_FIT_FREQUENCIES} frequencies")
    return data


#: The methods of ``seatvib fit``: the converged multistart fit (default) and the paper's GA.
FIT_METHODS = ("converged", "ga")
#: Keys of a ``fit.physical`` block (:meth:`seatvib.fit.PhysicalConstraints.from_config`).
PHYSICAL_KEYS = ("max_static_deflection_m", "band_max_hz", "min_damping_ratio_above_band", "min_damping_ratio_in_band",
                 "mass_fraction_ranges", "g_m_per_s2", "penalty_weight")


def _fit(model, data, bounds, total_mass_kg, method: str, settings, constraints=None, interval_steps: int = 0,
         workers: int = 1):
    """The numerics of ``seatvib fit``: :func:`seatvib.fit.fit_converged` (``settings`` a ConvergedSettings,
    optional physical ``constraints``) or :func:`seatvib.fit.fit_paper` (GASettings); then, with
    ``interval_steps`` > 0, the parameters' 95 % intervals from :func:`seatvib.fit.ensemble` (emcee around the
    fit, ``interval_steps`` burn-in and as many kept steps per walker; log residuals of STHT and APM, or of the
    responses the data have). Returns (result, ``{name: (lower, upper)}`` or None)."""
    from .fit import EnsembleSettings, ensemble, fit_converged, fit_paper

    if method == "ga":
        res = fit_paper(model, data, bounds, total_mass_kg, settings)
    else:
        res = fit_converged(model, data, bounds, total_mass_kg, settings, constraints, workers=workers)
    if interval_steps <= 0:
        return res, None
    responses = tuple(r for r in ("stht", "apm") if r in data.values) or tuple(data.values)
    st = EnsembleSettings(n_burn=interval_steps, n_steps=interval_steps, thin=10, seed=settings.seed,
                          responses=responses, n_prior=200)
    ens = ensemble(model, data, bounds, total_mass_kg, res.theta, st, constraints)  # None for the GA (no --physical)
    q = ens.intervals((0.025, 0.975))
    return res, {name: (float(lo), float(hi)) for name, lo, hi in zip(q["parameter"], q["q025"], q["q975"])}


def parameters_table(model, theta, bounds, data_name: str, seed: int, intervals: dict | None = None,
                     method: str = "ga"):
    """The fitted parameters with unit, start value, bounds and a flag for those on a bound (within 0.5 % of the
    searched range); ``ci_lower``/``ci_upper`` only when the fit gave ``intervals``."""
    import pandas as pd

    x, lo, hi = bounds.encode(theta), bounds.x_lower, bounds.x_upper
    tol = 0.005 * (hi - lo)
    how = f"GA seed {seed}" if method == "ga" else f"converged fit, seed {seed}"
    df = pd.DataFrame({
        "parameter": model.param_names, "label": [p.label for p in model.params], "unit": model.param_units,
        "value": theta, "start_value": model.defaults, "lower_bound": bounds.lower, "upper_bound": bounds.upper,
        "at_bound": (x - lo <= tol) | (hi - x <= tol),
        "source": f"estimated: seatvib fit to {data_name} ({how})",
    })
    if intervals:
        df["ci_lower"] = [intervals[n][0] for n in model.param_names]
        df["ci_upper"] = [intervals[n][1] for n in model.param_names]
    return df


def _config_block(path, section: str, what: str) -> tuple[dict, Path]:
    """The ``fit.<section>`` mapping of a workflow config, or the file itself when it is that mapping."""
    import yaml

    p = _check_readable(path, what)
    try:
        doc = yaml.safe_load(p.read_text(encoding="utf-8"))
    except yaml.YAMLError as exc:
        raise CLIError(f"{p}: not valid YAML ({exc})") from None
    if isinstance(doc, dict) and isinstance(doc.get("fit"), dict):
        if section not in doc["fit"] or not isinstance(doc["fit"][section], dict):
            raise CLIError(f"{p}: key 'fit.{section}': missing or not a mapping")
        return doc["fit"][section], p
    if not isinstance(doc, dict):
        raise CLIError(f"{p}: expected a workflow config with fit.{section}, or the fit.{section} mapping itself")
    return doc, p


def _fit_settings(a):
    """(method, settings, seed): ConvergedSettings from --settings and --starts / --hop-rounds / --seed, or
    GASettings from --ga-pop / --ga-gen / --no-polish / --seed; options of the other method are refused."""
    from .fit import ConvergedSettings, GASettings

    if a.method == "ga":
        given = [o for o, v in (("--starts", a.starts), ("--hop-rounds", a.hop_rounds), ("--settings", a.settings),
                                ("--physical", a.physical), ("--workers", a.workers)) if v is not None]
        if given:
            raise CLIError(f"{given[0]}: only with --method converged (the GA has --ga-pop, --ga-gen, --no-polish)")
        seed = 1 if a.seed is None else a.seed
        return GASettings(a.ga_pop or 100, a.ga_gen or 300, seed, not a.no_polish), seed
    given = [o for o, v in (("--ga-pop", a.ga_pop), ("--ga-gen", a.ga_gen), ("--no-polish", a.no_polish or None))
             if v is not None]
    if given:
        raise CLIError(f"{given[0]}: only with --method ga (the converged fit has --starts, --hop-rounds, --settings)")
    cfg = {}
    where = "fit.converged"
    if a.settings:
        cfg, p = _config_block(a.settings, "converged", "settings file")
        where = f"{p}: fit.converged"
    cfg = dict(cfg)
    for key, v in (("n_starts", a.starts), ("hop_rounds", a.hop_rounds), ("seed", a.seed)):
        if v is not None:
            cfg[key] = v
    st = ConvergedSettings.from_config(cfg, where=where)
    return st, st.seed


def _physical(a, model, bounds, total):
    """PhysicalConstraints from the --physical file (None without it) and the bounds with its mass ranges in."""
    from .fit import PhysicalConstraints

    if not a.physical:
        return None, bounds
    cfg, p = _config_block(a.physical, "physical", "physical-constraints file")
    unknown = sorted(set(cfg) - set(PHYSICAL_KEYS))
    if unknown:
        raise CLIError(f"{p}: key 'fit.physical': unknown key(s) {unknown}; expected {list(PHYSICAL_KEYS)}")
    c = PhysicalConstraints.from_config(cfg, total, where=f"{p}: fit.physical")
    try:
        return c, c.apply_to_bounds(model, bounds)
    except (KeyError, ValueError) as exc:
        msg = exc.args[0] if isinstance(exc, KeyError) and exc.args else str(exc)
        raise CLIError(f"--physical {p}: {msg} (mass_fraction_ranges must name masses of model {model.name!r}: "
                       f"{model.mass_names})") from None


def _convergence_table(diagnostics: dict):
    """One row per objective of the converged fit: how many local runs ended where, and the best value."""
    import pandas as pd

    from .fit import RESPONSES

    rows = []
    for key, d in diagnostics.items():
        if key == "eq15":
            resp, unit = "all given", "-"
        else:
            resp = RESPONSES[int(key[1]) - 1]
            unit = _RESPONSE_UNITS[resp]
        rows.append({"objective": key, "response": resp, "unit": unit, **{k: d.get(k) for k in (
            "best", "n_starts", "n_random_starts", "n_feasible", "n_within_1pct", "n_rounds", "n_lm_iterations",
            "ideal_point_updates")}})
    return pd.DataFrame(rows)


def _fit_figures(out: Path, model, theta, data, start_label: str):
    import numpy as np

    from . import io
    from .frf import body_frf
    from .report.figures import biodynamics as plots

    f = np.linspace(0.1, max(20.0, float(data.freq_hz.max())), 400)
    fitted = body_frf(model, theta, f).magnitudes()
    start = body_frf(model, model.defaults, f).magnitudes()
    paths = []
    name = Path(data.name).name
    for resp in ("stht", "dpmi", "apm"):
        if resp not in data.values:
            continue
        fig = plots.biodynamic_figure(resp, data.freq_hz, data.values[resp],
                                      [("published", start_label, f, start[resp][0]),
                                       ("refit", f"fitted to {name}", f, fitted[resp][0])], "")
        ax = fig.axes[0]
        for line in ax.lines:      # the plotter labels the points as the paper's data set
            if line.get_label().startswith("Boileau"):
                line.set_label(f"measured ({name})")
        ax.legend()
        ax.set_title(f"{ax.get_title().split(' (paper')[0]}: {name}")
        path = out / f"{resp}.png"
        io.save_figure(fig, path)
        plots.close(fig)
        paths.append(path)
    return paths


def cmd_fit(a) -> int:
    import numpy as np
    import pandas as pd

    from . import io
    from .fit import RESPONSES, check_physical, objectives

    data = _read_fit_data(a.data)
    model, model_path = _load_model(a.model)
    settings, seed = _fit_settings(a)
    bounds, bounds_cfg = _fit_bounds(model, a.bounds)
    total = a.total_mass if a.total_mass is not None else float(model.total_mass_kg)
    constraints, held = _physical(a, model, bounds, total)
    ms = model.mass_slice
    lo, hi = held.lower[ms].sum(), held.upper[ms].sum()
    if not lo <= total <= hi:
        within = "their bounds" + (" and the --physical mass ranges" if constraints else "")
        raise CLIError(f"--total-mass {total:g}: cannot be split over the masses within {within} "
                       f"({lo:g} .. {hi:g} kg in total; see --bounds)")
    out = _out_dir(a.out)
    n_values = sum(v.size for v in data.values.values())
    n_free = len(model.params) - 1
    if n_values < n_free:
        _note(a, f"seatvib fit: note: {n_values} measured magnitudes for {n_free} free parameters: the fit cannot "
                 "pin them all (compare several --seed values)")
    if a.total_mass is None:
        _note(a, f"seatvib fit: note: total mass {total:g} kg from {model_path.name}; give --total-mass for your subject")
    runs = len(data.values) + 1
    if a.method == "ga":
        desc = f"seatvib fit: GA {runs} runs x {settings.n_gen} generations, population {settings.pop_size}"
    else:
        desc = (f"seatvib fit: converged fit, {runs} searches x {settings.n_starts} starts"
                + (f" + {settings.hop_rounds} basin-hopping rounds" if settings.hop_rounds else "")
                + (", physical constraints" if constraints else ""))
    with _Progress(desc, ["fit", "figures"], a.quiet) as bar:
        bar.step("fit")
        res, intervals = _fit(model, data, bounds, total, a.method, settings, constraints, a.interval_steps,
                              a.workers or 1)
        bar.step("figures")
        start_label = (f"{model.name}, published Table 2" if a.model is None else f"{model.name}, values of "
                       f"{model_path.name}")
        figs = _fit_figures(out, model, res.theta, data, start_label)
    table = parameters_table(model, res.theta, held, Path(a.data).name, seed, intervals, method=a.method)
    J_start = objectives(model, model.defaults, data)[0]
    keys = ["J1", "J2", "J3"]
    summary = {
        "data": Path(a.data).name, "responses": [r for r in RESPONSES if r in data.values],
        "n_frequencies": int(data.freq_hz.size), "model": model.name, "model_file": model_path.name,
        "method": a.method,
        "total_mass_kg": float(res.theta[ms].sum()), "total_mass_constraint_kg": total,
        "J": dict(zip(keys, res.J.tolist())), "J_star": dict(zip(keys, res.J_star.tolist())),
        "J_units": dict(zip(keys, _RESPONSE_UNITS.values())),
        "J_start_model": dict(zip(keys, J_start.tolist())),
        "criterion_eq15": res.criterion,
        "bounds": bounds_cfg, "parameters_at_bound": table.loc[table["at_bound"], "parameter"].tolist(),
        "seatvib_version": __version__,
    }
    tables = {out / "parameters.csv": table}     # and summary.json
    status = EXIT_OK
    if a.method == "ga":
        summary["criterion_eq15_ga_only"] = res.criterion_ga
        summary["ga"] = {"pop_size": settings.pop_size, "n_gen": settings.n_gen, "seed": seed,
                         "polish": settings.polish}
        n = max(len(h) for h in res.history.values())
        hist = pd.DataFrame({"generation": np.arange(1, n + 1)})
        for k, h in res.history.items():
            hist[f"best_{k.replace('*', '_star')}"] = np.pad(np.asarray(h, float), (0, n - len(h)),
                                                             constant_values=np.nan)
        tables[out / "history.csv"] = hist
    else:
        rs = res.summary()
        summary["converged"] = rs["settings"]
        summary["convergence"] = rs["convergence"]
        summary["physical_constraints"] = rs["physical_constraints"]
        tables[out / "convergence.csv"] = _convergence_table(res.diagnostics)
        if constraints is not None:
            checks = check_physical(model, res.theta, constraints)
            summary["physical_ok"] = bool(checks["ok"].all()) and math.isfinite(res.criterion)
            tables[out / "physical_checks.csv"] = checks
            if not summary["physical_ok"]:
                status = EXIT_CHECK_FAILED
    if intervals:
        summary["intervals"] = {k: list(v) for k, v in intervals.items()}
    for path, df in tables.items():
        io.write_csv(path, df)
    _write_json(out / "summary.json", summary)
    paths = [out / "parameters.csv", out / "summary.json", *list(tables)[1:]]
    print(f"{a.data}: {', '.join(summary['responses'])} at {data.freq_hz.size} frequencies; model {model.name} "
          f"({model_path.name}); total mass {total:g} kg held exactly; method {a.method}, seed {seed}")
    for i, k in enumerate(keys):
        if math.isfinite(res.J[i]):
            print(f"  {k} = {res.J[i]:.4g} {_RESPONSE_UNITS[RESPONSES[i]]} (start model {J_start[i]:.4g}; "
                  f"alone-optimum J{i + 1}* = {res.J_star[i]:.4g})")
    if a.method == "ga":
        print(f"  Eq 15 criterion {res.criterion:.4g} (GA alone {res.criterion_ga:.4g})")
    else:
        print(f"  Eq 15 criterion {res.criterion:.4g}")
        print("  convergence (local runs ending within 1 % of the best / feasible / run):")
        for k, d in res.diagnostics.items():
            trivial = k == "eq15" and len(data.values) == 1   # one response: Eq 15 is 0 at its J* point
            once = " - found once: raise --starts" if d["n_within_1pct"] < 2 and not trivial else ""
            print(f"    {k:>4}: {d['n_within_1pct']} / {d['n_feasible']} / {d['n_starts']}{once}")
        if constraints is not None:
            print("  physical constraints: " + ("met (physical_checks.csv)" if summary["physical_ok"] else
                                               "NOT met by the result (physical_checks.csv): raise --starts"))
    at = summary["parameters_at_bound"]
    print(f"  parameters on a bound: {', '.join(at) if at else 'none'}")
    print("  parameter intervals: " + ("in parameters.csv (ci_lower, ci_upper)" if intervals else
                                       "not available from this fit; compare fits with several --seed values"))
    print("wrote " + ", ".join(str(p) for p in paths + figs))
    return status


def _add_fit(sub) -> None:
    p = sub.add_parser("fit", help="fit the body model to your own STHT / DPMI / APM data (converged fit or the "
                                   "paper's GA)",
                       description=(
                           "Fit the body model to measured biodynamic magnitudes with the paper's objectives: the "
                           "ideal point J_i* of each response alone (Eqs 12-14), then the global criterion (Eq 15), "
                           "the total mass held exactly (Eq 16), stiffnesses and dampings searched in log space.\n\n"
                           "--method converged (default, seatvib.fit.fit_converged): a multistart of batched "
                           "Levenberg-Marquardt runs, parallel basin hopping and a final polish per objective, the "
                           "workflow's settings (fit.converged: --settings CONFIG, or --starts / --hop-rounds for a "
                           "quick run); with --physical CONFIG the body is held to the physical rules of its "
                           "fit.physical (static sag, damping of the modes, segment mass ranges). Writes the "
                           "convergence of each search (how many local runs end at the best value) to "
                           "DIR/convergence.csv and summary.json. --method ga: the paper's GA (one run per objective, "
                           "SLSQP polish), its generations in DIR/history.csv.\n\n"
                           "DATA.csv: frequency_hz (Hz, strictly increasing) and any of stht (-), dpmi or "
                           "dpmi_n_s_per_m (N s/m), apm or apm_kg (kg) as magnitudes; '#' comments allowed. Writes "
                           "DIR/parameters.csv (usable as ride --body), DIR/summary.json (the J's), and "
                           "one figure per response given (DIR/stht.png, dpmi.png, apm.png)."),
                       epilog=_epilog("seatvib fit my_apm.csv --out my_fit --total-mass 72 --seed 3",
                                      "seatvib fit my_apm.csv --out my_fit --physical config/config.yaml",
                                      "seatvib fit my_apm.csv --out my_ga --method ga --seed 3",
                                      extra="a fit rests on one seed: run several --seed values and compare"))
    p.add_argument("data", metavar="DATA.csv", help="measured data (see above)")
    p.add_argument("-o", "--out", required=True, metavar="DIR", help="output directory")
    p.add_argument("--method", choices=FIT_METHODS, default="converged",
                   help="converged (default): the converged multistart fit; ga: the paper's GA")
    p.add_argument("--model", metavar="YAML", help="body model (default: the packaged paper 6-DoF model)")
    p.add_argument("--total-mass", type=positive("kg", 500.0), help="body mass on the seat, kg (default: the "
                                                                   "model's total_mass_kg, 60.98 kg for the paper model)")
    p.add_argument("--bounds", metavar="YAML", help="fit bounds as the workflow's fit.bounds (mass_kg, "
                                                    "stiffness_n_per_m, damping_n_s_per_m, overrides, log_scale)")
    p.add_argument("--seed", type=integer(0), default=None, help="seed of the fit (default 1, or fit.converged.seed "
                                                                 "of --settings)")
    p.add_argument("--interval-steps", type=integer(0), default=1000, metavar="N",
                   help="95 %% parameter intervals (ci_lower, ci_upper) from an emcee ensemble around the fit: N "
                        "burn-in and N kept steps of 48 walkers (default 1000; 0: no intervals)")
    g = p.add_argument_group("converged fit (--method converged)")
    g.add_argument("--physical", metavar="CONFIG", help="hold the body to the physical rules of fit.physical in a "
                                                        "workflow config (e.g. config/config.yaml) or a YAML of that "
                                                        "mapping; mass ranges are fractions of --total-mass")
    g.add_argument("--settings", metavar="CONFIG", help="search settings: fit.converged of a workflow config or a "
                                                        "YAML of that mapping (default: the workflow's defaults, "
                                                        "300 starts, at most 60 basin-hopping rounds)")
    g.add_argument("--starts", type=integer(1), default=None, help="random starts per objective (default 300)")
    g.add_argument("--hop-rounds", type=integer(0), default=None,
                   help="basin-hopping rounds at most (default 60; 0: the multistart and the polish only)")
    g.add_argument("--workers", type=integer(1), default=None,
                   help="processes that share the local runs (default 1; at most fit.converged.lm_chunks, 2 by "
                        "default, are used; the result is the same for any number)")
    g = p.add_argument_group("the paper's GA (--method ga)")
    g.add_argument("--ga-pop", type=integer(2), default=None, help="GA population (default 100, as the workflow)")
    g.add_argument("--ga-gen", type=integer(1), default=None, help="GA generations (default 300, as the workflow)")
    g.add_argument("--no-polish", action="store_true", help="skip the SLSQP polish of each GA result")
    _quiet(p)
    p.set_defaults(func=cmd_fit, _parser=p)


# ============================================================================ ride
#: Passenger analysis settings of the workflow's config (passenger:, roads.margin_m).
RIDE_DEFAULTS = {"f_max_hz": 50.0, "nperseg": 1024, "min_coherence": 0.9, "margin_m": 20.0}


def _ride_road(a, veh):
    """The two tracks of the ride: generated as the workflow's make_road, or a measured profile (both tracks)."""
    from . import roads

    v = roads.kmh_to_m_s(a.speed)
    need = roads.ride_distance_m(a.speed, a.duration, veh.wheelbase_m)
    token = a.road.strip()
    if token.upper() in roads.ISO8608_CLASSES:
        length = roads.ride_road_length_m(a.speed, a.duration, veh.wheelbase_m, RIDE_DEFAULTS["margin_m"],
                                          roads.ROAD_DEFAULTS["n_min"])
        x, zl, zr = roads.road_tracks(token.upper(), length, a.seed, track_width_m=veh.track_front_m,
                                      coherence=a.coherence)
        return x, zl, zr, f"ISO 8608 class {token.upper()}, seed {a.seed}, {a.coherence} tracks", token.upper()
    path = Path(token)
    if not path.exists():
        raise CLIError(f"--road: {token!r} is neither an ISO 8608 class ({', '.join(roads.ISO8608_CLASSES)}) nor a "
                       "profile file")
    _check_readable(path, "profile")
    x, z = roads.read_profile(path)
    try:
        z = roads.detrend_profile(x, z)
        if x[-1] - x[0] < need:
            raise CLIError(f"--duration {a.duration:g}: the profile {path} is {x[-1] - x[0]:.1f} m long, the ride needs "
                           f"{need:.1f} m (speed x duration + wheelbase); use --duration <= "
                           f"{(x[-1] - x[0] - veh.wheelbase_m) / v:.1f} s")
        x = x - x[0]
        if roads.ROAD_DEFAULTS["envelope_patch_m"] > 0:
            z = roads.envelope_filter(x, z, roads.ROAD_DEFAULTS["envelope_patch_m"])
    except CLIError:
        raise
    except ValueError as exc:
        raise CLIError(f"{path}: {exc}") from None
    return x, z, z, f"measured profile {path.name} (both tracks identical)", path.stem


def _simulate(veh, x, zl, zr, speed_m_s, duration_s, fs_hz, occupant, nonlinear):
    """The vehicle numerics of ``seatvib ride``: ONE library call. Swap in the vehicle system object's ride here
    when it lands (``vehicle.simulate`` stays as a wrapper meanwhile)."""
    from . import vehicle

    return vehicle.simulate(veh, x, zl, zr, speed_m_s, duration_s, fs_out_hz=fs_hz, occupant=occupant,
                            nonlinear=nonlinear)


def _passenger(model, theta, seat, settle_s):
    """The body numerics of ``seatvib ride`` (paper Eqs 1-6 driven one-way by the seat, as the workflow)."""
    from . import passenger as P

    resp = P.respond(model, theta, seat["t_s"].to_numpy(), seat["seat_disp_m"].to_numpy(),
                     seat["seat_vel_m_s"].to_numpy(), seat["seat_acc_m_s2"].to_numpy())
    d = RIDE_DEFAULTS
    tab = P.transmitted_table(resp, d["f_max_hz"], settle_s)
    f, a_seat, a_seg = P.spectra(resp, d["f_max_hz"], settle_s)
    est = P.transmissibility_estimates(resp, model, theta, d["f_max_hz"], settle_s, nperseg=d["nperseg"])
    ttab = P.transmissibility_table(est, resp.labels, min_coherence=d["min_coherence"])
    return resp, tab, (f, a_seat, a_seg), est, ttab


def cmd_ride(a) -> int:
    import numpy as np
    import pandas as pd

    from . import io, vehicle
    from .passenger import TAIL_S, analysed_samples
    from .report.figures import ride as ride_figs

    nseg = RIDE_DEFAULTS["nperseg"]
    if analysed_samples(a.duration, a.fs, a.settle) < nseg:
        raise CLIError(f"--duration {a.duration:g}: too short; after --settle {a.settle:g} s (less a {TAIL_S:g} s tail) "
                       f"the record must hold one Welch segment of {nseg} samples at --fs {a.fs:g} Hz, i.e. "
                       f"--duration >= {a.settle + TAIL_S + (nseg - 1) / a.fs:.3g} s")
    veh_path = Path(a.vehicle) if a.vehicle else packaged(*DEFAULT_VEHICLE)
    if a.vehicle:
        _check_readable(veh_path, "vehicle file")
    veh = vehicle.load_vehicle(veh_path)
    model, model_path = _load_model(a.model)
    if a.body:
        model = _read_body(model, _check_readable(a.body, "body parameter file"))
        body_note = f"parameters of {Path(a.body).name} on {model.name}"
    elif a.model:
        body_note = f"the values in {model_path.name} ({model.name})"
    else:
        body_note = ("the published Table 2 parameters of the paper's 6-DoF model (packaged); the workflow's rides use "
                     "the refit body: pass its parameters with --body")
    theta = model.defaults
    out = _out_dir(a.out)
    x, zl, zr, road_note, road_tag = _ride_road(a, veh)
    occ = vehicle.occupant_for(a.occupant, model, theta)
    name = f"{road_tag}{a.speed:g}"
    steps = ["vehicle", "passenger", "comfort", "figures"]
    with _Progress(f"seatvib ride {name}", steps, a.quiet) as bar:
        bar.step("vehicle")
        from . import roads

        res = _simulate(veh, x, zl, zr, roads.kmh_to_m_s(a.speed), a.duration, a.fs, occ, not a.linear)
        frame = res.to_frame()
        cols = ["t_s", "seat_disp_m", "seat_vel_m_s", "seat_acc_m_s2", "floor_acc_m_s2"]
        cols += [c for c in frame.columns if c.startswith("occ") and c.endswith("acc_m_s2")]
        seat = frame[cols]
        bar.step("passenger")
        resp, tab, (f, a_seat, a_seg), est, ttab = _passenger(model, theta, seat, a.settle)
        bar.step("comfort")
        accel = {"z": res.seat_acc_m_s2}
        ctab = _evaluate(accel, a.fs, "seat", a.exposure, False, "fft", 1.0, a.settle, "B.1")
        bar.step("figures")
        segments = pd.DataFrame({"t_s": resp.t_s, "seat_acc_m_s2": resp.seat_acc_m_s2})
        for i in range(model.n_dof):
            segments[f"m{i + 1}_acc_m_s2"] = resp.acc_m_s2[i]
        spec = pd.DataFrame({"freq_hz": f, "seat_m_s2": a_seat})
        for i, s in enumerate(a_seg):
            spec[f"m{i + 1}_m_s2"] = s
        h1 = pd.DataFrame({"freq_hz": est["f_hz"]})
        for i in range(model.n_dof):
            for key in ("h1_disp", "h1_vel", "h1_acc", "analytic", "coherence_acc"):
                h1[f"m{i + 1}_{key}"] = est[key][i]
        figs = {k: out / f"{k.replace('figure_', '')}.png"
                for k in ("figure_seat", "figure_transmitted", "figure_transmissibility")}
        ride_figs.scenario_figures(name, seat, spec, h1, tab, resp.labels, {}, figs)
        comfort_paths = _comfort_outputs(out, accel, a.fs, "seat", ctab, 1.0, a.settle, "fft",
                                         f"{name}: ISO 2631-1 weighted seat acceleration")
    k0 = int(a.settle * a.fs)
    sa = res.seat_acc_m_s2[k0:]
    summary = {
        "ride": name, "road": road_note, "speed_kmh": a.speed, "duration_s": a.duration, "seed": a.seed,
        "vehicle": veh_path.name, "body": body_note, "model": model.name, "occupant": a.occupant,
        "nonlinear": not a.linear, "fs_hz": a.fs, "settle_s": a.settle,
        "segments": {f"m{i + 1}": lab for i, lab in enumerate(resp.labels)},
        "airborne_fraction": res.airborne_fraction, "peak_susp_travel_m": res.peak_susp_travel_max_m,
        "bumpstop_hit": bool(res.bumpstop_hit),
        "seat_acc_rms_m_s2": float(np.sqrt(np.mean((sa - sa.mean()) ** 2))),
        "seat_acc_peak_m_s2": float(np.max(np.abs(sa))),
        "linear_model_valid": bool(res.airborne_fraction == 0 and not res.bumpstop_hit),
        "seatvib_version": __version__,
    }
    paths = [out / "seat.csv", out / "segments.csv", out / "transmitted.csv", out / "spectra.csv",
             out / "transmissibility.csv", out / "h1.csv", out / "ride_summary.json"]
    io.write_csv(paths[0], seat, float_format="%.9e")
    io.write_csv(paths[1], segments, float_format="%.9e")
    io.write_csv(paths[2], tab)
    io.write_csv(paths[3], spec)
    io.write_csv(paths[4], ttab)
    io.write_csv(paths[5], h1)
    _write_json(paths[6], summary)
    print(f"ride {name}: {road_note}, {a.speed:g} km/h for {a.duration:g} s, vehicle {veh.name}, body: {body_note}")
    print(f"  seat acceleration r.m.s. {summary['seat_acc_rms_m_s2']:.3g} m/s², peak {summary['seat_acc_peak_m_s2']:.3g} "
          f"m/s² (after {a.settle:g} s settling)")
    if not summary["linear_model_valid"]:
        print(f"  WARNING: wheels airborne {100 * res.airborne_fraction:.1f} % of the time"
              + (", bump stops hit" if res.bumpstop_hit else "")
              + ": the linear analysis of the body does not hold for this ride")
    print("  transmitted acceleration maxima (amplitude spectrum, 0-50 Hz):")
    for r in tab.itertuples(index=False):
        print(f"    {r.segment:22s} {r.max_amplitude_m_s2:.3g} m/s² at {r.freq_at_max_hz:.2f} Hz, r.m.s. {r.rms_m_s2:.3g} m/s²")
    print(comfort_summary(ctab, f"  seat record of {name}"))
    written = paths + list(figs.values()) + comfort_paths
    print("wrote " + ", ".join(str(p) for p in written))
    return EXIT_OK


def _add_ride(sub) -> None:
    p = sub.add_parser("ride", help="drive the car over a road: seat and segment accelerations, comfort, figures",
                       description=(
                           "One ride as the workflow makes it: an ISO 8608 road (or a measured profile), the "
                           "full-vehicle model (nonlinear tyres, dampers and bump stops; the seated body coupled on "
                           "the cushion), the seat motion applied to the body (paper Eqs 1-6), per-segment transmitted "
                           "accelerations (paper Tables 3-5), transmissibility (Table 6), the ISO 2631-1 summary of the "
                           "seat record, and the paper's figures for this ride.\n\n"
                           "Body: --body PARAMS.csv (parameter,value; e.g. seatvib fit's parameters.csv) on --model "
                           "(default the packaged paper 6-DoF); without --body the published Table 2 values. Writes "
                           "DIR/seat.csv, segments.csv, transmitted.csv, spectra.csv, transmissibility.csv, h1.csv, "
                           "ride_summary.json, comfort.csv, third_octave.csv and seat.png, transmitted.png, "
                           "transmissibility.png, comfort.png."),
                       epilog=_epilog("seatvib ride --road C --speed 70 --duration 60 --seed 1 --out ride_C70",
                                      "seatvib ride --road profile.txt --speed 50 --body my_fit/parameters.csv --out r"))
    p.add_argument("--road", required=True, metavar="CLASS|PROFILE", help="ISO 8608 class A..H, or a measured "
                                                                          "profile file (as road classify reads)")
    p.add_argument("--speed", required=True, type=positive("km/h", 250.0), help="forward speed, km/h")
    p.add_argument("--duration", type=positive("s", 3600.0), default=60.0, help="simulated time, s (default 60)")
    p.add_argument("--seed", type=integer(0), default=1, help="road seed (default 1)")
    p.add_argument("--coherence", choices=("coherent", "identical", "independent"), default="coherent",
                   help="relation of the two generated tracks (default coherent)")
    p.add_argument("--vehicle", metavar="YAML", help="vehicle file (default: the packaged Sandero)")
    p.add_argument("--model", metavar="YAML", help="body model (default: the packaged paper 6-DoF model)")
    p.add_argument("--body", metavar="PARAMS.csv", help="body parameters, parameter,value (default: the model's "
                                                        "values, the published Table 2 for the packaged model)")
    p.add_argument("--occupant", choices=("coupled", "rigid", "none"), default="coupled",
                   help="body on the cushion in the vehicle model (default coupled, as the workflow)")
    p.add_argument("--linear", action="store_true", help="linear vehicle model (no tyre lift-off, no bump stops)")
    p.add_argument("--fs", type=positive("Hz", 5000.0), default=200.0, help="output sampling rate, Hz (>= 100; "
                                                                            "default 200)")
    p.add_argument("--settle", type=nonnegative("s"), default=5.0, help="initial time left out of every analysis, s "
                                                                        "(default 5)")
    p.add_argument("--exposure", type=duration, help="daily exposure for the health part of the comfort summary")
    p.add_argument("-o", "--out", required=True, metavar="DIR", help="output directory")
    _quiet(p)
    p.set_defaults(func=cmd_ride, _parser=p)


# ============================================================================ verbs with their own parsers
def _non_empty_list(text: str) -> list[str]:
    items = [t.strip() for t in str(text).split(",") if t.strip()]
    if not items:
        raise argparse.ArgumentTypeError(f"expected a comma-separated list of names, got {text!r}")
    return items


def _prepare_sweep(rest: list[str]) -> list[str]:
    """``seatvib sweep``: the base config (``--base``, default ``config/config.yaml``) must be a YAML mapping."""
    import yaml

    base = "config/config.yaml"
    for i, tok in enumerate(rest):
        if tok == "--base" and i + 1 < len(rest):
            base = rest[i + 1]
        elif tok.startswith("--base="):
            base = tok.split("=", 1)[1]
    p = Path(base)
    if p.is_file():
        try:
            doc = yaml.safe_load(p.read_text(encoding="utf-8"))
        except (yaml.YAMLError, UnicodeDecodeError) as exc:
            raise CLIError(f"--base {p}: not valid YAML ({exc})") from None
        if not isinstance(doc, dict):
            raise CLIError(f"--base {p}: expected a workflow config (a YAML mapping), got {type(doc).__name__}")
    return rest


#: verb -> (module, one-line help, examples, argv preparation)
PASSTHROUGH = {
    "provenance": ("seatvib.workflow.provenance", "print or check the provenance record of a workflow output",
                   ("seatvib provenance results/figures/fig06_stht.png", "seatvib provenance --check results"), None),
    "sweep": ("seatvib.workflow.sweep", "write a workflow config sweeping roads x speeds x seeds (x bodies)",
              ("seatvib sweep --roads C D G --speeds 20 50 70 --seeds 1-10 -o sweep.yaml",), _prepare_sweep),
}


def _run_passthrough(verb: str, rest: list[str]) -> int:
    module_name, _, examples, prepare = PASSTHROUGH[verb]
    module = importlib.import_module(module_name)
    if any(t in ("-h", "--help") for t in rest):
        try:
            module.cli_main(["--help"])
        except SystemExit:
            pass
        print("\n" + _epilog(*examples))
        return EXIT_OK
    if prepare is not None:
        rest = prepare(rest)
    try:
        return int(module.cli_main(rest) or 0)
    except SystemExit as exc:     # argparse inside the module
        return exc.code if isinstance(exc.code, int) else EXIT_BAD_INPUT


# ============================================================================ discover
def cmd_discover(a) -> int:
    from .discovery import EFFECTS, STATUS_WORDS, Settings, discover_file
    from .report.discovery import write_run

    kw = {"ln_bf_decisive": a.ln_bf_decisive, "ln_bf_tie": a.ln_bf_tie, "population_sd_log": a.population_sd}
    if a.candidates:
        bad = [c for c in a.candidates if c not in EFFECTS]
        if bad:
            raise CLIError(f"--candidates: unknown effect(s) {bad}; known: {list(EFFECTS)}")
        kw["candidates"] = tuple(a.candidates)
    settings = Settings(**kw)
    with _Progress(f"seatvib discover {Path(a.data).name}", ["discover", "write"], a.quiet) as bar:
        bar.step("discover")
        d = discover_file(a.data, a.base, a.total_mass, a.seed, a.model, settings, a.base_sd, a.base_prior,
                          a.base_ensemble, a.reference)
        bar.step("write")
        v = write_run(d, a.out)
    tail = f" (cannot tell: {', '.join(d.tied)})" if d.status == "ambiguous" else f" ({STATUS_WORDS[d.status]})"
    print(f"{a.data}: effect {'+'.join(v['effects']) or 'none'}{tail}; gap {v['gap_before']:.4f} -> "
          f"{v['gap_after']:.4f}; outputs in {a.out}")
    return EXIT_OK


def _add_discover(sub) -> None:
    from .discovery import EFFECTS, Settings

    p = sub.add_parser("discover", help="find the effect a body model misses in measured biodynamic data",
                       description=(
                           "Find where a body model and measured biodynamic data disagree, name the missing effect, "
                           "and show the gap shrink, with the base model known only within its uncertainty: every "
                           "candidate effect and the base are compared by their Bayesian evidence (Laplace) with the "
                           "base parameters free within their prior.\n\n"
                           "DATA.csv: frequency_hz (Hz, strictly increasing) and any of stht (-), dpmi (N s/m), "
                           "apm (kg) as magnitudes, optional <column>_sd (then the noise is given, else estimated). "
                           "The prior of the base: --base alone holds it exactly; --base with --base-sd, "
                           "--base-prior or --base-ensemble make it uncertain; nothing gives the population prior; "
                           "--reference fits it to a reference condition of the same subject first. Writes "
                           "DIR/verdict.json, DIR/report.md, DIR/discovery.png."),
                       epilog=_epilog("seatvib discover my_data.csv --out disc --base my_fit/parameters.csv --base-sd 0.05",
                                      "seatvib discover condition_B.csv --out disc_B --reference condition_A.csv"))
    p.add_argument("data", metavar="DATA.csv", help="measured data (see above)")
    p.add_argument("-o", "--out", required=True, metavar="DIR", help="output directory")
    p.add_argument("--base", metavar="PARAMS.csv", help="base parameters, CSV parameter,value (m kg, k N/m, c N s/m); "
                                                        "held exactly unless --base-sd is given")
    p.add_argument("--base-sd", type=nonnegative("relative sd"), default=None,
                   help="relative 1 sigma of every base parameter (log-normal), e.g. 0.05")
    p.add_argument("--base-prior", metavar="PRIOR.csv", help="per-parameter prior, CSV parameter,value,sd_log")
    p.add_argument("--base-ensemble", metavar="DRAWS.csv", help="an ensemble of base parameter sets (one row per "
                   "draw, one column per parameter), e.g. the fit's results/fit/ensemble_draws.csv")
    p.add_argument("--reference", metavar="A.csv", help="data of a reference condition of the same subject: the "
                   "base is fitted to it within the prior, and its posterior is the prior here")
    p.add_argument("--total-mass", type=positive("kg", 500.0), default=None,
                   help="body mass in kg (default: the base's masses, or 60.98 kg)")
    p.add_argument("--seed", type=integer(0), default=1, help="random seed (starts, gap test; default 1)")
    p.add_argument("--model", metavar="YAML", default=None, help="base model (default: the packaged paper 6-DoF model)")
    p.add_argument("--candidates", type=_non_empty_list, default=None,
                   help=f"comma-separated subset of {','.join(EFFECTS)}")
    p.add_argument("--population-sd", type=positive("relative sd"), default=Settings.population_sd_log,
                   help="without a base: relative 1 sigma of the population prior around the model's values")
    p.add_argument("--ln-bf-decisive", type=positive("ln B"), default=Settings.ln_bf_decisive,
                   help=f"ln Bayes factor against the base needed to name an effect (default {Settings.ln_bf_decisive:g})")
    p.add_argument("--ln-bf-tie", type=positive("ln B"), default=Settings.ln_bf_tie,
                   help=f"lead over the runner-up needed to tell two candidates apart (default {Settings.ln_bf_tie:g})")
    _quiet(p)
    p.set_defaults(func=cmd_discover, _parser=p)


# ============================================================================ main
def build_parser() -> argparse.ArgumentParser:
    verbs = ["comfort", "road", "fit", "ride", "discover", *PASSTHROUGH]
    p = _Parser(prog="seatvib", description=(
        "seatvib: vertical vibration of a seated car passenger - ISO 2631-1 comfort of a record, ISO 8608 roads, "
        "the body fit of the paper on your own data, full-vehicle rides, discrepancy discovery, and the workflow's "
        "provenance and sweeps. 'seatvib VERB --help' shows the options, input formats and an example."),
        epilog=_epilog("seatvib comfort seatpad.csv --exposure 4h", "seatvib road classify profile.txt",
                       "seatvib ride --road C --speed 70 --out ride_C70"))
    p.add_argument("--version", action="version", version=f"seatvib {__version__}")
    sub = p.add_subparsers(dest="verb", metavar="{" + ",".join(verbs) + "}", parser_class=_Parser)
    _add_comfort(sub)
    _add_road(sub)
    _add_fit(sub)
    _add_ride(sub)
    _add_discover(sub)
    for verb, (_, help_, _, _) in PASSTHROUGH.items():
        sub.add_parser(verb, help=help_, add_help=False)
    return p


def _show_warning(verb: str):
    def show(message, category, filename, lineno, file=None, line=None):
        print(f"seatvib {verb}: warning: {message}", file=sys.stderr)

    return show


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``seatvib`` command; returns the exit status (0 ok, 1 failed check, 2 bad input)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv == ["--version"]:          # without building the parser (which imports the numerics)
        print(f"seatvib {__version__}")
        return EXIT_OK
    parser = build_parser()
    if not argv:
        parser.print_help(sys.stderr)
        return EXIT_BAD_INPUT
    verb = argv[0]
    with warnings.catch_warnings():
        warnings.simplefilter("default")
        warnings.showwarning = _show_warning(verb)
        try:
            if verb in PASSTHROUGH:
                return _run_passthrough(verb, argv[1:])
            try:
                args, extra = parser.parse_known_args(argv)
                if extra:               # reported by the verb's own parser, which shows its usage
                    getattr(args, "_parser", parser).error(f"unrecognized arguments: {' '.join(extra)}")
            except SystemExit as exc:
                return exc.code if isinstance(exc.code, int) else EXIT_BAD_INPUT
            verb = getattr(args, "verb", verb)
            warnings.showwarning = _show_warning(verb)
            return int(args.func(args))
        except (ValueError, OSError) as exc:   # DataError, ModelError, ConfigError, CLIError are ValueErrors
            msg = str(exc).strip() or type(exc).__name__
            if isinstance(exc, OSError) and getattr(exc, "filename", None) and str(exc.filename) not in msg:
                msg = f"{exc.filename}: {msg}"
            print(f"seatvib {verb}: {msg}", file=sys.stderr)
            return EXIT_BAD_INPUT
        except KeyboardInterrupt:
            print(f"seatvib {verb}: interrupted", file=sys.stderr)
            return 130


if __name__ == "__main__":
    raise SystemExit(main())
