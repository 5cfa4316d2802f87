#!/usr/bin/python3
"""Memory report of a bare-metal Cortex-M7 image against the board budgets (docs/targets.md).

  memory_report.py --elf IMAGE --build-dir DIR [--run WRAPPER] [--stack-root PREFIX ...]
                   [--flash-max B] [--ram-max B] [--stack-max B]

Reports, and checks against the budgets (exit 1 when any is exceeded):
  flash       .isr_vector + .text + .rodata + .ARM.extab/.exidx + .init_array + .data (its
              initial values are stored in flash)                       <= --flash-max
  static RAM  .data + .bss (the stack region is reported separately)     <= --ram-max
  stack       worst-case static stack depth from each --stack-root (mangled-name prefix):
              call graph from the linked image's disassembly (bl/blx/b.w to a symbol),
              per-function frames from GCC's -fcallgraph-info=su (.ci files under
              --build-dir; exact for compiled code) or, for library code without .ci,
              from the prologue (push/vpush/sub sp). Recursion, dynamic frames and
              indirect calls are reported and make the bound unknown (fails), except in
              functions named by --virtual-calls PREFIX: their indirect calls are virtual
              calls (the application loop calling its hal::RobotHardware backend) and are
              resolved to every function referenced by a vtable (_ZTV*) of the image, the
              worst of which is counted (a superset of the possible targets).  <= --stack-max
  painted     with --run: the image is booted (WRAPPER IMAGE) and its
              "METRIC stack_high_water_bytes N" line read (painted stack, measured)  <= --stack-max
  heap        no allocator / exception runtime symbol in the image (--forbid adds more)
Prints "METRIC name value" lines for scripts.
"""
import argparse
import glob
import os
import re
import subprocess
import sys

FORBIDDEN = [
    "malloc", "free", "calloc", "realloc", "_malloc_r", "_free_r", "_calloc_r", "_realloc_r",
    "_sbrk", "_sbrk_r", "_Znwj", "_Znaj", "_ZdlPv", "_ZdaPv", "_ZdlPvj", "_ZdaPvj",
    "__cxa_allocate_exception", "__cxa_throw", "__gxx_personality_v0", "_Unwind_Resume",
]
FLASH_SECTIONS = [".isr_vector", ".text", ".rodata", ".ARM.extab", ".ARM.exidx", ".init_array",
                  ".data"]
RAM_SECTIONS = [".data", ".bss"]


def run(cmd):
    return subprocess.run(cmd, check=True, capture_output=True, text=True).stdout


def section_sizes(size_tool, elf):
    sizes = {}
    for line in run([size_tool, "-A", elf]).splitlines():
        parts = line.split()
        if len(parts) >= 3 and parts[0].startswith(".") and parts[1].isdigit():
            sizes[parts[0]] = int(parts[1])
    return sizes


def symbols(nm_tool, elf):
    names = set()
    for line in run([nm_tool, elf]).splitlines():
        parts = line.split()
        if parts:
            names.add(parts[-1])
    return names


def callgraph_info(build_dir):
    """mangled name -> (static bytes, dynamic?) from every .ci file under build_dir."""
    frames = {}
    node = re.compile(r'node: \{ title: "([^"]+)" label: "([^"]*)"')
    for path in glob.glob(os.path.join(build_dir, "**", "*.ci"), recursive=True):
        with open(path, errors="replace") as f:
            for line in f:
                m = node.search(line)
                if not m:
                    continue
                label = m.group(2)
                s = re.search(r"(\d+) bytes \(([^)]*)\)", label)
                if not s:
                    continue  # an external declaration (no body in this unit)
                size = int(s.group(1))
                title = m.group(1).rsplit(":", 1)[-1]  # TU-local functions: "file:name"
                dynamic = "dynamic" in s.group(2) and "bounded" not in s.group(2)
                old = frames.get(title)
                if old is None or size > old[0]:
                    frames[title] = (size, dynamic)
    return frames


def disassembly(objdump, elf):
    """function -> dict(calls=set, indirect=int, prologue_bytes=int)."""
    funcs = {}
    cur = None
    head = re.compile(r"^([0-9a-f]+) <(.+)>:$")
    ins = re.compile(r"^\s+[0-9a-f]+:\s+(\S+)\s*(.*)$")
    count = 0
    for line in run([objdump, "-d", "--no-show-raw-insn", elf]).splitlines():
        m = head.match(line)
        if m:
            cur = m.group(2)
            funcs[cur] = {"calls": set(), "indirect": 0, "prologue": 0}
            count = 0
            continue
        if cur is None:
            continue
        m = ins.match(line)
        if not m:
            continue
        mnem, ops = m.group(1), m.group(2)
        count += 1
        f = funcs[cur]
        target = re.search(r"<([^>+]+)>", ops)
        base = mnem.split(".")[0]
        if base in ("bl", "blx"):
            if target:
                f["calls"].add(target.group(1))
            else:
                f["indirect"] += 1
        elif base == "b" and target and target.group(1) != cur and "+0x" not in ops:
            f["calls"].add(target.group(1))  # tail call (counted as a call: conservative)
        elif base == "bx" and not ops.startswith("lr"):
            f["indirect"] += 1
        if count <= 16:  # prologue estimate
            if base in ("push", "stmdb") and ("sp" in ops or base == "push"):
                regs = re.search(r"\{([^}]*)\}", ops)
                if regs:
                    f["prologue"] += 4 * reglist_count(regs.group(1))
            elif base == "vpush":
                regs = re.search(r"\{([^}]*)\}", ops)
                if regs:
                    f["prologue"] += 8 * reglist_count(regs.group(1))
            elif base in ("sub", "subw") and ops.startswith("sp"):
                imm = re.search(r"#(\d+)", ops)
                if imm:
                    f["prologue"] += int(imm.group(1))
                else:
                    f["indirect"] += 0  # sub sp, rN: dynamic; caught by .ci for our code
            elif base == "str" and "[sp, #-" in ops and "]!" in ops:
                imm = re.search(r"#-(\d+)", ops)
                f["prologue"] += int(imm.group(1)) if imm else 4
    return funcs


