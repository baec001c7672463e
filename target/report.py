#!/usr/bin/env python3
"""Size, stack and instruction report of the library on Cortex-M (make target-report), and the
regression check of make test against the committed target/report.json.

    report.py measure --cfg build/target/report.cfg --json OUT.json --txt OUT.txt [--worst]
    report.py check   --cfg build/target/report.cfg --json OUT.json --baseline target/report.json
    report.py markdown --json target/report.json   (README.md's cost table, from a report)

The configuration file (written by target/target.mk) names the cores, optimisation levels, the
TG8A_OCT_PHASES values measured and the build directory of each (core, opt, P). Modules are the
lib/*.c files: every one is measured without being listed anywhere. For each core, opt and P:

  flash_bytes   linked flash of the module, libgcc helpers included: a probe image that takes the
                address of every global function the module's object defines, minus the same image
                with a dummy in each slot (-nostdlib -T cm.ld -Wl,--gc-sections, then text + data).
                Taking the address keeps a function and everything it calls exactly as a call does.
  ram_bytes     sizeof the module's state struct (the first parameter of its *_init functions) at
                these options: nm -S of `char x[sizeof(T)]`, nothing is run
  stack_bytes   the deepest call path of any public function of the module, from GCC's
                -fcallgraph-info=su (own frames summed along the path); frames inside libgcc
                helpers are not covered and are listed in stack_note
  stack_sample_bytes  the same over the per-sample functions only (*_add*, *_gap: what a sample
                interrupt calls), for the octave+runstats and selftest rows
  octave+runstats  the product configuration the budgets speak of, "variance plus running
                statistics": flash of both modules' functions linked together (shared helpers
                counted once), state RAM of both, the stacks above, and the instructions of one
                tg8a_oct_add plus one tg8a_rs_add (with a temperature) per sample, measured as
                one call; its rows carry the budgets (M4F, 24 octaves, P = 1 and 4)
  selftest      its instruction figures are its one call per sample, tg8a_selftest_add while
                measuring (forwarding into its lent octave and runstats states); its RAM is
                tg8a_selftest_t alone (the lent states are the octave+runstats row's)
  tcomp         one tg8a_tcomp_apply per sample (cost.c, 2^16 samples): a cubic bias with a cubic
                gain correction on the module's row, a 64-point table on the row "tcomp table"
  insn_*        octave rows: target/cost/cost.c under QEMU -icount, the instructions executed
                inside each library call (exact; see cost.c for the calibration):
                insn_per_sample_avg over 2^20 white-noise-like samples, one tg8a_oct_add call each;
                insn_per_sample_block the same through tg8a_oct_add_block (128 per call);
                insn_max_in_run the most expensive of those 2^20 calls (sample 2^20, which closes
                blocks at levels 0..19); insn_per_sample_max, with --worst, the sample at position
                3 * 2^23 of a segment, where all 24 levels complete every term (the worst case);
                insn_get_all one tg8a_oct_get_all read-out of the overlapped Allan variance after
                the 2^20 samples (20 levels).
  ci_insn_*     the same four figures after the first 2^18 samples of that run: what make test
                re-measures (cost-check.elf, a quarter of the emulation time) and compares like
                with like; the worst-case sample (minutes) is measured by make target-report only.

check: re-measures everything but the worst case and fails (TAP "not ok") for every row where a
figure is more than 10 % above the committed one; both values are printed.

Modules whose figures are the same at every P get one row without "P=".
"""

import argparse
import concurrent.futures
import hashlib
import json
import os
import re
import subprocess
import sys
import textwrap

# Budgets of the product configuration: M4F (and the M0+ flash), 24 octaves, variance plus running
# statistics (the "octave+runstats" rows: one tg8a_oct_add and one tg8a_rs_add per sample, and
# the combined block entry tg8a_sample_add_block on 32-sample buffers). (core, row, figure, limit,
# opt); row None = every octave+runstats row of that core at BUDGET_PHASES, opt None = both. The
# figures are issue 12's: instructions at -O2, flash at -Os, and state RAM no larger than it was
# before it (1784 B at P = 1, 3624 at P = 4). The stack budget is the sample path's (the
# interrupt's: the add functions); the read-outs run in the main loop.
BUDGETS = [
    ("m4f", "octave+runstats P=1", "insn_per_sample_avg", 150, "-O2"),
    ("m4f", "octave+runstats P=4", "insn_per_sample_avg", 250, "-O2"),
    ("m4f", "octave+runstats P=1", "insn_per_sample_feed", 80, "-O2"),
    ("m4f", None, "insn_per_sample_max", 1000, "-O2"),
    ("m4f", "octave+runstats P=1", "ram_bytes", 1784, None),
    ("m4f", "octave+runstats P=4", "ram_bytes", 3624, None),
    ("m4f", None, "flash_bytes", 8192, "-Os"),
    ("m0plus", None, "flash_bytes", 12288, "-Os"),
    ("m4f", None, "stack_sample_bytes", 256, None),
]
BUDGET_ROW = "octave+runstats"
# What a figure over its budget measures and what stands in the way (the report prints it with
# the figure; for flash also the largest functions of the image).
OVER_NOTES = {
    "flash_bytes": "It is every public function of octave, runstats and sample linked together "
                   "(the read-outs and init included, libgcc helpers counted). The size-first "
                   "build already keeps one checked path per sample; what is left is mostly the "
                   "read-outs: exact wide-integer numerators and the 64-bit extended arithmetic "
                   "that rounds each value once, so that every core prints the host's bits.",
    "insn_per_sample_avg": "The average of one tg8a_oct_add and one tg8a_rs_add over 2^20 "
                           "white-noise samples.",
    "insn_per_sample_feed": "tg8a_sample_add_block on 32-sample buffers, per sample.",
    "insn_per_sample_max": "The sample at which every level completes its terms.",
    "ram_bytes": "sizeof of both states.",
    "stack_sample_bytes": "The deepest path of the per-sample functions.",
}
# The phases of the product build: the budgets without a row name apply to these rows only.
BUDGET_PHASES = (1, 4)
# The modules of the combined row, and the per-sample functions (the interrupt's path).
COMBO = ["octave", "runstats", "sample"]
SAMPLE_FN = re.compile(r"_(add|add_\w+|gap)$")
# The temperature compensation's module: its rows carry the instructions of one
# tg8a_tcomp_apply (cost.c), its "table" row those of a table model.
TCOMP = "tcomp"
TCOMP_FN = re.compile(r"_apply(_block)?$")
# The M0+ average may be at most this multiple of the M4F figure (same opt and P).
M0_FACTOR = 4.0
# A measured figure more than this fraction above the committed one fails make test.
REGRESSION = 0.10

