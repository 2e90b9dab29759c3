#!/usr/bin/env python3
"""Checks that the documentation's links and file references hold.

  check_docs.py              checks the repository; exits 1 naming every problem
  check_docs.py --self-test  shows on a scratch tree that each kind of problem is caught

Checked, in every Markdown file of the repository (README.md, CONTRIBUTING.md,
docs/, ...):
  - a link [text](target) to a relative target: the file exists inside the
    repository, and a #anchor names a heading of the target page;
  - a link to an absolute path or file:// URL, or one that leaves the
    repository (../ past its root): refused;
  - a file path in backquotes that starts with a top-level folder of the
    repository (`observer/include/...`): the file or folder exists (build/,
    out/ and .venv/ are made by the build and are not checked; paths with
    placeholders such as <name>, {a,b}, * or ... are not checked).
And in every tracked text file (code, configs, scripts, docs):
  - no reference to a design brief outside the repository (../shared/);
  - every docs/...md it names exists.
And docs/reference/sweep-report.md names every column of rows.csv and
conditions.csv (sweep/report_columns.json, which cdi-sweep's header is
generated from and python/cdi_tools/sweep.py reads); docs/reference/processes.md's
table of traffic classes puts every channel in its class and offset
(messages/channels.json, which cdi/messages/channels.h is generated from).
Python standard library only.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import tempfile
from collections.abc import Callable
from typing import Any, TypeVar

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LINK = re.compile(r"(?<!!)\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)|!\[[^\]]*\]\(([^)\s]+)\)")
CODE_PATH = re.compile(r"`([A-Za-z0-9_.\-]+/[^`\s]*)`")
DOCS_REF = re.compile(r"\bdocs/[A-Za-z0-9_\-/]+\.md\b")
# spelt apart: grep finds no such reference here
OUTSIDE_BRIEF = re.compile("shared/" + "DESIGN" + "|" + "DESIGN" + r"\.md|\.\./shared/")
GENERATED_DIRS = ("build/", "out/", ".venv/", "build-", "site/")
PLACEHOLDER = re.compile(r"[<>{}*]|\.\.\.|…|\bDIR\b|\bOUT\b|NAME|PREFIX|\bARM\b|\bSWEEP\b")


def tracked_files(root: str) -> list[str]:
    try:
        out = subprocess.run(
            ["git", "-C", root, "ls-files", "-co", "--exclude-standard"], capture_output=True, text=True, check=True
        ).stdout
        return sorted(set(out.split()))
    except (OSError, subprocess.CalledProcessError):
        files = []
        for d, dirs, names in os.walk(root):
            dirs[:] = [x for x in dirs if not x.startswith(".") and x not in ("build", "out")]
            files += [os.path.relpath(os.path.join(d, n), root) for n in names]
        return sorted(files)


def slug(heading: str) -> str:
    """The anchor Python-Markdown's toc extension gives a heading."""
    s = re.sub(r"[`*_]", "", heading).strip().lower()
    s = re.sub(r"[^\w\- ]", "", s, flags=re.UNICODE)
    return re.sub(r"[\s\-]+", "-", s).strip("-")


def anchors(path: str) -> set[str]:
    out: set[str] = set()
    in_code = False
    with open(path, encoding="utf-8") as f:
        for ln in f:
            if ln.startswith("```"):
                in_code = not in_code
            elif not in_code and ln.startswith("#"):
                out.add(slug(ln.lstrip("#")))
    return out


def strip_code_blocks(text: str) -> str:
    return re.sub(r"^```.*?^```", "", text, flags=re.S | re.M)


def check(root: str) -> list[str]:
    problems: list[str] = sweep_columns(root) + channel_table(root)
    files = tracked_files(root)
    top = {f.split("/")[0] for f in files if "/" in f}
    for rel in files:
        path = os.path.join(root, rel)
        if not os.path.isfile(path):
            continue
        try:
            with open(path, encoding="utf-8") as f:
                text = f.read()
        except (UnicodeDecodeError, OSError):
            continue
        for n, ln in enumerate(text.splitlines() if rel != "scripts/check_docs.py" else [], 1):  # its self-test's cases
            if OUTSIDE_BRIEF.search(ln):
                problems.append(f"{rel}:{n}: refers to a file outside the repository: {ln.strip()}")
            for m in DOCS_REF.finditer(ln):
                if not PLACEHOLDER.search(m.group(0)) and not os.path.isfile(os.path.join(root, m.group(0))):
                    problems.append(f"{rel}:{n}: names {m.group(0)}, which does not exist")
        if not rel.endswith(".md"):
            continue
        prose = strip_code_blocks(text)
        for n, ln in enumerate(prose.splitlines(), 1):
            for m in LINK.finditer(ln):
                target = m.group(1) or m.group(2)
                problems += check_link(root, rel, n, target)
            for m in CODE_PATH.finditer(ln):
                p = m.group(1).rstrip(".,:;")
                if p.split("/")[0] not in top or p.startswith(GENERATED_DIRS) or PLACEHOLDER.search(p):
                    continue
                p = p.split(" ")[0].split(":")[0]
                if not os.path.exists(os.path.join(root, p)):
                    problems.append(f"{rel}:{n}: names `{p}`, which does not exist")
    return problems


