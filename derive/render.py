"""Render every generated file from the derived models, in memory.

Nothing here touches the disk but the templates it reads: :mod:`derive.regenerate`
decides what to write.  The Jinja environment is strict (undefined names are
errors) and the templates emit the final formatting.
"""

from __future__ import annotations

import hashlib
import inspect
import json
from dataclasses import asdict, fields
from pathlib import Path

import jinja2
import sympy as sp

from derive import declaration
from derive.derivation import DerivedModel
from derive.gradient_context import gradient_context, gradient_manifest
from derive.kernel_context import model_context, result_layout, selections
from derive.latex import document
from derive.magnitude import magnitude_range
from derive.prose import markdown_prose, tex_code, tex_prose
from derive.road_context import road_context, road_manifest
from derive.road_gradient_context import road_gradient_context
from derive.simulation_context import simulation_context, simulation_manifest
from derive.statics import GRAVITY, python_text, statics
from derive.step_cache import cached
from derive.weightings import WEIGHTINGS

TEMPLATES = Path(__file__).resolve().parent.parent / "templates"
CSRC = Path(__file__).resolve().parent.parent / "csrc"


def environment(templates: Path = TEMPLATES) -> jinja2.Environment:
    """The project's strict Jinja environment, with its filters."""
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(templates),
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
        autoescape=False,
    )
    env.filters["pretty_json"] = lambda value: json.dumps(value, indent=2, ensure_ascii=False)
    env.filters["c_string"] = c_string_literal
    env.filters["tex_prose"] = tex_prose
    env.filters["tex_code"] = tex_code
    env.filters["markdown_prose"] = markdown_prose
    return env


def c_string_literal(text: str) -> str:
    """``text`` as one C string literal (ASCII, escapes for the rest)."""
    out = []
    for ch in text:
        if ch in '\\"':
            out.append("\\" + ch)
        elif ch == "\n":
            out.append("\\n")
        elif " " <= ch <= "~":
            out.append(ch)
        else:
            out.extend(f"\\{byte:03o}" for byte in ch.encode())
    return '"' + "".join(out) + '"'


