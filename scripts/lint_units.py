"""Translation units for the tidy step of scripts/lint.sh, one "DATABASE_DIR FILE" per line.

usage: lint_units.py ROOT LINT_BUILD_DIR HOST_COMPILE_COMMANDS [M7_COMPILE_COMMANDS]

Host units: every file under firmware/ and hal/ of the host compile database. Cortex-M7 units:
the files under hal/cortex_m7/, rewritten for clang (target arm-none-eabi, GCC-only options
dropped, the cross compiler's system include directories added) into
LINT_BUILD_DIR/cortex-m7-clang/compile_commands.json.
"""
import json
import os
import shlex
import subprocess
import sys


def entries(root, database):
    for entry in json.load(open(database)):
        path = os.path.realpath(os.path.join(entry["directory"], entry["file"]))
        yield os.path.relpath(path, root), path, entry


def cross_include_dirs():
    probe = subprocess.run(
        "echo | arm-none-eabi-g++ -mcpu=cortex-m7 -mfpu=fpv5-d16 -mfloat-abi=hard -mthumb "
        "-E -x c++ -v - 2>&1", shell=True, capture_output=True, text=True).stdout
    return probe.split("<...> search starts here:")[-1].split("End of search")[0].split()


def main(root, lint_dir, host_db, m7_db=""):
    for rel, path, _ in sorted(entries(root, host_db)):
        if rel.startswith(("firmware/", "hal/")):
            print(os.path.dirname(host_db), path)
    if not m7_db:
        return
    includes = cross_include_dirs()
    clang_db = []
    for rel, path, entry in sorted(entries(root, m7_db)):
        if not rel.startswith("hal/cortex_m7/"):
            continue
        args = [a for a in shlex.split(entry["command"])
                if a not in ("ccache", "-fstack-usage", "-fcallgraph-info=su")]
        args = ["clang++", "--target=arm-none-eabi", "-nostdinc"] + args[1:]
        for directory in includes:
            args += ["-isystem", directory]
        clang_db.append({"directory": entry["directory"], "file": path, "arguments": args})
    out_dir = os.path.join(lint_dir, "cortex-m7-clang")
    os.makedirs(out_dir, exist_ok=True)
    with open(os.path.join(out_dir, "compile_commands.json"), "w") as out:
        json.dump(clang_db, out, indent=1)
    for entry in clang_db:
        print(out_dir, entry["file"])


if __name__ == "__main__":
    main(*sys.argv[1:])