INSN = ["insn_per_sample_avg", "insn_per_sample_max", "insn_max_in_run", "insn_per_sample_block",
        "insn_per_sample_feed", "insn_get_all", "ci_insn_avg", "ci_insn_block", "ci_insn_max",
        "ci_insn_get_all", "ci_insn_feed"]
FIGURES = ["flash_bytes", "ram_bytes", "stack_bytes", "stack_sample_bytes"] + INSN
COMPARED = FIGURES  # every figure is checked where both the measurement and the baseline have it


class ReportError(Exception):
    pass


def run(cmd, timeout=600, **kw):
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=timeout,
                       stdin=subprocess.DEVNULL, check=False, **kw)
    if p.returncode != 0:
        raise ReportError("%s failed (%d):\n%s" % (" ".join(cmd[:3]), p.returncode,
                                                   p.stderr.decode(errors="replace")[-3000:]))
    return p.stdout.decode(errors="replace")


def read_cfg(path):
    cfg = {}
    with open(path, encoding="utf-8") as f:
        for line in f:
            line = line.strip()
            if not line:
                continue
            key, _, value = line.partition(" ")
            cfg[key] = value.strip()
    for key in ("cc", "nm", "size", "qemu", "icount", "cores", "opts", "phases", "lib_srcs",
                "build"):
        if key not in cfg:
            raise ReportError("%s: no '%s' line" % (path, key))
    return cfg


# ------------------------------------------------------------------------------- modules

def modules(cfg):
    """[(module name, source, header)] for every lib/tg8a_<name>.c."""
    out = []
    for src in cfg["lib_srcs"].split():
        base = os.path.splitext(os.path.basename(src))[0]
        name = base[5:] if base.startswith("tg8a_") else base
        hdr = os.path.join(os.path.dirname(src), base + ".h")
        out.append((name, src, hdr if os.path.exists(hdr) else None))
    return out


def symbols(cfg, objs):
    """{object: (global functions it defines, all symbols it defines, symbols it needs)}, from
    one nm -A -P call (lines "file: name type [value size]")."""
    out = {o: (set(), set(), set()) for o in objs}
    for line in run([cfg["nm"], "-A", "-P"] + objs).splitlines():
        path, _, rest = line.partition(": ")
        f = rest.split()
        if path not in out or len(f) < 2:
            continue
        if f[1] == "U":
            out[path][2].add(f[0])
        else:
            out[path][1].add(f[0])
            if f[1] in ("T", "W"):
                out[path][0].add(f[0])
    return out


def state_types(hdr):
    """The state structs of a module: the first parameter type of its *_init functions."""
    if hdr is None:
        return []
    with open(hdr, encoding="utf-8") as f:
        text = f.read()
    found = re.findall(r"\b(tg8a_\w+_init)\s*\(\s*(tg8a_\w+_t)\s*\*", text)
    return sorted({t for _, t in found})


# --------------------------------------------------------------------------------- flash

PROBE = """/* generated by target/report.py: keeps the functions below as a call would */
typedef void (*fn_t)(void);
%(externs)s
#ifdef BASE
static void dummy(void) {}
#define F(x) dummy
#else
#define F(x) x
#endif
static const volatile fn_t keep[] = {%(entries)s};
void Reset_Handler(void);
void Reset_Handler(void)
{
    for (unsigned i = 0; i < sizeof keep / sizeof keep[0]; i++) {
        fn_t f = keep[i];
        (void)f;
    }
    for (;;) {
    }
}
__attribute__((section(".vectors"), used)) static const fn_t vectors[2] = {
    (fn_t)0x20004000u, Reset_Handler};
"""


def flash_size(cfg, elf):
    """text + data of a linked image (what goes into flash)."""
    out = run([cfg["size"], "-B", elf]).splitlines()
    f = out[1].split()
    return int(f[0]) + int(f[1])


