#!/usr/bin/python3
"""The mutation audit of the test net (docs/testing.md): each mutant of the catalogue
(scripts/mutant_catalogue.py), a small plausible mistake in the source that is not generated,
is applied to a clone of this repository, built, generated/ re-derived with the mutated hofa,
and the whole suite run without the freshness test (which compares bytes, so re-deriving
erases what it sees). A mutant is killed by the tests that fail, or alive.

    scripts/mutants.py                  every mutant (hours on 2 cores)
    scripts/mutants.py guard_gamma ...  the named ones
    scripts/mutants.py --list           the catalogue
    scripts/mutants.py --check          each mutation's text found exactly once (seconds)

The clone is built once under --work (default /tmp/hofa-mutants) and each mutant is an
incremental build of it; the source is restored between mutants. The table goes to stdout and,
with --table FILE, to a Markdown file."""
import argparse
import os
import pathlib
import re
import shutil
import subprocess
import sys
import time

from mutant_catalogue import CATALOGUE

SOURCE = pathlib.Path(__file__).resolve().parents[1]
SEARCHED = ("derive", "runtime", "python")  # what is mutated: never tests/, generated/, models/
FRESHNESS = "Cli.CommittedGeneratedSourcesAreFresh"


def run(command, cwd, log=None, check=True):
    """A command without a shell; its output appended to `log`."""
    with open(log or os.devnull, "a") as sink:
        done = subprocess.run(command, cwd=cwd, stdout=sink, stderr=subprocess.STDOUT)
    if check and done.returncode != 0:
        raise RuntimeError(f"{' '.join(map(str, command))} failed (see {log})")
    return done.returncode


def sources(root):
    for folder in SEARCHED:
        for path in sorted((root / folder).rglob("*")):
            if path.suffix in (".cc", ".h", ".py", ".in") and path.is_file():
                yield path


def locate(root, mutant):
    """The one file holding the mutant's original text exactly once, else an error."""
    hits = [(p, p.read_text().count(mutant["original"])) for p in sources(root)]
    hits = [(p, n) for p, n in hits if n]
    if len(hits) != 1 or hits[0][1] != 1:
        where = ", ".join(f"{p.relative_to(root)} x{n}" for p, n in hits) or "nowhere"
        raise LookupError(f"{mutant['id']}: the original text is found {where}, not once")
    return hits[0][0]


def regenerate(clone, log):
    """generated/ as the mutated hofa derives it (the freshness test's files); the derivations
    that its own checks refused (a kill before any test), as "hofa derive <spec>". The files are
    derived into a scratch folder and only those that differ are copied in, so that a mutant
    which leaves generated/ as it is does not rebuild every test that includes it."""
    hofa, scratch = clone / "build/derive/hofa", clone / "build/mutant-generated"
    shutil.rmtree(scratch, ignore_errors=True)
    commands = [[hofa, "derive", spec, "-o", scratch] for spec in sorted((clone / "models").glob("*.yaml"))]
    for target, folder in (("double", "c"), ("float", "c_float")):
        commands.append([hofa, "derive", clone / "models/planar_quadrotor.yaml", "--target", "c", "--precision", target,
                         "-o", scratch / folder])
    refused = [f"hofa derive {pathlib.Path(c[2]).name}" + (" --target c" if len(c) > 5 else "")
               for c in commands if run(c, clone, log, check=False) != 0]
    for derived in sorted(p for p in scratch.rglob("*") if p.is_file()):
        committed = clone / "generated" / derived.relative_to(scratch)
        if not committed.exists() or committed.read_bytes() != derived.read_bytes():
            committed.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(derived, committed)
    return refused


def failed_tests(clone, log):
    """The ctest names that fail, the freshness test left out."""
    listing = clone / "build/mutant-ctest.log"
    run(["ctest", "--test-dir", "build", "-E", "^" + re.escape(FRESHNESS) + "$", "-j", str(os.cpu_count() or 2),
         "--timeout", "300", "--output-log", listing], clone, log, check=False)  # a mutant may make a test hang
    text = listing.read_text() if listing.exists() else ""
    block = text.split("The following tests FAILED:")[-1] if "The following tests FAILED:" in text else ""
    return re.findall(r"^\s*\d+ - (\S+)", block, re.M)


