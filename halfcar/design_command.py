"""``halfcar design MODEL --minimize OUTPUT --over NAME=LOW:HIGH ...``: the best suspension.

Prints the optimum of :func:`halfcar.optimize` in an engineer's terms
(:mod:`halfcar.design_report`); with ``--pareto OUTPUT`` the front of the
two objectives (:func:`halfcar.pareto`) as a table, and with ``--plot DIR``
drawn (:mod:`halfcar.design_figures`).  Exit status as for the other
commands: 1 when the optimum is not confirmed or a limit cannot be met (the
reason on stderr), 2 for a usage error.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from halfcar.catalogue import Model
from halfcar.road import CLASSES, iso8608

COMMAND = "halfcar design"
# Beyond these a run takes hours, not seconds: refused rather than left to run.
MAX_POINTS = 500
MAX_STARTS = 64


def _box(text: str) -> tuple[tuple[str, ...], tuple[float, float]]:
    names, sep, box = text.partition("=")
    low, colon, high = box.partition(":")
    if not sep or not colon or not names:
        raise argparse.ArgumentTypeError(f"expected NAME=LOW:HIGH (NAME,NAME to tie), got {text!r}")
    try:
        bounds = (float(low), float(high))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{names}: {box!r} is not LOW:HIGH in numbers") from None
    return tuple(n.strip() for n in names.split(",")), bounds


def _limit(text: str) -> tuple[str, float | tuple[str, float]]:
    output, sep, bound = text.partition("<=")
    if not sep or not output:
        raise argparse.ArgumentTypeError(
            f"expected OUTPUT<=VALUE or OUTPUT<=RATIO*static, got {text!r}"
        )
    bound = "".join(bound.split())  # "0.3 * static" as "0.3*static"
    static = bound.endswith("*static")
    number = bound[: -len("*static")] if static else bound
    try:
        value = float(number)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{output}: {bound!r} is not a number") from None
    return output.strip(), (("static", value) if static else value)


def _weighted(text: str) -> tuple[str, float]:
    name, sep, weight = text.partition("=")
    if not sep:
        return text.strip(), 1.0
    try:
        return name.strip(), float(weight)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{name}: weight {weight!r} is not a number") from None


def add_parser(sub, assignment) -> None:
    """The ``design`` subcommand on the ``halfcar`` parser's subparsers."""
    design = sub.add_parser(
        "design",
        help="the damping and springs that minimise an RMS response within limits; "
        "the Pareto front of two",
        description="Minimise the RMS of an output (ISO 2631-1 comfort, say) over a box of "
        "parameters, within RMS limits on other outputs (travel, road holding as a "
        "fraction of the derived static tyre load), with exact gradients. Prints the "
        "optimum with comfort, road holding and travel, and each active limit's price.",
    )
    design.add_argument("model", help="the model (see `halfcar models`)")
    design.add_argument(
        "--minimize",
        action="append",
        required=True,
        type=_weighted,
        metavar="OUTPUT[=WEIGHT]",
        help="the output whose RMS to minimise (repeat with weights for a weighted sum)",
    )
    design.add_argument(
        "--over",
        action="append",
        required=True,
        type=_box,
        metavar="NAME=LOW:HIGH",
        help="a design variable and its box in SI units; NAME1,NAME2=LOW:HIGH ties them "
        "(a passive damper: its c_on and c_off names, see `halfcar models`) (repeatable)",
    )
    design.add_argument(
        "--limit",
        action="append",
        default=[],
        type=_limit,
        metavar="OUTPUT<=VALUE",
        help="an RMS upper bound in the output's unit, or OUTPUT<=RATIO*static for a tyre "
        "load against its static load (repeatable)",
    )
    design.add_argument(
        "--set",
        action="append",
        default=[],
        type=assignment,
        metavar="NAME=VALUE",
        help="fix a parameter, in its SI unit (repeatable; default: the model's defaults)",
    )
    design.add_argument(
        "--start",
        action="append",
        default=[],
        type=assignment,
        metavar="NAME=VALUE",
        help="start a design variable here (default: its --set or default value, else the "
        "box's centre)",
    )
    design.add_argument(
        "--input",
        help="the input (default: the model's road with --road or --speed, else its first "
        "input type)",
    )
    design.add_argument(
        "--road", metavar="CLASS", help=f"ISO 8608 road class ({', '.join(CLASSES)}), with --speed"
    )
    design.add_argument("--speed", type=float, help="driving speed in m/s")
    design.add_argument(
        "--S0", type=float, help="input velocity density, (m/s)^2 per rad/s, instead of --road"
    )
    design.add_argument(
        "--starts", type=int, default=4, help="starts of the search (default: %(default)s)"
    )
    design.add_argument(
        "--pareto",
        metavar="OUTPUT",
        help="also trace the Pareto front of the (single) --minimize output against this one",
    )
    design.add_argument("--points", type=int, help="points on the --pareto front (default: 30)")
    design.add_argument("--json", action="store_true", help="print the numbers as JSON")
    design.add_argument(
        "--plot",
        metavar="DIR",
        help="with --pareto, draw the front (PNG and SVG) into a new folder",
    )
    design.add_argument(
        "--overwrite",
        action="store_true",
        help="replace the --plot folder if halfcar design wrote it (anything else is refused)",
    )
    design.set_defaults(run=run)


