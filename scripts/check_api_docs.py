#!/usr/bin/env python3
"""Checks that every public function of the C++ API states its contract.

  check_api_docs.py              checks the public headers; exits 1 listing
                                 file:line and function for every finding
  check_api_docs.py --self-test  shows on a scratch header that each kind of
                                 finding is caught and a documented one is not

The rule, over every public function (free function, public member function)
declared in a header under the Doxyfile's INPUT (the public headers,
<library>/include/cdi/...) or, with --generated DIR, under a folder of the
public headers the build generates (scripts/docs.sh gives
BUILD/generated/messages/include: cdi/messages/channels.h):
  - @param: every named parameter has an @param of its own name;
  - @returns (or @return): required when the function has a result, that is
    a return type other than void; not required of constructors, destructors,
    operators, deleted functions, or a getter, a function without parameters,
    whose brief says what it returns (a getter without a brief is a finding).
@throws is not checked (what a function throws is read from its code, not
from its declaration).

Doxygen's own checks are on as well (Doxyfile: WARN_IF_INCOMPLETE_DOC,
WARN_NO_PARAMDOC, warnings are errors), but Doxygen 1.9.4 reports only a
function whose parameters are documented in part: not one without any
@param, nor a missing @returns (the self-test's header shows both), which
is why this check exists.

Every public header is enforced. A header can be exempted in
NOT_ENFORCED_FILES, a library as a whole in NOT_ENFORCED (--all lists their
findings too, and they do not fail the check); both are empty.

Doxygen runs on the project's Doxyfile with XML output only, into a temporary
folder (the HTML reference of scripts/docs.sh is not touched). Run by
scripts/docs.sh (ctest docs.build); the self-test is ctest docs.api_checker.
Python standard library only.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# Libraries (top-level folders) whose headers are not yet held to the rule.
NOT_ENFORCED: frozenset[str] = frozenset()
# Headers not yet held to the rule (see the docstring).
NOT_ENFORCED_FILES: frozenset[str] = frozenset()


@dataclass(frozen=True)
class Finding:
    """One public function whose contract is incomplete."""

    file: str
    line: int
    function: str
    problem: str

    def __str__(self) -> str:
        return f"{self.file}:{self.line}: {self.function}: {self.problem}"


def run_doxygen(doxyfile: str, out_dir: str, cwd: str, generated: Sequence[str] = ()) -> str:
    """Runs Doxygen on doxyfile, and the folders of generated headers given, with XML output only into out_dir.

    Returns the folder of the XML files. Raises RuntimeError if Doxygen
    fails to run.
    """
    with open(doxyfile, encoding="utf-8") as f:
        config = f.read()
    for d in generated:
        config += f"\nINPUT += {d}\nSTRIP_FROM_INC_PATH += {d}\n"  # its full path: a header under include/cdi
    config += (
        "\nGENERATE_XML = YES\nGENERATE_HTML = NO\nGENERATE_LATEX = NO\n"
        f"OUTPUT_DIRECTORY = {out_dir}\nXML_OUTPUT = xml\nWARN_AS_ERROR = NO\n"
        "WARN_LOGFILE =\nQUIET = YES\n"
    )
    proc = subprocess.run(
        ["doxygen", "-"],
        input=config,
        text=True,
        cwd=cwd,
        capture_output=True,
        check=False,
    )
    if proc.returncode != 0:
        raise RuntimeError(f"doxygen failed ({proc.returncode}):\n{proc.stderr}")
    return os.path.join(out_dir, "xml")


def _text(node: ET.Element | None) -> str:
    return "" if node is None else "".join(node.itertext()).strip()


def _documented_params(member: ET.Element) -> set[str]:
    names: set[str] = set()
    for plist in member.iter("parameterlist"):
        if plist.get("kind") != "param":
            continue
        for pname in plist.iter("parametername"):
            # "@param a,b" documents both.
            for name in _text(pname).split(","):
                names.add(name.strip())
    return names


def _has_returns(member: ET.Element) -> bool:
    return any(s.get("kind") == "return" for s in member.iter("simplesect"))


def _needs_returns(member: ET.Element, params: list[str]) -> bool:
    name = _text(member.find("name"))
    result = _text(member.find("type"))
    args = _text(member.find("argsstring"))
    if not result or result == "void" or result.endswith(" void"):
        return False  # constructor, destructor, or no result
    if name.startswith("operator") or args.endswith("=delete"):
        return False
    # A getter (no parameters) whose brief says what it returns needs none.
    return bool(params) or not _text(member.find("briefdescription"))


def check_xml(xml_dir: str, repo: str) -> list[Finding]:
    """Lists the findings of the rule over Doxygen's XML in xml_dir.

    Every member appears in its file's and its class's or namespace's
    compound; each is checked once (by its id).
    """
    findings: list[Finding] = []
    seen: set[str] = set()
    for entry in sorted(os.listdir(xml_dir)):
        if not entry.endswith(".xml") or entry in ("index.xml", "Doxyfile.xml"):
            continue
        root = ET.parse(os.path.join(xml_dir, entry)).getroot()
        for member in root.iter("memberdef"):
            if member.get("kind") != "function" or member.get("prot") != "public":
                continue
            ident = member.get("id", "")
            if ident in seen:
                continue
            seen.add(ident)
            location = member.find("location")
            if location is None:
                continue
            path = location.get("declfile") or location.get("file") or ""
            line = int(location.get("declline") or location.get("line") or 0)
            rel = os.path.relpath(path, repo) if os.path.isabs(path) else path
            if "/include/cdi/" not in rel or not rel.endswith(".h"):
                continue
            if _text(member.find("argsstring")).endswith("=delete"):
                continue
            function = _text(member.find("qualifiedname")) or _text(member.find("name"))
            params = [
                _text(p.find("declname"))
                for p in member.findall("param")
                if p.find("declname") is not None and _text(p.find("declname"))
            ]
            missing = [p for p in params if p not in _documented_params(member)]
            if missing:
                findings.append(Finding(rel, line, function, "no @param for " + ", ".join(missing)))
            if _needs_returns(member, params) and not _has_returns(member):
                problem = "no @returns" if params else "no @returns and no brief"
                findings.append(Finding(rel, line, function, problem))
    findings.sort(key=lambda f: (f.file, f.line, f.function, f.problem))
    return findings


def library_of(finding: Finding) -> str:
    """The top-level folder (the library) of a finding's header."""
    return finding.file.split("/", 1)[0]


