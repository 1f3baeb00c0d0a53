"""``python3 -m shearcell``: the command line of the client.

Every subcommand takes --url/--token (defaults $SHEARCELL_URL, $SHEARCELL_TOKEN), prints
one clear line on failure and exits with a code that says what kind of failure it was,
so scripts can tell "daemon down" from "bad scene" from "job failed".
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from pathlib import Path
from typing import Any, Callable, Dict, Mapping, NoReturn, Optional, Sequence

from . import __version__
from .client import DEFAULT_URL, Client, tag_filter
from . import errors
from .job import TERMINAL_STATES, describe_failure
from .progress import ProgressBar, describe_progress, progress_fraction
from .trajectory import MissingDependency

__all__ = ["main", "build_parser", "EXIT_CODES"]

# Exit codes, most specific first (documented in README.md).
EXIT_OK = 0
EXIT_JOB_FAILED = 1        # a waited-for job (or sweep job) ended failed or cancelled
EXIT_USAGE = 2             # bad arguments, unreadable or unwritable local file
EXIT_CONNECTION = 3        # the daemon could not be reached
EXIT_NOT_FOUND = 4
EXIT_CONFLICT = 5
EXIT_INVALID = 6           # 400, 413, 415, 422
EXIT_AUTH = 7              # 401, 403
EXIT_UNAVAILABLE = 8       # 503
EXIT_SERVER = 9            # 5xx, unintelligible answers
EXIT_MISSING_DEPENDENCY = 10
EXIT_INTERRUPTED = 130     # Ctrl-C (128 + SIGINT, as shells report it)

EXIT_CODES = [
    (errors.JobFailed, EXIT_JOB_FAILED),
    (errors.ConnectionFailed, EXIT_CONNECTION),
    (errors.NotFound, EXIT_NOT_FOUND),
    (errors.Conflict, EXIT_CONFLICT),
    ((errors.InvalidScene, errors.BadRequest, errors.PayloadTooLarge, errors.UnsupportedMediaType), EXIT_INVALID),
    ((errors.Unauthorized, errors.Forbidden), EXIT_AUTH),
    (errors.ServiceUnavailable, EXIT_UNAVAILABLE),
    ((errors.ServerError, errors.ProtocolError), EXIT_SERVER),
    (MissingDependency, EXIT_MISSING_DEPENDENCY),
]


def _exit_code(exc: errors.ShearcellError) -> int:
    for classes, code in EXIT_CODES:
        if isinstance(exc, classes):  # type: ignore[arg-type]
            return code
    return EXIT_USAGE if exc.status is None else EXIT_SERVER


# --- argument parsing ------------------------------------------------------------------------

class _Parser(argparse.ArgumentParser):
    """argparse that reports a bad command line in one line, like every other failure."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_USAGE, f"shearcell: error: {message} (see: {self.prog} --help)\n")


def _connection_options() -> argparse.ArgumentParser:
    """--url/--token on every subcommand (SUPPRESS so main-level values are not overwritten)."""
    common = _Parser(add_help=False)
    group = common.add_argument_group("connection")
    group.add_argument("--url", default=argparse.SUPPRESS,
                       help=f"daemon base URL (default: $SHEARCELL_URL, else {DEFAULT_URL})")
    group.add_argument("--token", default=argparse.SUPPRESS,
                       help="bearer token (default: $SHEARCELL_TOKEN)")
    group.add_argument("--token-file", default=argparse.SUPPRESS, metavar="FILE",
                       help="read the bearer token from FILE (the daemon's --token-file)")
    group.add_argument("--timeout", type=_positive_seconds, default=argparse.SUPPRESS,
                       help="socket timeout of one request in seconds (default 30)")
    return common


def _tag(text: str) -> tuple:
    if "=" not in text:
        raise argparse.ArgumentTypeError(f"a tag is KEY=VALUE, got {text!r}")
    key, value = text.split("=", 1)
    if not key:
        raise argparse.ArgumentTypeError(f"a tag needs a key, got {text!r}")
    return key, value


def _positive_seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"a timeout is a positive number of seconds, got {text!r}")
    return value


def _json_scalar(text: str) -> Any:
    """Sweep values as JSON (0.5, true, "x"); bare words stay strings. NaN and Infinity
    are refused: JSON has no such numbers."""
    try:
        value = json.loads(text)
    except ValueError:
        return text
    if isinstance(value, float) and not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text!r} is not a finite number")
    return value