def load_json(path: str) -> tuple[object, list[str]]:
    """A JSON file's content, or a problem naming it."""
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f), []
    except (OSError, ValueError) as e:
        return None, [f"{os.path.relpath(path)}: cannot read it as JSON: {e}"]


T = TypeVar("T")


def read_source(
    root: str, page: str, source: str, parse: Callable[[Any], T], expected: str
) -> tuple[T | None, list[str]]:
    """What `parse` makes of the JSON file `source` that the page `page`
    describes (both relative to root): (None, []) when either file is
    missing, (None, [problem]) when the file does not read or `parse` raises
    (AssertionError, KeyError, TypeError, ValueError; the problem names the
    file and `expected`)."""
    if not all(os.path.isfile(os.path.join(root, p)) for p in (page, source)):
        return None, []
    data, problems = load_json(os.path.join(root, source))
    if problems:
        return None, problems
    try:
        return parse(data), []
    except (AssertionError, KeyError, TypeError, ValueError) as e:
        return None, [f"{source}: expected {expected} ({type(e).__name__}: {e})"]


def _report_columns(data: Any) -> list[str]:
    rows = data["rows"]
    cols = [*rows["always"], rows["spatial"], rows["target_axis"]]
    cols += [prefix + "R/h" for prefix in rows["per_limit_rate"]]
    cols += [rows["last"], *data["conditions"]]
    assert all(isinstance(c, str) for c in cols)
    return cols


def sweep_columns(root: str) -> list[str]:
    """The columns of rows.csv and conditions.csv (sweep/report_columns.json) that
    docs/reference/sweep-report.md does not name."""
    page = "docs/reference/sweep-report.md"
    cols, problems = read_source(
        root,
        page,
        "sweep/report_columns.json",
        _report_columns,
        "rows.always, rows.spatial, rows.target_axis, rows.per_limit_rate, rows.last and conditions, column names",
    )
    if cols is None:
        return problems
    with open(os.path.join(root, page), encoding="utf-8") as f:
        text = f.read()
    missing = [c for c in dict.fromkeys(cols) if f"`{c}`" not in text]
    return [f"{page}: does not describe the column `{c}`" for c in missing]


TABLE_ROW = re.compile(r"^\|\s*(\w+)\s*\|\s*\+(\d+)\s*\|\s*(.*?)\s*\|\s*$")


def _channel_offsets(data: Any) -> dict[str, int]:
    offsets = {c["constant"]: int(c["offset"]) for c in data["traffic_classes"]}
    return {c["name"]: offsets[c["class"]] for c in data["channels"]}


def channel_table(root: str) -> list[str]:
    """Where the traffic classes table of docs/reference/processes.md (| class | +offset |
    channels |) and messages/channels.json disagree on a channel's offset."""
    page = "docs/reference/processes.md"
    want, problems = read_source(
        root,
        page,
        "messages/channels.json",
        _channel_offsets,
        "traffic_classes (constant, offset) and channels (name, class of those)",
    )
    if want is None:
        return problems
    table: dict[str, int] = {}
    with open(os.path.join(root, page), encoding="utf-8") as f:
        for ln in f:
            m = TABLE_ROW.match(ln)
            if m:
                for c in m.group(3).split(","):
                    table[re.sub(r"_(&lt;|<)name(&gt;|>)$", "", c.strip())] = int(m.group(2))
    out = []
    for name, offset in want.items():
        if name not in table:
            out.append(
                f"docs/reference/processes.md: the traffic classes table lacks {name} (+{offset}, "
                "messages/channels.json)"
            )
        elif table[name] != offset:
            out.append(
                f"docs/reference/processes.md: the traffic classes table puts {name} on +{table[name]}, "
                f"messages/channels.json on +{offset}"
            )
    out += [
        f"docs/reference/processes.md: the traffic classes table names {name}, which messages/channels.json does not"
        for name in table
        if name not in want
    ]
    return out


