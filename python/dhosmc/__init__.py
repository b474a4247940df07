"""dhosmc: delayed higher-order sliding mode control (Python interface).

The compiled core (dhosmc._core) binds the C++ library; this package adds simulate() for
scenario files or dicts. Errors are dhosmc.InputError (a ValueError), dhosmc.NumericalError
(a RuntimeError) and dhosmc.IoError (an OSError), with the messages of the dhosmc command-line
program.
"""

import os

from . import _core
from ._core import (  # noqa: F401
    MAX_ORDER,
    ControlSample,
    Controller,
    DelayedHosmc,
    FirstOrderSmc,
    HomogeneousNorm,
    Hosmc,
    InputError,
    IoError,
    LinearFeedback,
    NumericalError,
    QuasiContinuous,
    SuperTwisting,
    Twisting,
    certify,
    controller_kinds,
    controller_parameter_cases,
    controller_parameters,
    design_homogeneous,
    design_lmi,
    design_spec,
    design_to_json,
    dilation,
    dilation_generator,
    input_vector,
    make_controller,
    read_design,
    shift_matrix,
)
from ._toml import to_toml

__all__ = [name for name in dir(_core) if not name.startswith("_")] + [
    "norm",
    "simulate",
    "sweep",
    "to_toml",
]
__version__ = "0.1.0"


def norm(P, y, **options):
    """V(y) of eq. (Q) for P: a float for y of shape (n,), an array for rows y of shape (m, n)."""
    return HomogeneousNorm(P, **options)(y)


def simulate(scenario, overrides=(), *, every=None, allow_divergence=False):
    """Simulates every controller of a scenario, as `dhosmc simulate` does.

    scenario: the path of a scenario file (TOML), or a dict with the same tables
        ({"plant": {...}, "signals": {...}, "simulation": {...}, "controller": [{...}, ...]}).
        A dict is converted to TOML text (dhosmc.to_toml) and read exactly like a file, so it is
        validated with the same messages; a relative "design" path in it is relative to the
        current directory.
    overrides: "key=value" strings, as --set of the command line (e.g. "simulation.step=1e-3").
    every: keep every k-th sample (default: the scenario's [output] every).
    allow_divergence: if False (default), a diverged loop raises NumericalError with the CLI's
        message (the results are its attribute `result`); if True, the results are returned and
        each controller's metrics say whether it diverged.

    Returns a dict: order, seed, step, duration, every, table (the CLI's metrics table),
    metrics ({name: the metrics.json entry}) and controllers ({name: {kind, t, x, y, u, d, V, psi,
    metrics}}) with t, u, d, V, psi of shape (N,) and x, y of shape (N, n); a controller with an
    observer also has xhat of shape (N, n), the estimate x̂ (the CSV's xhat1..xhatn), and with a
    [reference] every controller has x_ref of shape (N, n) (the CSV's xref1..xrefn). kind is the
    scenario's ("lqr" for a kind = "lqr" law). The samples are the rows of the CLI's CSV files.
    """
    if isinstance(scenario, dict):
        source, is_text = to_toml(scenario), True
    elif isinstance(scenario, (str, os.PathLike)):
        source, is_text = os.fspath(scenario), False
    else:
        raise TypeError("scenario must be a path or a dict")
    if isinstance(overrides, str):
        overrides = [overrides]
    return _core._simulate(source, is_text, list(overrides), every, allow_divergence)


def _toml_value(v):
    """A grid value as TOML text (strings are taken as TOML already if they parse, else quoted)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return v
    return to_toml({"v": v}).split("=", 1)[1].strip()


def sweep(scenario, grid=None, *, seeds=1, overrides=(), threads=0):
    """Monte-Carlo sweep in memory, the runs of `dhosmc sweep` (same seeds, same metrics).

    scenario: path of a scenario file, or a dict (written to a temporary TOML file).
    grid: {key: [values]} with scenario keys as in --set (e.g. {"signals.w_scale": [0.1, 1]});
        the cartesian product, the last key fastest. Strings are TOML text ('"rk4"' for a string).
    Returns {points: [{key: value}], controllers: [names], metrics: [names],
    values: array of shape (points, seeds, controllers, metrics)}. A point's value is the one
    given, a TOML number given as text as an int or a float ('1.02' -> 1.02), other text as is.
    A controller the grid does not touch is simulated once per seed, its values repeated at
    every point (the same numbers a run at each point gives).
    """
    import tempfile

    given = [(k, list(vs)) for k, vs in (grid or {}).items()]
    grid = [(k, [_toml_value(v) for v in vs]) for k, vs in given]
    if isinstance(overrides, str):
        overrides = [overrides]
    if isinstance(scenario, dict):
        with tempfile.NamedTemporaryFile("w", suffix=".toml", delete=False) as f:
            f.write(to_toml(scenario))
        try:
            result = _core._sweep(f.name, grid, seeds, list(overrides), threads)
        finally:
            os.unlink(f.name)
    else:
        result = _core._sweep(os.fspath(scenario), grid, seeds, list(overrides), threads)
    values = {k: {t: _grid_number(v) for t, v in zip(ts, vs)}
              for (k, vs), (_, ts) in zip(given, grid)}
    result["points"] = [{k: values[k][t] for k, t in p.items()} for p in result["points"]]
    return result


def _grid_number(v):
    """A grid value as given; TOML text of an integer or float as that number."""
    if not isinstance(v, str):
        return v
    import tomllib

    try:
        parsed = tomllib.loads("v = " + v)["v"]
    except (tomllib.TOMLDecodeError, KeyError):
        return v
    return parsed if isinstance(parsed, (int, float)) and not isinstance(parsed, bool) else v


def tune(scenario, vary, minimize, *, subject_to=(), seeds=1, evaluations=200, global_points=0,
         controller="", aggregate="mean", overrides=(), threads=0, out=None, figures=False):
    """Tune one controller's keys, as `dhosmc tune` does (docs/tune.md): the same search, seeds
    and results.

    vary: {key: (lo, hi)} or {key: (lo, hi, "log")}, scenario keys as in --set.
    minimize: a metric name or a list of them (the first is optimized; all form the Pareto front).
    subject_to: strings "metric<=value" / "metric>=value". global_points: Halton points (0: half
    the budget). out: a folder for the journal (a rerun resumes) and the files of `dhosmc tune`
    (figures draws pareto.png); None keeps nothing.
    Returns {keys, metrics, controller, x: (E, keys), values: (E, metrics) aggregated over the
    seeds, stage, feasible, violation, best (index or None), best_violation, pareto (indices),
    local_algorithm, local_result, from_journal, run_seeds}.
    """
    if isinstance(minimize, str):
        minimize = [minimize]
    if isinstance(subject_to, str):
        subject_to = [subject_to]
    if isinstance(overrides, str):
        overrides = [overrides]
    args = []
    for k, r in vary.items():
        r = list(r)
        text = f"{k}={float(r[0])!r}:{float(r[1])!r}"
        if len(r) == 3:
            text += ":" + str(r[2])
        args.append(text)
    call = (args, list(minimize), list(subject_to), seeds, evaluations, global_points, controller,
            aggregate, list(overrides), threads, "" if out is None else os.fspath(out), figures)
    if isinstance(scenario, dict):
        import tempfile

        with tempfile.NamedTemporaryFile("w", suffix=".toml", delete=False) as f:
            f.write(to_toml(scenario))
        try:
            return _core._tune(f.name, *call)
        finally:
            os.unlink(f.name)
    return _core._tune(os.fspath(scenario), *call)
