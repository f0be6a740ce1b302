"""Objectives over a run's samples (e_k, u_k at t_k = k*T, k = 1..N), and parsing of the tuner's
options: the search bounds (`--params TAG=LO:HI,...`), fixed values (`--set TAG=V,...`), the
scenarios (`--vary TAG=V1,V2,...`, repeatable) and the trajectory (`--trajectory step:AMP |
sine:AMP:FREQ_HZ | csv:FILE | project`).

- paper: sum over k of (w1*|e_k| + w2*u_k^2)*T, w1 = 0.999, w2 = 0.001 (seed 003 eq 40, seed 004 eq 25;
  their printed y_in^2 is read as u^2: docs/tuning.md);
- iae: sum |e_k|*T; ise: sum e_k^2*T; itae: sum t_k*|e_k|*T.
"""

from __future__ import annotations

import csv
import math

import numpy as np

from softplc.core.errors import SoftPLCError

W1, W2 = 0.999, 0.001
OBJECTIVES = ("paper", "iae", "ise", "itae")
PENALTY = 1e30  # the objective of a failed evaluation: a run that faulted, blew up or ended early, a fit off its domain


def objective(kind: str, t: np.ndarray, e: np.ndarray, u: np.ndarray, period_s: float) -> float:
    """The objective `kind` of samples e, u at times t (s), sample period `period_s`."""
    a = np.abs(e)
    if kind == "paper":
        terms = W1 * a + W2 * np.square(u)
    elif kind == "iae":
        terms = a
    elif kind == "ise":
        terms = np.square(e)
    elif kind == "itae":
        terms = t * a
    else:
        raise SoftPLCError(f"softplc: --objective: unknown objective '{kind}' (known: {', '.join(OBJECTIVES)})")
    return float(math.fsum(terms.tolist()) * period_s)


def _number(text: str, option: str, item: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise SoftPLCError(f"softplc: {option}: '{item}': '{text}' is not a number") from None
    if not math.isfinite(value):
        raise SoftPLCError(f"softplc: {option}: '{item}': '{text}' is not finite")
    return value


def _items(text: str, option: str, example: str) -> list[tuple[str, str]]:
    out = []
    for item in (t.strip() for t in text.split(",")):
        name, eq, value = item.partition("=")
        if not eq or not name.strip() or not value.strip():
            raise SoftPLCError(f"softplc: {option}: '{item}' is not {example}")
        if name.strip().casefold() in {n.casefold() for n, _ in out}:
            raise SoftPLCError(f"softplc: {option}: '{name.strip()}' is given twice")
        out.append((name.strip(), value.strip()))
    return out


def parse_bounds(text: str) -> list[tuple[str, float, float]]:
    """`Kp=0:10,Kd=0:5` -> [(tag, lo, hi), ...]; SoftPLCError (one line) for a malformed item,
    a non-number, an empty range (lo >= hi) or a tag given twice."""
    out = []
    for name, value in _items(text, "--params", "TAG=LO:HI"):
        item = f"{name}={value}"
        lo_text, colon, hi_text = value.partition(":")
        if not colon:
            raise SoftPLCError(f"softplc: --params: '{item}' is not TAG=LO:HI")
        lo, hi = _number(lo_text, "--params", item), _number(hi_text, "--params", item)
        if not lo < hi:
            raise SoftPLCError(f"softplc: --params: '{item}': the low bound must be below the high bound")
        out.append((name, lo, hi))
    return out


def parse_fixed(text: str | None) -> dict[str, float]:
    """`--set TAG=V,...` -> {tag: value}."""
    return {name: _number(value, "--set", f"{name}={value}") for name, value in _items(text, "--set", "TAG=VALUE")} if text else {}


def parse_vary(items: list[str] | None) -> list[dict[str, float]]:
    """`--vary TAG=V1,V2,...` (the option repeated for more tags) -> the scenarios, one {tag: value}
    per combination (the product, the first option's values outermost); [{}] without any."""
    axes: list[tuple[str, list[float]]] = []
    for item in items or []:
        name, eq, values = (part.strip() for part in item.partition("="))
        if not eq or not name or not values or not all(v.strip() for v in values.split(",")):
            raise SoftPLCError(f"softplc: --vary: '{item}' is not TAG=V1,V2,...")
        if name.casefold() in {n.casefold() for n, _ in axes}:
            raise SoftPLCError(f"softplc: --vary: '{name}' is given twice")
        axes.append((name, [_number(v.strip(), "--vary", item) for v in values.split(",")]))
    scenarios: list[dict[str, float]] = [{}]
    for name, values in axes:
        scenarios = [{**sc, name: v} for sc in scenarios for v in values]
    return scenarios


def trajectory(spec: str, period_s: float, samples: int) -> np.ndarray | None:
    """r(t_k) for t_k = k*T, k = 0..samples-1, from a --trajectory SPEC; None for `project`.
    `csv:FILE` is interpolated linearly in its (t, ref) rows (held past its ends)."""
    kind, _, rest = spec.partition(":")
    t = np.arange(samples) * period_s
    if kind == "project" and not rest:
        return None
    if kind == "step":
        return np.full(samples, _number(rest, "--trajectory", spec))
    if kind == "sine":
        amp, _, freq = rest.partition(":")
        return _number(amp, "--trajectory", spec) * np.sin(2 * math.pi * _number(freq, "--trajectory", spec) * t)
    if kind == "csv" and rest:
        ts, rs = read_columns(rest, "--trajectory", ("t", "ref"))
        if np.any(np.diff(ts) <= 0):
            raise SoftPLCError(f"softplc: --trajectory: {rest}: t must increase from row to row")
        return np.interp(t, ts, rs)
    raise SoftPLCError(f"softplc: --trajectory: '{spec}' is not step:AMP, sine:AMP:FREQ_HZ, csv:FILE or project")


_COUNT_WORDS = {2: "two", 3: "three"}


def read_rows(path: str, option: str, columns: tuple[str, ...]) -> tuple[np.ndarray, list[int]]:
    """The first len(columns) numeric columns of a CSV file as an array (a row per data row; a
    header row of names is skipped) and each row's line number; SoftPLCError naming FILE:LINE
    for a row that is not that many finite numbers, or a file with fewer than two rows."""
    n = len(columns)
    rows: list[list[float]] = []
    lines: list[int] = []
    try:
        with open(path, newline="", encoding="utf-8") as f:
            for line, row in enumerate(csv.reader(f), 1):
                if not row or all(not c.strip() for c in row):
                    continue
                try:
                    values = [float(c) for c in row[:n]] if len(row) >= n else None
                except ValueError:
                    if line == 1 and not rows:  # the header
                        continue
                    values = None
                if values is None or not all(math.isfinite(v) for v in values):
                    raise SoftPLCError(f"{path}:{line}: expected {_COUNT_WORDS.get(n, n)} numbers ({', '.join(columns)}), "
                                       f"got '{','.join(row)[:40]}'")
                rows.append(values)
                lines.append(line)
    except OSError as exc:
        raise SoftPLCError(f"softplc: {option}: cannot read '{path}': {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise SoftPLCError(f"softplc: {option}: {path} is not a UTF-8 text file") from None
    if len(rows) < 2:
        raise SoftPLCError(f"softplc: {option}: {path}: needs at least two rows of {', '.join(columns)}")
    return np.array(rows), lines


def read_columns(path: str, option: str, columns: tuple[str, ...]) -> tuple[np.ndarray, ...]:
    """`read_rows`'s columns, one array each."""
    return tuple(read_rows(path, option, columns)[0].T)

