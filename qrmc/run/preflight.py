"""Checks `qrmc run` makes before any work: settings, the results folder, and every oracle parsed."""

from __future__ import annotations

import inspect
import math
import os

from qrmc.errors import InputError
from .estimators import ESTIMATORS
from .estimators.intervals import two_sided_z
from .lock import LOCK_NAME
from .results import RESULTS_NAME, SETTINGS_NAME, _int
from .samplers import MODES

__all__ = ["check_settings", "check_estimator_options", "check_workers", "check_results_folder", "parse_oracles",
           "load_noise", "MAX_MC_SHOTS", "MAX_OPTION_INT", "WRITTEN_NAMES"]

# Monte Carlo needs about (z / 2 epsilon)^2 shots for a half-width epsilon at a = 1/2: beyond 10^12
# the run would take days on any device, and past ~10^18 the counts no longer fit 64-bit integers.
MAX_MC_SHOTS = 10**12
MAX_OPTION_INT = 10**7  # --estimator-option: the largest whole number taken
WRITTEN_NAMES = (RESULTS_NAME, SETTINGS_NAME, "summary.json", "lightmap.npy", "lightmap_exact.npy", LOCK_NAME,
                 "image.npy", "image_exact.npy")  # image*: camera scenes


def _real(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def load_noise(path):
    """An Aer NoiseModel from the JSON of NoiseModel.to_dict(); InputError naming the file if not."""
    from qiskit_aer.noise import NoiseModel

    from qrmc.files.jsondoc import parse_json_text, read_regular_bytes

    doc = parse_json_text(read_regular_bytes(path, "noise model"), os.fspath(path), "noise model")
    try:
        return NoiseModel.from_dict(doc)
    except Exception as exc:  # from_dict raises whatever the malformed part provokes
        raise InputError(f"not an Aer noise model (NoiseModel.to_dict() JSON): {type(exc).__name__}: "
                         f"{str(exc)[:200]}", file=os.fspath(path)) from None


def check_workers(workers) -> int:
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise InputError(f"expected a whole number of worker processes >= 1, got {workers!r}", field="--workers")
    return workers


def check_estimator_options(name: str, options) -> None:
    """Each (key, value) a constructor option of the estimator, of its default's type, in range."""
    field = "--estimator-option"
    if not isinstance(options, tuple) or not all(isinstance(o, tuple) and len(o) == 2 and isinstance(o[0], str)
                                                 for o in options):
        raise InputError(f"expected (name, value) pairs, got {options!r}", field=field)
    keys = [k for k, _ in options]
    twice = sorted({k for k in keys if keys.count(k) > 1})
    if twice:
        raise InputError(f"given more than once: {', '.join(twice)}", field=field)
    params = {k: p for k, p in inspect.signature(ESTIMATORS[name].__init__).parameters.items() if k != "self"}
    for key, value in options:
        if key not in params:
            raise InputError(f"{name} has no option {key!r}; its options: {', '.join(params)}", field=field)
        default = params[key].default
        kind = type(default)
        if _int(value) and abs(value) > MAX_OPTION_INT:
            # A count beyond this (shots, points, batch, startup) only exhausts memory or time mid-run.
            raise InputError(f"{name} option {key}: at most {MAX_OPTION_INT:,} in size, got {value}", field=field)
        if kind is bool and not isinstance(value, bool) or kind is int and not _int(value) \
                or kind is str and not isinstance(value, str) \
                or kind is float and not (value is None or _real(value) and math.isfinite(value)):
            raise InputError(f"{name} option {key}: expected {kind.__name__} like its default {default!r}, "
                             f"got {value!r}", field=field)
    try:
        ESTIMATORS[name](**dict(options))
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name} refuses {', '.join(f'{k}={v!r}' for k, v in options)}: {exc}", field=field) \
            from None


