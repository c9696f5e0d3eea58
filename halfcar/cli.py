"""Command line: ``halfcar paper``, ``rms``, ``ride``, ``design``, ``equations``, ``models``.

``halfcar paper`` reproduces the seed paper's results into a folder.

``halfcar ride MODEL --road C --speed 20`` reports comfort, road holding and
suspension travel on an ISO 8608 road under the road input (:mod:`halfcar.ride`).

``halfcar design MODEL --minimize OUTPUT --over NAME=LOW:HIGH`` finds the
best suspension within RMS limits (:mod:`halfcar.design_command`).

``halfcar rms`` with no arguments evaluates Table 2's car (the model's
defaults) under each of the paper's damping cases and prints the RMS of
every pair of each, then the ISO 2631-1 comfort reaction to each Wk-weighted
``a_w``.  ``--road C --speed 20`` sets ``S0`` from an ISO 8608 road.

Exit status: 0 on success; 1 when a result is NaN or +inf (each cause
explained on stderr in one line, by the rules of :mod:`halfcar.problems`;
``--errors ignore`` prints the table and exits 0) or an output is refused;
2 for a usage error (unknown model, case or parameter, bad syntax), as
argparse does.
"""

from __future__ import annotations

import argparse
import importlib
import math
import os
import signal
import sys
import threading
from collections.abc import Sequence
from pathlib import Path
from typing import NoReturn

import numpy as np

from halfcar import design_command, problems
from halfcar.catalogue import Model, model, models
from halfcar.comfort import verdict
from halfcar.evaluate import mean_square
from halfcar.road import CLASSES, iso8608
from halfcar.staging import MARKER
from halfcar.units import squared

USAGE_ERROR = 2
"""Exit status of a usage error, as argparse's."""
RESULT_ERROR = 1
"""Exit status when a result is NaN or +inf, or an output is refused."""


def _usage_error(command: str, message: str) -> NoReturn:
    """Say what is wrong in one line and exit with :data:`USAGE_ERROR`."""
    print(f"halfcar {command}: error: {message}", file=sys.stderr)
    raise SystemExit(USAGE_ERROR)


def _find_model(command: str, name: str) -> Model:
    try:
        return model(name)
    except ValueError as exc:
        _usage_error(command, str(exc))


