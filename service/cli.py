"""The ``taskkb`` command line: demo, serve, sparql, teach, demonstrate, run, learn, export,
import, migrate, validate.

Every subcommand exits 0 on success and 1 with a one-line message on stderr (no traceback) on
failure; an unexpected internal error exits 2, also with one line.
"""

from __future__ import annotations

import functools
import json
import os
import secrets
import sys
from contextlib import contextmanager
from pathlib import Path
from typing import Optional

import typer

from ontology.errors import TaskKBError
from service.settings import env_ontology, env_token, is_url, kb_location, token_file

app = typer.Typer(add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False,
                  help="taskkb: teach robots tasks and keep what they learn in one OWL "
                       "knowledge base.")

KbOption = typer.Option(None, "--kb", help="KB file, or the http(s) URL of a SPARQL 1.1 server "
                        "holding it (default: $TASKKB_KB or ~/.local/share/taskkb/kb, a directory)")
OntologyOption = typer.Option(None, "--ontology",
                              help="extra OWL file (RDF/XML or Turtle) extending the TBox")


def _fail(message: str, code: int = 1) -> None:
    typer.echo(f"taskkb: {message}", err=True)
    raise typer.Exit(code)


def one_line_errors(fn):
    """Turn every error into one line on stderr and a non-zero exit."""
    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except (typer.Exit, typer.Abort, SystemExit, KeyboardInterrupt):
            raise
        except TaskKBError as exc:
            _fail(str(exc).replace("\n", " "))
        except Exception as exc:  # a bug: still one line, but say it is ours
            _fail(f"internal error: {type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}", 2)
    return wrapper


def _kb_path(kb: Optional[str]) -> Path | str:
    path = kb_location(kb)
    if kb is None and not is_url(path):
        path.parent.mkdir(parents=True, exist_ok=True)
    return path


def _open(kb: Optional[str], ontology: Optional[Path] = None):
    from kb import KnowledgeBase
    return KnowledgeBase.open(_kb_path(kb), ontology=ontology or env_ontology())


@app.command()
@one_line_errors
def demo(output: Path = typer.Option(Path("taskkb-report"), "--output", "-o",
                                     help="folder for the report"),
         quiet: bool = typer.Option(False, "--quiet", help="print only the report's path"),
         only: Optional[str] = typer.Option(None, "--only", help="run only these scenarios "
                                            "(comma-separated: dialog, lab, set_the_table, "
                                            "arena, task_graphs, fleet; or none)")):
    """The main job: a fresh embedded KB, the seed scenarios stored and queried, a report."""
    from service.demo import run_demo, select_scenarios
    from service.progress import progress
    chosen = select_scenarios(only)
    with progress("demo", total=None) as bar:
        report = run_demo(output, echo=(lambda *_: None) if quiet else bar.print,
                          step=lambda done, total, what: bar.update(done, total, what),
                          scenarios=chosen)
    typer.echo(f"report written to {report}")


