#!/usr/bin/env python3
"""The include graph of the library points one way (CMakeLists.txt's layers):
io → analysis → sim → control → model → fixed, analysis → design → model; dhosmc::core (model,
control and the shared checks) includes nothing but the standard library and Eigen, so that it
builds for a controller board; the fixed-size core (fixed/, header-only) nothing but the standard
library and <math.h>, so that it builds without Eigen, heap or exceptions. Fails naming every include against the arrows.
Usage: layers_test.py SOURCE_DIR"""
import pathlib
import re
import sys

ALLOWED = {  # layer: the dhosmc/<folder>/ headers it may include
    "fixed": {"fixed"},
    "model": {"model", "detail", "fixed"},
    "control": {"model", "control", "detail", "fixed"},
    "sim": {"model", "control", "sim", "detail", "fixed"},
    "design": {"model", "design", "detail", "fixed"},
    "analysis": {"model", "control", "sim", "design", "analysis", "detail", "fixed"},
    "io": {"model", "control", "sim", "analysis", "design", "io", "detail", "fixed"},
}
CORE = {"model", "control"}
# What the core may include besides itself: the standard library and Eigen.
# The file-format libraries belong to io alone (the arrows: io marshals, the rest computes).
FILE_FORMATS = re.compile(r"^(nlohmann|toml\+\+|matio)")
CORE_SYSTEM = re.compile(r"^(Eigen/\w+|[a-z_]+|c[a-z]+)$")
FIXED_SYSTEM = re.compile(r"^([a-z_]+|math\.h)$")


def layer_of(path, root):
    rel = path.relative_to(root).parts
    if rel[0] == "include":
        return rel[2] if len(rel) > 3 else "top"
    return rel[1] if len(rel) > 2 else "top"


def main():
    root = pathlib.Path(sys.argv[1])
    files = [p for d in ("src", "include/dhosmc") for p in (root / d).rglob("*")
             if p.suffix in (".cpp", ".hpp", ".h")]
    bad = []
    for f in sorted(files):
        layer = layer_of(f, root)
        if layer == "detail":
            continue
        for line in f.read_text().splitlines():
            m = re.match(r'\s*#\s*include\s*([<"])([^>"]+)[>"]', line)
            if not m:
                continue
            kind, inc = m.groups()
            where = f.relative_to(root)
            d = re.match(r"dhosmc/(\w+)/", inc)
            if kind == '"' and d:
                if layer == "top" or d.group(1) not in ALLOWED[layer]:
                    bad.append(f"{where}: {layer} includes {inc}")
            elif kind == '"' and inc.startswith("../"):
                target = inc.split("/")[1]
                if target != "detail" and (layer == "top" or target not in ALLOWED[layer]):
                    bad.append(f"{where}: {layer} includes {inc}")
            elif kind == "<" and FILE_FORMATS.match(inc) and layer != "io":
                bad.append(f"{where}: {layer} includes <{inc}> (file formats are io's)")
            elif kind == "<" and layer == "fixed":
                if not FIXED_SYSTEM.match(inc):
                    bad.append(f"{where}: the fixed-size core includes <{inc}> (only std, math.h)")
            elif kind == "<" and (layer in CORE or f.name in ("input.cpp", "error.cpp") and layer == "top"):
                if not CORE_SYSTEM.match(inc):
                    bad.append(f"{where}: dhosmc::core includes <{inc}> (only std and Eigen)")
    for b in bad:
        print(b)
    print(f"layers: {len(files)} files, {len(bad)} includes against the arrows")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
