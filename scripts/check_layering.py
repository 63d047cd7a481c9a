#!/usr/bin/env python3
"""Fails when a tracked C++ file includes a module its part may not include.

The allowed table is scripts/layering.txt (one row per module or program folder). Every tracked
C++ file under src/<m>/, include/cloudforge/<m>/ or a program folder (apps/, tests/, ...) is
checked: each `#include` of `cloudforge/<x>/...` (a public header) or of `<x>/...` where <x> is
a module (another module's private header, through the library's src/ include path) must name
the file's own module or one its row allows. Public headers may include only public headers.
A file in a folder with no row, or an include of a module with no row, fails too, so a new
module is placed in the table on purpose. The table itself must stay acyclic.

Usage: scripts/check_layering.py [FILE...]   (default: every C++ file `git ls-files` lists)
"""
import os
import re
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TABLE = os.path.join(ROOT, "scripts", "layering.txt")
CXX = re.compile(r"\.(c|cc|cpp|cxx|h|hh|hpp|hxx|ipp|inl|tpp)$")
INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')


def read_table():
    rows = {}
    with open(TABLE, encoding="utf-8") as f:
        for number, line in enumerate(f, 1):
            line = line.split("#", 1)[0].strip()
            if not line:
                continue
            name, sep, allowed = line.partition(":")
            if not sep or not name.strip() or name.strip() in rows:
                sys.exit(f"{TABLE}:{number}: expected one 'part: modules...' row per part")
            rows[name.strip()] = set(allowed.split())
    return rows


def check_acyclic(rows, modules):
    state = {}

    def visit(m, path):
        if state.get(m) == "done":
            return
        if state.get(m) == "open":
            cycle = path[path.index(m):] + [m]
            sys.exit(f"{TABLE}: the table has a cycle: {' -> '.join(cycle)}")
        state[m] = "open"
        for dep in sorted(rows[m] - {"*"}):
            if dep in modules:
                visit(dep, path + [m])
        state[m] = "done"

    for m in sorted(modules):
        visit(m, [])


def part_of(path):
    """(part, is_public_header) for a repository-relative path, or (None, False)."""
    parts = path.split("/")
    if parts[0] == "src" and len(parts) > 2:
        return parts[1], False
    if parts[:2] == ["include", "cloudforge"] and len(parts) > 3:
        return parts[2], True
    if len(parts) > 1:
        return parts[0], False
    return None, False


def main(argv):
    rows = read_table()
    modules = {
        name
        for name in rows
        if os.path.isdir(os.path.join(ROOT, "src", name))
        or os.path.isdir(os.path.join(ROOT, "include", "cloudforge", name))
    }
    for name, allowed in rows.items():
        for dep in allowed - {"*"}:
            if dep not in modules:
                sys.exit(f"{TABLE}: row {name} allows '{dep}', which is not a module")
    check_acyclic(rows, modules)
    files = argv or subprocess.run(
        ["git", "-C", ROOT, "ls-files"], check=True, capture_output=True, text=True
    ).stdout.split()
    errors = []
    checked = 0
    for path in files:
        if not CXX.search(path):
            continue
        checked += 1
        part, public = part_of(path)
        if part not in rows:
            errors.append(f"{path}: '{part or '(top level)'}' has no row in scripts/layering.txt")
            continue
        allowed = rows[part] | {part}
        with open(os.path.join(ROOT, path), encoding="utf-8", errors="replace") as f:
            for number, line in enumerate(f, 1):
                m = INCLUDE.match(line)
                if not m:
                    continue
                target = m.group(2).split("/")
                if target[0] == "cloudforge" and len(target) > 2:
                    module, private = target[1], False
                elif len(target) > 1 and target[0] in modules and m.group(1) == '"':
                    module, private = target[0], True
                else:
                    continue  # a system, third-party or same-folder header
                where = f"{path}:{number}: {m.group(0).strip()}"
                if module not in rows:
                    errors.append(f"{where}: module '{module}' has no row in scripts/layering.txt")
                elif public and private:
                    errors.append(f"{where}: a public header includes a private one (src/)")
                elif module not in allowed and "*" not in allowed:
                    errors.append(f"{where}: {part} may not include {module} "
                                  f"(allowed: {' '.join(sorted(rows[part])) or 'nothing'})")
    for e in errors:
        print(f"layering: {e}", file=sys.stderr)
    if errors:
        print(f"layering: {len(errors)} violation(s) of scripts/layering.txt", file=sys.stderr)
        return 1
    print(f"layering: {checked} C++ files follow scripts/layering.txt", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
