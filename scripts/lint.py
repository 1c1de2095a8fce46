#!/usr/bin/python3
"""The C++ linters of scripts/test: clang-format's check over every tracked C++ file, and clang-tidy (the
checks of .clang-tidy) over the first-party translation units of a build's compile_commands.json.

    scripts/lint.py --build build [--jobs N] [--no-cache]

clang-tidy parses every translation unit again (10-20 CPU s each with Eigen), so a result is cached the way
ccache caches objects: a unit that was clean is not checked again while its preprocessed text, its flags,
.clang-tidy and clang-tidy's version are unchanged (key: their SHA-256, with the checkout's path taken out so
that clones share hits). Units with findings are never cached. Exits 1 on any finding, 2 on a usage error.

In a unity build (RISPA_UNITY_BUILD, the default) a unit is one of CMake's batches, unity_N_cxx.cxx, which
includes up to sixteen sources: clang-tidy then parses the headers they share, and runs its matchers over them,
once for the batch instead of once per source (the daemon's first eight sources: 18 s against about 90 s). The
sources' findings are reported as in a unit of their own (HeaderFilterRegex covers them); the one finding of the
batch file itself, bugprone-suspicious-include on its `#include "....cpp"` lines, is CMake's doing and ignored.
clang-tidy applies the checks of the main file's folder to everything in a unit, and a batch lives in the build
folder: each batch is checked with its sources' checks instead (--checks), once per set of checks when its
sources' folders have different .clang-tidy files, each finding kept where its file's own checks apply.
"""

import argparse
import concurrent.futures
import functools
import hashlib
import json
import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parent.parent
# Every first-party folder but tests/: tests/ (Catch2's macros) and the fuzz harnesses are checked by the
# compiler's warnings only.
CHECKED_FOLDERS = ("model/", "drivers/", "control/", "firmware/")
TIDY = "clang-tidy-14"
FORMAT = "clang-format-14"


def tracked_cpp_files():
    out = subprocess.run(["git", "-C", str(ROOT), "ls-files", "*.cpp", "*.hpp", "*.h"], check=True,
                         capture_output=True, text=True).stdout
    return [ROOT / line for line in out.splitlines() if line]


def check_format():
    files = [str(f) for f in tracked_cpp_files()]
    result = subprocess.run([FORMAT, "--dry-run", "--Werror", *files], capture_output=True, text=True)
    unformatted = sorted({line.split(":", 1)[0] for line in result.stderr.splitlines() if ": error:" in line})
    for path in unformatted:
        print(f"lint: {os.path.relpath(path, ROOT)} is not clang-formatted (run: {FORMAT} -i {path})")
    if result.returncode != 0 and not unformatted:
        print(f"lint: {FORMAT} failed: {result.stderr.strip()[:500]}")
        return False
    return not unformatted


UNITY_INCLUDE = re.compile(r'^#include "(.+)"$', re.MULTILINE)


def unit_sources(entry):
    """The sources a compile_commands.json entry compiles: a unity batch's included files, else its own."""
    file = Path(entry["directory"], entry["file"]).resolve()
    if file.suffix == ".cxx" and file.parent.name == "Unity" and file.name.startswith("unity_"):
        return [os.path.relpath(path, ROOT) for path in UNITY_INCLUDE.findall(file.read_text())]
    return [os.path.relpath(file, ROOT)]


def first_party_units(build, folders):
    """(entry, its first-party sources) for every unit with one, each source once: a source compiled into two
    targets (the allocation tests rebuild some with other flags) is checked in the first."""
    database = json.loads((build / "compile_commands.json").read_text())
    units, seen = [], set()
    for entry in database:
        sources = [source for source in unit_sources(entry) if source.startswith(folders)]
        if sources and not set(sources) <= seen:
            seen.update(sources)
            units.append((entry, sources))
    return units


def tidy_configs(unit):
    """Every .clang-tidy from the unit's folder up to the root's: the checks clang-tidy applies to it."""
    texts = []
    folder = Path(unit).resolve().parent
    while True:
        config = folder / ".clang-tidy"
        if config.exists():
            texts.append(config.read_bytes())
        if folder == ROOT or folder == folder.parent:
            return b"\0".join(texts)
        folder = folder.parent