def _version() -> str:
    """The installed distribution's version."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("halfcar-rms")
    except PackageNotFoundError:  # pragma: no cover - running from an uninstalled tree
        return "unknown (halfcar-rms is not installed)"


def _assignment(text: str) -> tuple[str, float]:
    name, sep, value = text.partition("=")
    if not sep or not name:
        raise argparse.ArgumentTypeError(f"expected NAME=VALUE, got {text!r}")
    try:
        return name.strip(), float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{name}: {value!r} is not a number") from None


def _columns(m: Model, cases: list[str], overrides: dict[str, float]) -> list[tuple[str, dict]]:
    """(label, parameters) of each column to evaluate."""
    missing = [p.name for p in m.parameters if p.required and p.name not in overrides]
    if not cases and missing:
        if not m.cases:
            _usage_error("rms", f"model {m.name!r} needs {', '.join(missing)} (--set)")
        cases = [c.name for c in m.cases]
    if not cases:
        return [("given", dict(overrides))]
    columns = []
    for name in dict.fromkeys(cases):  # a case given twice is one column
        try:
            case = m.case(name)
        except ValueError as exc:
            _usage_error("rms", str(exc))
        columns.append((name, {**case.values, **overrides}))
    return columns


def _input_rows(m: Model, speed: float | None) -> list[str]:
    """The inputs ``halfcar rms`` tabulates: the model's input types and, with a road's
    speed, the road input it declares where that is a delayed one (a half car's rear axle
    a wheelbase behind the front)."""
    delayed = speed is not None and m.road is not None and m.delayed(m.road) is not None
    return [*m.input_names, *([m.road] if delayed else [])]


def _delayed_rows(m: Model, rows: list[str], speed: float | None) -> dict[str, dict]:
    """Each delayed input among ``rows`` with its own parameters (its speed) at ``speed``."""
    return {name: {m.speed_parameter(name): speed} for name in rows if m.delayed(name)}


def _evaluate(
    m: Model, columns: list[tuple[str, dict]], S0: float, delayed: dict[str, dict]
) -> list[np.ndarray]:
    """Mean squares (input row, output) of each column: the input types' rows, then each
    ``delayed`` input's at its own parameters (:func:`_delayed_rows`); NaN and +inf are
    explained separately."""
    results = []
    for _, params in columns:
        values = mean_square(m, S0=S0, errors="ignore", **params)
        for name, own in delayed.items():
            row = mean_square(m, name, S0=S0, errors="ignore", **own, **params)
            values = np.vstack([values, row])
        results.append(values)
    return results


def _quantity(m: Model, name: str, value: float) -> str:
    return f"{name} = {value:g} {m.units[name]}"


def _cause_line(m: Model, cause: problems.Cause, values: dict[str, float]) -> str:
    """The parameters of ``cause`` with their values and units, its rule and its result."""
    named = ", ".join(_quantity(m, name, values[name]) for name in cause.parameters)
    if cause.kind == "unstable" and not named:
        return f"{cause.rule}, with no parameter <= 0 (the damping law destabilises it); +inf"
    return f"{named}: {cause.rule}; {cause.result}" if named else f"{cause.rule}; {cause.result}"


def _where(labels: list[str], total: int) -> str:
    if total > 3 and len(labels) == total:
        return f"all {total} cases"
    return ("case " if len(labels) == 1 else "cases ") + ", ".join(labels)


def explain(
    m: Model,
    columns: list[tuple[str, dict]],
    S0: float,
    results: list[np.ndarray],
    own: dict[str, float] | None = None,
) -> list[str]:
    """One line per cause of a NaN or +inf result over all columns, saying where it occurs.

    E.g. ``m_s = -730 kg: must be > 0; NaN in all 6 cases``.  The rules are
    :func:`halfcar.problems.causes`.  ``own``, where ``results`` have a delayed
    input's row, are that input's parameters (its speed).
    """
    found: dict[str, list[str]] = {}
    for (label, params), result in zip(columns, results, strict=True):
        values = {**m.defaults, **params, "S0": S0, **(own or {})}
        for cause in problems.causes(m, values, result):
            found.setdefault(_cause_line(m, cause, values), []).append(label)
    return [f"{line} in {_where(labels, len(columns))}" for line, labels in found.items()]


def _format_table(
    m: Model, rows: list[str], columns: list[tuple[str, dict]], values: list, square: bool
) -> str:
    if not square:
        values = [np.sqrt(v) for v in values]
    labels = [label for label, _ in columns]
    widths = [max(11, len(label)) for label in labels]
    width = max(18, *(len(y.name) for y in m.outputs))
    head = f"{'input':8s} {'output':{width}s} {'unit':10s}" + "".join(
        f" {label:>{w}s}" for label, w in zip(labels, widths, strict=True)
    )
    lines = [head, "-" * len(head)]
    for i, t in enumerate(rows):
        for j, y in enumerate(m.outputs):
            unit = squared(y.unit) if square else y.unit
            cells = "".join(f" {v[i, j]:>{w}.6g}" for v, w in zip(values, widths, strict=True))
            lines.append(f"{t:8s} {y.name:{width}s} {unit:10s}{cells}")
    return "\n".join(lines)


def _comfort_lines(
    m: Model, rows: list[str], columns: list[tuple[str, dict]], values: list
) -> list[str]:
    """ISO 2631-1 Annex C's words for each Wk-weighted RMS (vertical ``a_w`` in m/s^2).

    Annex C's bands are for vertical comfort, so only Wk outputs get them;
    We (rotational) and Wf (motion sickness) have no such words.  A NaN or
    +inf result (no ride to judge) gets none either.
    """
    wk = [(j, y) for j, y in enumerate(m.outputs) if y.weighting == "Wk"]
    output_width = max((len(y.name) for _, y in wk), default=0)
    case_width = max(len(label) for label, _ in columns)
    lines = []
    for i, t in enumerate(rows):
        for j, y in wk:
            for (label, _), v in zip(columns, values, strict=True):
                a_w = float(np.sqrt(v[i, j]))
                words = verdict(a_w)
                lines.append(
                    f"{t:8s} {y.name:{output_width}s} {label:>{case_width}s} "
                    f"{a_w:11.4g} {y.unit}  {words}"
                )
    return lines


def _describe_parameters(m: Model, columns: list[tuple[str, dict]]) -> str:
    given = {name for _, params in columns for name in params}
    fixed = [
        f"{p.name} = {p.default:g} {p.unit}"
        for p in m.parameters
        if p.default is not None and p.name not in given
    ]
    lines = [f"{m.name}: {m.title}"]
    if fixed:
        lines.append("  defaults: " + ", ".join(fixed))
    for label, params in columns:
        values = ", ".join(_quantity(m, k, v) for k, v in params.items())
        lines.append(f"  {label}: {values}")
    return "\n".join(lines)


DEFAULT_MODEL = "half_car_2dof"
"""``halfcar rms``'s model without one named: the seed's."""


def _add_model_argument(command: argparse.ArgumentParser, default: str | None) -> None:
    """The model, positional (``halfcar ride MODEL``) or as ``--model MODEL``: every
    command takes both, so neither spelling is a trap."""
    shown = f" (default: {default})" if default else ""
    command.add_argument(
        "model", nargs="?", help=f"model name, one of {', '.join(models())}{shown}"
    )
    command.add_argument("--model", dest="model_option", metavar="MODEL", help="the same, by name")


def _chosen_model(command: str, args: argparse.Namespace, default: str | None = None) -> Model:
    """The model named by ``MODEL`` or ``--model MODEL`` (one of them, or both alike), else
    ``default``; a usage error without one."""
    given = [name for name in (args.model, args.model_option) if name is not None]
    if len(set(given)) > 1:
        _usage_error(command, f"two models named: {given[0]} and --model {given[1]}")
    if not given and default is None:
        _usage_error(command, f"name a model, one of {', '.join(models())}")
    return _find_model(command, given[0] if given else default)


def _command_rms(args: argparse.Namespace) -> int:
    m = _chosen_model("rms", args, DEFAULT_MODEL)
    overrides = dict(args.set)
    unknown = sorted(set(overrides) - set(m.parameter_names))
    if unknown:
        _usage_error(
            "rms",
            f"unknown parameter {', '.join(unknown)} for {m.name}; "
            f"valid: {', '.join(m.parameter_names)}",
        )
    columns = _columns(m, args.case, overrides)
    S0, source, speed = _input_density(args)
    rows = _input_rows(m, speed)
    delayed = _delayed_rows(m, rows, speed)
    results = _evaluate(m, columns, S0, delayed)
    own = {k: v for d in delayed.values() for k, v in d.items()}
    problems_found = [] if args.errors == "ignore" else explain(m, columns, S0, results, own)
    if problems_found and args.errors == "raise":
        for line in problems_found:
            print(f"halfcar rms: {line}", file=sys.stderr)
        return RESULT_ERROR
    if args.json or args.csv:
        return _print_rms_data(m, args, rows, columns, results, S0, speed, problems_found)
    what = "mean square" if args.mean_square else "RMS"
    print(_describe_parameters(m, columns))
    print(f"{_quantity(m, 'S0', S0)} (two-sided white input velocity{source})\n")
    print(f"{what} responses")
    print(_format_table(m, rows, columns, results, args.mean_square))
    if own and len(rows) > 1:
        print("\nThe rows' inputs, each with this S0 (the road input as halfcar ride takes it):")
        for t in (*m.inputs, *m.delayed_inputs):
            if t.name in rows:
                print(f"  {t.name}: {t.description}")
    # Annex C's reactions are to a_w, an RMS, under a real input.
    comfort = [] if args.mean_square else _comfort_lines(m, rows, columns, results)
    if comfort and not source and args.S0 is None:
        print(
            "\nISO 2631-1 comfort: the a_w above are for the paper's unit input S0, not a "
            "road; give --road CLASS --speed V (or --S0) for the comfort reaction"
        )
    elif comfort:
        print("\nISO 2631-1 comfort (Annex C) of each Wk-weighted RMS a_w")
        print("\n".join(comfort))
        if m.comfort is not None:
            print(f"\nThe model's comfort point, where the occupant sits: {m.comfort}")
    sys.stdout.flush()  # the table before the explanations, when both go to a terminal
    for line in problems_found:
        print(f"halfcar rms: {line}", file=sys.stderr)
    return RESULT_ERROR if problems_found else 0


def _print_rms_data(
    m: Model,
    args: argparse.Namespace,
    rows: list[str],
    columns: list[tuple[str, dict]],
    results: list[np.ndarray],
    S0: float,
    speed: float | None,
    problems_found: list[str],
) -> int:
    """``halfcar rms --json`` or ``--csv``: the table's numbers, then the causes on stderr."""
    import json

    from halfcar import rms_report

    if args.json:
        road = None if args.road is None else {"class": args.road.upper(), "speed": speed}
        data = rms_report.as_json(m, rows, columns, results, S0, road, args.mean_square)
        print(json.dumps(data, indent=2))
    else:
        print(rms_report.as_csv(m, rows, columns, results, args.mean_square), end="")
    sys.stdout.flush()
    for line in problems_found:
        print(f"halfcar rms: {line}", file=sys.stderr)
    return RESULT_ERROR if problems_found else 0