def _usage(message: str):
    print(f"{COMMAND}: error: {message}", file=sys.stderr)
    raise SystemExit(2)


def _check(args: argparse.Namespace) -> None:
    if args.pareto is not None and len(args.minimize) != 1:
        _usage("--pareto traces the front of one --minimize output against another")
    if args.plot is not None and args.pareto is None:
        _usage("--plot draws the Pareto front: give --pareto OUTPUT")
    if args.overwrite and args.plot is None:
        _usage("--overwrite needs --plot (it replaces the --plot folder)")
    if args.points is not None and args.pareto is None:
        _usage("--points is the --pareto front's: give --pareto OUTPUT")
    args.points = 30 if args.points is None else args.points
    if not 2 <= args.points <= MAX_POINTS:
        _usage(f"--points must be 2 to {MAX_POINTS}, got {args.points}")
    if not 1 <= args.starts <= MAX_STARTS:
        _usage(f"--starts must be 1 to {MAX_STARTS}, got {args.starts}")
    if args.speed is not None and not (math.isfinite(args.speed) and args.speed > 0):
        _usage(f"--speed must be a finite speed > 0 in m/s, got {args.speed:g}")
    if args.road is not None and args.speed is None:
        _usage("--road needs --speed (the driving speed in m/s)")


def _unique(pairs: list[tuple], option: str) -> dict:
    """``pairs`` as a dict, or a usage error naming a key given twice (a repeated
    option would otherwise keep only its last value, silently)."""
    found: dict = {}
    for key, value in pairs:
        if key in found:
            shown = ",".join(key) if isinstance(key, tuple) else key
            _usage(f"{option} {shown} is given twice")
        found[key] = value
    return found


def _keywords(m: Model, args: argparse.Namespace) -> dict:
    over = _unique(
        [((names[0] if len(names) == 1 else names), box) for names, box in args.over], "--over"
    )
    fixed = _unique(args.set, "--set")
    unknown = [name for name in fixed if name not in m.parameter_names]
    if unknown:
        _usage(
            f"--set {unknown[0]}: not a parameter of {m.name}; valid parameters: "
            f"{', '.join(m.parameter_names)}"
        )
    return {
        "over": over,
        "subject_to": _unique(args.limit, "--limit") or None,
        "input": args.input,
        "road": args.road,
        "speed": args.speed,
        "S0": args.S0,
        "start": _unique(args.start, "--start") or None,
        **fixed,
    }


def _marks(m: Model, result, objectives, fixed: dict) -> list[tuple[str, float, float, tuple]]:
    """The start, the optimum and every named case: (label, second, first objective RMS,
    the limited outputs it exceeds)."""
    from halfcar.evaluate import rms

    first, second = objectives
    own = {}
    delayed = m.delayed(result.input)
    if delayed is not None:
        own = {p.name: result.speed for p in delayed.parameters}
    limited = list(result.limits)
    outputs = list(dict.fromkeys([first, second, *limited]))
    marks = []
    start = {n: v for label, v in result.starts[0].items() for n in label.split(" = ")}
    designs = [("start", {**m.defaults, **fixed, **start})]
    designs.append(("optimum of --minimize", result.params))
    designs += [(f"case {c.name}", {**m.defaults, **fixed, **c.values}) for c in m.cases]
    for label, params in designs:
        if any(p.name not in params for p in m.parameters):
            continue
        values = dict(
            zip(
                outputs,
                map(
                    float,
                    rms(m, result.input, outputs, result.S0, errors="ignore", **params, **own),
                ),
                strict=True,
            )
        )
        exceeded = tuple(y for y in limited if values[y] > result.limits[y] * (1 + 1e-9))
        marks.append((label, values[second], values[first], exceeded))
    return marks


