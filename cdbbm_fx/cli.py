# SPDX-License-Identifier: MIT
"""The ``cdbbm`` command line (DESIGN.md §4).

::

    cdbbm cases [--json]
    cdbbm run CASE|SCENE.toml [--method cdbbm|fem] [--set KEY=VALUE]... [--out DIR]
              [--resume DIR]
    cdbbm verify [CASE...] [--quick] [--out DIR]
    cdbbm --version

Bad input exits with status 2 and a one-line message naming the parameter, before any
mesh is built. A run exits with the code of its status (:mod:`cdbbm_fx.run.status`): 0
completed, 1 error, 3 failed (a step did not converge or failed a check; one line names
the step and the check), 130 interrupted.
"""

from __future__ import annotations

import argparse
import json
import sys
import warnings
from collections.abc import Sequence
from pathlib import Path

from cdbbm_fx.params import SECTIONS, ParameterError, ParameterWarning
from cdbbm_fx.plugins import command_hooks, load_method, method_names
from cdbbm_fx.run.folder_lock import FolderBusy
from cdbbm_fx.run.status import EXIT_BAD_INPUT
from cdbbm_fx.scene import CASES, create_scene

__all__ = ["main"]


def _cases_table(as_json: bool) -> str:
    catalogue = {}
    described = {}
    for section in SECTIONS:
        described.update(section.describe())
    for name, case in CASES.items():
        params = {}
        defaults = create_scene(name).parameters()
        for key in case.all_keys():
            info = dict(described[key])
            info["default"] = defaults[key]
            params[key] = info
        catalogue[name] = {
            "title": case.title,
            "methods": list(case.methods),
            "parameters": params,
        }
    if as_json:
        return json.dumps(catalogue, indent=2, default=list)
    lines = []
    for name, entry in catalogue.items():
        lines.append(f"{name}: {entry['title']}  [--method {'|'.join(entry['methods'])}]")
        for key, info in entry["parameters"].items():
            extra = ""
            if "choices" in info:
                extra = f"  {{{'|'.join(info['choices'])}}}"
            elif "range" in info:
                extra = f"  ({info['range']})"
            default = info["default"]
            default_text = f"{default!r}" if isinstance(default, str) else f"{default}"
            lines.append(
                f"  {key:<28} = {default_text:<12} [{info['unit']}]  {info['doc']}{extra}"
            )
        lines.append("")
    return "\n".join(lines)


def _parser() -> argparse.ArgumentParser:
    fmt = argparse.ArgumentDefaultsHelpFormatter
    p = argparse.ArgumentParser(
        prog="cdbbm",
        description="Continuum-Discontinuum Bonded-Block Model on dolfinx",
        formatter_class=fmt,
    )
    p.add_argument("--version", action="store_true", help="print package, dolfinx, PETSc "
                   "and MPI versions")
    sub = p.add_subparsers(dest="command")
    c = sub.add_parser("cases", help="list cases and their parameters", formatter_class=fmt)
    c.add_argument("--json", action="store_true", help="machine-readable output")
    r = sub.add_parser("run", help="run one case or scene file", formatter_class=fmt)
    r.add_argument("case", help="built-in case name or scene .toml file")
    r.add_argument("--method", choices=method_names(), default="cdbbm",
                   help="the CDBBM or a registered reference method (cdbbm.methods)")
    r.add_argument("--set", dest="overrides", action="append", default=[],
                   metavar="KEY=VALUE", help="override a parameter (repeatable)")
    r.add_argument("--out", type=Path, default=None,
                   help="output folder (default: out/<case>)")
    r.add_argument("--quiet", action="store_true", help="no progress lines")
    r.add_argument("--resume", type=Path, default=None, metavar="DIR",
                   help="continue the interrupted run in DIR from its last checkpoint "
                   "(same case and --set values; output goes to DIR)")
    r.add_argument("--debug", action="store_true",
                   help="show the traceback of an unexpected error")
    p.set_defaults(handlers={name: add(sub) for name, add in command_hooks().items()})
    return p


def _print_versions() -> None:
    from cdbbm_fx._compat import versions

    for name, value in versions().items():
        print(f"{name}: {value}")