def libgcc_bytes(mapfile):
    """Bytes of allocated input sections that come from libgcc.a, from a linker map."""
    total = 0
    in_alloc = False
    pending = None
    with open(mapfile, encoding="utf-8", errors="replace") as f:
        lines = f.read().split("Linker script and memory map", 1)[-1].splitlines()
    for line in lines:
        m = re.match(r"^(\.\S+)", line)
        if m:
            in_alloc = m.group(1) in (".text", ".data", ".ARM.exidx")
            continue
        if not in_alloc:
            continue
        m = re.match(r"^\s+(\.\S+)\s*$", line)
        if m:
            pending = m.group(1)
            continue
        m = re.match(r"^\s+(\.\S+)?\s*0x([0-9a-f]+)\s+0x([0-9a-f]+)\s+(\S+)", line)
        if m and (m.group(1) or pending):
            if "libgcc.a(" in m.group(4):
                total += int(m.group(3), 16)
        pending = None
    return total


def largest_functions(cfg, elf, count=8):
    """[[name, bytes], ...]: the largest functions of a linked image, largest first (what a flash
    figure over its budget is made of)."""
    out = []
    for line in run([cfg["nm"], "-S", "--size-sort", "-t", "d", elf]).splitlines():
        f = line.split()
        if len(f) == 4 and f[2] in "tT":
            out.append([f[3], int(f[1])])
    return sorted(out, key=lambda x: -x[1])[:count]


def link_probe(cfg, core, opt, workdir, name, functions, lib, base):
    """(flash bytes, libgcc bytes) of one probe image; base: every table slot a dummy."""
    os.makedirs(workdir, exist_ok=True)
    src = os.path.join(workdir, name + ".c")
    with open(src, "w", encoding="utf-8") as f:
        f.write(PROBE % {"externs": "\n".join("extern void %s(void);" % fn for fn in functions),
                         "entries": ", ".join("F(%s)" % fn for fn in functions)})
    for kind in ("base",) if base else ("probe",):
        elf = os.path.join(workdir, "%s-%s.elf" % (name, kind))
        cmd = [cfg["cc"]] + cfg["flags." + core].split() + [
            "-std=c99", "-" + opt, "-ffunction-sections", "-fdata-sections", "-nostdlib",
            "-T", "target/cm.ld", "-Wl,--gc-sections", "-Wl,-z,noexecstack",
            "-Wl,-Map=" + elf[:-4] + ".map"]
        if kind == "base":
            cmd.append("-DBASE")
        cmd += [src, lib, "-lgcc", "-o", elf]
        run(cmd)
        return flash_size(cfg, elf), libgcc_bytes(elf[:-4] + ".map"), largest_functions(cfg, elf)


def object_closure(syms):
    """{object: digest of the bytes of it and of every library object it needs, transitively}:
    two probes with the same digest link the same code (e.g. a module built for another P whose
    objects did not change), so one link serves both."""
    defs = {sym: o for o, (_, defined, _) in syms.items() for sym in defined}
    out = {}
    for o in syms:
        seen, todo = {o}, [o]
        while todo:
            for sym in syms[todo.pop()][2]:
                d = defs.get(sym)
                if d is not None and d not in seen:
                    seen.add(d)
                    todo.append(d)
        h = hashlib.sha256()
        for d in sorted(seen, key=os.path.basename):
            with open(d, "rb") as f:
                h.update(os.path.basename(d).encode() + b"\0" + f.read())
        out[o] = h.hexdigest()
    return out


class Probes:
    """Probe links on a thread pool. The base image depends only on core, opt and table length,
    so it is linked once per such triple; a probe whose objects are byte-identical to an earlier
    one's (same digest) reuses its result."""

    def __init__(self, cfg, pool, build):
        self.cfg, self.pool, self.build = cfg, pool, build
        self.bases = {}
        self.done = {}

    def submit(self, core, opt, workdir, name, functions, lib, digest=None):
        if digest is not None and (core, opt, name, digest) in self.done:
            return self.done[(core, opt, name, digest)]
        res = self._submit(core, opt, workdir, name, functions, lib)
        if digest is not None:
            self.done[(core, opt, name, digest)] = res
        return res

    def _submit(self, core, opt, workdir, name, functions, lib):
        key = (core, opt, len(functions))
        if key not in self.bases:
            names = ["tg8a_probe_slot%d" % i for i in range(len(functions))]
            self.bases[key] = self.pool.submit(
                link_probe, self.cfg, core, opt,
                os.path.join(self.build, "report", "base-%s-%s" % (core, opt)),
                "base%d" % len(functions), names, lib, True)
        probe = self.pool.submit(link_probe, self.cfg, core, opt, workdir, name, functions, lib,
                                 False)
        base = self.bases[key]
        return lambda: (probe.result()[0] - base.result()[0], probe.result()[1] - base.result()[1],
                        probe.result()[2])



# ----------------------------------------------------------------------------------- RAM

def ram_sizes(cfg, core, phases, workdir, hdr_types):
    """sizeof each state type at these options, from nm -S of char arrays (nothing runs)."""
    types = [(h, t) for h, ts in hdr_types for t in ts]
    if not types:
        return {}
    os.makedirs(workdir, exist_ok=True)
    src = os.path.join(workdir, "ram.c")
    with open(src, "w", encoding="utf-8") as f:
        f.write("/* generated by target/report.py */\n")
        for h in sorted({h for h, _ in types}):
            f.write('#include "%s"\n' % os.path.basename(h))
        for _, t in types:
            f.write("char sizeof_%s[sizeof(%s)];\n" % (t, t))
    obj = os.path.join(workdir, "ram.o")
    run([cfg["cc"]] + cfg["flags." + core].split() +
        ["-std=c99", "-fno-common", "-DTG8A_OCT_PHASES=%d" % phases, "-Ilib", "-c", src,
         "-o", obj])
    out = {}
    for line in run([cfg["nm"], "-S", "-t", "d", obj]).splitlines():
        f = line.split()
        if len(f) == 4 and f[3].startswith("sizeof_"):
            out[f[3][7:]] = int(f[1], 10)
    return out


