"""The programs and Python modules the sources call are all in scripts/requirements.txt.

Derived from the code, so that the list cannot go stale: C++ `find_program("x")`, CMake
`find_program(VAR x)`, the interpreters and tools the CMake tests run, non-standard Python
imports, and what Octave's functions call implicitly (print → Ghostscript). The execve trace
that scripts/test.sh checks (scripts/check_setup.sh --trace) covers what this scan cannot see.
Run: /usr/bin/python3 tests/setup/requirements_test.py SOURCE_DIR
"""
import pathlib
import re
import sys

root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".").resolve()
provides = {}
for line in (root / "scripts/requirements.txt").read_text().splitlines():
    if line.strip() and not line.startswith("#"):
        profile, package, what = line.split()
        provides[what] = package

SKIP = {"build", ".git", "corpus", "out"}


def files(*patterns):
    for pattern in patterns:
        for p in sorted(root.rglob(pattern)):
            rel = p.relative_to(root)
            if not SKIP.intersection(rel.parts) and not rel.parts[0].startswith("build"):
                yield p


needed = {}  # "kind:name" -> where it was seen


def need(what, where):
    needed.setdefault(what, str(where.relative_to(root)))


for p in files("*.cpp", "*.hpp"):
    for m in re.finditer(r'find_program\("([\w.+-]+)"\)', p.read_text()):
        need("program:" + m.group(1), p)
for p in files("CMakeLists.txt", "*.cmake"):
    text = p.read_text()
    for m in re.finditer(r"find_program\(\s*\w+\s+(?:NAMES\s+)?([\w.+-]+)", text):
        need("program:" + m.group(1), p)
    if "Python3" in text or "python3" in text:
        need("program:python3-config", p)  # the bindings' headers: python3-dev
    if re.search(r"-m\s+pytest|pytest", text):
        need("python:pytest", p)
stdlib = set(sys.stdlib_module_names)
local = {"dhosmc", "_core", "conftest"}
for p in files("*.py"):
    for m in re.finditer(r"^\s*(?:import|from)\s+([A-Za-z_]\w*)", p.read_text(), re.M):
        mod = m.group(1)
        if mod not in stdlib and mod not in local and not (p.parent / (mod + ".py")).exists():
            need("python:" + mod, p)
for p in files("*.m"):
    text = re.sub(r"%.*", "", p.read_text())
    if re.search(r"\bprint\s*\(", text):
        need("program:gs", p)  # Octave's print writes PNG through Ghostscript
    if re.search(r"\b(figure|plot)\s*\(", text):
        need("program:gnuplot", p)  # octave-cli's graphics toolkit
for p in files("*.py"):
    text = p.read_text()
    for prog in ("arm-none-eabi-gcc", "qemu-system-arm"):  # tests/deploy/deploy_test.py
        if '"' + prog + '"' in text:
            need("program:" + prog, p)
for p in files("*.sh"):
    text = p.read_text()
    for prog in ("strace", "mpirun", "clang++", "gnuplot", "octave-cli", "pkg-config"):
        if re.search(r"(^|[\s;|&(])" + re.escape(prog) + r"\s", text, re.M):
            need("program:" + prog, p)

missing = {w: where for w, where in needed.items() if w not in provides}
for w, where in sorted(missing.items()):
    print(f"requirements: {where} uses {w}, which scripts/requirements.txt does not provide")
print(f"requirements: {len(needed)} programs and modules used, {len(missing)} missing")
sys.exit(1 if missing else 0)
