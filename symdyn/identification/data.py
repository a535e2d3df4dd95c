"""Measured data for identification: reading ``data.csv``, checking it, and velocities and
accelerations from positions where they were not recorded.

The file has a header row ``t, q1..qn, tau1..taun`` and optionally ``dq1..dqn`` and
``ddq1..ddqn`` (any column order; names as written here, case and surrounding spaces
ignored).  Time in s, positions in rad (m), torques in N m (N).

Without ``dq``/``ddq`` columns, positions are low-pass filtered without phase lag (a
fourth-order Butterworth filter run forwards and backwards, ``scipy.signal.filtfilt``)
and differentiated by central differences (with ``dq`` given and no ``ddq``, the
velocities are filtered and differentiated).  The torques are left as measured: with a
cut-off well above the trajectory's frequencies the filter does not change the motion,
and filtering the torques as well would smear each Coulomb friction step, which the
model keeps sharp (sign(dq)).  The samples within one cut-off period of either end,
where the filter has no data on one side, are dropped.
"""
from __future__ import annotations

import csv
import io
import math
import warnings
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..errors import SymdynError
from ..files import NotRegularFile, open_regular_file

MAX_BYTES = 500_000_000
#: largest magnitude of a measured value (as of a robot file's numbers): the least squares
#: square them, and 1e300 N m would overflow to a residual of inf
MAX_MAGNITUDE = 1e15


@dataclass(frozen=True)
class Measurements:
    """Samples of a joint trajectory and its torques, each (N, n) (t: (N,)).

    Attributes
    ----------
    t, q, dq, ddq, tau : ndarray
    source : str
        The file (or ``"<memory>"``), for messages.
    derived : str
        ``""`` when dq and ddq were given, else how they were obtained.
    """

    t: np.ndarray
    q: np.ndarray
    dq: np.ndarray | None
    ddq: np.ndarray | None
    tau: np.ndarray
    source: str = "<memory>"
    derived: str = ""

    @property
    def count(self) -> int:
        return len(self.t)

    @property
    def dof(self) -> int:
        return self.q.shape[1]


def _expected(n: int, with_derivatives=False) -> list:
    columns = ["t", *(f"q{i + 1}" for i in range(n))]
    if with_derivatives:
        columns += [f"dq{i + 1}" for i in range(n)] + [f"ddq{i + 1}" for i in range(n)]
    return columns + [f"tau{i + 1}" for i in range(n)]


def read_measurements(path, dof: int) -> Measurements:
    """Read and check ``data.csv`` for a robot of ``dof`` joints.

    Raises
    ------
    SymdynError
        Naming the file and what to change: a missing or extra column, a row that is not
        numbers (NaN, empty, text), time that does not increase.
    """
    path = Path(path)
    label = str(path)
    header, values = _read_table(path, label, dof, _check_header)
    velocity_columns = sum(1 for i in range(dof) if f"dq{i + 1}" in header)
    acceleration_columns = sum(1 for i in range(dof) if f"ddq{i + 1}" in header)
    has_dq, has_ddq = velocity_columns == dof, acceleration_columns == dof
    not_finite = [index + 2 for index in np.flatnonzero(~np.all(np.isfinite(values), axis=1))]
    if not_finite:
        raise SymdynError(f"{label}: rows {_lines(not_finite)} have NaN or infinite values; "
                          "remove those rows (or fill them from their neighbours)")
    huge = [index + 2 for index in np.flatnonzero(np.any(np.abs(values) > MAX_MAGNITUDE,
                                                         axis=1))]
    if huge:
        raise SymdynError(f"{label}: rows {_lines(huge)} have values beyond "
                          f"±{MAX_MAGNITUDE:g} (their squares overflow the least squares): "
                          "check the units")
    column = {name: values[:, j] for j, name in enumerate(header)}

    def block(prefix):
        return np.column_stack([column[f"{prefix}{i + 1}"] for i in range(dof)])

    measurements = Measurements(column["t"], block("q"), block("dq") if has_dq else None,
                                block("ddq") if has_ddq else None, block("tau"), label)
    check_time(measurements)
    return measurements