def _input_density(args: argparse.Namespace) -> tuple[float, str, float | None]:
    """``S0`` [(m/s)^2 per rad/s] from ``--S0``, or from ``--road`` and ``--speed``; its
    description; the speed [m/s] (None without a road)."""
    if args.road is None:
        if args.speed is not None:
            _usage_error("rms", "--speed needs --road (an ISO 8608 class)")
        return (1.0 if args.S0 is None else args.S0), "", None
    if args.S0 is not None:
        _usage_error("rms", "give --S0 or --road, not both")
    speed = 20.0 if args.speed is None else args.speed
    if not (math.isfinite(speed) and speed > 0.0):
        _usage_error("rms", f"--speed must be a finite speed > 0 in m/s, got {speed:g}")
    try:
        S0 = float(iso8608(args.road, speed))
    except ValueError as exc:
        _usage_error("rms", str(exc))
    return S0, f": ISO 8608 class {args.road.upper()} road at {speed:g} m/s", speed


def _import_optional(what: str, module: str, extra: str = "paper"):
    """Import ``module``, which needs ``extra``'s packages, or exit saying which to install
    (``what`` names the command); a missing module of the project's own is an error."""
    try:
        return importlib.import_module(module)
    except ModuleNotFoundError as exc:
        from halfcar.extras import install_hint, needs

        if not needs(extra, exc.name):
            raise
        raise SystemExit(
            f"{what} needs {exc.name}, which is not installed: {install_hint(extra)}"
        ) from None


