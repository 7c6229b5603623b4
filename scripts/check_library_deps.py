#!/usr/bin/env python3
"""Checks that every apple library declares, in its CMakeLists.txt, each apple library its code
includes (include/apple/<lib>/ and src/<lib>/, tests excluded), that the declared graph has no
cycle, and that public headers include no third-party headers but Eigen's and fmt's. Run by CTest (library_deps_test); prints one line per problem and exits 1 if there is any."""

import pathlib
import re
import sys

root = pathlib.Path(__file__).resolve().parent.parent
problems = []

declared = {}
for cmake in sorted((root / "src").glob("*/CMakeLists.txt")):
    text = cmake.read_text()
    for m in re.finditer(r"apple_add(?:_interface)?_library\((\w+)(.*?)\)\s*$", text, re.S | re.M):
        name, body = m.group(1), m.group(2)
        deps = set(re.findall(r"apple::(\w+)", body))
        declared[name] = (deps, cmake.parent.name)

def sources(lib, directory):
    files = list((root / "include" / "apple" / lib).glob("*.hpp"))
    src = root / "src" / directory
    files += [p for p in src.glob("*.[ch]pp") if p.is_file()]
    return files

for lib, (deps, directory) in declared.items():
    if not (root / "include" / "apple" / lib).is_dir() and lib != directory:
        continue  # an adapter target without headers of its own (robot_kdl): checked through its sources
    used = set()
    for path in sources(lib, directory):
        for inc in re.findall(r'#include "apple/(\w+)/', path.read_text()):
            if inc != lib:
                used.add((inc, path.relative_to(root)))
    for inc, path in sorted(used):
        if inc not in deps:
            problems.append(f"{lib}: {path} includes apple/{inc}/ but src/{directory}/CMakeLists.txt does not list apple::{inc}")

# Third-party code stays inside the library that wraps it: public headers include the standard
# library, Eigen and fmt only, but for the adapters whose purpose is a third-party type.
ALLOWED_THIRD_PARTY = {"Eigen", "fmt"}
ADAPTER_HEADERS = {"robot/kdl_chain.hpp": {"kdl"}}
for header in sorted((root / "include" / "apple").glob("*/*.hpp")):
    rel = header.relative_to(root / "include" / "apple").as_posix()
    allowed = ALLOWED_THIRD_PARTY | ADAPTER_HEADERS.get(rel, set())
    if rel.startswith("testing/") and rel.endswith("_contract.hpp"):
        allowed = allowed | {"gtest"}
    for inc in re.findall(r"#include <([^>]+)>", header.read_text()):
        top = inc.split("/")[0]
        if "/" in inc and top not in allowed:
            problems.append(f"include/apple/{rel} includes <{inc}>: keep third-party headers out of public headers")

# No cycles in the declared graph.
state = {}
def visit(lib, stack):
    if state.get(lib) == "done":
        return
    if state.get(lib) == "open":
        problems.append("dependency cycle: " + " -> ".join(stack + [lib]))
        return
    state[lib] = "open"
    for dep in sorted(declared.get(lib, (set(), ""))[0]):
        if dep in declared:
            visit(dep, stack + [lib])
    state[lib] = "done"
for lib in sorted(declared):
    visit(lib, [])

for p in problems:
    print(p)
print(f"{len(declared)} libraries checked, {len(problems)} problems")
sys.exit(1 if problems else 0)