def _check_header(header, label, dof) -> None:
    """The header's columns: t, q1..qn, tau1..taun, and all or none of dq, ddq."""
    required = set(_expected(dof))
    optional = {f"dq{i + 1}" for i in range(dof)} | {f"ddq{i + 1}" for i in range(dof)}
    missing = [c for c in _expected(dof) if c not in header]
    unknown = [c for c in header if c not in required | optional]
    if missing or unknown:
        found_q = sum(1 for h in header if h.startswith("q") and h[1:].isdigit())
        hint = (f" (the file has {found_q} position columns: is it for another robot?)"
                if found_q and found_q != dof else "")
        parts = []
        if missing:
            parts.append(f"missing {', '.join(missing)}")
        if unknown:
            parts.append(f"unexpected {', '.join(unknown)}")
        raise SymdynError(f"{label}: {'; '.join(parts)}: for a {dof}-joint robot the header is "
                          f"{', '.join(_expected(dof))}, optionally with dq1..dq{dof} and "
                          f"ddq1..ddq{dof}{hint}")
    velocity_columns = sum(1 for i in range(dof) if f"dq{i + 1}" in header)
    acceleration_columns = sum(1 for i in range(dof) if f"ddq{i + 1}" in header)
    if (velocity_columns not in (0, dof) or acceleration_columns not in (0, dof)
            or (acceleration_columns and not velocity_columns)):
        raise SymdynError(f"{label}: give all of dq1..dq{dof} (and then, if you have them, all "
                          f"of ddq1..ddq{dof}), or none of them")


def _open(path: Path, label: str):
    """The CSV file as text (a regular file of at most ``MAX_BYTES``: a FIFO or /dev/zero
    is refused, never waited on or read without end)."""
    try:
        raw = open_regular_file(path, MAX_BYTES)
    except FileNotFoundError:
        raise SymdynError(f"{label}: no such file") from None
    except NotRegularFile as error:
        raise SymdynError(f"{label}: {str(error).rsplit(' is ', 1)[-1]}: the data must be a "
                          "CSV file") from None
    except OSError as error:
        if error.errno == 27:
            raise SymdynError(f"{label}: the file is larger than 500 MB") from None
        raise SymdynError(f"{label}: cannot read the file ({error.strerror or error})") from None
    return io.TextIOWrapper(raw, encoding="utf-8-sig", newline="")


def _is_blank(row) -> bool:
    return not row or (len(row) == 1 and not row[0].strip())


def _read_table(path: Path, label: str, dof: int, check_header) -> tuple:
    """``(header, values)``: the header's names (lower case) and the rows as an (N, width)
    array, read in one streaming pass by numpy's parser (a 200 MB file in seconds, in the
    memory of its numbers); only a file that does not parse is read again, row by row, to
    say which rows are wrong."""
    try:
        with _open(path, label) as text:
            rows = csv.reader(text)
            first = next((row for row in rows if not _is_blank(row)), None)
            if first is None:
                raise SymdynError(f"{label}: the file is empty; expected a header "
                                  f"{', '.join(_expected(dof))}")
            header = [name.strip().lower() for name in first]
            if len(set(header)) != len(header):
                duplicated = sorted({h for h in header if header.count(h) > 1})
                raise SymdynError(f"{label}: column {', '.join(duplicated)} appears twice")
            check_header(header, label, dof)
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")           # "input contained no data"
                    values = np.loadtxt(text, delimiter=",", comments=None, ndmin=2,
                                        dtype=float, quotechar='"')
            except ValueError:
                values = None
    except UnicodeDecodeError as error:
        raise SymdynError(f"{label}: cannot read the file ({error})") from None
    if values is None or (values.size and values.shape[1] != len(header)):
        return header, _rows_one_by_one(path, label, len(header))
    return header, values.reshape(-1, len(header))


def _rows_one_by_one(path: Path, label: str, width: int) -> np.ndarray:
    """The rows of a file numpy's parser refused (blank lines of spaces, say), read row by
    row; or the error that names the rows that are not ``width`` numbers."""
    bad_width, bad_value, values = [], [], []
    with _open(path, label) as text:
        rows = (row for row in csv.reader(text) if not _is_blank(row))
        next(rows, None)
        for index, row in enumerate(rows):
            if len(row) != width:
                bad_width.append(index + 2)
                continue
            try:
                values.append([float(x) for x in row])
            except ValueError:
                bad_value.append(index + 2)
    if bad_width:
        raise SymdynError(f"{label}: rows {_lines(bad_width)} do not have {width} values like "
                          "the header; fix or remove them")
    if bad_value:
        raise SymdynError(f"{label}: rows {_lines(bad_value)} have values that are not "
                          "numbers; fix or remove them")
    return np.array(values, dtype=float).reshape(-1, width)


def _lines(numbers, shown=8) -> str:
    text = ", ".join(str(n) for n in numbers[:shown])
    return text + (f" and {len(numbers) - shown} more" if len(numbers) > shown else "")


