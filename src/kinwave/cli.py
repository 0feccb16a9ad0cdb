"""The ``kinwave`` command: catalogue queries, trajectory export and benchmarks.

    kinwave catalog search [CONDITION ...] [--columns a,b,c | --all-columns]   a row per registered file
    kinwave catalog list [--stage S] [CONDITION ...]           registered files
    kinwave catalog show ID                                    one entry, its status and run record (each copy's status)
    kinwave catalog verify                                     non-zero exit on a missing, changed or damaged entry
    kinwave catalog export FILE.csv|.parquet|.json|.yaml [CONDITION ...] [--columns ... | --all-columns]
    kinwave export TRAJECTORY.h5 TARGET.h5md [--thickness T]   a copy MDAnalysis opens
    kinwave bench NAME [args...]                               (NAME: interfaces, md)

A CONDITION is KEY OP VALUE, OP one of = == != < <= > >= in: stage=interfaces 'n0>1000'
'seed in 0,1,2' (quote it for the shell). The catalogue commands work from anywhere inside the
repository (they walk up to the folder holding dvc.yaml) and refuse outside it.

The command dispatches to every part of the package (the catalogue in io, the export in md, the
benchmarks of md and interfaces), so it sits above them all, at the package's top level.
"""

from __future__ import annotations

import argparse
import importlib
import json
import os
import sys
import warnings
from typing import Any

from kinwave.io import catalog

# Benchmarks live beside the code they measure; each module has ``main(argv) -> int``.
BENCHES = {
    "interfaces": "kinwave.interfaces.bench",
    "md": "kinwave.md.bench",
}


def _columns(text: str | None) -> list[str] | None:
    return None if text is None else [c.strip() for c in text.split(",") if c.strip()]


def _catalog(args: argparse.Namespace) -> int:
    root = catalog.find_root(args.root, advice="pass --root REPOSITORY")
    if args.action == "search":
        frame = catalog.search(*args.conditions, root=root, columns=_columns(args.columns),
                               all_columns=args.all_columns)
        if frame.empty:
            print("no registered file matches", file=sys.stderr)
            return 0
        print(frame.to_string(index=False))
        print(f"{len(frame)} files", file=sys.stderr)
        return 0
    if args.action == "list":
        entries = catalog.list_entries(root, stage=args.stage, terms=args.conditions)
        for e in entries:
            print(f"{e['id']}  {e['stage']:<16} {catalog.status(e, root).state:<8} {e['path']}")
        print(f"{len(entries)} entries", file=sys.stderr)
        return 0
    if args.action == "show":
        entry = catalog.find(args.id, root)
        shown = {**entry, "status": catalog.status(entry, root).state}
        every = catalog.copies(entry["id"], root)
        if len(every) > 1:  # one output registered in several folders: each copy's own status
            shown["copies"] = [{"path": e["path"], "status": catalog.status(e, root).state} for e in every]
        print(json.dumps(shown, indent=2))
        return 0
    if args.action == "verify":
        found = catalog.scan(root)
        bad = 0
        for e in found.entries:
            st = catalog.status(e, root)
            if st.state != "ok":
                bad += 1
                print(f"{st.entry_id}  {st.state:<8} {st.path}")
        for name, why in found.damaged:
            print(f"{'-' * 12}  damaged  {name}: {why}")
        print(f"{len(found.entries)} entries checked under {root}: {bad} missing or changed, "
              f"{len(found.damaged)} damaged catalogue files", file=sys.stderr)
        return 1 if bad or found.damaged else 0
    if args.action == "export":
        n = catalog.export(args.file, *args.conditions, root=root, columns=_columns(args.columns),
                           all_columns=args.all_columns)
        print(f"{n} files written to {args.file}", file=sys.stderr)
        return 0
    raise AssertionError(args.action)


def _export(args: argparse.Namespace) -> int:
    from kinwave.md.h5md_export import ExportError, export_for_mdanalysis

    try:
        target = export_for_mdanalysis(args.trajectory, args.target, thickness=args.thickness)
    except (ExportError, OSError) as exc:
        print(f"kinwave export: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {target} (open with MDAnalysis.Universe({str(target)!r}))", file=sys.stderr)
    return 0


def _column_options(parser: argparse.ArgumentParser) -> None:
    which = parser.add_mutually_exclusive_group()
    which.add_argument("--columns", help="comma-separated columns (default: stage, the keys of the conditions, "
                                         "the parameters that differ between the matching runs, path, format, "
                                         "id, status)")
    which.add_argument("--all-columns", action="store_true",
                       help="every column: the whole config, result values, run records")


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="kinwave", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)

    cat = sub.add_parser("catalog", help="query the data catalogue")
    cat.add_argument("--root", default=None,
                     help="a folder inside the repository (default: the current directory)")
    csub = cat.add_subparsers(dest="action", required=True)
    search = csub.add_parser("search", help="registered files with their runs' parameters and results, a row each")
    search.add_argument("conditions", nargs="*", metavar="CONDITION")
    _column_options(search)
    lst = csub.add_parser("list", help="registered files")
    lst.add_argument("--stage")
    lst.add_argument("conditions", nargs="*", metavar="CONDITION", help="conditions on the config")
    show = csub.add_parser("show", help="one entry, with its status and run record")
    show.add_argument("id")
    csub.add_parser("verify", help="report entries whose file is missing or changed, and damaged catalogue files")
    exp = csub.add_parser("export", help="the search table to CSV, Parquet or JSON, or an intake 2 catalogue "
                                         "(.yaml), by the file's suffix")
    exp.add_argument("file")
    exp.add_argument("conditions", nargs="*", metavar="CONDITION")
    _column_options(exp)

    traj = sub.add_parser("export", help="copy an H5MD trajectory into a file MDAnalysis opens")
    traj.add_argument("trajectory")
    traj.add_argument("target", help="the copy, *.h5md")
    traj.add_argument("--thickness", type=float, default=None,
                      help="slab thickness in the trajectory's length unit (default: one disc diameter 2a)")

    bench = sub.add_parser("bench", help="run a benchmark (prints JSON)")
    bench.add_argument("name", choices=sorted(BENCHES))
    bench.add_argument("rest", nargs=argparse.REMAINDER)
    return parser


def _warn(message: Any, category: Any, *_: Any, **__: Any) -> None:
    print(f"kinwave: {message}", file=sys.stderr)


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    with warnings.catch_warnings():
        warnings.simplefilter("always", catalog.CatalogWarning)
        warnings.showwarning = _warn
        try:
            if args.command == "catalog":
                return _catalog(args)
            if args.command == "export":
                return _export(args)
            module = importlib.import_module(BENCHES[args.name])
            return int(module.main(args.rest) or 0)
        except catalog.CatalogError as exc:
            print(f"kinwave: {exc}", file=sys.stderr)
            return 2
        except BrokenPipeError:  # the reader stopped (`kinwave catalog list | head`): not an error
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
            return 0


if __name__ == "__main__":
    sys.exit(main())