def cache_key(entry, sources, tidy_version):
    """SHA-256 of what clang-tidy's answer depends on, or None when the unit cannot be preprocessed."""
    arguments = entry["arguments"] if "arguments" in entry else shlex.split(entry["command"])
    # The compile command without its output, preprocessing only, without line markers (they hold paths).
    preprocess = [a for i, a in enumerate(arguments) if a != "-o" and (i == 0 or arguments[i - 1] != "-o")]
    preprocess = [a for a in preprocess if a != "-c"] + ["-E", "-P"]
    result = subprocess.run(preprocess, cwd=entry["directory"], capture_output=True)
    if result.returncode != 0:
        return None
    root = str(ROOT).encode()
    digest = hashlib.sha256()
    configs = b"\1".join(tidy_configs(ROOT / source) for source in sources)
    for part in (tidy_version, configs, os.path.relpath(entry["file"], ROOT).encode(),
                 " ".join(preprocess).replace(str(ROOT), "").encode(), result.stdout.replace(root, b"")):
        digest.update(hashlib.sha256(part).digest())
    return digest.hexdigest()


@functools.lru_cache(maxsize=None)
def folder_checks(folder):
    """The Checks clang-tidy applies to a file in `folder` (its .clang-tidy files merged), without whitespace."""
    dump = subprocess.run([TIDY, "--dump-config", str(Path(folder) / "unit.cpp")], capture_output=True,
                          text=True, check=True).stdout
    return "".join(yaml.safe_load(dump)["Checks"].split())


def file_checks(path):
    return folder_checks(str(Path(path).resolve().parent))


def run_tidy(entry, sources, build):
    """clang-tidy over one unit: (exit code, findings, output), with each source's own checks."""
    batch_file = str(Path(entry["directory"], entry["file"]).resolve())
    check_sets = sorted({file_checks(ROOT / source) for source in sources})
    code, findings, output = 0, [], ""
    for checks in check_sets:
        result = subprocess.run([TIDY, "-p", str(build), "--quiet", f"--checks={checks}", entry["file"]],
                                capture_output=True, text=True)
        code = code or result.returncode
        output += result.stdout
        for line in result.stdout.splitlines():
            if ": warning: " not in line and ": error: " not in line:
                continue
            if line.startswith(batch_file + ":") and line.endswith("[bugprone-suspicious-include]"):
                continue  # the batch's own #include of each source
            located = line.split(":", 1)[0]
            if len(check_sets) > 1 and Path(located).is_file() and file_checks(located) != checks:
                continue  # judged in the run with that file's checks
            findings.append(line)
    return code, findings, output


def check_tidy(build, jobs, cache_dir, folders):
    units = first_party_units(build, folders)
    if not units:
        print(f"lint: no first-party unit in {build}/compile_commands.json")
        return False
    tidy_version = subprocess.run([TIDY, "--version"], capture_output=True, check=True).stdout

    def one(unit):
        entry, sources = unit
        key = cache_key(entry, sources, tidy_version) if cache_dir else None
        if key and (cache_dir / key).exists():
            return sources, True, 0, [], ""
        code, findings, text = run_tidy(entry, sources, build)
        if key and code == 0 and not findings:
            (cache_dir / key).touch()
        return sources, False, code, findings, text

    if cache_dir:
        cache_dir.mkdir(parents=True, exist_ok=True)
    clean = True
    cached = 0
    seen = set()
    with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as pool:
        for done in concurrent.futures.as_completed([pool.submit(one, unit) for unit in units]):
            sources, hit, code, findings, text = done.result()
            cached += hit
            if code != 0 or findings:
                clean = False
                new = [f for f in findings if f not in seen]
                seen.update(new)
                print(f"lint: clang-tidy on {', '.join(sources)}: {len(findings)} finding(s)")
                print("\n".join(new) if new else text.strip()[:2000], flush=True)
    source_count = sum(len(sources) for _, sources in units)
    print(f"lint: clang-tidy checked {source_count} sources in {len(units)} units "
          f"({cached} unchanged since a clean run)")
    return clean


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--build", type=Path, required=True, help="a configured build folder (compile_commands.json)")
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--no-cache", action="store_true", help="check every unit")
    parser.add_argument("--folders", nargs="+", default=list(CHECKED_FOLDERS),
                        help="clang-tidy only the units below these folders (default: %(default)s)")
    args = parser.parse_args()
    build = args.build.resolve()
    if not (build / "compile_commands.json").is_file():
        print(f"lint: {build}/compile_commands.json missing (configure the build first)", file=sys.stderr)
        return 2
    cache_home = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache"))
    cache_dir = None if args.no_cache else cache_home / "rispa-tidy"
    formatted = check_format()
    folders = tuple(f.rstrip("/") + "/" for f in args.folders)
    tidy_clean = check_tidy(build, max(1, args.jobs), cache_dir, folders)
    print("lint: clean" if formatted and tidy_clean else "lint: findings above")
    return 0 if formatted and tidy_clean else 1


if __name__ == "__main__":
    sys.exit(main())