def _command_paper(args: argparse.Namespace) -> int:
    from halfcar.staging import OutputError
    from halfcar.status import Status

    reproduce = _import_optional("halfcar paper", "halfcar.paper").reproduce
    try:
        with Status("halfcar paper"):
            written = reproduce(args.out, overwrite=args.overwrite)
    except OutputError as exc:
        raise SystemExit(f"halfcar paper: {exc}") from None
    print(f"wrote {len(written)} files to {Path(args.out).absolute()}:")
    for path in written:
        print(f"  {path.name}")
    return 0


def _command_equations(args: argparse.Namespace) -> int:
    m = _chosen_model("equations", args)
    if not args.pdf:
        if args.out is not None or args.overwrite:
            _usage_error("equations", "--out and --overwrite need --pdf (Markdown goes to stdout)")
        print(m.markdown(), end="")
        return 0
    from halfcar import equations_pdf
    from halfcar.staging import OutputError, check_file_target, write_file

    if args.out is not None and (not args.out or args.out.endswith(("/", os.sep))):
        _usage_error("equations", f"--out {args.out!r} is not a file name (give e.g. car.pdf)")
    target = Path(args.out or f"{m.name}.pdf")
    owned, writer = equations_pdf.is_sealed, equations_pdf.WRITER
    try:  # refuse before the (slow) LaTeX run; write_file checks again
        from halfcar.status import Status, step

        check_file_target(target, owned, writer, args.overwrite)
        with Status("halfcar equations"):
            step("running LaTeX")
            pdf = equations_pdf.build(m)
        written = write_file(target, pdf, owned, writer, args.overwrite)
    except (OutputError, equations_pdf.PdfError) as exc:
        raise SystemExit(f"halfcar equations: {exc}") from None
    print(f"wrote {written}")
    return 0