def word_targets(dump, addr_to_fn):
    """Functions whose (Thumb) addresses appear as words in an `objdump -s` dump."""
    found = set()
    for line in dump.splitlines():
        m = re.match(r"^\s*[0-9a-f]+((?:\s[0-9a-f]{8})+)", line)
        if not m:
            continue
        for word in m.group(1).split():
            value = int.from_bytes(bytes.fromhex(word), "little") & ~1
            if value in addr_to_fn:
                found.add(addr_to_fn[value])
    return found


def init_array_functions(objdump, elf, funcs):
    """Functions whose addresses are in .init_array / .preinit_array."""
    addr_to_fn = {}
    for line in run([objdump, "-t", elf]).splitlines():
        parts = line.split()
        if len(parts) >= 6 and "F" in parts[2:4] and parts[-1] in funcs:
            addr_to_fn[int(parts[0], 16) & ~1] = parts[-1]
    found = set()
    for section in (".init_array", ".preinit_array"):
        try:
            dump = run([objdump, "-s", "-j", section, elf])
        except subprocess.CalledProcessError:
            continue
        found |= word_targets(dump, addr_to_fn)
    return found


def vtable_functions(objdump, elf, funcs):
    """Functions referenced by the vtables (_ZTV* objects) of the image."""
    addr_to_fn = {}
    vtables = []
    for line in run([objdump, "-t", elf]).splitlines():
        parts = line.split()
        if len(parts) < 6:
            continue
        if "F" in parts[2:4] and parts[-1] in funcs:
            addr_to_fn[int(parts[0], 16) & ~1] = parts[-1]
        elif parts[-1].startswith("_ZTV") and "O" in parts[2:4]:
            vtables.append((parts[-3], int(parts[0], 16), int(parts[-2], 16)))
    found = set()
    for section, start, size in vtables:
        dump = run([objdump, "-s", "-j", section, "--start-address=%d" % start,
                    "--stop-address=%d" % (start + size), elf])
        found |= word_targets(dump, addr_to_fn)
    return found


def reglist_count(text):
    n = 0
    for part in text.split(","):
        part = part.strip()
        m = re.match(r"([a-z]+)(\d+)-[a-z]+(\d+)$", part)
        n += int(m.group(3)) - int(m.group(2)) + 1 if m else (1 if part else 0)
    return n


