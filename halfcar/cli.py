"""Command line: ``halfcar paper``, ``halfcar rms``, ``halfcar equations``, ``halfcar models``.

``halfcar paper`` reproduces the seed paper's results into a folder.

``halfcar rms`` with no arguments evaluates Table 2's car (the model's
defaults) under each of the paper's damping cases and prints the eight RMS
values of each.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from halfcar.catalogue import Model, model, models
from halfcar.evaluate import mean_square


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
            raise SystemExit(f"halfcar: model {m.name!r} needs {', '.join(missing)} (--set)")
        cases = [c.name for c in m.cases]
    if not cases:
        return [("given", dict(overrides))]
    columns = []
    for name in cases:
        try:
            case = m.case(name)
        except KeyError as exc:
            raise SystemExit(f"halfcar: {exc.args[0]}") from None
        columns.append((name, {**case.values, **overrides}))
    return columns


def _format_table(m: Model, columns: list[tuple[str, dict]], S0: float, square: bool) -> str:
    values = [mean_square(m, S0=S0, **params) for _, params in columns]
    if not square:
        values = [np.sqrt(v) for v in values]
    labels = [label for label, _ in columns]
    widths = [max(11, len(label)) for label in labels]
    head = f"{'input':8s} {'output':18s} {'unit':10s}" + "".join(
        f" {label:>{w}s}" for label, w in zip(labels, widths, strict=True)
    )
    lines = [head, "-" * len(head)]
    for i, t in enumerate(m.inputs):
        for j, y in enumerate(m.outputs):
            unit = f"({y.unit})^2" if square else y.unit
            cells = "".join(f" {v[i, j]:>{w}.6g}" for v, w in zip(values, widths, strict=True))
            lines.append(f"{t.name:8s} {y.name:18s} {unit:10s}{cells}")
    return "\n".join(lines)


def _describe_parameters(m: Model, columns: list[tuple[str, dict]]) -> str:
    units = {p.name: p.unit for p in m.parameters}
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
        values = ", ".join(f"{k} = {v:g} {units[k]}" for k, v in params.items())
        lines.append(f"  {label}: {values}")
    return "\n".join(lines)


def _command_rms(args: argparse.Namespace) -> int:
    m = model(args.model)
    overrides = dict(args.set)
    unknown = sorted(set(overrides) - set(m.parameter_names))
    if unknown:
        raise SystemExit(
            f"halfcar: unknown parameter {', '.join(unknown)} for {m.name}; "
            f"valid: {', '.join(m.parameter_names)}"
        )
    columns = _columns(m, args.case, overrides)
    what = "mean square" if args.mean_square else "RMS"
    print(_describe_parameters(m, columns))
    print(f"S0 = {args.S0:g} (m/s)^2 per rad/s (two-sided white input velocity)\n")
    print(f"{what} responses")
    print(_format_table(m, columns, args.S0, args.mean_square))
    return 0


def _command_paper(args: argparse.Namespace) -> int:
    try:
        from halfcar.paper import reproduce
        from halfcar.paper.staging import OutputError
    except ModuleNotFoundError as exc:
        if exc.name not in ("matplotlib", "scipy"):
            raise
        raise SystemExit(
            f"halfcar paper needs matplotlib and scipy ({exc}); "
            "install them with: pip install 'halfcar-rms[paper]'"
        ) from None
    try:
        written = reproduce(args.out, overwrite=args.overwrite)
    except OutputError as exc:
        raise SystemExit(f"halfcar paper: {exc}") from None
    print(f"wrote {len(written)} files to {Path(args.out).absolute()}:")
    for path in written:
        print(f"  {path.name}")
    return 0


TEX_PACKAGES = "texlive-latex-base texlive-latex-recommended latexmk"


def _command_equations(args: argparse.Namespace) -> int:
    m = model(args.model)
    if not args.pdf:
        print(m.markdown(), end="")
        return 0
    import shutil
    import subprocess
    import tempfile

    engine = shutil.which("latexmk") or shutil.which("pdflatex")
    if engine is None:
        raise SystemExit(
            f"halfcar equations --pdf needs a LaTeX engine: apt-get install {TEX_PACKAGES}"
        )
    target = Path(args.out or f"{m.name}.pdf").absolute()
    with tempfile.TemporaryDirectory(prefix="halfcar-tex-") as build:
        source = Path(build) / f"{m.name}.tex"
        source.write_text(m.latex())
        command = (
            [engine, "-pdf", "-interaction=nonstopmode", "-halt-on-error", source.name]
            if engine.endswith("latexmk")
            else [engine, "-interaction=nonstopmode", "-halt-on-error", source.name]
        )
        run = subprocess.run(command, cwd=build, capture_output=True, text=True)
        pdf = source.with_suffix(".pdf")
        if run.returncode != 0 or not pdf.exists():
            log = source.with_suffix(".log")
            tail = log.read_text(errors="replace")[-2000:] if log.exists() else run.stdout
            raise SystemExit(f"halfcar equations: {Path(engine).name} failed:\n{tail}")
        try:
            shutil.copyfile(pdf, target)
        except OSError as exc:
            raise SystemExit(f"halfcar equations: cannot write {target}: {exc}") from None
    print(f"wrote {target}")
    return 0


def _command_models(args: argparse.Namespace) -> int:
    for name in models():
        m = model(name)
        print(f"{name} (order {m.order}): {m.title}")
        print(f"  source: {m.source}")
        for p in m.parameters:
            default = "required" if p.default is None else f"default {p.default:g}"
            print(f"  {p.name:8s} [{p.unit}] {p.description} ({default})")
        print(f"  inputs:  {', '.join(m.input_names)}")
        print(f"  outputs: {', '.join(m.output_names)}")
        print(f"  cases:   {', '.join(c.name for c in m.cases)}")
    return 0


def parser() -> argparse.ArgumentParser:
    """The ``halfcar`` argument parser."""
    top = argparse.ArgumentParser(
        prog="halfcar",
        description="Exact mean-square ride responses of suspension models (compiled kernels).",
    )
    sub = top.add_subparsers(dest="command", required=True)
    rms = sub.add_parser(
        "rms",
        help="print RMS responses (default: Table 2's car, each of the paper's damping cases)",
        description="Evaluate the RMS of every (input type, output) pair. Without --case "
        "and without the required damping in --set, every case of the model is "
        "evaluated.",
    )
    rms.add_argument(
        "--model",
        default="half_car_2dof",
        choices=models(),
        help="model name (default: %(default)s)",
    )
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
        default=1.0,
        help="two-sided spectral density of the input velocity, (m/s)^2 per rad/s "
        "(default: %(default)s)",
    )
    rms.add_argument("--mean-square", action="store_true", help="print mean squares instead of RMS")
    rms.set_defaults(run=_command_rms)
    paper = sub.add_parser(
        "paper",
        help="reproduce Ihsan et al. (2009): Figs. 3-10, their data, summary.json, report.md",
        description="Write the paper's figures (PNG), the data behind them (CSV), "
        "summary.json and report.md into one folder, all at once.",
    )
    paper.add_argument(
        "--out", default="halfcar-paper", help="folder to create (default: ./%(default)s)"
    )
    paper.add_argument("--overwrite", action="store_true", help="replace the folder if it exists")
    paper.set_defaults(run=_command_paper)
    equations = sub.add_parser(
        "equations",
        help="print a model's derived equations (Markdown), or build them as a PDF",
        description="The parameter table, equations of motion, state space, transfer "
        "function coefficients and mean-square closed form of a model.",
    )
    equations.add_argument("model", choices=models(), help="model name")
    equations.add_argument(
        "--pdf",
        action="store_true",
        help="build a PDF with the machine's LaTeX (latexmk or pdflatex)",
    )
    equations.add_argument("--out", help="PDF file to write (default: ./MODEL.pdf)")
    equations.set_defaults(run=_command_equations)
    listing = sub.add_parser("models", help="list the models, their parameters and cases")
    listing.set_defaults(run=_command_models)
    return top


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``halfcar`` command."""
    args = parser().parse_args(argv)
    return args.run(args)


if __name__ == "__main__":
    sys.exit(main())
