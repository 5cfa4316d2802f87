#!/usr/bin/python3
"""Cortex-M7 cycles of one controller step, from the instructions QEMU executed.

QEMU counts instructions, not cycles (docs/targets.md §4). This script replays one pack of
a replay bundle on the M7 image with one instruction per translation block and the
execution log on (`-singlestep -d exec,nochain`), cuts the trace of one call of
`Controller::step` out of it, classifies every executed instruction with the image's
disassembly (arm-none-eabi-objdump) and prices the mix with the Cortex-M7 latencies of the
LLVM scheduling model (llvm/lib/Target/ARM/ARMScheduleM7.td; Arm does not publish an
instruction timing table for the M7):

  double divide / square root 30, single 16; double multiply 7, multiply-accumulate 11,
  add / subtract / compare / abs / neg / min / max 4, other FP 3; integer divide 7,
  multiply 2; loads 2 (load-use); load / store multiple 1 a register; taken branch 2 plus
  the mispredict penalty 6 (forward branches, the worse of the model's two figures).

Two figures:
  serial   every instruction waits for the full latency of the one before it and every
           taken branch mispredicts: an upper bound for an in-order core with
           zero-wait-state memory (TCM or cache hits; flash wait states and cache misses
           are not modelled).
  issue    one cycle an instruction (no dual issue credited) plus the blocking part of
           the long FP operations (divide and square root: latency - 1): the cost when
           the compiler's schedule hides the other latencies.

The traced instruction count of the step is checked against the image's own SysTick count
(METRIC replay_step_instructions_max of the one-pack bundle, 40-instruction resolution):
the tool fails if they differ by more than 80: up to 40 from the counter (a difference of
two readings, each rounded down to 40 instructions) and up to 40 more where QEMU rewinds a
translation block at a timer read and the log shows part of it twice or not at all (seen:
49 on the hunted worst step).

usage: m7_cycle_estimate.py IMAGE BUNDLE [GLOBAL_TICK] [--mhz 480] [--keep-trace DIR]
                             [--profile TOP]
  IMAGE        build/cortex-m7/tests/targets/target_replay
  BUNDLE       a replay bundle (build/host/replay/hunt.bundle), or a scenario pack
               (build/host/replay/C.pack: its first GLOBAL_TICK + 1 ticks are replayed)
  GLOBAL_TICK  tick index over the whole bundle; default: the bundle's worst tick by
               instructions (a first run of the image without the trace finds it)
"""
import argparse
import collections
import os
import re
import struct
import subprocess
import sys
import tempfile

REPLAY_FIELDS = 44  # tests/targets/replay_format.hpp
PACK_MAGIC = 0x5052574C  # "LWRP"
BUNDLE_MAGIC = 0x4252574C  # "LWRB"
SYSTICK_RESOLUTION = 40
COUNT_TOLERANCE = 2 * SYSTICK_RESOLUTION  # the counter's rounding + rewound blocks

# Latency (cycles) by instruction class; see the module docstring for the source.
LATENCY = {
    "fp64_divsqrt": 30, "fp32_divsqrt": 16, "fp64_mul": 7, "fp64_mac": 11, "fp64_alu": 4,
    "fp_other": 3, "fp_load_store": 2, "fp_multiple": 1, "int_div": 7, "int_mul": 2,
    "load": 2, "store": 1, "multiple": 1, "branch": 1, "other": 1,
}
TAKEN_BRANCH_EXTRA = 1 + 6  # taken (2 in the model) and, serially, mispredicted


QEMU_M7 = os.path.join(os.path.dirname(os.path.abspath(__file__)), "qemu-cortex-m7.sh")


def image_metrics(image, bundle, trace=None):
    """The image's METRIC lines for a budget replay of bundle (optionally traced), run by
    the board's QEMU wrapper with the trace options added."""
    env = dict(os.environ, LWR_QEMU_TIMEOUT="900")
    if trace:
        env["LWR_QEMU_EXTRA_ARGS"] = f"-singlestep -d exec,nochain -D {trace}"
    run = subprocess.run(["bash", QEMU_M7, image, bundle, "budget"], capture_output=True,
                         text=True, timeout=960, env=env)
    metrics = dict(re.findall(r"METRIC (\S+) (\S+)", run.stdout))
    if run.returncode != 0 or "replay_step_instructions_max" not in metrics:
        sys.exit(f"the image failed (exit {run.returncode}):\n{run.stdout[-2000:]}")
    return metrics


