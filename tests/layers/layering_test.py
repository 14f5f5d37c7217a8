"""The layering check (ctest `layering`): every first-party #include follows the module graph
that CMake builds, so a layering violation fails a test instead of linking silently.

    layering_test.py SOURCE_DIR

The graph is read from where CMake takes it, never restated here:
  - the library modules and their DEPS: the ikeer_add_module(...) calls of CMakeLists.txt, in
    order, lowest first. A module's DEPS may name only modules declared before it;
  - the `ikeer` executable: ikeer_* in target_link_libraries(ikeer ...) of tools/CMakeLists.txt;
  - the tests: ikeer_test_library / ikeer_test_folder / ikeer_test_uses in tests/CMakeLists.txt
    (a test links its folder's module plus what it declares), and the fuzz targets' libs_<name>
    in tests/fuzz/CMakeLists.txt.
Checked: a library module includes only itself and its DEPS (a module above it or one not
declared is a violation) and every DEPS entry is used; the executable, each test and each fuzz
target include only modules they link (directly or through a linked module's DEPS), and a
test's ikeer_test_uses brings something it includes. A header of
tests/common with no .cc of its own is followed into the test that includes it. The test
plug-ins (tests/plugins) are left out: they link nothing and resolve against the executable.
Each violation names the file, the include and the modules; exits 1 if there is any.
"""

import os
import re
import sys

SOURCE_EXTS = (".cc", ".h")
INCLUDE = re.compile(r'^\s*#\s*include\s*"([^"]+)"')


def cmake_calls(path, command):
    """The argument lists of every `command(...)` call in a CMake file (comments removed)."""
    text = "\n".join(line.split("#", 1)[0] for line in open(path).read().splitlines())
    return [m.group(1).split() for m in re.finditer(r"\b%s\s*\(([^)]*)\)" % command, text)]


def keyword_args(args, keywords):
    out, key = {k: [] for k in keywords}, None
    for a in args:
        if a in keywords:
            key = a
        elif key:
            out[key].append(a)
    return out


class Graph:
    def __init__(self, root):
        self.root = root
        self.modules = []  # (name, dirs, excludes), lowest first
        self.deps = {}
        for args in cmake_calls(os.path.join(root, "CMakeLists.txt"), "ikeer_add_module"):
            kw = keyword_args(args[1:], ("DIRS", "EXCLUDE", "DEPS"))
            self.modules.append((args[0], kw["DIRS"], kw["EXCLUDE"]))
            self.deps[args[0]] = kw["DEPS"]
        self.rank = {name: i for i, (name, _, _) in enumerate(self.modules)}
        # The executable.
        self.tool_libs = []
        for args in cmake_calls(os.path.join(root, "tools/CMakeLists.txt"),
                                "target_link_libraries"):
            if args and args[0] == "ikeer":
                self.tool_libs += [a for a in args[1:] if a in self.deps]
        # Test libraries (tests/common pieces), folders and per-test declarations.
        tests_cmake = os.path.join(root, "tests/CMakeLists.txt")
        self.test_lib_files, self.test_lib_deps = {}, {}
        for args in cmake_calls(tests_cmake, "ikeer_test_library"):
            kw = keyword_args(args[1:], ("SOURCES", "DEPS"))
            self.test_lib_deps[args[0]] = kw["DEPS"]
            for s in kw["SOURCES"]:
                stem = os.path.splitext("tests/" + s)[0]
                self.test_lib_files[stem + ".cc"] = args[0]
                self.test_lib_files[stem + ".h"] = args[0]
        self.test_folder = {a[0]: a[1:] for a in cmake_calls(tests_cmake, "ikeer_test_folder")}
        self.test_uses = {a[0]: a[1:] for a in cmake_calls(tests_cmake, "ikeer_test_uses")}
        self.fuzz_libs = {}
        for args in cmake_calls(os.path.join(root, "tests/fuzz/CMakeLists.txt"), "set"):
            if args and args[0].startswith("libs_"):
                self.fuzz_libs[args[0][5:]] = args[1:]
        self.fuzz_util_libs = [a for args in cmake_calls(
            os.path.join(root, "tests/fuzz/CMakeLists.txt"), "target_link_libraries")
            if args and args[0] == "ikeer_fuzz_util" for a in args[1:]]

    def module_of(self, rel):
        """The library module a first-party file belongs to, or None."""
        best, best_len = None, -1
        for name, dirs, excludes in self.modules:
            if any(rel.startswith(x + "/") for x in excludes):
                continue
            for d in dirs:
                if rel.startswith(d + "/") and len(d) > best_len:
                    best, best_len = name, len(d)
        return best

    def closure(self, libs):
        """The libraries `libs` link, with everything their DEPS bring."""
        seen, todo = set(), list(libs)
        while todo:
            lib = todo.pop()
            if lib in seen:
                continue
            seen.add(lib)
            todo += self.deps.get(lib, []) + self.test_lib_deps.get(lib, [])
        return seen


def resolve(root, rel_file, include):
    """The repository path an #include "..." names, or None."""
    here = os.path.dirname(rel_file)
    for candidate in (include, os.path.join(here, include), os.path.join("tests", include)):
        if os.path.isfile(os.path.join(root, candidate)):
            return os.path.normpath(candidate)
    return None