def _command_models(args: argparse.Namespace) -> int:
    for name in models():
        m = model(name)
        print(f"{name} (order {m.order}): {m.title}")
        print(f"  source: {m.source}")
        for p in m.parameters:
            default = "required" if p.default is None else f"default {p.default:g}"
            print(f"  {p.name:8s} [{p.unit}] {p.description} ({default})")
        print(f"  inputs:  {', '.join((*m.input_names, *m.delayed_names))}")
        for d in m.delayed_inputs:
            own = ", ".join(f"{p.name} [{p.unit}]" for p in d.parameters)
            print(f"    {d.name}, with {own}: {d.description}")
        print(f"  outputs: {', '.join(m.output_names)}")
        print(f"  cases:   {', '.join(c.name for c in m.cases)}")
        for line in _role_lines(m):
            print(f"  {line}")
    return 0


def _role_lines(m: Model) -> list[str]:
    """What the declaration says each part is: ``halfcar models``' last lines for ``m``."""
    lines = [f"comfort: {m.comfort or 'none declared'}; road input: {m.road or 'none declared'}"]
    for d in m.dampers:
        spring = f", spring {d.spring}" if d.spring else ""
        travel = f", travel {d.travel}" if d.travel else ""
        lines.append(f"damper {d.name}: {d.c_on}, {d.c_off}{spring}{travel}")
    loads = m.static_loads()
    for t in m.tyres:
        lines.append(f"tyre {t.name}: load {t.load}, static {float(loads[t.name]):.5g} N")
    if m.masses:
        lines.append("masses: " + ", ".join(f"{w.name} {w.parameter}" for w in m.masses))
    return lines


def _ride_columns(m: Model, args: argparse.Namespace) -> list[tuple[str, dict]]:
    """The cars ``halfcar ride`` compares: each --case, else passive and semi-active at --zeta."""
    from halfcar import ride

    overrides = dict(args.set)
    unknown = sorted(set(overrides) - set(m.parameter_names))
    if unknown:
        _usage_error(
            "ride",
            f"unknown parameter {', '.join(unknown)} for {m.name}; "
            f"valid: {', '.join(m.parameter_names)} (the speed is --speed)",
        )
    if args.case:
        if args.zeta is not None:
            _usage_error("ride", "give --case or --zeta, not both")
        columns = []
        for name in dict.fromkeys(args.case):
            try:
                case = m.case(name)
            except ValueError as exc:
                _usage_error("ride", str(exc))
            columns.append((name, {**case.values, **overrides}))
        return columns
    zeta = RIDE_ZETA if args.zeta is None else args.zeta
    if not (np.isfinite(zeta) and zeta > 0):
        _usage_error("ride", f"--zeta must be a damping ratio > 0, got {zeta:g}")
    values = {**m.defaults, **overrides}
    # Every parameter given or defaulted: the springs and masses --zeta reads, and any
    # other outside the model (a damper below zero), named rather than blamed on them.
    outside = [
        f"{_quantity(m, p.name, values[p.name])}: {rule}"
        for p in m.parameters
        if p.name in values
        and (rule := problems.domain_rule(m, p.name, float(values[p.name]), p.domain))
    ]
    if outside:
        _usage_error(
            "ride",
            "--zeta takes the damping from the springs and the masses they carry, which "
            f"need a car inside the model: {'; '.join(outside)}; give the dampers with --case "
            "(and --set to change them)",
        )
    try:
        corners = ride.corners(m, overrides)
    except ValueError as exc:
        _usage_error(
            "ride", f"{exc}: --zeta cannot set its damping; give --case (and --set to change it)"
        )
    undamped = [
        f"{_quantity(m, c.damper.spring, float(c.spring_rate))} carrying {float(c.mass):g} kg"
        for c in corners
        if not float(c.spring_rate) * float(c.mass) >= 0
    ]
    if undamped:
        _usage_error(
            "ride",
            "--zeta sets c_s = 2 zeta sqrt(k m) on each damper's spring k and the mass m it "
            f"carries at rest, which needs k m >= 0: not so for {'; '.join(undamped)}; give the "
            "dampers with --case (and --set to change them)",
        )
    return [
        (ride.SYSTEM_LABELS[system], {**ride.damping(m, zeta, system, overrides), **overrides})
        for system in ride.SYSTEMS
    ]