def one_pack_bundle(bundle_path, global_tick, out_path):
    """Writes the pack that holds global_tick as a bundle of its own; returns local tick."""
    data = open(bundle_path, "rb").read()
    if struct.unpack_from("<I", data, 0)[0] == PACK_MAGIC:
        _, _, config_doubles, ticks = struct.unpack_from("<IIII", data, 0)
        if global_tick >= ticks:
            sys.exit(f"tick {global_tick} is not in {bundle_path} ({ticks} ticks)")
        head = struct.pack("<IIII", PACK_MAGIC, 1, config_doubles, global_tick + 1)
        body = data[16:16 + 8 * config_doubles + 8 * REPLAY_FIELDS * (global_tick + 1)]
        with open(out_path, "wb") as fh:
            fh.write(struct.pack("<III", BUNDLE_MAGIC, 1, 1) + head + body)
        return global_tick
    magic, version, packs = struct.unpack_from("<III", data, 0)
    offset, tick = 12, 0
    for _ in range(packs):
        _, _, config_doubles, ticks = struct.unpack_from("<IIII", data, offset)
        size = 16 + 8 * config_doubles + 8 * REPLAY_FIELDS * ticks
        if tick <= global_tick < tick + ticks:
            with open(out_path, "wb") as fh:
                fh.write(struct.pack("<III", magic, version, 1) + data[offset:offset + size])
            return global_tick - tick
        offset += size
        tick += ticks
    sys.exit(f"tick {global_tick} is not in {bundle_path} ({tick} ticks)")


def disassembly(image):
    """{address: mnemonic} of every instruction, and the address of Controller::step."""
    out = subprocess.run(["arm-none-eabi-objdump", "-d", "-C", "--no-show-raw-insn", image],
                         check=True, capture_output=True, text=True).stdout
    insns = {}
    owner = {}
    step = None
    function = "?"
    for line in out.splitlines():
        m = re.match(r"^([0-9a-f]{8}) <(.*)>:$", line)
        if m:
            function = m.group(2)
            if function.startswith("lwr::control::Controller::step("):
                step = int(m.group(1), 16)
        m = re.match(r"^\s+([0-9a-f]+):\s+(\S+)\s*(.*)$", line)
        if m:
            insns[int(m.group(1), 16)] = (m.group(2), m.group(3))
            owner[int(m.group(1), 16)] = function
    if step is None:
        sys.exit("Controller::step not found in the image")
    return insns, step, owner


def short_name(function):
    """A demangled name without its argument list and template arguments."""
    out, depth = [], 0
    for ch in function.split("(")[0]:
        if ch == "<":
            depth += 1
        elif ch == ">":
            depth -= 1
        elif depth == 0:
            out.append(ch)
    return "".join(out)


def print_profile(pcs, owner, top):
    """Instructions of the step by the function that holds them (self, not inclusive)."""
    per = collections.Counter(short_name(owner.get(pc, "?")) for pc in pcs)
    print(f"instructions by function (self), top {top}:")
    for name, n in per.most_common(top):
        print(f"  {n:8d}  {100.0 * n / len(pcs):5.1f} %  {name}")


def classify(mnemonic, operands):
    base = mnemonic.split(".")[0]
    if base.startswith("v"):
        f64 = ".f64" in mnemonic
        core = re.sub(r"(eq|ne|cs|cc|mi|pl|vs|vc|hi|ls|ge|lt|gt|le)$", "", base)
        if core in ("vdiv", "vsqrt"):
            return "fp64_divsqrt" if f64 else "fp32_divsqrt"
        if core in ("vmul", "vnmul"):
            return "fp64_mul" if f64 else "fp_other"
        if core in ("vmla", "vmls", "vnmla", "vnmls", "vfma", "vfms", "vfnma", "vfnms"):
            return "fp64_mac" if f64 else "fp_other"
        if core in ("vadd", "vsub", "vcmp", "vcmpe", "vabs", "vneg", "vmaxnm", "vminnm"):
            return "fp64_alu" if f64 else "fp_other"
        if core in ("vldr", "vstr"):
            return "fp_load_store"
        if core in ("vldmia", "vldmdb", "vstmia", "vstmdb", "vpush", "vpop", "vldm", "vstm"):
            return "fp_multiple"
        return "fp_other"
    if base in ("sdiv", "udiv"):
        return "int_div"
    if base in ("mul", "mla", "mls", "umull", "smull", "umlal", "smlal"):
        return "int_mul"
    if base.startswith(("ldm", "stm", "push", "pop")):
        return "multiple"
    if base.startswith("ldr"):
        return "load"
    if base.startswith("str"):
        return "store"
    if base in ("b", "bl", "blx", "bx", "cbz", "cbnz", "tbb", "tbh") or (
            base.startswith("b") and len(base) <= 3):
        return "branch"
    return "other"