def _sha256(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()


def manifest_models(derived: list[DerivedModel]) -> dict:
    """The manifest's per-model entries: the declaration plus what was derived."""
    entries = {}
    for d in derived:
        entry = d.model.to_dict()
        entry["definition_hash"] = d.model.definition_hash()
        entry["pairs"] = [list(pair) for pair in d.pairs]
        bounds = cached("magnitude range", d.model, lambda d=d: magnitude_range(d))
        entry["magnitude_range"] = {
            "low": bounds.low,
            "high": bounds.high,
            "polynomial_degree": bounds.degree,
        }
        entry["kernels"] = {
            "mean_square": f"{d.model.name}_mean_square",
            "coefficients": f"{d.model.name}_coefficients",
            "arguments_admissible": f"{d.model.name}_arguments_admissible",
        }
        entry["selection_kernels"] = [
            {"kernel": f"{d.model.name}_mean_square{suffix}", "pairs": chosen}
            for suffix, chosen in selections(d)
        ]
        entry["gradient"] = gradient_manifest(d)
        entry["simulation"] = simulation_manifest(d)
        entry["route"] = "closed form (paper Eq. 16)" if d.closed_form else "Astrom's recursion"
        entry["delayed"] = {road.name: road_manifest(d, road) for road in d.model.delayed_inputs}
        entry["layout"] = result_layout(d)
        entry["statics"] = statics_manifest(d)
        entries[d.model.name] = entry
    return entries


def statics_manifest(derived: DerivedModel) -> dict:
    """Each tyre's static load [N] and each spring's carried mass [kg] (derive.statics),
    as arithmetic in the parameters that the runtime evaluates (halfcar.expressions)."""
    found = cached("statics", derived.model, lambda: statics(derived))
    return {
        "gravity": GRAVITY,
        "tyre_loads": {name: python_text(e) for name, e in found.tyre_loads.items()},
        "carried_masses": {name: python_text(e) for name, e in found.carried_masses.items()},
        "determinant": python_text(found.determinant),
    }


# The declaration's classes the runtime describes its models with.
RUNTIME_CLASSES = (
    declaration.Parameter,
    declaration.InputType,
    declaration.DelayedInput,
    declaration.Output,
    declaration.Case,
    declaration.Damper,
    declaration.Mass,
    declaration.Tyre,
)


def declaration_schema() -> dict:
    """Field names and docstring of each of :data:`RUNTIME_CLASSES`, by class name.

    The runtime builds its classes from these (``halfcar.catalogue``), so that
    they are declared once, in :mod:`derive.declaration`.
    """
    return {
        cls.__name__: {"doc": inspect.getdoc(cls), "fields": [f.name for f in fields(cls)]}
        for cls in RUNTIME_CLASSES
    }


def header_model(derived: DerivedModel) -> dict:
    """What templates/kernels.h.j2 declares of one model: its name and its loops."""
    name = derived.model.name
    loops = [f"{name}_mean_square{suffix}" for suffix, _ in selections(derived)]
    delayed = [f"{name}_{road.name}_mean_square" for road in derived.model.delayed_inputs]
    gradients = list(gradient_manifest(derived).values())
    return {
        "name": name,
        "loops": [*loops, f"{name}_coefficients", *delayed, *gradients],
        "delayed": bool(delayed),
    }


def weightings_manifest() -> dict:
    """The ISO 2631-1 table and each weighting's polynomials (ascending in ``s``), for halfcar."""
    entries = {}
    for w in WEIGHTINGS.values():
        numerator, denominator = w.polynomials()
        entries[w.name] = {
            "use": w.use,
            "table": {k: v for k, v in asdict(w).items() if k not in ("name", "use")},
            "numerator": [float(sp.N(c, 30)) for c in numerator],
            "denominator": [float(sp.N(c, 30)) for c in denominator],
            "sections": [
                {
                    "numerator": [float(sp.N(c, 30)) for c in num],
                    "denominator": [float(sp.N(c, 30)) for c in den],
                }
                for num, den in w.sections()
            ],
        }
    return entries


def api_declarations(path: Path = CSRC / "halfcar_api.h") -> str:
    """The declarations between csrc/halfcar_api.h's cffi markers, for the cdef."""
    text = path.read_text()
    begin, end = "/* cffi: begin */\n", "/* cffi: end */\n"
    if text.count(begin) != 1 or text.count(end) != 1:
        raise ValueError(f"{path} must hold one {begin.strip()} and one {end.strip()} marker")
    return text.split(begin)[1].split(end)[0].rstrip("\n")


def gradient_orders(derived: list[DerivedModel]) -> dict[int, dict[str, list[int]]]:
    """Per model order, the weighting orders (0: none) whose gradient algorithms its
    models need, undelayed and under a road (templates/gradient_instances.c.j2)."""
    found: dict[int, dict[str, set[int]]] = {}
    for d in derived:
        orders = {0} | {w.order for w in d.weightings}
        entry = found.setdefault(d.order, {"integral": set(), "road": set()})
        entry["integral"] |= orders
        if d.model.delayed_inputs:
            entry["road"] |= orders
    return {n: {k: sorted(v) for k, v in e.items()} for n, e in found.items()}


def render_all(derived: list[DerivedModel], templates: Path = TEMPLATES) -> dict[str, str]:
    """Every file of ``generated/`` by its name there, rendered from ``derived``.

    Each model's sources include only its own header (``<model>.h``), so that a
    model added or changed recompiles only its own files and the few that list
    every model (the umbrella header's users: the cffi module, documents.c,
    manifest.c).
    """
    env = environment(templates)
    files: dict[str, str] = {}
    models = [header_model(d) for d in derived]
    header = env.get_template("kernels.h.j2")
    files["halfcar_kernels.h"] = header.render(models=models, cdef=False)
    files["halfcar_kernels.cdef"] = header.render(models=models, cdef=True, api=api_declarations())
    for m in models:
        files[f"{m['name']}.h"] = env.get_template("model_header.h.j2").render(m=m)
    kernel = env.get_template("model_kernel.c.j2")
    for d in derived:
        # What the templates are given is SymPy work on the model alone: cached.
        context = cached("kernel context", d.model, lambda d=d: model_context(d))
        files[f"{d.model.name}.c"] = kernel.render(**context)
        files[f"{d.model.name}_gradient.c"] = env.get_template("gradient_kernel.c.j2").render(
            **cached("gradient context", d.model, lambda d=d: gradient_context(d))
        )
        files[f"{d.model.name}_state_space.c"] = env.get_template("state_space.c.j2").render(
            **cached("simulation context", d.model, lambda d=d: simulation_context(d))
        )
        for road in d.model.delayed_inputs:
            files[f"{d.model.name}_{road.name}.c"] = env.get_template("road_kernel.c.j2").render(
                **cached(f"{road.name} context", d.model, lambda d=d, r=road: road_context(d, r))
            )
            files[f"{d.model.name}_{road.name}_gradient.c"] = env.get_template(
                "road_gradient_kernel.c.j2"
            ).render(
                **cached(
                    f"{road.name} gradient context",
                    d.model,
                    lambda d=d, r=road: road_gradient_context(d, r),
                )
            )
        doc = cached("document", d.model, lambda d=d: document(d))
        tex = env.get_template("document.tex.j2").render(doc=doc)
        markdown = env.get_template("document.md.j2").render(doc=doc)
        files[f"{d.model.name}.tex"] = tex
        files[f"{d.model.name}.md"] = markdown
        files[f"{d.model.name}_document.c"] = env.get_template("model_document.c.j2").render(
            d={
                "name": d.model.name,
                "latex_lines": tex.splitlines(keepends=True),
                "markdown_lines": markdown.splitlines(keepends=True),
            }
        )
    names = [d.model.name for d in derived]
    files["documents.c"] = env.get_template("documents.c.j2").render(names=names)
    # One file per order, so a model of a new order compiles only its own.
    for n in sorted({d.order for d in derived if d.model.delayed_inputs}):
        files[f"wheelbase_delay_order{n}.c"] = env.get_template(
            "wheelbase_delay_instances.c.j2"
        ).render(order=n)

    for n, orders in sorted(gradient_orders(derived).items()):
        files[f"gradient_order{n}.c"] = env.get_template("gradient_instances.c.j2").render(
            order=n, integral=orders["integral"], road=orders["road"]
        )

    sources = {name: _sha256(text) for name, text in sorted(files.items())}
    # The hand-written C is compiled in too, with the build script's flags: a
    # change there makes the manifest, and so the extension, stale.
    for path in sorted([*CSRC.glob("*.[chi]*"), CSRC / "build_extension.py"]):
        sources[f"csrc/{path.name}"] = _sha256(path.read_text())
    manifest = env.get_template("manifest.json.j2").render(
        models=manifest_models(derived),
        schema=declaration_schema(),
        weightings=weightings_manifest(),
        sources=sources,
    )
    files["manifest.json"] = manifest
    files["manifest.c"] = env.get_template("manifest.c.j2").render(
        manifest_lines=manifest.splitlines(keepends=True)
    )
    return dict(sorted(files.items()))