def first_party_files(root):
    for top in ("io", "retarget", "filters", "curation", "tools", "tests"):
        for dirpath, dirnames, filenames in os.walk(os.path.join(root, top)):
            dirnames[:] = sorted(d for d in dirnames if d not in ("build", "corpus", "regressions"))
            for f in sorted(filenames):
                if f.endswith(SOURCE_EXTS):
                    yield os.path.relpath(os.path.join(dirpath, f), root)


def includes(root, rel):
    out = []
    with open(os.path.join(root, rel), errors="replace") as f:
        for n, line in enumerate(f, 1):
            m = INCLUDE.match(line)
            if m:
                out.append((n, m.group(1)))
    return out


def main():
    root = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else ".")
    g = Graph(root)
    problems = []
    if not g.modules:
        problems.append("CMakeLists.txt: no ikeer_add_module(...) call found")
    for name, deps in g.deps.items():
        for d in deps:
            if d not in g.rank:
                problems.append(f"CMakeLists.txt: {name} DEPS {d}, which is not a module")
            elif g.rank[d] >= g.rank[name]:
                problems.append(f"CMakeLists.txt: {name} DEPS {d}, a module declared after it "
                                f"(dependencies point one way: lowest first)")

    def unit_of(rel):
        """(unit name, the libraries the unit may include) for a file, or None to skip."""
        module = g.module_of(rel)
        if module:
            return module, {module} | set(g.deps[module])
        if rel.startswith("tools/"):
            return "ikeer", g.closure(g.tool_libs)
        if rel in g.test_lib_files:
            lib = g.test_lib_files[rel]
            return lib, {lib} | g.closure(g.test_lib_deps[lib])
        if rel.startswith("tests/fuzz/"):
            stem = os.path.splitext(os.path.basename(rel))[0]
            libs = list(g.fuzz_util_libs)
            if stem.endswith("_fuzz"):
                name = stem[: -len("_fuzz")]
                if name not in g.fuzz_libs:
                    return "fuzz " + name, None  # reported below
                libs += g.fuzz_libs[name]
            return "ikeer_fuzz_util", g.closure(libs)
        parts = rel.split("/")
        if len(parts) == 3 and parts[2].endswith("_test.cc"):
            folder, test = parts[1], parts[1] + "/" + parts[2][: -len(".cc")]
            if folder not in g.test_folder:
                return "test " + test, None
            libs = g.test_folder[folder] + g.test_uses.get(test, [])
            return "test " + test, g.closure(libs + ["ikeer_test_common"])
        return None

    used_deps = {name: set() for name in g.deps}
    for rel in first_party_files(root):
        if rel.startswith("tests/plugins/"):
            continue
        if rel.startswith("tests/common/") and rel not in g.test_lib_files:
            if rel.endswith(".cc"):
                problems.append(f"{rel}: in no ikeer_test_library(...) of tests/CMakeLists.txt")
            continue  # header-only helper: checked in each test that includes it
        unit = unit_of(rel)
        if unit is None:
            continue
        name, allowed = unit
        if allowed is None:
            problems.append(f"{rel}: {name} has no declaration in tests/CMakeLists.txt "
                            f"(ikeer_test_folder) or tests/fuzz/CMakeLists.txt (libs_<name>)")
            continue
        owners = set()
        # Follow header-only helpers of tests/common into this file.
        todo, seen = [(rel, n, inc) for n, inc in includes(root, rel)], set()
        while todo:
            src, line, inc = todo.pop(0)
            target = resolve(root, src, inc)
            where = f"{src}:{line}" + ("" if src == rel else f" (included by {rel})")
            if target is None:
                problems.append(f'{where}: #include "{inc}" names no first-party file')
                continue
            if (target.startswith("tests/common/") and target not in g.test_lib_files
                    and target not in seen):
                seen.add(target)
                todo += [(target, n, i) for n, i in includes(root, target)]
                continue
            owner = g.module_of(target) or g.test_lib_files.get(target)
            if owner is None or owner == name:
                continue
            owners.add(owner)
            if name in used_deps:
                used_deps[name].add(owner)
            if owner not in allowed:
                why = ("above it" if name in g.rank and owner in g.rank and
                       g.rank[owner] > g.rank[name] else "not among what it links / its DEPS")
                problems.append(f'{where}: #include "{inc}": {name} includes {owner}, {why}')
        if name.startswith("test "):
            test = name[len("test "):]
            declared = g.test_uses.get(test, [])
            for lib in declared:
                others = g.closure(g.test_folder[test.split("/")[0]] + ["ikeer_test_common"] +
                                   [d for d in declared if d != lib])
                if not (owners & (g.closure([lib]) - others)):
                    problems.append(f"tests/CMakeLists.txt: ikeer_test_uses({test} ... {lib}), "
                                    f"but {rel} needs nothing only {lib} brings")
    for name, deps in g.deps.items():
        for d in deps:
            if d not in used_deps[name]:
                problems.append(f"CMakeLists.txt: {name} DEPS {d}, but no source of {name} "
                                f"includes it (declare only what is used)")
    for p in problems:
        print("layering:", p)
    print(f"layering: {len(g.modules)} modules, {len(problems)} problem(s)")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