@app.command()
@one_line_errors
def serve(kb: Optional[str] = KbOption, host: str = typer.Option("127.0.0.1", "--host"),
          port: int = typer.Option(8000, "--port"),
          token: Optional[str] = typer.Option(None, "--token", help="bearer token for writes "
                                              "(default: $TASKKB_TOKEN, else one generated "
                                              "and stored beside the KB)"),
          tokens: Optional[Path] = typer.Option(
              None, "--tokens", help="file of 'name token' lines: several callers, each "
              "named in the provenance of what it teaches (with --token too, that one is "
              "'operator')"),
          ontology: Optional[Path] = OntologyOption,
          sparql_timeout: Optional[float] = typer.Option(
              None, "--sparql-timeout", help="seconds a SPARQL query may run (default: "
              "$TASKKB_SPARQL_TIMEOUT, else 10)"),
          workers: int = typer.Option(1, "--workers", help="server processes; more than one "
                                      "share one store process (a KB directory) or the SPARQL server (--kb URL)")):
    """Run the HTTP service (binds to 127.0.0.1 unless --host says otherwise)."""
    import uvicorn

    from service.app import WORKER_ENV, create_app
    if not 0 <= port <= 65535:
        _fail(f"--port: {port} is not a TCP port (0-65535)")
    if workers < 1:
        _fail(f"--workers: {workers} is not a number of processes (1 or more)")
    if sparql_timeout is not None and not sparql_timeout > 0:
        _fail(f"--sparql-timeout: {sparql_timeout:g} is not a positive number of seconds")
    path = _kb_path(kb)
    if not is_url(path) and not path.parent.is_dir():
        _fail(f"--kb: directory {path.parent} does not exist")
    table: dict[str, str] = {}
    if tokens is not None:  # named callers (service/identity.py); no token generated then
        from service.identity import DEFAULT_NAME, read_tokens_file
        table = read_tokens_file(tokens)
        token = token or env_token()
        if token:
            if DEFAULT_NAME in table:
                _fail(f"--tokens: {tokens} names {DEFAULT_NAME!r}, the name of --token "
                      f"(or $TASKKB_TOKEN); give one of them")
            table[DEFAULT_NAME] = token
    else:
        token = token or env_token() or _stored_token(path)
        if not token:  # an emptied token file must not switch the write guard off
            _fail(f"the token file {token_file(path)} is empty; delete it to have "
                  "a new token generated, or pass --token")
    ontology = ontology or env_ontology()
    if workers > 1:
        # each worker process builds its own app from these settings (service.app.from_env);
        # the KB is checked here first, so a bad URL fails once, with one line
        from kb import KnowledgeBase
        from service.settings import sparql_timeout as timeout_setting
        held = None
        if is_url(path):
            create_app(path, token=table or token, ontology=ontology,
                       sparql_timeout=sparql_timeout).state.kb.close()
            shared = str(path)
        else:
            # a KB directory: one store process for every worker, each worker its client
            held = KnowledgeBase.serve(path, ontology=ontology, timeout_s=max(
                1, round(timeout_setting(sparql_timeout))))
            shared = held.url
        os.environ[WORKER_ENV] = json.dumps({
            "kb": shared, "tokens": table or {"operator": token}, "ontology":
            None if ontology is None else str(ontology), "sparql_timeout": sparql_timeout})
        typer.echo(f"taskkb serving {path} on http://{host}:{port} with {workers} worker "
                   "processes (writes need the bearer token; SPARQL at /sparql, API "
                   "documentation at /docs; a dialog session lives in the worker that "
                   "opened it)", err=True)
        try:
            uvicorn.run("service.app:from_env", factory=True, host=host, port=port,
                        workers=workers, log_level="warning")
        finally:
            if held is not None:
                held.close()
        return
    application = create_app(path, token=table or token, ontology=ontology,
                             sparql_timeout=sparql_timeout, long_lived=True)
    typer.echo(f"taskkb serving {path} on http://{host}:{port} (writes need the bearer "
               "token; SPARQL at /sparql, API documentation at /docs)", err=True)
    uvicorn.run(application, host=host, port=port, log_level="warning")


