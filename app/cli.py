"""catapult: the service's work from the command line, with no server running.

    catapult size request.json        size a catapult; writes request.design.json, .trajectory.csv, .plot.svg
    catapult simulate request.json    analyse one configuration; writes request.simulation.json, .trajectory.csv
    catapult sweep sweep.json         run a sweep in this process; writes sweep.sweep.csv (one row per point)
    catapult serve [--host H] [--port P] [--workers N]
    catapult keys create --role engineer --name <label>    make an API key (printed once); keys list, keys revoke

The request files are the JSON bodies of ``POST /api/v1/designs`` and
``POST /api/v1/simulations``, validated by the same schemas. The cords are
the built-in catalogue plus the file ``CATAPULT_USER_CORDS`` names. Bad input
exits with status 2 and the problem, field by field, on stderr; an
infeasible design is an answer (status 0, with its diagnosis).

A subcommand is a :class:`Command` in :data:`COMMANDS`: its name, a function
that adds its arguments and one that runs it and returns the exit status.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ValidationError

from app.core.errors import Problem, launch_problem, validation_problem
from app import keys_cli
from app.core.strict_json import loads_strict

EXIT_BAD_INPUT = 2


@dataclass(frozen=True)
class Command:
    name: str
    help: str
    add_arguments: Callable[[argparse.ArgumentParser], None]
    run: Callable[[argparse.Namespace], int]


class BadInput(Exception):
    """A request the service would answer with a 4xx problem document."""

    def __init__(self, problem: dict[str, Any]):
        super().__init__(problem["detail"])
        self.problem = problem


def _request_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("request", type=Path, help="the request body as JSON (the API's, e.g. examples/*.json)")
    parser.add_argument("--output-dir", type=Path, default=None,
                        help="where the results go (default: next to the request)")
    parser.add_argument("--time-limit", type=float, default=30.0, help="sizing time limit [s] (default 30)")


def read_request(path: Path, model: type[BaseModel]) -> Any:
    """The file's JSON validated by ``model`` (strict JSON: no NaN or Infinity); :class:`BadInput` otherwise."""
    try:
        document = loads_strict(path.read_bytes())
    except OSError as exc:
        raise BadInput({"status": 400, "detail": f"cannot read {path}: {exc.strerror}"}) from None
    except json.JSONDecodeError as exc:
        raise BadInput({"status": 400, "detail": f"{path} is not valid JSON: {exc}"}) from None
    try:
        return model.model_validate(document)
    except ValidationError as exc:
        errors = [{**error, "loc": ("body", *error["loc"])} for error in exc.errors()]
        raise BadInput(validation_problem(errors).document()) from None


def _catalog():
    from app.core.config import Settings
    from app.services.cords import base_catalog

    return base_catalog(Settings().user_cords)


def _solved(job: Callable[..., dict[str, Any]], *args: Any) -> dict[str, Any]:
    from solver.domain import LaunchError

    try:
        return job(*args)
    except LaunchError as exc:
        raise BadInput(launch_problem(exc.reason, exc.message, exc.details).document()) from None


def _prepared(prepare: Callable[..., Any], *args: Any) -> Any:
    try:
        return prepare(*args)
    except Problem as exc:
        raise BadInput(exc.document()) from None


def _outputs(args: argparse.Namespace, suffix: str) -> Callable[[str], Path]:
    folder = args.output_dir or args.request.parent
    folder.mkdir(parents=True, exist_ok=True)
    stem = args.request.name.removesuffix(".json")
    return lambda extension: folder / f"{stem}.{suffix}{extension}" if suffix else folder / f"{stem}{extension}"


def _write(path: Path, content: str | bytes) -> None:
    path.write_bytes(content.encode() if isinstance(content, str) else content)
    print(f"wrote {path}")


def size(args: argparse.Namespace) -> int:
    """Size a catapult as ``POST /api/v1/designs`` does, print the design, write JSON, CSV and SVG."""
    from app.schemas.designs import DesignRequest, DesignResponse
    from app.services import designs, exports

    request = read_request(args.request, DesignRequest)
    catalog = _catalog()
    prepared = _prepared(designs.prepare, request, catalog, args.time_limit)
    job, job_args = designs.job_for(prepared)
    case = designs.new_case(prepared.request, _solved(job, *job_args), catalog)
    document = DesignResponse.model_validate(case.response).model_dump(mode="json")
    print(design_summary(document))
    output = _outputs(args, "")
    _write(output(".design.json"), json.dumps(document, indent=2))
    if case.trajectory is not None:
        trajectory = designs.trajectory_of(case)
        _write(output(".trajectory.csv"), exports.trajectory_csv(trajectory))
        _write(output(".plot.svg"), exports.trajectory_svg(trajectory, designs.plot_title(case)))
    return 0


def design_summary(document: dict[str, Any]) -> str:
    lines = [f"{document['status']}: {document['message']}"]
    design, performance = document["design"], document["performance"]
    if design is not None and performance is not None:
        lines.append(f"  {design['count']} × {design['cord_id']}, cord length {design['cord_length_m']:.3f} m, "
                     f"roller {design['roller_displacement_m']:.3f} m, preload {design['preload_force_n']:.0f} N")
        lines.append(f"  exit speed {performance['exit_speed_m_s']:.3f} m/s (required "
                     f"{document['required_speed_m_s']:.3f}), peak {performance['peak_acceleration_g']:.2f} g")
        for margin in document["margins"]:
            lines.append(f"    {margin['name']:<22} {margin['value']:10.4f} limit {margin['limit']:10.4f} "
                         f"{margin['unit']:<4}{' binding' if margin['binding'] else ''}")
    if document["diagnosis"] is not None:
        lines.extend(f"  suggestion: {text}" for text in document["diagnosis"]["suggestions"])
    return "\n".join(lines)