def check_time(measurements: Measurements) -> None:
    """Time must increase strictly."""
    steps = np.diff(measurements.t)
    if measurements.count < 2:
        raise SymdynError(f"{measurements.source}: only {measurements.count} samples")
    backwards = np.flatnonzero(steps <= 0)
    if backwards.size:
        raise SymdynError(f"{measurements.source}: time does not increase at rows "
                          f"{_lines([int(i) + 3 for i in backwards])}; sort the rows by t and "
                          "remove repeated samples")


def from_arrays(t, q, tau, dq=None, ddq=None, source="<memory>") -> Measurements:
    """Measurements from arrays (t: (N,), the others (N, n)), checked like a file."""
    t = np.asarray(t, dtype=float).ravel()
    arrays = [np.atleast_2d(np.asarray(x, dtype=float)) if x is not None else None
              for x in (q, dq, ddq, tau)]
    for name, array in zip(("q", "dq", "ddq", "tau"), arrays):
        if array is None:
            continue
        if array.shape[0] != len(t) or array.shape != arrays[0].shape:
            raise SymdynError(f"{source}: {name} has shape {array.shape}; expected "
                              f"({len(t)}, {arrays[0].shape[1]})")
        if not np.all(np.isfinite(array)):
            rows = np.flatnonzero(~np.all(np.isfinite(array), axis=1))
            raise SymdynError(f"{source}: samples {_lines([int(r) for r in rows])} of {name} "
                              "are NaN or infinite; remove them")
        if np.abs(array).max(initial=0.0) > MAX_MAGNITUDE:
            rows = np.flatnonzero(np.any(np.abs(array) > MAX_MAGNITUDE, axis=1))
            raise SymdynError(f"{source}: samples {_lines([int(r) for r in rows])} of {name} "
                              f"are beyond ±{MAX_MAGNITUDE:g}: check the units")
    if not np.all(np.isfinite(t)):
        raise SymdynError(f"{source}: t has NaN or infinite values")
    measurements = Measurements(t, arrays[0], arrays[1], arrays[2], arrays[3], source)
    check_time(measurements)
    return measurements


def differentiate(measurements: Measurements, cutoff: float | None = None,
                  order: int = 4) -> Measurements:
    """Velocities and accelerations where the data has none (see the module notes).

    Parameters
    ----------
    cutoff : float, optional
        Cut-off frequency of the low-pass filter in Hz (default: a fifth of the sample
        rate, at most 20 Hz).  Choose it a few times above the highest frequency of the
        trajectory (``symdyn excite``: harmonics / period) and below the noise.
    order : int
        Order of the Butterworth filter.
    """
    if measurements.dq is not None and measurements.ddq is not None:
        return measurements
    try:
        from scipy.signal import butter, filtfilt
    except ImportError:
        raise SymdynError("velocities and accelerations from positions need scipy: "
                          "pip install 'symdyn[identify]'") from None
    t = measurements.t
    steps = np.diff(t)
    step = float(np.median(steps))
    if np.max(np.abs(steps - step)) > 1e-3 * step + 1e-9:
        raise SymdynError(f"{measurements.source}: the samples are not evenly spaced in time "
                          f"(steps from {steps.min():.6g} to {steps.max():.6g} s); resample the "
                          "data evenly, or give dq and ddq columns")
    rate = 1.0 / step
    if cutoff is None:
        cutoff = min(rate / 5.0, 20.0)
    if not (0 < cutoff < rate / 2):
        raise SymdynError(f"--cutoff: {cutoff:g} Hz must be between 0 and half the sample "
                          f"rate ({rate / 2:g} Hz)")
    margin = int(math.ceil(rate / cutoff))
    if measurements.count <= 4 * margin + 3 * (order + 1):
        raise SymdynError(f"{measurements.source}: {measurements.count} samples are too few to "
                          f"filter at {cutoff:g} Hz ({rate:g} Hz sampling); record longer or "
                          "give dq and ddq columns")
    numerator, denominator = butter(order, cutoff / (rate / 2))
    q = filtfilt(numerator, denominator, measurements.q, axis=0)
    if measurements.dq is not None:
        dq = filtfilt(numerator, denominator, measurements.dq, axis=0)
    else:
        dq = np.gradient(q, t, axis=0)
    ddq = np.gradient(dq, t, axis=0)
    keep = slice(margin, measurements.count - margin)
    what = "ddq from dq" if measurements.dq is not None else "dq, ddq from q"
    return replace(measurements, t=t[keep], q=q[keep], dq=dq[keep], ddq=ddq[keep],
                   tau=measurements.tau[keep],
                   derived=f"{what}: zero-phase Butterworth low-pass (order {order}, "
                           f"{cutoff:g} Hz at {rate:g} Hz sampling) and central differences; "
                           f"{margin} samples dropped at each end")