def prepare(work, log):
    clone = work / "clone"
    if not clone.exists():
        run(["git", "clone", "--quiet", SOURCE, clone], work, log)
        run(["cmake", "-S", ".", "-B", "build", "-G", "Ninja", "-DCMAKE_BUILD_TYPE=Release",
             "-DCMAKE_CXX_COMPILER_LAUNCHER=ccache", "-DCMAKE_C_COMPILER_LAUNCHER=ccache"], clone, log)
    run(["git", "fetch", "--quiet", SOURCE, "HEAD"], clone, log)
    run(["git", "reset", "--quiet", "--hard", "FETCH_HEAD"], clone, log)
    run(["cmake", "--build", "build"], clone, log)
    return clone


def try_mutant(clone, mutant, log):
    """(outcome, tests): "killed" with the failing tests, "alive", or "does not build"."""
    path = locate(clone, mutant)
    text = path.read_text()
    path.write_text(text.replace(mutant["original"], mutant["mutated"]))
    try:
        if run(["cmake", "--build", "build", "--target", "hofa"], clone, log, check=False) != 0:
            return "does not build", []
        refused = regenerate(clone, log)  # then the tests that compile generated/ in are built on it
        if refused:
            return "killed", refused
        if run(["cmake", "--build", "build"], clone, log, check=False) != 0:
            return "does not build", []
        failures = failed_tests(clone, log)
        return ("killed" if failures else "alive"), failures
    finally:
        run(["git", "checkout", "--quiet", "--", "."], clone, log)
        run(["git", "clean", "--quiet", "-fd", "generated"], clone, log)


def table(rows):
    lines = ["| mutant | where | mistake | outcome | killed by |", "|---|---|---|---|---|"]
    for mutant, where, outcome, tests in rows:
        shown = ", ".join(f"`{t}`" for t in tests[:4]) + (f" and {len(tests) - 4} more" if len(tests) > 4 else "")
        if mutant.get("equivalent"):
            shown = "equivalent: " + mutant["equivalent"]
        lines.append(f"| `{mutant['id']}` | `{where}` | {mutant['mistake']} | {outcome} | {shown} |")
    alive = sum(1 for m, _, o, _ in rows if o == "alive" and not m.get("equivalent"))
    lines.append("")
    lines.append(f"{len(rows)} mutants, {alive} alive among the non-equivalent.")
    return "\n".join(lines) + "\n"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("ids", nargs="*", help="mutants to run (default: all)")
    parser.add_argument("--list", action="store_true", help="print the catalogue")
    parser.add_argument("--check", action="store_true", help="check that each mutation applies once")
    parser.add_argument("--work", default="/tmp/hofa-mutants", help="where the clone is built")
    parser.add_argument("--table", help="also write the table to this Markdown file")
    arguments = parser.parse_args()
    known = {m["id"]: m for m in CATALOGUE}
    unknown = [i for i in arguments.ids if i not in known]
    if unknown:
        sys.exit(f"error: no mutant {', '.join(unknown)} (see --list)")
    chosen = [known[i] for i in arguments.ids] if arguments.ids else CATALOGUE
    if arguments.list:
        for m in chosen:
            print(f"{m['id']:28} {m['mistake']}")
        return 0
    if arguments.check:
        problems = 0
        for m in chosen:
            try:
                print(f"{m['id']:28} {locate(SOURCE, m).relative_to(SOURCE)}")
            except LookupError as error:
                print(error, file=sys.stderr)
                problems += 1
        return 1 if problems else 0
    work = pathlib.Path(arguments.work)
    work.mkdir(parents=True, exist_ok=True)
    log = work / "mutants.log"
    clone = prepare(work, log)
    rows = []
    for m in chosen:
        began = time.monotonic()
        where = str(locate(clone, m).relative_to(clone))
        outcome, tests = try_mutant(clone, m, log)
        rows.append((m, where, outcome, tests))
        print(f"{m['id']:28} {outcome:14} {len(tests):3} tests  {time.monotonic() - began:6.0f} s", flush=True)
        if arguments.table:  # after each mutant, so that a long run stopped early keeps its rows
            pathlib.Path(arguments.table).write_text(table(rows))
    print(table(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