def check_settings(settings) -> None:
    """Every RunSettings field, each problem an InputError naming the option."""
    if settings.mode not in MODES:
        raise InputError(f"unknown mode '{settings.mode}'; expected one of {', '.join(MODES)}", field="--mode")
    if settings.estimator not in ESTIMATORS:
        raise InputError(f"unknown estimator {settings.estimator!r}; expected one of {', '.join(sorted(ESTIMATORS))}",
                         field="--estimator")
    check_estimator_options(settings.estimator, settings.estimator_options)
    eps, calls, conf = settings.epsilon, settings.max_oracle_calls, settings.confidence
    if eps is None and calls is None:
        raise InputError("set --epsilon, --max-oracle-calls or both", field="--epsilon")
    if eps is not None and not (_real(eps) and math.isfinite(eps) and 0.0 < eps < 1.0):
        raise InputError(f"expected a target half-width strictly between 0 and 1, got {eps!r}", field="--epsilon")
    if calls is not None and (isinstance(calls, bool) or not isinstance(calls, int) or calls < 1):
        raise InputError(f"expected a whole number of oracle calls >= 1, got {calls!r}", field="--max-oracle-calls")
    if not (_real(conf) and math.isfinite(conf) and 0.0 < conf < 1.0):
        raise InputError(f"expected a confidence level strictly between 0 and 1, got {conf!r}",
                         field="--confidence")
    if isinstance(settings.seed, bool) or not isinstance(settings.seed, int) or settings.seed < 0:
        raise InputError(f"expected a whole number >= 0, got {settings.seed!r}", field="--seed")
    if settings.estimator == "mc" and eps is not None:
        needed = (two_sided_z(conf) / (2 * eps)) ** 2
        if needed > MAX_MC_SHOTS and (calls is None or calls > MAX_MC_SHOTS):
            raise InputError(f"Monte Carlo needs about {needed:.2g} shots per pixel for epsilon {eps:g}, more "
                             f"than the {MAX_MC_SHOTS:.0e} qrmc allows (its error falls as 1/sqrt(N)); use a "
                             "larger --epsilon, a --max-oracle-calls budget or a quantum estimator",
                             field="--epsilon")
    if settings.noise and settings.mode != "circuit":
        raise InputError("a noise model needs --mode circuit", field="--noise")
    if not settings.reuse_states and settings.mode != "circuit":
        raise InputError("running circuits from scratch needs --mode circuit", field="--from-scratch")
    if settings.noise:
        load_noise(settings.noise)


def check_results_folder(folder, out_dir, *, default: bool, names=WRITTEN_NAMES) -> None:
    """The results folder may be written: a folder (or absent), the default one inside the compile
    folder even through links, and no file qrmc writes there a symbolic link."""
    if os.path.lexists(out_dir) and not os.path.isdir(out_dir):
        raise InputError("exists and is not a folder", file=out_dir, field="--out")
    if default:
        root = os.path.realpath(folder)
        real = os.path.realpath(out_dir)
        if os.path.commonpath([root, real]) != root:
            raise InputError(f"is a link that leads outside the compile folder (to {real}); qrmc writes "
                             "through no link: remove it or pass --out", file=out_dir)
    for name in names:
        path = os.path.join(out_dir, name)
        if os.path.islink(path):
            raise InputError(f"is a symbolic link (to {os.readlink(path)}); qrmc never writes through links: "
                             "remove it or use another --out folder", file=path)
        if os.path.lexists(path) and not os.path.isfile(path):
            raise InputError("exists and is not a regular file", file=path)


def parse_oracles(groups: list, *, workers: int = 1, load=None) -> list:
    """One parsed circuit per group (its first entry's file), all of them before any result exists.

    With workers > 1 the parses run in a process pool; the first bad file raises its InputError.
    """
    if load is None:
        from .oracle_files import load_oracle as load
    firsts = [g[0] for g in groups]
    if workers <= 1 or len(firsts) <= 1:
        return [load(e) for e in firsts]
    from concurrent.futures import ProcessPoolExecutor

    with ProcessPoolExecutor(max_workers=min(workers, len(firsts))) as pool:
        results = list(pool.map(_load_or_error, [load] * len(firsts), firsts))
    for res in results:
        if isinstance(res, _Failed):
            raise InputError(res.message, file=res.file, field=res.field, line=res.line)
    return results


class _Failed:
    """An InputError's parts: the exception itself may hold objects that cannot cross processes."""

    def __init__(self, exc: InputError):
        self.message, self.file, self.field, self.line = exc.message, exc.file, exc.field, exc.line


def _load_or_error(load, entry):
    try:
        return load(entry)
    except InputError as exc:
        return _Failed(exc)