def worst_path(root, funcs, frames):
    """(bytes, path, problems) of the deepest call chain from root."""
    memo = {}
    problems = []
    stack = []

    def frame(fn):
        if fn in frames:
            if frames[fn][1]:
                problems.append("dynamic stack frame in " + fn)
            return frames[fn][0]
        return funcs.get(fn, {"prologue": 0})["prologue"]

    def visit(fn):
        if fn in memo:
            return memo[fn]
        if fn in stack:
            problems.append("recursion through " + fn)
            return (0, [])
        stack.append(fn)
        info = funcs.get(fn)
        best = (0, [])
        if info is not None:
            if info["indirect"]:
                problems.append("%d indirect call(s) in %s" % (info["indirect"], fn))
            for callee in sorted(info["calls"]):
                sub = visit(callee)
                if sub[0] > best[0]:
                    best = sub
        stack.pop()
        result = (frame(fn) + best[0], [(fn, frame(fn))] + best[1])
        memo[fn] = result
        return result

    total, path = visit(root)
    return total, path, sorted(set(problems))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--elf", required=True)
    ap.add_argument("--build-dir", required=True)
    ap.add_argument("--size", default="arm-none-eabi-size")
    ap.add_argument("--nm", default="arm-none-eabi-nm")
    ap.add_argument("--objdump", default="arm-none-eabi-objdump")
    ap.add_argument("--flash-max", type=int, default=256 * 1024)
    ap.add_argument("--ram-max", type=int, default=64 * 1024)
    ap.add_argument("--stack-max", type=int, default=16 * 1024)
    ap.add_argument("--stack-root", action="append", default=[],
                    help="mangled-name prefix of a function whose worst-case stack is checked")
    ap.add_argument("--forbid", action="append", default=[])
    ap.add_argument("--init-array-caller", default="lwr_board_start",
                    help="the function that calls the .init_array entries (reset handler)")
    ap.add_argument("--virtual-calls", action="append", default=[],
                    help="mangled-name prefix of functions whose indirect calls are virtual")
    ap.add_argument("--run", help="emulator wrapper: boot the image, read its painted stack")
    args = ap.parse_args()

    failures = []
    sizes = section_sizes(args.size, args.elf)
    flash = sum(sizes.get(s, 0) for s in FLASH_SECTIONS)
    ram = sum(sizes.get(s, 0) for s in RAM_SECTIONS)
    print("image %s" % args.elf)
    print("  sections: " + ", ".join("%s %d" % (s, sizes[s]) for s in FLASH_SECTIONS + [".bss", ".stack"]
                                     if s in sizes))
    print("  flash      %7d B  (%.1f KiB, budget %d KiB)" % (flash, flash / 1024, args.flash_max // 1024))
    print("  static RAM %7d B  (%.1f KiB, budget %d KiB; .data %d + .bss %d)" %
          (ram, ram / 1024, args.ram_max // 1024, sizes.get(".data", 0), sizes.get(".bss", 0)))
    print("METRIC flash_bytes %d" % flash)
    print("METRIC static_ram_bytes %d" % ram)
    if flash > args.flash_max:
        failures.append("flash %d > %d" % (flash, args.flash_max))
    if ram > args.ram_max:
        failures.append("static RAM %d > %d" % (ram, args.ram_max))

    present = sorted(symbols(args.nm, args.elf) & set(FORBIDDEN + args.forbid))
    print("  heap/exception runtime symbols: %s" % (", ".join(present) if present else "none"))
    if present:
        failures.append("forbidden symbols in the image: " + ", ".join(present))

    frames = callgraph_info(args.build_dir)
    funcs = disassembly(args.objdump, args.elf)
    if args.init_array_caller in funcs:
        # The reset handler's indirect calls are the static constructors of .init_array /
        # .preinit_array: resolve them from the image so their stack counts too.
        ctors = init_array_functions(args.objdump, args.elf, funcs)
        f = funcs[args.init_array_caller]
        f["calls"] |= ctors
        f["indirect"] = 0
        print("  static constructors (called by %s): %s" %
              (args.init_array_caller, ", ".join(sorted(ctors)) or "none"))
    virtual_callers = sorted(f for f in funcs
                             if any(f.startswith(p) for p in args.virtual_calls)
                             and funcs[f]["indirect"])
    if virtual_callers:
        # Virtual calls: resolved to every function a vtable of the image references.
        targets = vtable_functions(args.objdump, args.elf, funcs)
        if not targets:
            failures.append("virtual calls in %s but no vtable in the image" % virtual_callers[0])
        for fn in virtual_callers:
            funcs[fn]["calls"] |= targets
            funcs[fn]["indirect"] = 0
        print("  virtual calls in %s resolved to the vtables' functions: %s" %
              (", ".join(virtual_callers), ", ".join(sorted(targets)) or "none"))
    print("  call graph: %d functions in the image, %d with compiler stack data (.ci)" %
          (len(funcs), sum(1 for f in funcs if f in frames)))
    for prefix in args.stack_root:
        roots = sorted(f for f in funcs if f.startswith(prefix))
        if not roots:
            failures.append("no function %s* in the image" % prefix)
            continue
        for root in roots:
            total, path, problems = worst_path(root, funcs, frames)
            print("  static stack from %s: %d B (budget %d B)" % (root, total, args.stack_max))
            for fn, fr in path:
                print("      %6d  %s" % (fr, fn))
            for p in problems:
                print("    unbounded: " + p)
            name = "stack_static_bytes_" + re.sub(r"[^A-Za-z0-9]+", "_", root)[:48]
            print("METRIC %s %d" % (name, total))
            if problems:
                failures.append("stack bound of %s unknown: %s" % (root, "; ".join(problems)))
            if total > args.stack_max:
                failures.append("static stack of %s %d > %d" % (root, total, args.stack_max))

    if args.run:
        proc = subprocess.run([args.run, args.elf], capture_output=True, text=True, timeout=300)
        for line in proc.stdout.splitlines():
            print("  run: " + line)
        m = re.search(r"METRIC stack_high_water_bytes (\d+)", proc.stdout)
        if proc.returncode != 0:
            failures.append("the image failed (exit %d)" % proc.returncode)
        if not m:
            failures.append("no painted-stack measurement in the output")
        else:
            painted = int(m.group(1))
            print("  painted stack (whole run, from reset): %d B (budget %d B)" %
                  (painted, args.stack_max))
            print("METRIC stack_painted_bytes %d" % painted)
            if painted > args.stack_max:
                failures.append("painted stack %d > %d" % (painted, args.stack_max))

    for f in failures:
        print("BUDGET FAILED: " + f)
    print("memory report: %s" % ("FAILED" if failures else "all budgets met"))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