RIDE_ZETA = 0.3
"""``halfcar ride``'s damping ratio without --case or --zeta (a passenger car's)."""


def _ride_problems(m: Model, report) -> list[str]:
    """One line per cause of a NaN or +inf number of the report, with the speeds it occurs at."""
    found: dict[str, list[str]] = {}
    for column in report.columns:
        for k, speed in enumerate(report.speeds):
            results = column.raw[:, k]
            if np.all(np.isfinite(results)):
                continue
            values = {**m.defaults, **column.parameters, "S0": float(report.S0[k])}
            if (name := m.speed_parameter(m.road)) is not None:
                values[name] = float(speed)
            for cause in problems.causes(m, values, results):
                line = _cause_line(m, cause, values)
                found.setdefault(line, []).append(f"{column.label} at {speed:g} m/s")
    return [f"{line} ({', '.join(where)})" for line, where in found.items()]


def _command_ride(args: argparse.Namespace) -> int:
    import json

    from halfcar import ride
    from halfcar.road import class_roughness

    m = _chosen_model("ride", args)
    if args.overwrite and args.plot is None:
        _usage_error("ride", "--overwrite needs --plot (it replaces the --plot folder)")
    if args.carpet_speed is not None:
        if args.plot is None:
            _usage_error("ride", "--carpet-speed needs --plot (it is the carpet figure's speed)")
        if not (math.isfinite(args.carpet_speed) and args.carpet_speed > 0):
            _usage_error("ride", f"--carpet-speed must be > 0 m/s, got {args.carpet_speed:g}")
    try:
        speeds = ride.speeds_from(args.speed)
        class_roughness(args.road)
        ride.road_input(m)
    except ValueError as exc:
        _usage_error("ride", str(exc))
    if args.travel is not None and not (np.isfinite(args.travel) and args.travel > 0):
        _usage_error("ride", f"--travel must be a length > 0 in m, got {args.travel:g}")
    columns = _ride_columns(m, args)
    if args.plot is not None:
        _check_plot_target(args)
    report = ride.evaluate(m, args.road, speeds, columns, args.travel)
    found = _ride_problems(m, report)
    if args.json:
        print(json.dumps(ride.to_json(report), indent=2))
    elif args.csv:
        print(ride.to_csv(report), end="")
    else:
        print(ride.text(report))
    sys.stdout.flush()
    for line in found:
        print(f"halfcar ride: {line}", file=sys.stderr)
    if found:
        return RESULT_ERROR
    if args.plot is not None:
        return _ride_plots(report, columns, dict(args.set), args)
    return 0


def _check_plot_target(args: argparse.Namespace) -> None:
    """Refuse a --plot folder, or a missing plotting library, before any computing."""
    from halfcar.staging import OutputError, check_folder_target

    _import_optional("halfcar ride --plot", "halfcar.ride_figures")
    try:
        check_folder_target(args.plot, "halfcar ride", args.overwrite)
    except OutputError as exc:
        raise SystemExit(f"halfcar ride: {exc}") from None


def _ride_plots(report, columns: list[tuple[str, dict]], overrides: dict, args) -> int:
    from halfcar.staging import OutputError, staged_folder

    ride_figures = _import_optional("halfcar ride --plot", "halfcar.ride_figures")
    target = Path(args.plot)
    from halfcar.status import Status, step

    try:
        with (
            Status("halfcar ride"),
            staged_folder(target, "halfcar ride", args.overwrite) as folder,
        ):
            step("drawing the figures")
            speed = ride_figures.carpet_speed(report, args.carpet_speed)
            written = ride_figures.write(report, columns, overrides, folder, speed)
            names = [p.name for p in written]
    except OutputError as exc:
        raise SystemExit(f"halfcar ride: {exc}") from None
    carpet = f" (the trade-off carpet at {speed:g} m/s)" if "tradeoff_carpet.png" in names else ""
    print(f"wrote {len(names)} files to {target.absolute()}{carpet}:", file=sys.stderr)
    for name in names:
        print(f"  {name}", file=sys.stderr)
    return 0