def build_parser() -> argparse.ArgumentParser:
    common = _connection_options()
    parser = _Parser(
        prog="python3 -m shearcell", parents=[common],
        description="Client of the shearcell DEM shear simulation service (shearcelld).",
        epilog="Exit codes: 0 ok, 1 job failed/cancelled, 2 usage, 3 daemon unreachable, 4 not found, "
               "5 conflict, 6 invalid input, 7 unauthorized, 8 unavailable, 9 server error, "
               "10 missing optional module, 130 interrupted.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    def add(name: str, help_text: str) -> argparse.ArgumentParser:
        return sub.add_parser(name, parents=[common], help=help_text, description=help_text)

    p = add("submit", "submit a scene (JSON file) as a new job and print its id")
    p.add_argument("scene", metavar="SCENE.json")
    p.add_argument("--tag", action="append", type=_tag, default=[], metavar="K=V",
                   help="attach a tag (repeatable)")
    p.add_argument("--idempotency-key", metavar="KEY",
                   help="resubmitting with the same key returns the original job")
    p.add_argument("--wait", action="store_true", help="wait for the job to finish (progress bar on a TTY)")
    p.add_argument("--json", action="store_true", help="print the job document as JSON")

    p = add("status", "show one job, or list jobs (newest first)")
    p.add_argument("id", nargs="?", metavar="ID")
    p.add_argument("--state", help="list only jobs in this state")
    p.add_argument("--tag", type=_tag, metavar="K=V", help="list only jobs with this tag")
    p.add_argument("--json", action="store_true", help="print JSON documents")

    p = add("watch", "follow a job live: progress and the latest observables, until it ends")
    p.add_argument("id", metavar="ID")
    p.add_argument("--json", action="store_true", help="print every event as one JSON line")

    p = add("download", "save a finished job's trajectory (HDF5)")
    p.add_argument("id", metavar="ID")
    p.add_argument("-o", "--output", metavar="FILE", help="target file or directory (default ./ID.h5)")

    p = add("analysis", "print a job's critical-state analysis")
    p.add_argument("id", metavar="ID")
    p.add_argument("--json", action="store_true", help="print the whole analysis as JSON")

    p = add("cancel", "cancel a job (or a sweep with --sweep)")
    p.add_argument("id", metavar="ID")
    p.add_argument("--sweep", action="store_true", help="ID is a sweep: cancel all its unfinished jobs")

    p = add("log", "print a job's log")
    p.add_argument("id", metavar="ID")

    p = add("sweep", "submit a sweep: one job per value (and seed) of a scene parameter")
    p.add_argument("scene", metavar="SCENE.json")
    p.add_argument("--parameter", required=True, metavar="PTR",
                   help="JSON Pointer into the scene, e.g. /contact/rotation_threshold/mu_c")
    p.add_argument("--values", required=True, nargs="+", type=_json_scalar, metavar="V")
    p.add_argument("--seeds", nargs="+", type=int, metavar="S")
    p.add_argument("--idempotency-key", metavar="KEY",
                   help="resubmitting with the same key returns the original sweep")
    p.add_argument("--fit", default="saturating_exponential", help="fit of the table (default %(default)s; 'none' for none)")
    p.add_argument("--wait", action="store_true", help="wait for every job, then print the table and fit")
    p.add_argument("--json", action="store_true", help="print the sweep document as JSON")

    p = add("plot", "write PNG figures of a job, a sweep (sweep id) or a trajectory file")
    p.add_argument("target", metavar="ID|FILE")
    p.add_argument("--out", default=".", metavar="DIR", help="output directory (default .)")
    return parser


def _client(args: argparse.Namespace) -> Client:
    token = getattr(args, "token", None)
    token_file = getattr(args, "token_file", None)
    if token is None and token_file:
        try:
            token = Path(token_file).read_text().strip()
        except OSError as exc:
            raise errors.ShearcellError(f"cannot read token file {token_file}: {exc.strerror or exc}") from exc
    try:
        return Client(getattr(args, "url", None), token=token, timeout=getattr(args, "timeout", 30.0))
    except ValueError as exc:  # a --url / $SHEARCELL_URL that is not an http(s) URL
        raise errors.ShearcellError(str(exc)) from exc


# --- output helpers -------------------------------------------------------------------------

def _print_json(doc: Any) -> None:
    json.dump(doc, sys.stdout, indent=2, sort_keys=True)
    sys.stdout.write("\n")


def _job_line(doc: Mapping[str, Any]) -> str:
    frac = progress_fraction(doc.get("progress") or {})
    tags = ",".join(f"{k}={v}" for k, v in (doc.get("tags") or {}).items())
    pct = f"{frac * 100:5.1f}%" if frac is not None else "    -"
    stage = (doc.get("progress") or {}).get("stage") or ""
    return f"{doc.get('id', '?'):<28} {doc.get('state', '?'):<11} {pct} {stage:<9} {tags}"


OBSERVABLES_SHOWN = ("strain", "p", "q_over_p", "mu_star", "coordination", "solid_fraction", "inertial_number")


def _observables_line(record: Mapping[str, Any]) -> str:
    parts = [f"{k}={record[k]:.4g}" for k in OBSERVABLES_SHOWN
             if isinstance(record.get(k), (int, float)) and not isinstance(record.get(k), bool)]
    return f"[{record.get('stage', '?')}] step {record.get('step', '?')}  " + "  ".join(parts)


def _final(doc: Mapping[str, Any]) -> int:
    """Report a terminal job and map its state to the exit code."""
    if doc.get("state") == "succeeded":
        return EXIT_OK
    print(f"shearcell: {describe_failure(dict(doc))}", file=sys.stderr)
    return EXIT_JOB_FAILED


# --- commands -----------------------------------------------------------------------------

def cmd_submit(args: argparse.Namespace) -> int:
    client = _client(args)
    job = client.submit(args.scene, tags=dict(args.tag) or None, idempotency_key=args.idempotency_key)
    if args.json and not args.wait:
        _print_json(job.document)
    else:
        print(job.id)
        sys.stdout.flush()
    if not args.wait:
        return EXIT_OK
    doc = job.wait(progress=True)
    if args.json:
        _print_json(doc)
    else:
        print(f"{job.id} {doc.get('state')}")
    return _final(doc)


def cmd_status(args: argparse.Namespace) -> int:
    client = _client(args)
    if args.id:
        doc = client.get_job(args.id).document
        if args.json:
            _print_json(doc)
            return EXIT_OK
        print(f"id:       {doc.get('id')}")
        print(f"state:    {doc.get('state')}")
        if doc.get("progress"):
            print(f"progress: {describe_progress(doc['progress'])}")
        if doc.get("tags"):
            print("tags:     " + ", ".join(f"{k}={v}" for k, v in doc["tags"].items()))
        timings = {**doc, **(doc.get("timings") or {})}
        for key in ("created_at", "started_at", "finished_at"):
            if timings.get(key):
                print(f"{key.replace('_at', '') + ':':<9} {timings[key]}")
        if doc.get("resumes"):
            print(f"resumes:  {doc['resumes']}")
        if doc.get("error"):
            print(f"error:    {describe_failure(doc)}")
        return EXIT_OK
    jobs = [j.document for j in client.jobs(state=args.state, tag=tag_filter(args.tag))]
    if args.json:
        _print_json(jobs)
    else:
        for doc in jobs:
            print(_job_line(doc))
    return EXIT_OK


def _advance(progress: Mapping[str, Any], record: Mapping[str, Any]) -> Dict[str, Any]:
    """The progress object moved on to an observable record's step, stage and strain.

    The service's own fraction and ETA refer to the older progress event, so they are
    dropped and the fraction is recomputed from strain (or steps) against the target.
    """
    out = {k: v for k, v in progress.items() if k not in ("fraction", "eta_s")}
    for key in ("step", "stage", "strain"):
        if record.get(key) is not None:
            out[key] = record[key]
    return out


def cmd_watch(args: argparse.Namespace) -> int:
    client = _client(args)
    job = client.get_job(args.id)
    interactive = sys.stderr.isatty() and not args.json
    bar = ProgressBar(sys.stderr, enabled=interactive, label=job.id)
    state = job.state
    progress: Dict[str, Any] = dict(job.progress)

    def say(line: str, stream: Any = sys.stdout) -> None:
        """A line above the bar: erase the bar, print, draw the bar again."""
        bar.clear()
        print(line, file=stream, flush=True)
        bar.update(progress, state, force=True)

    def reconnecting(error: BaseException) -> None:
        if not args.json:
            say(f"shearcell: {error}; reconnecting", sys.stderr)

    with job.stream(on_reconnect=reconnecting) as events:
        for event in events:
            if args.json:
                print(json.dumps(event.to_json()), flush=True)
                continue
            if event.type == "state":
                state = event.data.get("state", state)
                say(f"state: {state}" + (f" ({event.data['reason']})" if event.data.get("reason") else ""))
            elif event.type == "progress":
                progress = dict(event.data)
                bar.update(progress, state)
            elif event.type == "observables":
                # Records come more often than progress events in fast runs: they carry
                # the current stage and strain, so the bar follows them too.
                progress = _advance(progress, event.data)
                say(_observables_line(event.data))
            elif event.type == "log" and event.data.get("message"):
                say(f"log: {event.data['message']}")
    bar.clear()
    doc = job.status()
    if not args.json:
        print(f"{job.id} {doc.get('state')}")
    return _final(doc)


def cmd_download(args: argparse.Namespace) -> int:
    path = _client(args).job(args.id).download(args.output)
    print(path)
    return EXIT_OK


def cmd_analysis(args: argparse.Namespace) -> int:
    doc = _client(args).job(args.id).analysis()
    if args.json:
        _print_json(doc)
        return EXIT_OK
    window = doc.get("window") or doc.get("critical_state") or {}
    if window:
        reached = bool(window.get("reached"))
        span = ""
        if reached and _is_number(window.get("strain_begin")) and _is_number(window.get("strain_end")):
            span = f" over strain {window['strain_begin']:.4g}..{window['strain_end']:.4g}"
        print("critical state: " + ("reached" if reached else "not reached") + span
              + (f" ({window['reason']})" if window.get("reason") else ""))
    averages = doc.get("averages") or {}
    for name, est in sorted(averages.items()):
        if isinstance(est, Mapping) and _is_number(est.get("mean")):
            print(f"  {name:<26} {_estimate(est['mean'], est.get('error'))}")
    for key in ("normal_force", "tangential_force", "rolling_torque"):
        dist = doc.get(key) or (doc.get("distributions") or {}).get(key)
        if not isinstance(dist, Mapping):
            continue
        if _is_number(dist.get("alpha")) and _is_number(dist.get("beta")):
            print(f"  P({key}): alpha = {_estimate(dist.get('alpha'), dist.get('alpha_error'))}, "
                  f"beta = {_estimate(dist.get('beta'), dist.get('beta_error'))}"
                  f" ({dist.get('samples', '?')} contacts)")
        elif dist.get("reason"):
            print(f"  P({key}): {dist['reason']}")
    for key in ("peak_q_over_p", "transient_hardness"):
        if _is_number(doc.get(key)):
            print(f"  {key:<26} {doc[key]:.5g}")
    if not window and not averages:
        _print_json(doc)
    return EXIT_OK


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _estimate(mean: Any, error: Any) -> str:
    """'0.123 ± 0.004', or the mean alone when the error is unknown."""
    text = f"{mean:.5g}" if _is_number(mean) else "-"
    return text + (f" ± {error:.2g}" if _is_number(error) else "")


def cmd_cancel(args: argparse.Namespace) -> int:
    client = _client(args)
    doc = client.get_sweep(args.id).cancel() if args.sweep else client.job(args.id).cancel()
    print(f"{args.id} {doc.get('state', 'cancelling')}")
    return EXIT_OK


def cmd_log(args: argparse.Namespace) -> int:
    sys.stdout.write(_client(args).job(args.id).log())
    return EXIT_OK


def _print_sweep_table(doc: Mapping[str, Any]) -> None:
    from .plots import _fit_parameters, _row_value  # numpy-free helpers

    rows = doc.get("table") or []
    if doc.get("partial"):
        print("table: partial (values without a critical state are listed with their reason)")
    if rows:
        print(f"{'value':>10}  {'mu_star':>10}  {'± err':>8}  {'q_over_p':>10}  {'± err':>8}")
        for row in rows:
            mu, mu_err = _row_value(row, "mu_star")
            qp, qp_err = _row_value(row, "q_over_p")
            fmt = lambda v, w: f"{v:>{w}.4g}" if v is not None else " " * (w - 1) + "-"  # noqa: E731
            print(f"{fmt(row.get('value'), 10)}  {fmt(mu, 10)}  {fmt(mu_err, 8)}  {fmt(qp, 10)}  {fmt(qp_err, 8)}")
            # Every job of the value that added nothing, with its id and why.
            for m in row.get("missing") or []:
                print(f"{'':>10}  missing: job {m.get('job_id')} (seed {m.get('seed')}, {m.get('state')}): "
                      f"{m.get('reason')}")
    fit = doc.get("fit")
    params = _fit_parameters(fit) if isinstance(fit, Mapping) else None
    if params:
        p = fit.get("parameters") or {}
        err = lambda n: (p.get(n) or {}).get("error") if isinstance(p.get(n), Mapping) else None  # noqa: E731
        pm = lambda n: f"{params[n]:.4g}" + (f"({err(n):.2g})" if err(n) is not None else "")  # noqa: E731
        print(f"fit: mu* = {pm('A')} - {pm('B')} exp(-{pm('C')} x)"
              + (f", reduced chi^2 = {fit['reduced_chi2']:.3g}" if fit.get("reduced_chi2") is not None else "")
              + (f" ({fit['message']})" if fit.get("message") else ""))
    elif isinstance(fit, Mapping) and fit.get("message"):
        print(f"fit: not converged: {fit['message']}")
    elif fit:
        print("fit: " + json.dumps(fit))


def cmd_sweep(args: argparse.Namespace) -> int:
    client = _client(args)
    fit = None if args.fit in ("", "none") else args.fit
    sweep = client.sweep(args.scene, args.parameter, args.values, seeds=args.seeds, fit=fit,
                         idempotency_key=args.idempotency_key)
    if not args.wait:
        if args.json:
            _print_json(sweep.document)
        else:
            print(sweep.id)
            for entry in sweep.document.get("jobs") or []:
                print(f"  value={entry.get('value')} seed={entry.get('seed')} job={entry.get('job_id')}")
        return EXIT_OK
    print(sweep.id, flush=True)
    doc = sweep.wait(progress=True)
    if args.json:
        _print_json(doc)
    else:
        print(f"{sweep.id} {doc.get('state')}")
        _print_sweep_table(doc)
    failed = [e for e in doc.get("jobs") or [] if e.get("state") != "succeeded"]
    for entry in failed:
        print(f"shearcell: job {entry.get('job_id')} (value {entry.get('value')}, seed {entry.get('seed')}) "
              f"ended {entry.get('state')}", file=sys.stderr)
    return EXIT_JOB_FAILED if failed else EXIT_OK


def cmd_plot(args: argparse.Namespace) -> int:
    try:
        return _plot(args)
    except ValueError as exc:  # the figures' "no data to plot"
        raise errors.ShearcellError(f"nothing to plot for {args.target}: {exc}") from exc


def _plot(args: argparse.Namespace) -> int:
    from . import plots

    target = Path(args.target)
    looks_like_file = os.sep in args.target or target.suffix.lower() in (".h5", ".hdf5")
    if looks_like_file and not target.is_file():
        raise errors.ShearcellError(f"no such trajectory file: {target}")
    if target.is_file():
        written = plots.plot_trajectory_file(target, args.out)
    else:
        client = _client(args)
        try:
            job = client.get_job(args.target)
        except errors.NotFound:
            try:
                sweep = client.get_sweep(args.target)
            except errors.NotFound as exc:
                raise errors.NotFound(f"{args.target} is neither a job, a sweep nor a trajectory file",
                                      status=404) from exc
            written = plots.plot_sweep_result(sweep, args.out)
        else:
            if job.state not in TERMINAL_STATES:
                raise errors.Conflict(f"job {job.id} is {job.state}; plot it when it has finished", status=409)
            written = plots.plot_job(job, args.out)
    for path in written:
        print(path)
    return EXIT_OK


COMMANDS: Dict[str, Callable[[argparse.Namespace], int]] = {
    "submit": cmd_submit,
    "status": cmd_status,
    "watch": cmd_watch,
    "download": cmd_download,
    "analysis": cmd_analysis,
    "cancel": cmd_cancel,
    "log": cmd_log,
    "sweep": cmd_sweep,
    "plot": cmd_plot,
}


def main(argv: Optional[Sequence[str]] = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return COMMANDS[args.command](args)
    except errors.ShearcellError as exc:
        lines = str(exc).splitlines() or [exc.__class__.__name__]
        print(f"shearcell: error: {lines[0]}", file=sys.stderr)
        for line in lines[1:]:
            print(f"shearcell:   {line.strip()}", file=sys.stderr)
        return _exit_code(exc)
    except TimeoutError as exc:
        print(f"shearcell: error: {exc}", file=sys.stderr)
        return EXIT_CONNECTION
    except KeyboardInterrupt:
        print("shearcell: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        try:
            sys.stdout.close()
        except OSError:
            pass
        return EXIT_OK
    except OSError as exc:  # a local file or directory (download -o, plot --out)
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"shearcell: error: {where}{exc.strerror or exc}", file=sys.stderr)
        return EXIT_USAGE