def run(args: argparse.Namespace) -> int:
    """``halfcar design``."""
    from halfcar.catalogue import model as find_model

    _check(args)
    try:
        m = find_model(args.model)
    except ValueError as exc:
        _usage(str(exc))
    if args.road is not None:
        try:
            iso8608(args.road, args.speed)
        except ValueError as exc:
            _usage(str(exc))
    if args.plot is not None:
        _check_plot(args)
    design = _import_optional(f"{COMMAND}", "halfcar.design", "design")
    from halfcar import design_report

    minimize = _unique(args.minimize, "--minimize")
    keywords = _keywords(m, args)
    if args.road is None and args.S0 is None:
        _usage(
            "give the input's size: --road CLASS --speed V (an ISO 8608 road) or --S0 "
            "(its velocity density); comfort bands and static-load ratios mean nothing "
            "without it"
        )
    try:
        result = design.optimize(m, minimize, starts=args.starts, **keywords)
    except (TypeError, ValueError) as exc:
        _usage(str(exc))
    ratios = {k: v[1] for k, v in (keywords["subject_to"] or {}).items() if isinstance(v, tuple)}
    boxes = {" = ".join(names): box for names, box in args.over}
    front = objectives = None
    if args.pareto is not None and result.success:
        objectives = (next(iter(minimize)), args.pareto)
        front = _front(m, objectives, args, keywords)
    if args.json:
        problem = {
            "minimize": minimize,
            "boxes": {label: list(box) for label, box in boxes.items()},
            "ratios": ratios,
        }
        data = design_report.to_json(m, result, args.road, front, objectives, problem)
        data["speed"] = args.speed  # with a road class it sets S0 for any input
        print(json.dumps(data, indent=2))
    else:
        print(design_report.text(m, result, minimize, boxes, ratios, args.road, args.speed))
        if front is not None:
            names = [n for names, _ in args.over for n in names]
            print()
            print(design_report.front_text(m, front, objectives, names))
    sys.stdout.flush()
    status = 0
    if not result.success:
        print(f"{COMMAND}: {result.message}", file=sys.stderr)
        if args.pareto is not None:
            print(
                f"{COMMAND}: no Pareto front traced: the optimum is not confirmed", file=sys.stderr
            )
        status = 1
    if front is not None and not bool(front["success"].all()):
        bad = int((~front["success"].values.astype(bool)).sum())
        print(
            f"{COMMAND}: {bad} of {front.sizes['point']} points of the front are not confirmed "
            "optima (marked *): the front may be wrong there",
            file=sys.stderr,
        )
        status = 1
    if front is not None and args.plot is not None:
        title = f"{m.name} on {design_report.load_case(m, result, args.road, args.speed)}"
        marks = _marks(m, result, objectives, dict(args.set))
        _plot(m, front, objectives, marks, title, args)
    return status


def _front(m: Model, objectives, args, keywords):
    pareto = _import_optional(f"{COMMAND} --pareto", "halfcar.pareto_front", "design").pareto
    from halfcar.status import Status, step

    try:
        with Status(COMMAND):
            step(f"tracing the Pareto front ({args.points} points)")
            return pareto(m, objectives, points=args.points, starts=args.starts, **keywords)
    except (TypeError, ValueError) as exc:
        _usage(str(exc))


def _import_optional(what: str, module: str, extra: str = "paper"):
    from halfcar.cli import _import_optional as imported

    return imported(what, module, extra)


def _check_plot(args) -> None:
    from halfcar.staging import OutputError, check_folder_target

    _import_optional(f"{COMMAND} --plot", "halfcar.design_figures")
    try:
        check_folder_target(args.plot, COMMAND, args.overwrite)
    except OutputError as exc:
        raise SystemExit(f"{COMMAND}: {exc}") from None


def _plot(m, front, objectives, marks, title, args) -> None:
    from halfcar import design_figures
    from halfcar.staging import OutputError, staged_folder

    target = Path(args.plot)
    try:
        with staged_folder(target, COMMAND, args.overwrite) as folder:
            fig = design_figures.front_figure(m, front, objectives, marks, title)
            written = [p.name for p in design_figures.write(fig, folder)]
    except OutputError as exc:
        raise SystemExit(f"{COMMAND}: {exc}") from None
    print(f"wrote {len(written)} files to {target.absolute()}:", file=sys.stderr)
    for name in written:
        print(f"  {name}", file=sys.stderr)