def registers_in(operands):
    """Registers of a {..} list (load/store multiple), ranges counted in full."""
    m = re.search(r"\{(.*)\}", operands)
    if not m:
        return 1
    count = 0
    for part in m.group(1).split(","):
        part = part.strip()
        r = re.match(r"[rds](\d+)-[rds](\d+)", part)
        count += int(r.group(2)) - int(r.group(1)) + 1 if r else 1
    return max(count, 1)


def step_trace(trace_path, step_addr, call_index):
    """PCs of call number call_index of the step (from its entry to its return)."""
    pcs = []
    with open(trace_path) as fh:
        for line in fh:
            if line.startswith("cpu_io_recompile"):
                if pcs:
                    pcs.pop()  # that TB was rewound and runs again
                continue
            m = re.match(r"Trace \d+: \S+ \[[0-9a-f]+/([0-9a-f]+)/", line)
            if m:
                pcs.append(int(m.group(1), 16))
    calls = 0
    for i, pc in enumerate(pcs):
        if pc != step_addr:
            continue
        if calls == call_index:
            ret = pcs[i - 1] + 4  # the bl before the entry is 32 bits
            for j in range(i + 1, len(pcs)):
                if pcs[j] == ret:
                    return pcs[i:j]
            sys.exit("the step did not return inside the trace")
        calls += 1
    sys.exit(f"call {call_index} of the step not found ({calls} calls traced)")


def price(pcs, insns):
    counts = collections.Counter()
    serial = issue = taken = 0
    for k, pc in enumerate(pcs):
        mnemonic, operands = insns.get(pc, ("?", ""))
        cls = classify(mnemonic, operands)
        counts[cls] += 1
        lat = LATENCY[cls]
        if cls in ("multiple", "fp_multiple"):
            regs = registers_in(operands)
            lat = regs * (2 if cls == "fp_multiple" else 1)  # a d register is two words
        serial += lat
        issue += 1 + (lat - 1 if cls in ("fp64_divsqrt", "fp32_divsqrt") else 0)
        if k + 1 < len(pcs) and cls == "branch" and pcs[k + 1] != pc + (
                4 if mnemonic.endswith(".w") or mnemonic in ("bl", "blx") else 2):
            taken += 1
            serial += TAKEN_BRANCH_EXTRA
    return counts, serial, issue, taken


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("image")
    ap.add_argument("bundle")
    ap.add_argument("global_tick", type=int, nargs="?", default=None)
    ap.add_argument("--mhz", type=float, default=480.0)
    ap.add_argument("--keep-trace", default=None)
    ap.add_argument("--profile", type=int, default=0, metavar="TOP",
                    help="also print the TOP functions by instructions executed in them")
    a = ap.parse_args()
    if not os.path.exists(a.bundle):
        print(f"no replay bundle {a.bundle} (run the host tree's tests first)")
        return 77  # CTest: skipped unless LWR_REPLAY_REQUIRED
    work = a.keep_trace or tempfile.mkdtemp(prefix="m7cycles.")
    os.makedirs(work, exist_ok=True)
    if a.global_tick is None:
        a.global_tick = int(image_metrics(a.image, a.bundle)["replay_step_instructions_max_tick"])
    one = os.path.join(work, "one.bundle")
    local = one_pack_bundle(a.bundle, a.global_tick, one)
    trace = os.path.join(work, "trace.log")
    metrics = image_metrics(a.image, one, trace)
    insns, step_addr, owner = disassembly(a.image)
    pcs = step_trace(trace, step_addr, local)
    counts, serial, issue, taken = price(pcs, insns)
    if not a.keep_trace:
        os.remove(trace)
    measured = int(metrics["replay_step_instructions_max"])
    max_tick = int(metrics["replay_step_instructions_max_tick"])
    print(f"pack tick {local} of global tick {a.global_tick}; image: worst tick {max_tick}, "
          f"{measured} instructions (SysTick)")
    print(f"traced instructions of the step: {len(pcs)}")
    for cls, n in sorted(counts.items(), key=lambda kv: -kv[1]):
        print(f"  {cls:14s} {n:8d}  latency {LATENCY[cls]}")
    print(f"taken branches: {taken}")
    if a.profile > 0:
        print_profile(pcs, owner, a.profile)
    print(f"cycles, issue estimate:  {issue:9d}  ({issue / a.mhz:8.1f} us at {a.mhz:.0f} MHz, "
          f"CPI {issue / len(pcs):.2f})")
    print(f"cycles, serial bound:    {serial:9d}  ({serial / a.mhz:8.1f} us at {a.mhz:.0f} MHz, "
          f"CPI {serial / len(pcs):.2f})")
    if local == max_tick and abs(len(pcs) - measured) > COUNT_TOLERANCE:
        sys.exit(f"traced {len(pcs)} instructions, the image counted {measured}: "
                 "the trace does not cover the step it measured")
    return 0


if __name__ == "__main__":
    sys.exit(main())