def simulate(args: argparse.Namespace) -> int:
    """Analyse one configuration as ``POST /api/v1/simulations`` does; write JSON and CSV."""
    from app.schemas.simulations import SimulationRequest
    from app.services import exports, jobs, simulations

    request = read_request(args.request, SimulationRequest)
    cord, launch = _prepared(simulations.prepare, request, _catalog())
    solved = _solved(jobs.run_simulation, launch, cord.window())
    performance = solved["performance"]
    warnings = [*performance["warnings"], *simulations.service_notes(request, cord, performance)]
    document = {"request": request.model_dump(mode="json"), "cord_id": cord.id, "performance": performance,
                "warnings": warnings}
    print(f"{request.configuration.count} × {cord.id}: "
          f"exit speed {performance['exit_speed_m_s']:.3f} m/s after {performance['launch_time_s']:.4f} s, "
          f"peak {performance['peak_acceleration_g']:.2f} g")
    for warning in warnings:
        print(f"  warning: {warning}")
    output = _outputs(args, "simulation")
    _write(output(".json"), json.dumps(document, indent=2))
    _write(output(".trajectory.csv"), exports.trajectory_csv(solved["trajectory"]))
    return 0


def sweep(args: argparse.Namespace) -> int:
    """Run a sweep as ``POST /api/v1/sweeps`` does, in this process; write one CSV row per point."""
    from app.schemas.sweeps import SweepRequest
    from app.services import designs, sweep_store, sweeps
    from solver.domain import LaunchError

    request = read_request(args.request, SweepRequest)
    catalog = _catalog()
    axes, points = _prepared(sweep_store.prepare_points, request, catalog, args.time_limit, sweeps.MAX_SWEEP_POINTS)
    cases, statuses = [], {}
    for number, prepared in enumerate(points, start=1):
        job, job_args = designs.job_for(prepared)
        try:
            case = designs.new_case(prepared.request, job(*job_args), catalog)
            cases.append((prepared.request, case.response, "succeeded", None, None))
            statuses[case.status] = statuses.get(case.status, 0) + 1
        except LaunchError as exc:
            problem = launch_problem(exc.reason, exc.message, exc.details).document()
            cases.append((prepared.request, None, "failed", problem, None))
            statuses["failed"] = statuses.get("failed", 0) + 1
        print(f"\r{number}/{len(points)} points", end="", file=sys.stderr, flush=True)
    print(file=sys.stderr)
    print(f"{len(points)} points: " + ", ".join(f"{count} {status}" for status, count in sorted(statuses.items())))
    _write(_outputs(args, "sweep")(".csv"), sweeps.rows_csv(sweeps.sweep_rows(axes, cases)))
    return 0


def _serve_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--host", default=None, help="interface to bind (default HOST or 127.0.0.1)")
    parser.add_argument("--port", type=int, default=None, help="TCP port (default PORT or 8000)")
    parser.add_argument("--workers", type=int, default=None, help="solver processes, 0 = in-process (default 2)")
    parser.add_argument("--log-level", default=None, help="default info")


def serve(args: argparse.Namespace) -> int:
    """Upgrade the database and serve the HTTP API (``python -m app``)."""
    from app.__main__ import main as serve_main

    options = {"--host": args.host, "--port": args.port, "--workers": args.workers, "--log-level": args.log_level}
    serve_main([item for flag, value in options.items() if value is not None for item in (flag, str(value))])
    return 0


COMMANDS: tuple[Command, ...] = (
    Command("size", "size a catapult from a design request (JSON)", _request_argument, size),
    Command("simulate", "analyse one configuration from a simulation request (JSON)", _request_argument, simulate),
    Command("sweep", "run a design-space sweep (the JSON of POST /api/v1/sweeps) and write its CSV", _request_argument,
            sweep),
    Command("serve", "serve the HTTP API", _serve_arguments, serve),
)


def parser(commands: tuple[Command, ...] = COMMANDS) -> argparse.ArgumentParser:
    top = argparse.ArgumentParser(prog="catapult", description=__doc__.splitlines()[0],
                                  formatter_class=argparse.RawDescriptionHelpFormatter)
    subparsers = top.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for command in commands:
        sub = subparsers.add_parser(command.name, help=command.help, description=command.help)
        command.add_arguments(sub)
        sub.set_defaults(run=command.run)
    keys_cli.add_parser(subparsers)          # keys create / list / revoke: run(args) takes the settings itself
    return top


def problem_text(problem: dict[str, Any]) -> str:
    """A problem document as lines for a terminal: the detail, then each bad field with its limit."""
    lines = [f"catapult: {problem['detail']}"]
    for error in problem.get("errors") or []:
        limit = ", ".join(f"{k} {v}" for k, v in (error.get("limit") or {}).items())
        lines.append(f"  {error['field']}: {error['reason']}{f' (limit: {limit})' if limit else ''}")
    if problem.get("details"):
        lines.append("  " + ", ".join(f"{k} = {v}" for k, v in problem["details"].items()))
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    try:
        return args.run(args)
    except BadInput as exc:
        print(problem_text(exc.problem), file=sys.stderr)
        return EXIT_BAD_INPUT


def console() -> None:
    """The ``catapult`` console script."""
    sys.exit(main())


if __name__ == "__main__":
    console()
