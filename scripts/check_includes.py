#!/usr/bin/python3
"""Checks that the include graph of tvcbf follows its module graph.

Usage: check_includes.py SOURCE_DIR MODULE=DEP,DEP ... (CMake passes the
graph it declared with tvcbf_module, so the graph is written once).

Checks, each failure printed with the file and the include:
  1. the declared module graph has no cycle;
  2. a module's files (src/tvcbf/<m>/, tests excluded) include only headers of
     the module itself and of the modules it depends on (transitively);
  3. no cycle between files (src/, tools/, python/src/, tests included);
  4. the core modules include no file-format or printing headers
     (<fstream>, <iostream>, nlohmann, yaml-cpp, urdfdom, CLI11).
Standard library only; exits 1 on any failure.
"""

import os
import re
import sys

CORE = {"common", "geometry", "collision", "barrier", "qp", "filter", "estimation", "kinematics"}
FORBIDDEN_IN_CORE = re.compile(r"^\s*#\s*include\s*<(fstream|iostream|nlohmann/|yaml-cpp/|urdf|CLI/)")
INCLUDE = re.compile(r'^\s*#\s*include\s*"(tvcbf/[^"]+)"')


def main(argv):
    root = argv[1]
    graph = {}
    for item in argv[2:]:
        name, _, deps = item.partition("=")
        graph[name] = [d for d in deps.split(",") if d]
    errors = []

    # 1. acyclic module graph, and the transitive closure.
    closure = {}

    def visit(m, stack):
        if m in stack:
            errors.append("module cycle: " + " -> ".join(stack[stack.index(m):] + [m]))
            return set()
        if m in closure:
            return closure[m]
        reach = set()
        for d in graph.get(m, []):
            if d not in graph:
                errors.append("module %s depends on an undeclared module %s" % (m, d))
                continue
            reach |= {d} | visit(d, stack + [m])
        closure[m] = reach
        return reach

    for m in graph:
        visit(m, [])

    # Index every file by its include name.
    files = {}  # include name -> path
    for base, prefix in (("src", ""), ("tools", ""), ("python/src", "python/")):
        top = os.path.join(root, base)
        for dirpath, _, names in os.walk(top):
            for n in names:
                if n.endswith((".h", ".cc")):
                    path = os.path.join(dirpath, n)
                    files[prefix + os.path.relpath(path, top)] = path
    includes = {}
    for name, path in files.items():
        with open(path, encoding="utf-8") as f:
            lines = f.readlines()
        includes[name] = []
        parts = name.split("/")
        module = parts[1] if len(parts) > 2 and parts[0] == "tvcbf" and os.path.isdir(os.path.join(root, "src", "tvcbf", parts[1])) else None
        is_test = "/test/" in name
        for lineno, line in enumerate(lines, 1):
            m = INCLUDE.match(line)
            if m:
                inc = m.group(1)
                includes[name].append(inc)
                target = inc.split("/")[1] if inc.count("/") >= 2 else None
                if module and not is_test and target and target != module:
                    if module in graph and target not in closure.get(module, set()):
                        errors.append("%s:%d: module %s includes %s, but does not depend on module %s"
                                      % (path, lineno, module, inc, target))
            if module in CORE and not is_test and FORBIDDEN_IN_CORE.match(line):
                errors.append("%s:%d: the core module %s includes %s (file formats and printing live in io/tools)"
                              % (path, lineno, module, line.strip()))

    # 3. no file-level cycle (includes resolved to indexed files).
    state = {}

    def dfs(n, stack):
        state[n] = 1
        for inc in includes.get(n, []):
            if inc not in files:
                continue
            if state.get(inc) == 1:
                errors.append("include cycle: " + " -> ".join(stack[stack.index(inc):] + [inc]) if inc in stack
                              else "include cycle through " + inc)
            elif inc not in state:
                dfs(inc, stack + [inc])
        state[n] = 2

    for n in sorted(files):
        if n not in state:
            dfs(n, [n])

    for e in errors:
        print(e)
    print("include graph: %d modules, %d files, %d problems" % (len(graph), len(files), len(errors)))
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