# --------------------------------------------------------------------------------- stack

NODE = re.compile(r'node: \{ title: "([^"]+)" label: "([^"]*)"')
EDGE = re.compile(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"')


def call_graph(ci_files):
    """Nodes (title -> (bytes or None, qualifier, builtin)) and edges from GCC's .ci files.
    Static functions are titled file:name; globals by name, so graphs join across files."""
    nodes, edges = {}, {}
    for path in ci_files:
        with open(path, encoding="utf-8", errors="replace") as f:
            text = f.read()
        for title, label in NODE.findall(text):
            m = re.search(r"\\n(\d+) bytes \(([^)]*)\)", label)
            if m:
                nodes[title] = (int(m.group(1)), m.group(2), False)
            elif title not in nodes:
                nodes[title] = (None, "", "<built-in>" in label)
        for a, b in EDGE.findall(text):
            edges.setdefault(a, set()).add(b)
    return nodes, edges


def deepest(fn, nodes, edges, memo, stack=()):
    """(bytes, path, helpers not covered, unknown callees, dynamic) of the deepest path."""
    if fn in memo:
        return memo[fn]
    if fn in stack:
        raise ReportError("recursion through %s (the library must not recurse)" % fn)
    own, qual, builtin = nodes.get(fn, (None, "", False))
    if own is None:
        res = (0, [fn], {fn} if builtin or fn.startswith("__") else set(),
               set() if builtin or fn.startswith("__") else {fn}, False)
        memo[fn] = res
        return res
    best = (0, [], set(), set(), False)
    helpers, unknown, dynamic = set(), set(), qual != "static"
    for callee in sorted(edges.get(fn, ())):
        sub = deepest(callee, nodes, edges, memo, stack + (fn,))
        helpers |= sub[2]
        unknown |= sub[3]
        dynamic |= sub[4]
        if sub[0] > best[0] or not best[1]:
            best = sub
    res = (own + best[0], [fn] + best[1], helpers, unknown, dynamic)
    memo[fn] = res
    return res


def short(title):
    return title.rsplit(":", 1)[-1]


def module_stack(functions, nodes, edges):
    """(bytes, note) of the deepest call path of any of the functions; the note names the path
    and the libgcc helpers called along it, whose frames are not included."""
    memo = {}
    best = None
    unknown, dynamic = set(), False
    for fn in functions:
        r = deepest(fn, nodes, edges, memo)
        unknown |= r[3]
        dynamic |= r[4]
        if best is None or r[0] > best[0]:
            best = r
    if best is None:
        return None, ""
    on_path = [t for t in best[1] if nodes.get(t, (None,))[0] is not None]
    helpers = {c for t in on_path for c in edges.get(t, ()) if nodes.get(c, (None,))[0] is None
               and (nodes.get(c, (None, "", False))[2] or c.startswith("__"))}
    note = " > ".join(short(t) for t in on_path) + " (%d B)" % best[0]
    if helpers:
        note += "; not covered: frames of " + ", ".join(sorted(helpers))
    if unknown:
        note += "; callees without stack data: " + ", ".join(sorted(unknown))
    if dynamic:
        note += "; a frame is dynamic (not static)"
    return best[0], note


# -------------------------------------------------------------------------- instructions

def run_cost(cfg, core, elf, timeout):
    board = cfg["board." + core]
    out = run([cfg["qemu"], "-M", board, "-display", "none", "-monitor", "none", "-serial",
               "none", "-semihosting-config", "enable=on,target=native", "-icount",
               "shift=" + cfg["icount"], "-kernel", elf], timeout=timeout)
    vals = {}
    for line in out.splitlines():
        f = line.split()
        if len(f) == 3 and f[0] == "C":
            vals[f[1]] = int(f[2])
    if vals.get("end") != 1 or vals.get("errors", 1) != 0:
        raise ReportError("%s: incomplete or failed measurement:\n%s" % (elf, out))
    return vals


# ------------------------------------------------------------------------------- measure

def measure(cfg, worst, ci_only):
    cores, opts = cfg["cores"].split(), cfg["opts"].split()
    phases = [int(p) for p in cfg["phases"].split()]
    mods = modules(cfg)
    build = cfg["build"]
    jobs = max(1, os.cpu_count() or 1)
    pool = concurrent.futures.ThreadPoolExecutor(max_workers=jobs)

    # instruction counts first: they take longest (QEMU), the rest runs meanwhile
    cost_jobs = {}
    for core in cores:
        for opt in opts:
            for p in phases:
                d = cfg["dir.%s.%s.%d" % (core, opt, p)]
                cost_jobs[(core, opt, p, "run")] = pool.submit(
                    run_cost, cfg, core,
                    os.path.join(d, "cost-check.elf" if ci_only else "cost.elf"), 900)
                if worst:
                    cost_jobs[(core, opt, p, "worst")] = pool.submit(
                        run_cost, cfg, core, os.path.join(d, "cost-worst.elf"), 3600)

    rows = []
    flash_jobs = {}
    probes = Probes(cfg, pool, build)
    for core in cores:
        for p in phases:
            ram = ram_sizes(cfg, core, p, os.path.join(build, "report", "%s-p%d" % (core, p)),
                            [(h, state_types(h)) for _, _, h in mods])
            for opt in opts:
                d = cfg["dir.%s.%s.%d" % (core, opt, p)]
                lib = os.path.join(d, "libtg8a.a")
                work = os.path.join(build, "report", "%s-%s-p%d" % (core, opt, p))
                ci = [os.path.join(d, "lib", os.path.splitext(os.path.basename(s))[0] + ".ci")
                      for _, s, _ in mods]
                nodes, edges = call_graph(ci)
                objs = [os.path.join(d, "lib", os.path.splitext(os.path.basename(s))[0] + ".o")
                        for _, s, _ in mods]
                syms = symbols(cfg, objs)
                digests = object_closure(syms)
                all_fns = []
                by_mod = {}
                for name, src, hdr in mods:
                    obj = os.path.join(d, "lib", os.path.splitext(os.path.basename(src))[0] + ".o")
                    fns = sorted(syms[obj][0])
                    all_fns += fns
                    stack, note = module_stack(fns, nodes, edges)
                    types = state_types(hdr)
                    row = {"core": core, "opt": "-" + opt, "module": name, "phases": p,
                           "flash_bytes": None, "libgcc_bytes": None,
                           "ram_bytes": sum(ram[t] for t in types) if types else None,
                           "stack_bytes": stack, "stack_note": note,
                           "functions": len(fns)}
                    for k in FIGURES[3:]:
                        row[k] = None
                    if name in ("selftest", TCOMP):
                        per_sample = SAMPLE_FN if name == "selftest" else TCOMP_FN
                        row["stack_sample_bytes"] = module_stack(
                            [f for f in fns if per_sample.search(f)], nodes, edges)[0]
                    if fns:
                        flash_jobs[id(row)] = probes.submit(core, opt, work, name, fns, lib,
                                                            digests[obj])
                    by_mod[name] = (fns, obj, types)
                    rows.append(row)
                if all(m in by_mod for m in COMBO):
                    fns = sorted(f for m in COMBO for f in by_mod[m][0])
                    stack, note = module_stack(fns, nodes, edges)
                    row = {"core": core, "opt": "-" + opt, "module": BUDGET_ROW, "phases": p,
                           "flash_bytes": None, "libgcc_bytes": None,
                           "ram_bytes": sum(ram[t] for m in COMBO for t in by_mod[m][2]),
                           "stack_bytes": stack, "stack_note": note, "functions": len(fns)}
                    for k in FIGURES[3:]:
                        row[k] = None
                    row["stack_sample_bytes"] = module_stack(
                        [f for f in fns if SAMPLE_FN.search(f)], nodes, edges)[0]
                    flash_jobs[id(row)] = probes.submit(
                        core, opt, work, BUDGET_ROW.replace("+", "_"), fns, lib,
                        "".join(digests[by_mod[m][1]] for m in COMBO))
                    rows.append(row)
                stack, note = module_stack(all_fns, nodes, edges)
                row = {"core": core, "opt": "-" + opt, "module": "library", "phases": p,
                       "flash_bytes": None, "libgcc_bytes": None, "ram_bytes": None,
                       "stack_bytes": stack, "stack_note": note, "functions": len(all_fns)}
                for k in FIGURES[3:]:
                    row[k] = None
                flash_jobs[id(row)] = probes.submit(core, opt, work, "library", all_fns, lib)
                rows.append(row)
    for row in rows:
        if id(row) in flash_jobs:
            row["flash_bytes"], row["libgcc_bytes"], top = flash_jobs[id(row)]()
            if row["module"].startswith(BUDGET_ROW):
                row["flash_largest"] = top
    for row in list(rows):
        if row["module"] == TCOMP:
            tcomp_figures(row, rows, cost_jobs, ci_only)
    for row in rows:
        if row["module"] not in ("octave", BUDGET_ROW, "selftest"):
            continue
        key = (row["core"], row["opt"][1:], row["phases"])
        c = cost_jobs[key + ("run",)].result()
        ck = "" if ci_only else "_ck"
        w = cost_jobs[key + ("worst",)].result() if worst else None
        if row["module"] != "octave":
            # the combined call (oct + rs) and the self-test's call, from the same run
            tag = "combo" if row["module"] == BUDGET_ROW else "st"
            row["ci_insn_avg"] = round(c[tag + "_sum" + ck] / c[tag + "_n" + ck], 2)
            row["ci_insn_max"] = c[tag + "_max" + ck]
            if tag == "combo":
                row["ci_insn_block"] = round(c["combo_block_sum" + ck] /
                                             c["combo_block_n" + ck], 2)
                row["ci_insn_feed"] = round(c["feed_sum" + ck] / c["feed_n" + ck], 2)
            if not ci_only:
                row["insn_per_sample_avg"] = round(c[tag + "_sum"] / c[tag + "_n"], 2)
                row["insn_max_in_run"] = c[tag + "_max"]
                if tag == "combo":
                    row["insn_per_sample_block"] = round(c["combo_block_sum"] /
                                                         c["combo_block_n"], 2)
                    row["insn_per_sample_feed"] = round(c["feed_sum"] / c["feed_n"], 2)
            if w is not None and (tag + "_worst") in w:
                row["insn_per_sample_max"] = max(w[tag + "_worst"], c[tag + "_max"])
            continue
        # the check image ends at the checkpoint, so its final figures are the checkpoint's
        row["ci_insn_avg"] = round(c["add_sum" + ck] / c["add_n" + ck], 2)
        row["ci_insn_block"] = round(c["block_sum" + ck] / c["block_n" + ck], 2)
        row["ci_insn_max"] = c["add_max" + ck]
        row["ci_insn_get_all"] = c["get_all" + ck]
        if not ci_only:
            row["insn_per_sample_avg"] = round(c["add_sum"] / c["add_n"], 2)
            row["insn_per_sample_block"] = round(c["block_sum"] / c["block_n"], 2)
            row["insn_max_in_run"] = c["add_max"]
            row["insn_get_all"] = c["get_all"]
        if w is not None:
            row["insn_per_sample_max"] = max(w["worst"], c["add_max"])
        if c["state_bytes"] != row["ram_bytes"]:
            raise ReportError("%s: sizeof on the target %d, from nm %s" %
                              (key, c["state_bytes"], row["ram_bytes"]))
    pool.shutdown()
    return collapse(rows, phases)


def tcomp_figures(row, rows, cost_jobs, ci_only):
    """The compensation's instructions per sample (cost.c: tg8a_tcomp_apply with a cubic bias and
    a cubic gain on the module's row, with a full table on an added row "tcomp table"), from the
    run of the same core, opt and P."""
    c = cost_jobs[(row["core"], row["opt"][1:], row["phases"], "run")].result()
    ck = "" if ci_only else "_ck"
    table = dict(row)
    table["module"] = TCOMP + " table"
    for r, key in ((row, "tcomp"), (table, "tctab")):
        r["ci_insn_avg"] = round(c[key + "_sum" + ck] / c[key + "_n" + ck], 2)
        r["ci_insn_max"] = c[key + "_max" + ck]
        if not ci_only:
            r["insn_per_sample_avg"] = round(c[key + "_sum"] / c[key + "_n"], 2)
            r["insn_max_in_run"] = c[key + "_max"]
    rows.insert(rows.index(row) + 1, table)


def collapse(rows, phases):
    """One row per (core, opt, module) when the figures do not depend on P; else one per P,
    named "module P=n"."""
    groups = {}
    for r in rows:
        groups.setdefault((r["core"], r["opt"], r["module"]), []).append(r)
    out = []
    for (core, opt, module), rs in groups.items():
        same = all(all(r[k] == rs[0][k] for k in FIGURES + ["stack_note"]) for r in rs)
        if same and module not in ("octave", "library", BUDGET_ROW):
            r = dict(rs[0])
            r["phases"] = None
            out.append(r)
        else:
            for r in rs:
                r = dict(r)
                r["module"] = "%s P=%d" % (module, r["phases"])
                out.append(r)
    order = {m: i for i, m in enumerate(["octave", BUDGET_ROW, "library"])}
    out.sort(key=lambda r: (r["core"], r["opt"], order.get(r["module"].split()[0], -1),
                            r["module"].split()[0], r["phases"] or 0))
    return out


# ------------------------------------------------------------------------------- budgets

def budget_of(row, rows):
    """{figure: limit} for a row."""
    out = {}
    if not row["module"].startswith(BUDGET_ROW + " "):
        return out
    for core, module, fig, limit, opt in BUDGETS:
        if core == row["core"] and opt in (None, row["opt"]) and (
                module == row["module"] or (module is None and row["phases"] in BUDGET_PHASES)):
            out[fig] = limit
    if row["core"] == "m0plus" and row["phases"] in BUDGET_PHASES:
        for r in rows:
            if (r["core"], r["opt"], r["module"]) == ("m4f", row["opt"], row["module"]) and \
                    r["insn_per_sample_avg"] is not None:
                out["insn_per_sample_avg"] = round(M0_FACTOR * r["insn_per_sample_avg"], 2)
    return out


def fmt(v):
    if v is None:
        return "-"
    if isinstance(v, float):
        return "%.1f" % v
    return str(v)


COLUMNS = [("flash_bytes", "flash B"), ("libgcc_bytes", "of it libgcc"), ("ram_bytes", "state RAM B"),
           ("stack_bytes", "stack B"), ("stack_sample_bytes", "sample stack B"),
           ("insn_per_sample_avg", "insn/sample avg"),
           ("insn_per_sample_block", "avg in blocks"),
           ("insn_per_sample_feed", "avg combined/32"), ("insn_max_in_run", "max in 2^20"),
           ("insn_per_sample_max", "worst sample"), ("insn_get_all", "get_all")]


def table(rows):
    head = ["core", "opt", "module"] + [c[1] for c in COLUMNS]
    body = []
    for r in rows:
        b = budget_of(r, rows)
        cells = [r["core"], r["opt"], r["module"]]
        for key, _ in COLUMNS:
            cell = fmt(r[key])
            if key in b and r[key] is not None:
                cell += " (<=%s %s)" % (fmt(b[key]), "PASS" if r[key] <= b[key] else "OVER")
            elif key in b:
                cell += " (<=%s ?)" % fmt(b[key])
            cells.append(cell)
        body.append(cells)
    widths = [max(len(str(x)) for x in col) for col in zip(head, *body)]
    lines = ["  ".join(str(c).rjust(w) if i >= 3 else str(c).ljust(w)
                       for i, (c, w) in enumerate(zip(cells, widths))).rstrip()
             for cells in [head] + body]
    lines.insert(1, "-" * len(lines[0]))
    notes = ["",
             "flash: linked bytes of the module's functions incl. the libgcc helpers they pull in "
             "(probe minus base image).",
             "state RAM: sizeof the module's state struct; stack: deepest call path of a public "
             "function (GCC -fcallgraph-info=su),",
             "  libgcc helper frames not included; sample stack: the same over the per-sample "
             "functions (*_add*, *_gap) only.",
             "Instructions (QEMU -icount, exact), per call over 2^20 white-noise samples: octave "
             "rows one tg8a_oct_add, octave+runstats",
             "  rows one tg8a_oct_add + one tg8a_rs_add (with a temperature), selftest rows one "
             "tg8a_selftest_add while measuring;",
             "  'avg in blocks' through the _add_block forms (128 per call); "
             "'avg combined/32' through",
             "  tg8a_sample_add_block (both modules, one pass, 32 samples per call); "
             "'worst sample': position 3*2^23",
             "  of a segment, where every level completes all its terms ('-' for the combined "
             "rows where the board's RAM holds",
             "  no second state). tcomp rows: one tg8a_tcomp_apply over 2^16 of the samples, a "
             "cubic bias with a cubic gain",
             "  correction ('tcomp') or a 64-point table ('tcomp table'); the figures of the "
             "module (flash, stack) are on both.",
             "octave+runstats is the product configuration the budgets speak of (flash of both "
             "modules linked together, RAM of",
             "  both states); selftest RAM is tg8a_selftest_t alone, its octave and runstats "
             "states are lent (the octave+runstats row).",
             ""] + budget_table(rows) + ["",
             "deepest stack paths:"]
    seen = set()
    for r in rows:
        key = (r["core"], r["opt"], r["module"])
        if r["stack_note"] and key not in seen:
            seen.add(key)
            notes.append("  %-6s %-4s %-12s %s" % (r["core"], r["opt"], r["module"], r["stack_note"]))
    return "\n".join(lines + notes) + "\n"


def budget_table(rows):
    """The budgets against the combined figures, one line each: PASS or OVER."""
    lines = ["budgets of the product build (issue 12: M4F instructions at -O2, flash at -Os on the "
             "M4F and the M0+; %s levels, variance plus running statistics: the %s rows)" %
             ("24", BUDGET_ROW)]
    head = "  %-6s %-4s %-3s %-27s %10s %10s  %s" % ("core", "opt", "P", "figure", "limit",
                                                    "measured", "verdict")
    lines += [head, "  " + "-" * (len(head) - 2)]
    names = dict(COLUMNS)
    over = []
    for r in rows:
        if not r["module"].startswith(BUDGET_ROW + " "):
            continue
        b = budget_of(r, rows)
        for fig in ["insn_per_sample_avg", "insn_per_sample_feed", "insn_per_sample_max",
                    "ram_bytes", "flash_bytes", "stack_sample_bytes"]:
            if fig not in b:
                continue
            v = r.get(fig)
            label = names[fig] + (" (<= 4x M4F)" if r["core"] == "m0plus" and
                                  fig == "insn_per_sample_avg" else "")
            verdict = "?" if v is None else ("PASS" if v <= b[fig] else "OVER")
            lines.append("  %-6s %-4s %-3s %-27s %10s %10s  %s" % (
                r["core"], r["opt"], r["phases"], label, fmt(b[fig]), fmt(v), verdict))
            if verdict == "OVER":
                over.append((r, fig, v - b[fig]))
    if over:
        lines += ["", "not reached: what each figure measures and what stands in the way"]
    for r, fig, excess in over:
        lines += textwrap.wrap("%s %s P=%s %s: %s over. %s" % (
            r["core"], r["opt"], r["phases"], names[fig], fmt(excess), OVER_NOTES[fig]),
            width=110, initial_indent="  ", subsequent_indent="    ")
        if fig == "flash_bytes" and r.get("flash_largest"):
            lines += textwrap.wrap("largest functions: " + ", ".join(
                "%s %d" % (n, b) for n, b in r["flash_largest"]), width=110,
                initial_indent="    ", subsequent_indent="      ")
    return lines


# ------------------------------------------------------------------------------ markdown

# README.md's cost table: (core, module, label); the modules' rows of both opts are read.
README_ROWS = [
    ("m4f", "octave P=1", "octave P=1"), ("m4f", "octave P=4", "octave P=4"),
    ("m4f", "octave P=16", "octave P=16"),
    ("m4f", "octave+runstats P=1", "octave+runstats P=1"),
    ("m4f", "octave+runstats P=4", "octave+runstats P=4"),
    ("m4f", "selftest P=4", "selftest P=4 (one call per sample)"),
    ("m4f", "runstats", "runstats"), ("m4f", "noise", "noise (five- and seven-term fits)"),
    ("m4f", "lmp", "lmp"), ("m4f", "tcomp", "tcomp (cubic bias and gain / table)"),
    ("m3", "octave+runstats P=1", "octave+runstats P=1"),
    ("m3", "octave+runstats P=4", "octave+runstats P=4"),
    ("m0plus", "octave P=1", "octave P=1"), ("m0plus", "octave P=4", "octave P=4"),
    ("m0plus", "octave+runstats P=1", "octave+runstats P=1"),
    ("m0plus", "octave+runstats P=4", "octave+runstats P=4"),
    ("m0plus", "selftest P=4", "selftest P=4 (one call per sample)"),
    ("m0plus", "tcomp", "tcomp (cubic bias and gain / table)"),
]
CORE_NAMES = {"m4f": "M4F", "m3": "M3", "m0plus": "M0+"}


def markdown(rows):
    """README.md's table of what the library costs, from a report's rows."""
    by = {(r["core"], r["opt"], r["module"]): r for r in rows}

    def num(v):
        return "-" if v is None else "%d" % round(v)

    out = ["| core | configuration | flash B (-Os / -O2) | state RAM B | stack B | instructions "
           "per sample, avg / worst: -Os (-O2) | combined entry, 32 per call (-O2) |",
           "|---|---|---|---|---|---|---|"]
    for core, module, label in README_ROWS:
        s_, o_ = by.get((core, "-Os", module)), by.get((core, "-O2", module))
        if s_ is None or o_ is None:
            continue
        stack = num(s_["stack_bytes"])
        if s_.get("stack_sample_bytes") is not None and module != "tcomp":
            stack += " / " + num(s_["stack_sample_bytes"])
        if module == "tcomp":
            t_s, t_o = by[(core, "-Os", "tcomp table")], by[(core, "-O2", "tcomp table")]
            insn = "%s / %s (%s / %s)" % (num(s_["insn_per_sample_avg"]),
                                          num(t_s["insn_per_sample_avg"]),
                                          num(o_["insn_per_sample_avg"]),
                                          num(t_o["insn_per_sample_avg"]))
        elif module == "runstats":
            insn = "(in octave+runstats)"
        elif module == "noise":
            insn = "read-out only"
        elif s_.get("insn_per_sample_avg") is None:
            insn = "-"
        else:
            insn = "%s / %s (%s / %s)" % (num(s_["insn_per_sample_avg"]),
                                          num(s_["insn_per_sample_max"]),
                                          num(o_["insn_per_sample_avg"]),
                                          num(o_["insn_per_sample_max"]))
        out.append("| %s | %s | %s / %s | %s | %s | %s | %s |" % (
            CORE_NAMES[core], label, num(s_["flash_bytes"]), num(o_["flash_bytes"]),
            num(s_["ram_bytes"]), stack, insn, num(o_.get("insn_per_sample_feed"))))
    return "\n".join(out) + "\n"


# --------------------------------------------------------------------------------- check

def check(rows, baseline_path):
    """TAP: one test per measured row against the committed report."""
    try:
        with open(baseline_path, encoding="utf-8") as f:
            base = {(r["core"], r["opt"], r["module"]): r for r in json.load(f)}
    except (OSError, ValueError, KeyError, TypeError) as e:
        print("1..1\nnot ok 1 - baseline %s unreadable: %s" % (baseline_path, e))
        return 1
    print("1..%d" % (len(rows) + 1))
    fails = 0
    n = 0
    for r in rows:
        n += 1
        key = (r["core"], r["opt"], r["module"])
        name = "%s %s %s" % key
        b = base.get(key)
        if b is None:
            print("ok %d - %s # SKIP not in %s (new: make target-report-update)" %
                  (n, name, baseline_path))
            continue
        # the whole library's figures follow its set of modules: a merged module is not a
        # regression (its own row is new), so that row waits for a new baseline
        if r["module"].startswith("library") and r.get("functions") != b.get("functions"):
            print("ok %d - %s # SKIP the library now has %s public functions, %s committed "
                  "(make target-report-update)" % (n, name, r.get("functions"), b.get("functions")))
            continue
        worse, parts = [], []
        for fig in COMPARED:
            mv, bv = r.get(fig), b.get(fig)
            if mv is None or bv is None:
                continue
            parts.append("%s %s (committed %s)" % (fig, fmt(mv), fmt(bv)))
            if mv > bv * (1.0 + REGRESSION):
                worse.append("%s %s > committed %s + 10 %%" % (fig, fmt(mv), fmt(bv)))
        # a budget the committed report meets is kept as well (10 % may cross it)
        for fig, limit in budget_of(r, rows).items():
            mv, bv = r.get(fig), b.get(fig)
            if mv is not None and bv is not None and bv <= limit < mv:
                worse.append("%s %s over its budget %s" % (fig, fmt(mv), fmt(limit)))
        if worse:
            fails += 1
            print("not ok %d - %s: %s" % (n, name, "; ".join(worse)))
        else:
            print("ok %d - %s: %s" % (n, name, ", ".join(parts) if parts else "nothing to compare"))
    n += 1
    gone = sorted(set(base) - {(r["core"], r["opt"], r["module"]) for r in rows})
    if gone:
        fails += 1
        print("not ok %d - rows of %s no longer measured: %s" %
              (n, baseline_path, "; ".join(" ".join(k) for k in gone)))
    else:
        print("ok %d - every committed row is measured" % n)
    return 1 if fails else 0


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("mode", choices=["measure", "check", "markdown"])
    ap.add_argument("--cfg")
    ap.add_argument("--json", required=True)
    ap.add_argument("--txt")
    ap.add_argument("--baseline")
    ap.add_argument("--worst", action="store_true",
                    help="also measure the all-levels worst-case sample (minutes)")
    a = ap.parse_args(argv)
    if a.mode == "markdown":  # README.md's cost table from a report's JSON
        with open(a.json, encoding="utf-8") as f:
            sys.stdout.write(markdown(json.load(f)))
        return 0
    if a.cfg is None:
        ap.error("--cfg is required for measure and check")
    try:
        cfg = read_cfg(a.cfg)
        rows = measure(cfg, a.worst and a.mode == "measure", a.mode == "check")
    except (ReportError, OSError, subprocess.TimeoutExpired) as e:
        if a.mode == "check":
            print("1..1\nnot ok 1 - measurement failed")
        print("report.py: %s" % e, file=sys.stderr)
        return 1
    with open(a.json, "w", encoding="utf-8") as f:
        json.dump(rows, f, indent=1)
        f.write("\n")
    text = table(rows)
    if a.txt:
        with open(a.txt, "w", encoding="utf-8") as f:
            f.write(text)
    if a.mode == "check":
        return check(rows, a.baseline)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