def enforced(finding: Finding) -> bool:
    """Whether the finding's library and header are held to the rule."""
    return library_of(finding) not in NOT_ENFORCED and finding.file not in NOT_ENFORCED_FILES


def check_repo(repo: str, show_all: bool, generated: Sequence[str] = ()) -> int:
    """Runs the check on the repository and the folders of generated headers given; returns the exit code
    (0: no finding)."""
    if shutil.which("doxygen") is None:
        print("check_api_docs: doxygen is missing: run scripts/setup.sh", file=sys.stderr)
        return 1
    with tempfile.TemporaryDirectory(prefix="cdi-api-docs-") as tmp:
        findings = check_xml(run_doxygen(os.path.join(repo, "Doxyfile"), tmp, repo, generated), repo)
    held = [f for f in findings if enforced(f)]
    shown = findings if show_all else held
    for f in shown:
        print(f)
    by_library: dict[str, int] = {}
    for f in shown:
        by_library[library_of(f)] = by_library.get(library_of(f), 0) + 1
    if held:
        counts = ", ".join(f"{lib} {n}" for lib, n in sorted(by_library.items()))
        print(
            f"check_api_docs: {len(held)} finding(s) in public headers ({counts}); "
            "document every parameter with @param and every result with @returns",
            file=sys.stderr,
        )
        return 1
    exempt = sorted(NOT_ENFORCED | NOT_ENFORCED_FILES)
    note = f" (not yet enforced: {', '.join(exempt)})" if exempt else ""
    print(f"check_api_docs: every public function states its parameters and result{note}")
    return 0


SELF_TEST_HEADER = """\
#pragma once
namespace cdi {
/// Sum of two lengths.
/// @param a first length [m]
/// @returns a + b [m]
double Documented(double a, double b);
/// Scales in place.
/// @param x the value scaled
/// @param factor the scale, > 0
void Complete(double& x, double factor);
/// Without a result contract.
/// @param a a length [m]
double NoReturns(double a);
class Box {
 public:
  /// A box of a side.
  /// @param side its side [m]
  explicit Box(double side);
  /// Side [m].
  double side() const;
  double bare() const;
};
}  // namespace cdi
"""


def self_test() -> int:
    """Checks the rule on a scratch header: each finding is caught, the rest pass."""
    if shutil.which("doxygen") is None:
        print("check_api_docs: doxygen is missing: run scripts/setup.sh", file=sys.stderr)
        return 1
    with tempfile.TemporaryDirectory(prefix="cdi-api-docs-self-") as tmp:
        include = os.path.join(tmp, "lib", "include", "cdi", "lib")
        os.makedirs(include)
        with open(os.path.join(include, "x.h"), "w", encoding="utf-8") as f:
            f.write(SELF_TEST_HEADER)
        doxyfile = os.path.join(tmp, "Doxyfile")
        with open(doxyfile, "w", encoding="utf-8") as f:
            f.write(
                "INPUT = lib/include\nFILE_PATTERNS = *.h\nRECURSIVE = YES\n"
                "EXTRACT_ALL = YES\nJAVADOC_AUTOBRIEF = YES\nFULL_PATH_NAMES = YES\n"
                "STRIP_FROM_PATH = .\n"
            )
        got = {(f.function, f.problem) for f in check_xml(run_doxygen(doxyfile, os.path.join(tmp, "out"), tmp), tmp)}
    want = {
        ("cdi::Documented", "no @param for b"),
        ("cdi::NoReturns", "no @returns"),
        ("cdi::Box::bare", "no @returns and no brief"),
    }
    if got != want:
        print(
            f"check_api_docs --self-test: got {sorted(got)}, expected {sorted(want)}",
            file=sys.stderr,
        )
        return 1
    print(f"check_api_docs --self-test: {len(want)} findings caught, documented functions pass")
    return 0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--self-test", action="store_true", help="check the rule on a scratch header")
    parser.add_argument("--all", action="store_true", help="also list libraries not yet enforced")
    parser.add_argument(
        "--generated",
        action="append",
        default=[],
        metavar="DIR",
        help="a folder of public headers the build generates (BUILD/generated/messages/include), checked too",
    )
    args = parser.parse_args()
    if args.self_test:
        return self_test()
    return check_repo(REPO, args.all, args.generated)


if __name__ == "__main__":
    sys.exit(main())
