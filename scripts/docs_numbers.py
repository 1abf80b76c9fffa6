"""Numbers in README and docs that a benchmark or a run produced, checked against their files.

A number is written in Markdown between two invisible comments that name its source:

    <!--#study.json:speedup_local_over_serial:.2f-->1.71<!--/#-->

``study.json`` is a file of ``benchmarks/results/`` (a ``.csv`` file is read as a table, the
key then being ``ROW.COLUMN`` with ``ROW`` the first column's value), the key a dotted path
into it (list items by index; ``KEY1/KEY2`` for a ratio of two), and the last field a Python
format specification, optionally preceded by a scale (``*100:.1f`` for a fraction in per cent);
``len`` writes the length of a list (``unstable:len`` for how many orders were unstable).

``python scripts/docs_numbers.py`` lists every number whose text differs from its source and
exits 1 if there is one (the test suite runs the same check); ``--write`` rewrites them.
"""

from __future__ import annotations

import argparse
import csv
import json
import re
import sys
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"
SPAN = re.compile(r"<!--#(?P<src>[^:>]+):(?P<key>[^:>]+):(?P<fmt>[^>]*?)-->(?P<text>.*?)<!--/#-->")


def documents(root: Path = ROOT) -> list[Path]:
    """README.md and every Markdown file under docs/ (the generated API pages excluded)."""
    docs = sorted(p for p in (root / "docs").rglob("*.md") if "_build" not in p.parts)
    return [root / "README.md", *docs]


def _load(name: str, results: Path, cache: dict[str, Any]) -> Any:
    if name not in cache:
        path = results / name
        if not path.is_file():
            raise KeyError(f"no results file {name}")
        if name.endswith(".csv"):
            with path.open(newline="", encoding="utf-8") as fh:
                rows = list(csv.DictReader(fh))
            first = next(iter(rows[0])) if rows else ""
            cache[name] = {row[first]: row for row in rows}
        else:
            cache[name] = json.loads(path.read_text(encoding="utf-8"))
    return cache[name]


def _lookup(src: str, key: str, results: Path, cache: dict) -> Any:
    node = _load(src, results, cache)
    for part in key.split("."):
        if isinstance(node, list):
            node = node[int(part)]
        elif isinstance(node, dict) and part in node:
            node = node[part]
        else:
            raise KeyError(f"{src} has no {key!r} (at {part!r})")
    return node


def value(src: str, key: str, fmt: str, results: Path = RESULTS, cache: dict | None = None) -> str:
    """The text a span must hold: ``key`` of ``src`` (or ``key1/key2``), scaled and formatted."""
    cache = {} if cache is None else cache
    if "/" in key:
        num, den = key.split("/", 1)
        node: Any = float(_lookup(src, num, results, cache)) / float(
            _lookup(src, den, results, cache)
        )
    else:
        node = _lookup(src, key, results, cache)
    if fmt == "len":
        return str(len(node))
    scale, _, spec = fmt.rpartition(":") if fmt.startswith("*") else ("", "", fmt.lstrip(":"))
    if scale:
        node = float(node) * float(scale[1:])
    if isinstance(node, str) and spec:
        node = float(node)
    return format(node, spec)


def check(paths: list[Path], results: Path = RESULTS, write: bool = False) -> list[str]:
    """Every span whose text differs from its source, as ``file:line: text != value``."""
    problems: list[str] = []
    cache: dict[str, Any] = {}
    for path in paths:
        text = path.read_text(encoding="utf-8")

        def fix(m: re.Match[str], path: Path = path, text: str = text) -> str:
            line = text.count("\n", 0, m.start()) + 1
            try:
                want = value(m["src"], m["key"], m["fmt"], results, cache)
            except (KeyError, ValueError, IndexError) as exc:
                problems.append(f"{path.name}:{line}: {m.group(0)}: {exc}")
                return m.group(0)
            if m["text"] != want:
                problems.append(
                    f"{path.name}:{line}: {m['text']} != {want} ({m['src']}:{m['key']})"
                )
            return m.group(0).replace(f"-->{m['text']}<!--", f"-->{want}<!--", 1)

        new = SPAN.sub(fix, text)
        if write and new != text:
            path.write_text(new, encoding="utf-8")
    return problems


def main(argv: list[str] | None = None) -> int:
    """Check (or with ``--write`` rewrite) the numbers of README and docs."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--write", action="store_true", help="rewrite stale numbers from the files")
    args = ap.parse_args(argv)
    problems = check(documents(), write=args.write)
    for p in problems:
        print(p)
    return 1 if problems and not args.write else 0


if __name__ == "__main__":
    sys.exit(main())