def _stored_token(location: Path | str) -> str:
    """The token kept beside the KB (for a remote KB: in the config folder), made (and printed
    once) the first time."""
    token_path = token_file(location)
    if token_path.exists():
        return token_path.read_text().strip()
    token = secrets.token_urlsafe(24)
    fd = os.open(token_path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    with os.fdopen(fd, "w") as fh:
        fh.write(token + "\n")
    typer.echo(f"generated a write token (stored in {token_path}): {token}", err=True)
    return token


@app.command()
@one_line_errors
def sparql(query: str = typer.Argument(..., help="a SPARQL 1.1 query or update"),
           kb: Optional[str] = KbOption, ontology: Optional[Path] = OntologyOption,
           fmt: str = typer.Option("table", "--format", help="table, tsv or json")):
    """Run one SPARQL query against the KB (a file, or a SPARQL server with --kb URL)."""
    from kb.sparql import query_form
    if fmt not in ("table", "tsv", "json"):
        _fail(f"--format: {fmt!r} is not one of table, tsv, json")
    with _open(kb, ontology) as store:
        form = query_form(query)
        if form == "SELECT":
            names, rows = store.sparql_select(query)
            _print_rows(names, rows, fmt)
        elif form == "ASK":
            answer = store.sparql(query)
            typer.echo(json.dumps({"boolean": answer}) if fmt == "json" else
                       ("true" if answer else "false"))
        elif form == "UPDATE":
            store.sparql(query)
            typer.echo("update applied")
        else:
            typer.echo(store.sparql(query).serialize(format="turtle"))


def _print_rows(names: list[str], rows: list[list], fmt: str) -> None:
    def cell(v):
        return "" if v is None else str(v)
    if fmt == "json":
        typer.echo(json.dumps({"vars": names, "rows": [[None if v is None else
                                                         (v if isinstance(v, (int, float, bool))
                                                          else str(v)) for v in r]
                                                        for r in rows]}, indent=1))
        return
    if fmt == "tsv":
        typer.echo("\t".join(names))
        for r in rows:
            typer.echo("\t".join(cell(v) for v in r))
        return
    from rich.console import Console
    from rich.table import Table
    table = Table(*names, show_lines=False)
    for r in rows:
        table.add_row(*(cell(v) for v in r))
    Console().print(table)
    typer.echo(f"{len(rows)} row(s)")


@app.command()
@one_line_errors
def teach(kb: Optional[str] = KbOption,
          execute: bool = typer.Option(True, "--run/--no-run",
                                       help="run an activity you ask for (outside training) "
                                            "on the simulated robot in the lab"),
          max_time: float = typer.Option(300.0, "--max-time", help="sim seconds per run")):
    """An interactive teaching dialog in the terminal (seed 000): one utterance a line.

    A line "@PLACE" or "@X Y" says where you (the teacher) stand now, for "come here"; it
    may also end an utterance ("Come here @door"). "bye" or end of input ends the dialog.
    What you teach is stored in the KB as you teach it; outside training, an activity you
    name is run on the simulated robot in the built-in lab (nobody else there).
    """
    from reasoning.dialog import Session
    from reasoning.dialog import apply_turn, runnable
    from service.routes.dialog import world_locations

    def where(words: str):
        parts = words.replace(",", " ").split()
        try:
            return [float(parts[0]), float(parts[1])] if len(parts) == 2 else words.strip()
        except ValueError:
            return words.strip()

    with _open(kb) as store, TerminalLines() as lines:
        session = Session(store, world_locations("lab"))
        typer.echo("Teach me. Say 'When I say T', \"Let's learn to T\", 'Let me show you what to do "
                   "when I say T' or \"Let's make a to-do list called L\"; then for example "
                   "'go to the door then say hello', 'If you see Kevin, say hi. Otherwise, say "
                   "bye', 'come here', 'Thank you'. 'help' lists every kind of phrase; '@door' "
                   "or '@x y' says where you stand; 'bye' ends.")
        while True:
            line = lines.read(f"[{session.training or 'execution'}] you: ")
            if line is None:
                break
            text = line.strip()
            if text.casefold().strip(" .!") in ("bye", "goodbye", "quit", "exit"):
                break
            at = None
            if "@" in text:
                text, _, place = text.partition("@")
                at = where(place)
                text = text.strip()
            try:
                if not text:
                    if at is not None:
                        typer.echo(f"(you are at {session.move_teacher(at)})")
                    continue
                turn = session.hear(text, at)
            except TaskKBError as exc:  # "@kitchen" in the lab: say it as the robot would
                typer.echo(f"robot: Sorry, {str(exc).removeprefix('teacher_at: ')}")
                continue
            apply_turn(store, turn)
            for reply in turn.replies:
                typer.echo(f"robot: {reply}")
            if execute and turn.run is not None:
                try:
                    with c_output_silenced():  # pybullet's banner and log lines
                        from sim.runner import run
                        activity, params = runnable(turn.run)
                        result = run(store, activity, "lab", max_time, params=params)
                except TaskKBError as exc:
                    typer.echo(f"robot: I cannot do that: {exc}")
                    continue
                for e in result.transcript:
                    if e["event"] == "goto":
                        typer.echo(f"  {e['t']:6.1f} s  goto {e['location']}")
                    elif e["event"] in ("say", "ask"):
                        typer.echo(f"  {e['t']:6.1f} s  <{e['text']}>")
                typer.echo(f"robot: {turn.run['activity']}: {result.status} after "
                           f"{result.sim_time:.1f} sim seconds.")
    typer.echo("robot: Goodbye.")


def history_file() -> Path:
    """Where ``taskkb teach`` keeps the lines you said: ``$XDG_STATE_HOME/taskkb/teach_history``
    (default ``~/.local/state/taskkb/teach_history``)."""
    base = Path(os.environ.get("XDG_STATE_HOME") or Path.home() / ".local" / "state")
    return base / "taskkb" / "teach_history"


class TerminalLines:
    """The dialog's input. On a terminal: GNU readline's line editing (arrows, Ctrl-A/E, ...)
    and a history kept across sessions (:func:`history_file`; Up recalls what you said); Ctrl-C
    drops the line being typed, end of input (Ctrl-D) ends. Otherwise (a pipe, a file): plain
    lines, no prompt."""

    HISTORY_LENGTH = 1000

    def __init__(self) -> None:
        self.interactive = sys.stdin.isatty() and sys.stdout.isatty()
        self.readline = None

    def __enter__(self) -> "TerminalLines":
        if self.interactive:
            try:
                import readline
            except ImportError:  # a Python without readline: no editing, still a prompt
                return self
            self.readline = readline
            readline.set_history_length(self.HISTORY_LENGTH)
            try:
                readline.read_history_file(history_file())
            except OSError:
                pass  # no history yet
        return self

    def __exit__(self, *exc) -> None:
        if self.readline is not None:
            try:
                history_file().parent.mkdir(parents=True, exist_ok=True)
                self.readline.write_history_file(history_file())
            except OSError:
                pass  # a history that cannot be saved loses nothing that was taught

    def read(self, prompt: str) -> str | None:
        """The next line (None at the end of input)."""
        if not self.interactive:
            line = sys.stdin.readline()
            return line if line else None
        while True:
            try:
                return input(prompt)  # with readline imported, input() edits and recalls
            except EOFError:
                typer.echo()
                return None
            except KeyboardInterrupt:  # as in a shell: drop the line, ask again
                typer.echo()


@contextmanager
def c_output_silenced():
    """Send what C code writes to the terminal to /dev/null for the block: pybullet prints its
    build banner (to standard error) when imported and log lines when it connects, with
    ``printf`` past Python's ``sys.stdout``/``sys.stderr``, into the middle of the dialog.
    Python's own output is flushed first; the block's own output (there should be none: errors
    come out as exceptions) goes the same way."""
    streams = [s for s in (sys.stdout, sys.stderr) if _fileno(s) is not None]
    if not streams:  # no real file descriptors (captured output): nothing reaches a terminal
        yield
        return
    import ctypes
    libc = ctypes.CDLL(None)
    for stream in streams:
        stream.flush()
    libc.fflush(None)
    devnull = os.open(os.devnull, os.O_WRONLY)
    saved = [(_fileno(s), os.dup(_fileno(s))) for s in streams]
    try:
        for fd, _ in saved:
            os.dup2(devnull, fd)
        yield
    finally:
        libc.fflush(None)  # what C buffered inside the block goes to /dev/null too
        for stream in streams:
            stream.flush()
        for fd, copy in saved:
            os.dup2(copy, fd)
            os.close(copy)
        os.close(devnull)


def _fileno(stream) -> int | None:
    try:
        return stream.fileno()
    except (AttributeError, OSError, ValueError):
        return None


@app.command()
@one_line_errors
def demonstrate(label: str = typer.Argument(..., help="the task's label, e.g. 'set the table'"),
                kb: Optional[str] = KbOption,
                input_file: Optional[Path] = typer.Option(None, "--input", "-i",
                                                          help="read from FILE, not stdin")):
    """Teach a pick/place task by one demonstration (seed 001): one line per event.

    A line is a vocal command (Hello, Follow me, Stop, Watch, Completed) or the ZONE STATE
    the robot sees, as JSON ({"table": {"objects": [{"id", "type", "pos"}]}}), after Stop
    (the zone shown) or Watch (after a change). Blank lines and "#" comments are skipped.
    After Completed the task map is stored; without it nothing is.
    """
    from reasoning.demonstration import DemonstrationSession

    session = DemonstrationSession(label)
    lines = (input_file.read_text().splitlines() if input_file is not None
             else sys.stdin.read().splitlines())
    for n, raw in enumerate(lines, 1):
        text = raw.strip()
        if not text or text.startswith("#"):
            continue
        try:
            if text.startswith("{"):
                try:
                    snapshot = json.loads(text)
                except ValueError as exc:
                    raise TaskKBError(f"not a JSON zone state ({exc})") from None
                steps = session.snapshot(snapshot)
                for s in steps:
                    typer.echo(f"robot: I saw {s.primitive.capitalize()}({s.object}) "
                               f"in the {s.zone}")
            else:
                typer.echo(f"robot: {session.command(text)}")
        except TaskKBError as exc:
            raise type(exc)(f"line {n}: {exc}") from None
        if session.state == "completed":
            break
    if session.state != "completed":
        _fail("the demonstration ended without 'Completed'; nothing was stored")
    task_map = session.result()
    with _open(kb) as store:
        store.save(task_map)
    typer.echo(f"stored task map {task_map.label!r}: " + ", ".join(
        f"{s.primitive}({s.object}@{s.zone})" for s in task_map.steps))


def _import_pybullet_quietly() -> None:
    """Import pybullet with stderr silenced: its C extension prints a build-time banner there,
    which would make a one-line error two lines."""
    saved = os.dup(2)
    null = os.open(os.devnull, os.O_WRONLY)
    os.dup2(null, 2)
    try:
        import pybullet  # noqa: F401
    finally:
        os.dup2(saved, 2)
        os.close(saved)
        os.close(null)


def _scenario_option(world: str, seed: Optional[int], faults: list[str]):
    """The SCENARIO a CLI run uses: ``--world`` is a built-in world's name, a JSON SCENARIO
    or @FILE holding one; ``--seed`` and ``--fault NAME=P`` are added to it."""
    text = world.strip()
    if text.startswith("@"):
        try:
            text = Path(text[1:]).read_text()
        except OSError as exc:
            raise TaskKBError(f"--world: cannot read {text[1:]!r} ({exc.strerror})") from None
    if text.startswith("{"):
        try:
            scenario = json.loads(text)
        except ValueError as exc:
            raise TaskKBError(f"--world: not a JSON scenario ({exc})") from None
    else:
        scenario = {"world": text}
    if seed is not None:
        scenario["seed"] = seed
    for item in faults:
        name, _, value = item.partition("=")
        try:
            scenario.setdefault("faults", {})[name.strip()] = float(value)
        except ValueError:
            raise TaskKBError(f"--fault {item!r}: expected NAME=PROBABILITY, e.g. "
                              "drop=0.3") from None
    return scenario


@app.command("run")
@one_line_errors
def run_cmd(activity: str = typer.Argument(..., help="the label of a stored activity or a "
                                                      "behavior"),
            kb: Optional[str] = KbOption,
            world: str = typer.Option("lab", "--world", "-w",
                                      help="a built-in world, a JSON SCENARIO, or @FILE"),
            seed: Optional[int] = typer.Option(None, "--seed", help="seeds the run's faults "
                                               "and noise: the same seed, the same run"),
            fault: list[str] = typer.Option([], "--fault", help="NAME=P, a fault of seed 001 "
                                            "V-B (crowded_grasp, drop, slip); repeatable"),
            max_time: Optional[float] = typer.Option(None, "--max-time",
                                                     help="sim seconds (default 300)"),
            as_json: bool = typer.Option(False, "--json", help="print the answer of POST /run")):
    """Run an activity in the simulator, headless, as POST /run does; print the transcript."""
    _import_pybullet_quietly()
    from sim.runner import run

    scenario = _scenario_option(world, seed, fault)
    with _open(kb) as store:
        result = run(store, activity, scenario, max_time)
    out = result.to_dict()
    if as_json:
        typer.echo(json.dumps(out, indent=1))
    else:
        for ev in out["transcript"]:
            rest = " ".join(f"{k}={v}" for k, v in ev.items() if k not in ("t", "event", "final",
                                                                         "steps"))
            typer.echo(f"{ev['t']:7.1f}  {ev['event']:10s} {rest}")
        typer.echo(f"{out['status']} after {out['sim_time']:.1f} sim seconds"
                   + (f": {out['reason']}" if out.get("reason") else ""))
    if out["status"] != "success":
        raise typer.Exit(1)


@app.command("learn")
@one_line_errors
def learn_cmd(label: str = typer.Argument(..., help="the label to store the learned network "
                                                    "under"),
              teacher: str = typer.Option(..., "--teacher", help="the stored behavior network "
                                          "the teacher robot runs"),
              kb: Optional[str] = KbOption,
              world: str = typer.Option("arena", "--world", "-w",
                                        help="a built-in world, a JSON SCENARIO, or @FILE"),
              seed: int = typer.Option(0, "--seed")):
    """Robot-to-robot teaching (seed 002 section 5), as POST /networks with a teacher does: a
    learner robot follows a teacher robot running TEACHER, and learns LABEL."""
    _import_pybullet_quietly()
    from sim.scenario import scenario_from
    from reasoning.network_structure import sequence
    from sim.robot_teacher import learn_from_robot

    scenario = scenario_from(_scenario_option(world, None, []), "--world")
    with _open(kb) as store:
        network = store.load(teacher)
        if network.kind != "network":
            raise TaskKBError(f"--teacher: {teacher!r} is a {network.kind}, not a behavior "
                              "network")
        episode, reproduces = learn_from_robot(network, scenario, label, seed)
        store.save(episode.network)
    typer.echo(f"teacher: {episode.status} after {episode.sim_time:.1f} sim seconds")
    typer.echo(f"stored network {label!r}: " + " > ".join(sequence(episode.network)))
    typer.echo("it reproduces the teacher's task" if reproduces
               else "it does NOT reproduce the teacher's task")


@app.command("export")
@one_line_errors
def export_cmd(kb: Optional[str] = KbOption,
               fmt: str = typer.Option("turtle", "--format", help="turtle or xml"),
               output: Optional[Path] = typer.Option(None, "--output", "-o",
                                                     help="file to write (default: stdout)")):
    """Write the whole KB (TBox and everything learned) as Turtle or RDF/XML."""
    if fmt not in ("turtle", "xml"):
        _fail(f"--format: {fmt!r} is not one of turtle, xml")
    with _open(kb) as store:
        data = store.export(fmt)
    if output is None:
        sys.stdout.buffer.write(data)
    else:
        tmp = output.with_name(output.name + ".part")
        tmp.write_bytes(data)
        tmp.replace(output)  # never leave a half-written export behind
        typer.echo(f"wrote {len(data)} bytes to {output}", err=True)


@app.command("import")
@one_line_errors
def import_cmd(file: Path = typer.Argument(..., help="a Turtle, N-Triples, RDF/XML, TriG or "
                                           "N-Quads file"),
               kb: Optional[str] = KbOption):
    """Merge an RDF file (e.g. an export) into the KB: every triple lands, or none does."""
    from service.progress import progress
    with _open(kb) as store:
        with progress(f"importing {file.name}", transient=True) as bar:
            added = store.import_file(file, progress=lambda done, total: bar.update(done, total))
    typer.echo(f"imported {added} triples from {file}")


@app.command()
@one_line_errors
def migrate(old: Path = typer.Argument(..., help="a KB file of the earlier owlready2/SQLite "
                                       "format"),
            new: Path = typer.Argument(..., help="where the converted KB goes (a new "
                                       "directory)")):
    """Convert a KB of the earlier format: every structure, version and provenance record."""
    from kb.migrate import migrate as convert
    from service.progress import progress
    with progress(f"migrating {old.name}", transient=True) as bar:
        counts = convert(old, new, progress=lambda done, total: bar.update(done, total))
    typer.echo(f"migrated {old} to {new}: {counts['structures']} structures, "
               f"{counts['versions']} earlier versions, {counts['triples']} triples")


@app.command()
@one_line_errors
def validate(kb: Optional[str] = KbOption):
    """Check every stored structure against its SHACL shapes (ontology/shapes.ttl).

    Exits 0 when all conform; otherwise prints one line per broken structure (kind, label, the
    shapes it violates, where and why) and exits 1."""
    from kb.validation import check_kb
    with _open(kb) as store:
        reports = check_kb(store)
    broken = [r for r in reports if not r.ok]
    for r in broken:
        shown = "; ".join(str(v) for v in r.violations[:3])
        more = f" (and {len(r.violations) - 3} more)" if len(r.violations) > 3 else ""
        typer.echo(f"broken {r.kind} {r.label!r} ({', '.join(r.shapes)}): {shown}{more}")
    if broken:
        _fail(f"{len(broken)} of {len(reports)} stored structures break their shapes")
    typer.echo(f"{len(reports)} stored structures, all conform to their shapes")


def main() -> None:
    app()


if __name__ == "__main__":
    main()