def _run(args: argparse.Namespace) -> int:
    from mpi4py import MPI

    from cdbbm_fx.run import EXIT_CODES, Status, check_out_dir

    scene = create_scene(args.case, args.overrides)  # validates before any mesh is built
    out = args.out if args.out is not None else Path("out") / Path(str(args.case)).stem
    if args.resume is not None:
        if args.out is not None and args.out.resolve() != args.resume.resolve():
            raise ParameterError(f"--resume {args.resume} writes into that folder: drop "
                                 f"--out {args.out}")
        out = args.resume
    check_out_dir(out)
    comm = MPI.COMM_WORLD
    try:
        model_class = load_method(args.method)
    except ModuleNotFoundError as err:
        raise ParameterError(f"--method {args.method}: its model is not available ({err})"
                             ) from err
    model = model_class(scene, comm)
    result = model.run(out, progress=not args.quiet, resume=args.resume is not None)
    s = result.summary
    status = Status(s["status"])
    if comm.rank == 0:
        print(f"{s['case']} ({s['method']}, {s['cells']} cells, {comm.size} rank(s)):"
              f" status {s['status']}, {s['steps']} step(s), {s['wall_time_s']:.2f} s")
        print("  active terms: " + ", ".join(s["terms"]))
        if "tip_deflection" in s:
            line = f"  tip deflection {s['tip_deflection']:.8g} mm"
            ref = s.get("reference")
            if ref:
                line += (f"; {ref['name'].split(' (')[0]} {ref['tip_deflection']:.8g} mm, error "
                         f"{100 * ref['relative_error']:+.3f} %")
            print(line)
        times = ", ".join(f"{k} {v:.3f}" for k, v in s["timings_s"].items())
        print(f"  time [s]: {times}")
        print(f"  wrote {out}/history.csv, summary.json"
              + (", deflection.csv" if result.deflection is not None else ""))
        if status is Status.FAILED:
            print(f"cdbbm: failed: {s['status_detail']}; the history up to step "
                  f"{s['steps']} is in {out}/history.csv", file=sys.stderr)
        elif status is Status.INTERRUPTED:
            method = " --method fem" if args.method == "fem" else ""
            print(f"cdbbm: interrupted after step {s['steps']}; continue with "
                  f"cdbbm run {args.case}{method} --resume {out}", file=sys.stderr)
    return EXIT_CODES[status]


def _run_collectively(args: argparse.Namespace) -> int:
    """Run; an unexpected error prints one line (its traceback with ``--debug``).

    Under MPI an error on one rank aborts all ranks instead of hanging them.
    """
    from mpi4py import MPI

    from cdbbm_fx.run import EXIT_CODES, Status

    comm = MPI.COMM_WORLD
    try:
        return _run(args)
    except (ParameterError, FolderBusy):  # raised on every rank alike
        raise
    except Exception as err:
        if args.debug:
            raise
        where = f" on rank {comm.rank}" if comm.size > 1 else ""
        print(f"cdbbm: error{where}: {type(err).__name__}: {err} (--debug shows the "
              "traceback)", file=sys.stderr, flush=True)
        if comm.size > 1:
            comm.Abort(EXIT_CODES[Status.ERROR])
        return EXIT_CODES[Status.ERROR]


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``cdbbm`` console script; returns the exit status."""
    parser = _parser()
    args = parser.parse_args(argv)
    if args.version:
        _print_versions()
        return 0
    if args.command is None:
        parser.print_help()
        return EXIT_BAD_INPUT
    if hasattr(sys.stdout, "reconfigure"):  # progress lines reach a pipe or log as they come
        sys.stdout.reconfigure(line_buffering=True)
    with warnings.catch_warnings():
        warnings.simplefilter("always", ParameterWarning)
        # restored on leaving the block (formatwarning would not be)
        warnings.showwarning = lambda message, *args, **kwargs: print(
            f"cdbbm: warning: {message}", file=sys.stderr
        )
        try:
            if args.command == "cases":
                print(_cases_table(args.json))
                return 0
            if args.command == "run":
                return _run_collectively(args)
            if args.command in args.handlers:
                return int(args.handlers[args.command](args))
        except (ParameterError, FolderBusy) as err:
            print(f"cdbbm: error: {err}", file=sys.stderr)
            return EXIT_BAD_INPUT
    return EXIT_BAD_INPUT


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