def parser() -> argparse.ArgumentParser:
    """The ``halfcar`` argument parser."""
    top = argparse.ArgumentParser(
        prog="halfcar",
        description="Exact mean-square ride responses of suspension models (compiled kernels).",
    )
    top.add_argument("--version", action="version", version=f"halfcar {_version()}")
    sub = top.add_subparsers(dest="command", required=True)
    rms = sub.add_parser(
        "rms",
        help="print RMS responses (default: Table 2's car, each of the paper's damping cases)",
        description="Evaluate the RMS of every (input type, output) pair. Without --case "
        "and without the required damping in --set, every case of the model is "
        "evaluated. With --road and --speed a half car's road input (the rear axle a "
        "wheelbase behind the front) is evaluated too.",
    )
    _add_model_argument(rms, DEFAULT_MODEL)
    rms.add_argument(
        "--case",
        action="append",
        default=[],
        help="a named parameter set of the model (repeatable; see `halfcar models`)",
    )
    rms.add_argument(
        "--set",
        action="append",
        default=[],
        type=_assignment,
        metavar="NAME=VALUE",
        help="set a parameter, in its SI unit (repeatable)",
    )
    rms.add_argument(
        "--S0",
        type=float,
        default=None,
        help="two-sided spectral density of the input velocity, (m/s)^2 per rad/s "
        "(default: 1, the paper's unit input)",
    )
    rms.add_argument(
        "--road",
        metavar="CLASS",
        help=f"set S0 from an ISO 8608 road class, one of {', '.join(CLASSES)} "
        "(halfcar.road.iso8608), at --speed",
    )
    rms.add_argument(
        "--speed",
        type=float,
        help="driving speed in m/s, with --road (default: 20)",
    )
    rms.add_argument("--mean-square", action="store_true", help="print mean squares instead of RMS")
    formats = rms.add_mutually_exclusive_group()
    formats.add_argument(
        "--json", action="store_true", help="print the numbers as JSON (NaN and inf as null)"
    )
    formats.add_argument(
        "--csv", action="store_true", help="print the table as CSV, one column per case"
    )
    rms.add_argument(
        "--errors",
        choices=problems.ERRORS,
        default="warn",
        help="about NaN and +inf results (see halfcar.problems): 'warn' prints the table, "
        "then one line per cause on stderr, and exits 1; 'raise' prints only those lines "
        "and exits 1; 'ignore' prints the table and exits 0 (default: %(default)s)",
    )
    rms.set_defaults(run=_command_rms)
    paper = sub.add_parser(
        "paper",
        help="reproduce Ihsan et al. (2009): Figs. 3-10, their data, summary.json, report.md",
        description="Write the paper's figures (PNG and SVG), the data behind them (CSV), "
        "summary.json and report.md into one folder, all at once, with a record of them "
        f"({MARKER}). The folder's parent must exist.",
    )
    paper.add_argument(
        "--out", default="halfcar-paper", help="folder to create (default: ./%(default)s)"
    )
    paper.add_argument(
        "--overwrite",
        action="store_true",
        help="replace the folder if halfcar paper wrote it; a folder holding anything else "
        "(or changed since), the current or home folder and their ancestors are refused",
    )
    paper.set_defaults(run=_command_paper)
    equations = sub.add_parser(
        "equations",
        help="print a model's derived equations (Markdown), or build them as a PDF",
        description="The parameter table, equations of motion, state space, transfer "
        "function coefficients and mean-square closed form of a model.",
    )
    _add_model_argument(equations, None)
    equations.add_argument(
        "--pdf",
        action="store_true",
        help="build a PDF with the machine's LaTeX (latexmk or pdflatex)",
    )
    equations.add_argument(
        "--out", help="PDF file to write (default: ./MODEL.pdf); its folder must exist"
    )
    equations.add_argument(
        "--overwrite",
        action="store_true",
        help="replace the PDF if halfcar equations wrote it (any other file is refused)",
    )
    equations.set_defaults(run=_command_equations)
    ride = sub.add_parser(
        "ride",
        help="comfort, road holding and suspension travel on an ISO 8608 road at a speed",
        description="A car under its road input (the half cars' rear axle a wheelbase behind "
        "the front, exactly) on an ISO 8608 road: ISO 2631-1 weighted a_w with Annex C's "
        "comfort band, RMS dynamic over static tyre load per axle, RMS suspension deflection "
        "per axle (3 sigma against --travel). Without --case, passive and semi-active "
        "damping at --zeta are compared.",
    )
    _add_model_argument(ride, None)
    ride.add_argument(
        "--road", required=True, metavar="CLASS", help="ISO 8608 road class, A (best) to H"
    )
    ride.add_argument(
        "--speed",
        required=True,
        metavar="V|START:STOP:COUNT",
        help="driving speed in m/s, or COUNT speeds from START to STOP",
    )
    ride.add_argument(
        "--case",
        action="append",
        default=[],
        help="a named parameter set of the model instead of --zeta (repeatable)",
    )
    ride.add_argument(
        "--zeta",
        type=float,
        help="damping ratio of each axle on its share of the sprung mass, c_s = 2 zeta "
        "sqrt(k_s m_i); passive c_on = c_off = c_s, semi-active 2.2 c_s and 0.2 c_s "
        f"(default: {RIDE_ZETA:g})",
    )
    ride.add_argument(
        "--set",
        action="append",
        default=[],
        type=_assignment,
        metavar="NAME=VALUE",
        help="set a parameter, in its SI unit (repeatable)",
    )
    ride.add_argument(
        "--travel", type=float, metavar="LIMIT", help="suspension travel limit in m (3 sigma)"
    )
    ride_formats = ride.add_mutually_exclusive_group()
    ride_formats.add_argument("--json", action="store_true", help="print the numbers as JSON")
    ride_formats.add_argument(
        "--csv", action="store_true", help="print the numbers as CSV, one row per speed"
    )
    ride.add_argument(
        "--plot",
        metavar="DIR",
        help="write comfort and road holding against speed and the trade-off carpet "
        "(PNG and SVG) into a new folder",
    )
    ride.add_argument(
        "--overwrite",
        action="store_true",
        help="replace the --plot folder if halfcar ride wrote it (anything else is refused)",
    )
    ride.add_argument(
        "--carpet-speed",
        type=float,
        metavar="V",
        help="the speed in m/s of the --plot trade-off carpet (default: the --speed nearest "
        "the middle of those given)",
    )
    ride.set_defaults(run=_command_ride)
    design_command.add_parser(sub, _assignment)
    listing = sub.add_parser("models", help="list the models, their parameters and cases")
    listing.set_defaults(run=_command_models)
    return top


INTERRUPTED = 130  # the shell's status for a command ended by SIGINT


_MAIN_PROCESS = os.getpid()


def _terminate_cleanly(signum: int, frame: object) -> None:
    # SIGTERM ends the process without unwinding; raising instead removes the
    # staged outputs on the way out, as after Ctrl-C.  Worker processes forked
    # from this one (the figures) end quietly.
    if os.getpid() != _MAIN_PROCESS:
        raise SystemExit(1)
    print(f"halfcar: stopped by signal {signum}", file=sys.stderr)
    raise SystemExit(128 + signum)  # as a shell reports a process the signal ended


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``halfcar`` command."""
    args = parser().parse_args(argv)
    in_main_thread = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, _terminate_cleanly) if in_main_thread else None
    try:
        return args.run(args)
    except KeyboardInterrupt:
        print("halfcar: interrupted", file=sys.stderr)
        return INTERRUPTED
    except BrokenPipeError:
        # The reader went away (`halfcar rms | head -1`): stop quietly, and keep
        # Python from reporting the same error again when it flushes stdout.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    finally:
        if in_main_thread:
            signal.signal(signal.SIGTERM, previous)


if __name__ == "__main__":
    sys.exit(main())