def check_link(root: str, rel: str, n: int, target: str) -> list[str]:
    if re.match(r"(https?|mailto):", target):
        return []
    if target.startswith(("file:", "/")) or re.match(r"[A-Za-z]:\\", target):
        return [f"{rel}:{n}: link to a file outside the repository: {target}"]
    file_part, _, anchor = target.partition("#")
    base = os.path.dirname(os.path.join(root, rel))
    dest = os.path.normpath(os.path.join(base, file_part)) if file_part else os.path.join(root, rel)
    if os.path.commonpath([os.path.abspath(root), os.path.abspath(dest)]) != os.path.abspath(root):
        return [f"{rel}:{n}: link leaves the repository: {target}"]
    if not os.path.exists(dest):
        return [f"{rel}:{n}: broken link: {target}"]
    if anchor and dest.endswith(".md") and anchor not in anchors(dest):
        return [f"{rel}:{n}: broken anchor: {target}"]
    return []


def self_test() -> int:
    """Each kind of problem on a scratch tree must be reported; a clean tree must pass."""
    cases = {
        "broken link": ("docs/a.md", "[x](missing.md)\n"),
        "broken anchor": ("docs/a.md", "# Top\n[x](#nowhere)\n"),
        "outside (absolute)": ("docs/a.md", "[x](/etc/passwd)\n"),
        "outside (../)": ("docs/a.md", "[x](../../outside.md)\n"),
        "outside brief": ("model/x.h", "/// see " + "shared/" + "DESIGN" + ".md\n"),
        "missing file": ("docs/a.md", "the header `model/include/none.h`\n"),
        "missing docs page": ("model/x.h", "/// docs/theory/none.md\n"),
        "undescribed column": (
            "docs/reference/sweep-report.md",
            "`item` `azimuth_deg` `target_per_h` `limit_s@R/h` `simulated_s` `arm`\n",
        ),
        "channel in the wrong class": (
            "docs/reference/processes.md",
            "| class | offset | channels |\n|---|---|---|\n| admin | +0 | HEALTH |\n| state | +0 | ARM_STATE |\n",
        ),
        "channel missing from the table": ("docs/reference/processes.md", "| admin | +0 | HEALTH |\n"),
        "channel unknown to channels.json": (
            "docs/reference/processes.md",
            "| admin | +0 | HEALTH, OTHER |\n| state | +1 | ARM_STATE |\n",
        ),
    }
    failures = 0
    with tempfile.TemporaryDirectory() as tmp:
        os.makedirs(os.path.join(tmp, "docs"))
        os.makedirs(os.path.join(tmp, "model"))
        with open(os.path.join(tmp, "model", "keep.h"), "w", encoding="utf-8") as f:
            f.write("/// a header\n")
        # The shared data files, as small as the checks read them; a page describing them is a case.
        os.makedirs(os.path.join(tmp, "sweep"))
        os.makedirs(os.path.join(tmp, "messages"))
        os.makedirs(os.path.join(tmp, "docs", "reference"))
        with open(os.path.join(tmp, "sweep", "report_columns.json"), "w", encoding="utf-8") as f:
            json.dump(
                {
                    "rows": {
                        "always": ["item", "kind"],
                        "spatial": "azimuth_deg",
                        "target_axis": "target_per_h",
                        "per_limit_rate": ["limit_s@"],
                        "last": "simulated_s",
                    },
                    "conditions": ["arm"],
                },
                f,
            )
        with open(os.path.join(tmp, "messages", "channels.json"), "w", encoding="utf-8") as f:
            json.dump(
                {
                    "traffic_classes": [
                        {"constant": "kPortAdmin", "offset": 0},
                        {"constant": "kPortState", "offset": 1},
                    ],
                    "channels": [
                        {"name": "HEALTH", "class": "kPortAdmin"},
                        {"name": "ARM_STATE", "class": "kPortState"},
                    ],
                },
                f,
            )
        clean = os.path.join(tmp, "docs", "ok.md")
        with open(clean, "w", encoding="utf-8") as f:
            f.write("# Ok\n[self](ok.md#ok) `model/` and `docs/ok.md`\n")
        if check(tmp):
            print(f"self-test: a clean tree was reported: {check(tmp)}")
            failures += 1
        for name, (rel, text) in cases.items():
            path = os.path.join(tmp, rel)
            with open(path, "w", encoding="utf-8") as f:
                f.write(text)
            found = check(tmp)
            os.remove(path)
            if not found:
                print(f"self-test: '{name}' was not reported")
                failures += 1
            else:
                print(f"self-test: '{name}' reported: {found[0]}")
    print(f"{len(cases) + 1 - failures} passed, {failures} failed")
    return 1 if failures else 0


def main() -> int:
    if sys.argv[1:] == ["--self-test"]:
        return self_test()
    problems = check(REPO)
    for p in problems:
        print(p, file=sys.stderr)
    if problems:
        print(f"check_docs: {len(problems)} problems", file=sys.stderr)
        return 1
    print("check_docs: every link and referenced file is inside the repository and exists")
    return 0


if __name__ == "__main__":
    sys.exit(main())
