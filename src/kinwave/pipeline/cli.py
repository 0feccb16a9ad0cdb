"""The ``kinwave`` command: catalogue queries and benchmarks.

    kinwave catalog list [--stage S] [--where key=value ...]
    kinwave catalog show ID
    kinwave catalog verify
    kinwave catalog export FILE.csv|FILE.parquet
    kinwave bench NAME [args...]      (NAME: interfaces, md, ...)
"""

from __future__ import annotations

import argparse
import importlib
import json
import sys
from typing import Any

from kinwave.io import catalog

# Benchmarks live beside the code they measure; each module has ``main(argv) -> int``.
BENCHES = {
    "interfaces": "kinwave.interfaces.bench",
    "md": "kinwave.md.bench",
}


def _parse_where(items: list[str]) -> dict[str, str]:
    out = {}
    for item in items:
        if "=" not in item:
            raise SystemExit(f"--where expects key=value, got {item!r}")
        k, v = item.split("=", 1)
        out[k] = v
    return out


def _flat_row(entry: dict[str, Any]) -> dict[str, Any]:
    row = {k: entry.get(k) for k in ("id", "stage", "path", "seed", "created")}
    row["commit"] = entry.get("git", {}).get("commit", "")[:10]

    def walk(prefix: str, node: Any) -> None:
        if isinstance(node, dict):
            for k, v in node.items():
                walk(f"{prefix}{k}.", v)
        elif not isinstance(node, list):
            row["config." + prefix[:-1]] = node

    walk("", entry.get("config", {}))
    return row


def _catalog(args: argparse.Namespace) -> int:
    if args.action == "list":
        entries = catalog.list_entries(args.root, stage=args.stage, where=_parse_where(args.where))
        for e in entries:
            st = catalog.status(e, args.root).state
            print(f"{e['id']}  {e['stage']:<16} {st:<8} {e['path']}")
        print(f"{len(entries)} entries", file=sys.stderr)
        return 0
    if args.action == "show":
        entry = catalog.find(args.id, args.root)
        entry = {**entry, "status": catalog.status(entry, args.root).state}
        print(json.dumps(entry, indent=2))
        return 0
    if args.action == "verify":
        bad = 0
        for e in catalog.list_entries(args.root):
            st = catalog.status(e, args.root)
            if st.state != "ok":
                bad += 1
                print(f"{st.entry_id}  {st.state:<8} {st.path}")
        print(f"{bad} entries missing or changed", file=sys.stderr)
        return 1 if bad else 0
    if args.action == "export":
        import pandas as pd

        frame = pd.DataFrame([_flat_row(e) for e in catalog.list_entries(args.root)])
        if args.file.endswith(".parquet"):
            frame.to_parquet(args.file)
        else:
            frame.to_csv(args.file, index=False)
        print(f"{len(frame)} entries written to {args.file}", file=sys.stderr)
        return 0
    raise AssertionError(args.action)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="kinwave", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)

    cat = sub.add_parser("catalog", help="query the data catalogue")
    cat.add_argument("--root", default=".", help="repository root (default: current directory)")
    csub = cat.add_subparsers(dest="action", required=True)
    lst = csub.add_parser("list", help="list entries")
    lst.add_argument("--stage")
    lst.add_argument("--where", nargs="*", default=[], metavar="KEY=VALUE")
    show = csub.add_parser("show", help="show one entry")
    show.add_argument("id")
    csub.add_parser("verify", help="report entries whose file is missing or changed")
    exp = csub.add_parser("export", help="export every entry to CSV or Parquet")
    exp.add_argument("file")

    bench = sub.add_parser("bench", help="run a benchmark (prints JSON)")
    bench.add_argument("name", choices=sorted(BENCHES))
    bench.add_argument("rest", nargs=argparse.REMAINDER)

    args = parser.parse_args(argv)
    try:
        if args.command == "catalog":
            return _catalog(args)
        module = importlib.import_module(BENCHES[args.name])
        return int(module.main(args.rest) or 0)
    except catalog.CatalogError as exc:
        print(f"kinwave: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
