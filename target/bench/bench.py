#!/usr/bin/env python3
"""Host benchmarks (make bench; never part of make test). Prints a table, writes build/bench.json.

  library    samples/s of the octave cascade for each TG8A_OCT_PHASES (one bench binary per P,
             target/bench/bench.c), through tg8a_oct_add_block and per-sample tg8a_oct_add, next
             to a plain summation loop over the same int32 buffer (the memory-bound limit), as a
             ratio. Data: generated white noise (deterministic), and, if the file exists on this
             machine, the ADIS16405 gyro record (local benchmarking only: its licence forbids
             committing it, and nothing of it is written anywhere).
  numpy      on the same 1e7 samples as the library and analyze: ref/allan_ref.py's exact oavar
             over the octave grid (its numpy path forms the terms vectorised and sums their
             squares as exact Python integers; minutes), and, for scale, a plain vectorised
             float64 oavar in numpy (cumsum, slices, dot); both timed without the file read.
  analyze    `tg8a analyze --m octave --csv` on 1e7 and 1e8 samples of white + random-walk rate
             (int16 counts), for oadev alone and for all seven statistics (every row with its
             confidence interval, which the CSV always carries): CPU time (user + sys of the
             process, all its threads: the machine is shared, so wall time says little; wall is
             printed too), best of --repeats runs (--repeats-long at 1e8), and peak memory, when
             `tg8a analyze --help` succeeds; otherwise "not available". Next to each, NumPy
             float64 computes the same rows (the same statistics at the m the tool printed,
             vectorised, the record in RAM; thread CPU time, best of the same number of runs),
             with the ratio of the CPU times and the largest relative difference of the values
             (all seven at 1e8 in NumPy needs about 10 GB: only with --numpy-long-all). The
             issue 11 figures are printed with met / not met. The
             peak RSS comes from GNU time (/usr/bin/time, Debian package "time"), which starts
             the tool from its own small process: a child forked from this Python process would
             inherit its footprint in ru_maxrss (Linux counts the pre-exec memory, over 1 GiB
             here once numpy holds the record). Without GNU time the figure is left out. Its 1e7 results are compared with both numpy
             results (largest relative difference over the octaves): a timing of a wrong answer
             would be worthless.
  engine     the host engine alone (target/bench/engine_bench.c, build/bench/engine-bench) on
             --samples int16 counts in its spool: oadev and all seven statistics at every octave,
             and the noise identification of the intervals (nid_run), CPU time, best of
             --repeats, on one thread and on two; ns per term = CPU ns per walk position of the
             sweep (the sum over the octaves of L - 2m + 1), the noise identification per sample.
  host       date, CPU model (/proc/cpuinfo), CPUs, Python: the table's heading.
"""

import argparse
import json
import os
import platform
import subprocess
import sys
import time

GYRO_DEFAULT = "/work/shared/data/adis16405/imu1_gyro_counts_i16le.bin"


def write_white(path, n, seed):
    """n int16 samples of white noise in [-2048, 2048), little-endian; reused if present."""
    if os.path.exists(path) and os.path.getsize(path) == 2 * n:
        return
    import numpy as np
    rng = np.random.default_rng(seed)
    tmp = path + ".tmp"
    with open(tmp, "wb") as f:
        left = n
        while left:
            k = min(left, 1 << 24)
            f.write(rng.integers(-2048, 2048, size=k, dtype=np.int16).astype("<i2").tobytes())
            left -= k
    os.replace(tmp, path)


def run_bench(binary, path, channels, channel, repeats):
    out = subprocess.run([binary, path, str(channels), str(channel), str(repeats)],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, check=False)
    if out.returncode != 0:
        raise RuntimeError("%s: %s" % (binary, out.stderr.decode(errors="replace")))
    vals = {}
    for line in out.stdout.decode().splitlines():
        f = line.split()
        if len(f) == 3 and f[0] == "B":
            vals[f[1]] = float(f[2])
    vals["ratio_block"] = vals["add_block_sps"] / vals["sum_sps"]
    vals["ratio_add"] = vals["add_sps"] / vals["sum_sps"]
    return vals


def run_engine(binary, n, repeats, threads):
    """engine-bench's B lines (see target/bench/engine_bench.c), or an error."""
    if not os.path.exists(binary):
        return {"error": "%s not built" % binary}
    out = subprocess.run([binary, str(n), str(repeats), str(threads)], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, check=False)
    if out.returncode != 0:
        return {"error": out.stderr.decode(errors="replace")[-300:]}
    vals = {}
    for line in out.stdout.decode().splitlines():
        f = line.split()
        if len(f) == 3 and f[0] == "B":
            vals[f[1]] = float(f[2])
    return vals


def load_i16(path, n):
    import numpy as np
    return np.fromfile(path, dtype="<i2", count=n).astype(np.int64)


def numpy_ref(root, path, n):
    """ref/allan_ref.py's exact oavar at every octave of the record's first n samples."""
    sys.path.insert(0, os.path.join(root, "ref"))
    import allan_ref as ar
    y = load_i16(path, n)
    t0 = time.thread_time()
    seg = ar._as_segments([y])
    values = {}
    m = 1
    while 2 * m <= n:
        s, k = ar.stats(seg, m, ["oavar"])["oavar"]
        values[m] = ar.variance_from_sum("oavar", m, s, k)
        m *= 2
    dt = time.thread_time() - t0
    return {"samples": n, "octaves": len(values), "seconds": dt, "sps": n / dt,
            "oavar": values}


def numpy_float(path, n):
    """A plain vectorised float64 oavar in numpy at every octave."""
    import numpy as np
    y = load_i16(path, n)
    t0 = time.thread_time()
    x = np.concatenate(([0.0], np.cumsum(y, dtype=np.float64)))
    values = {}
    m = 1
    while 2 * m <= n:
        d = x[2 * m:] - 2.0 * x[m:-m] + x[:-2 * m]
        values[m] = float(np.dot(d, d)) / (2.0 * m * m * d.size)
        m *= 2
    dt = time.thread_time() - t0
    return {"samples": n, "octaves": len(values), "seconds": dt, "sps": n / dt,
            "oavar": values}


def host_info():
    model = "?"
    try:
        with open("/proc/cpuinfo", encoding="utf-8", errors="replace") as f:
            for line in f:
                if line.lower().startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return {"date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
            "machine": platform.machine(), "cpu_model": model, "cpus": os.cpu_count(),
            "python": platform.python_version()}


def max_rel_diff(dev_by_m, oavar_by_m):
    """Largest |dev - sqrt(oavar)| / sqrt(oavar) over the octaves both have."""
    worst = 0.0
    for m, var in oavar_by_m.items():
        if m in dev_by_m and var > 0:
            ref = var ** 0.5
            worst = max(worst, abs(dev_by_m[m] - ref) / ref)
    return worst


def analyze_available(tg8a):
    if not os.path.exists(tg8a):
        return False
    try:
        r = subprocess.run([tg8a, "analyze", "--help"], stdout=subprocess.DEVNULL,
                           stderr=subprocess.DEVNULL, stdin=subprocess.DEVNULL, timeout=30)
    except (OSError, subprocess.TimeoutExpired):
        return False
    return r.returncode == 0


GNU_TIME = "/usr/bin/time"
ALL7 = ["adev", "oadev", "mdev", "tdev", "hdev", "ohdev", "totdev"]
RATE_HZ = 100.0


def write_wrw(path, n, seed):
    """n int16 samples of white noise (sd 300 counts) plus a random walk (steps sd 0.5), clipped
    to int16, little-endian; reused if present."""
    if os.path.exists(path) and os.path.getsize(path) == 2 * n:
        return
    import numpy as np
    rng = np.random.default_rng(seed)
    tmp = path + ".tmp"
    walk = 0.0
    with open(tmp, "wb") as f:
        left = n
        while left:
            k = min(left, 1 << 24)
            rw = walk + np.cumsum(rng.normal(0.0, 0.5, k))
            walk = float(rw[-1])
            v = np.clip(np.round(rng.normal(0.0, 300.0, k) + rw), -32768, 32767)
            f.write(v.astype("<i2").tobytes())
            left -= k
    os.replace(tmp, path)


def run_analyze(tg8a, path, tmpdir, stats):
    """One tg8a analyze run: wall and CPU time (user + sys, from GNU time), peak RSS (KiB), and
    its values per statistic and m from the CSV."""
    cmd = [tg8a, "analyze", path, "--rate", "%g" % RATE_HZ, "--format", "i16le", "--stat",
           ",".join(stats), "--m", "octave", "--csv", "--tmpdir", tmpdir]
    rss_path = path + ".rss"
    gnu = os.path.exists(GNU_TIME)
    if gnu:
        cmd = [GNU_TIME, "-f", "%M %U %S", "-o", rss_path] + cmd
    out_path = path + ".csv"
    with open(out_path, "wb") as out:
        t0 = time.perf_counter()
        p = subprocess.run(cmd, stdout=out, stderr=subprocess.PIPE, stdin=subprocess.DEVNULL,
                           check=False)
        dt = time.perf_counter() - t0
    if p.returncode != 0:
        return {"error": "exit %d: %s" % (p.returncode, p.stderr.decode(errors="replace")[-300:])}
    rss = cpu = None
    if gnu:
        with open(rss_path, encoding="ascii") as f:
            fields = f.read().split()[-3:]
        rss = int(fields[0])
        cpu = float(fields[1]) + float(fields[2])
    rows = {}
    with open(out_path, encoding="utf-8") as f:
        for row in f.read().splitlines()[1:]:
            c = row.split(",")
            if len(c) >= 4 and c[3]:
                rows.setdefault(c[0], {})[int(c[1])] = float(c[3])
    return {"seconds": dt, "cpu_seconds": cpu, "peak_rss_kib": rss, "rows": rows}


def best_analyze(tg8a, path, tmpdir, stats, repeats):
    """Best of repeats runs (least CPU time, or wall time without GNU time)."""
    best = None
    for _ in range(repeats):
        r = run_analyze(tg8a, path, tmpdir, stats)
        if "error" in r:
            return r
        key = r["cpu_seconds"] if r["cpu_seconds"] is not None else r["seconds"]
        if best is None or key < best["_key"]:
            best = dict(r, _key=key)
        best["wall_best"] = min(best.get("wall_best", r["seconds"]), r["seconds"])
    best.pop("_key")
    return best


def numpy_rows(path, n, want, repeats):
    """The rows want (statistic -> list of m) in NumPy float64, vectorised, the record in RAM:
    values per statistic and m, and the thread CPU time, best of repeats."""
    import numpy as np
    y = np.fromfile(path, dtype="<i2", count=n).astype(np.float64)
    tau0 = 1.0 / RATE_HZ
    best = None
    vals = {}
    for _ in range(repeats):
        t0 = time.thread_time()
        vals = {}
        x = np.concatenate(([0.0], np.cumsum(y)))
        L = n
        xs = None
        if "totdev" in want:
            # the phase reflected about both ends (NIST SP 1065): x*[-j], x, x*[L+j]
            xs = np.concatenate((2.0 * x[0] - x[L - 1:0:-1], x, 2.0 * x[L] - x[L - 1:0:-1]))
        for st, ms in want.items():
            out = {}
            for m in ms:
                if st in ("adev", "oadev", "mdev", "tdev"):
                    d = x[2 * m:] - 2.0 * x[m:-m] + x[:-2 * m]
                    if st == "adev":
                        d = d[::m]
                    if st in ("adev", "oadev"):
                        var = float(np.dot(d, d)) / (2.0 * m * m * d.size)
                    else:
                        c = np.concatenate(([0.0], np.cumsum(d)))
                        s = c[m:] - c[:-m]
                        var = float(np.dot(s, s)) / (2.0 * m ** 4 * s.size)
                        if st == "tdev":
                            tau = m * tau0
                            var *= tau * tau / 3.0
                elif st in ("hdev", "ohdev"):
                    h = x[3 * m:] - 3.0 * x[2 * m:-m] + 3.0 * x[m:-2 * m] - x[:-3 * m]
                    if st == "hdev":
                        h = h[::m]
                    var = float(np.dot(h, h)) / (6.0 * m * m * h.size)
                else:  # totdev: terms i = 1 .. L-1, x[i] at xs[L - 1 + i]
                    d = (xs[L - m:2 * L - 1 - m] - 2.0 * xs[L:2 * L - 1] +
                         xs[L + m:2 * L - 1 + m])
                    var = float(np.dot(d, d)) / (2.0 * m * m * (L - 1))
                out[m] = var ** 0.5
            vals[st] = out
        dt = time.thread_time() - t0
        best = dt if best is None else min(best, dt)
    return {"cpu_seconds": best, "rows": vals}


def max_rel_rows(a, b):
    """Largest relative difference over the rows both have."""
    worst = 0.0
    for st, ms in b.items():
        for m, v in ms.items():
            if st in a and m in a[st] and v > 0:
                worst = max(worst, abs(a[st][m] - v) / v)
    return worst


def en(n):
    """1e7 for 10000000; other counts as they are."""
    n = int(n)  # the library rows carry the count as a float
    k = len(str(n)) - 1
    return "1e%d" % k if n == 10 ** k else str(n)


def markdown(res):
    """The README's benchmark table from a bench.json (bench.py --markdown build/bench.json)."""
    h = res["host"]
    out = ["Measured %s with `make bench` on %s (%s), %d CPUs, Python %s; the machine "
           "may be shared with other builds, so times are CPU times (tg8a: user + sys of all its "
           "threads; NumPy and the library: thread CPU time), best of the runs "
           "(`build/bench.json`)." % (h["date"], h["cpu_model"], h["machine"], h["cpus"],
                                     h["python"]), "",
           "| what | samples | CPU time | rate | peak RSS | NumPy float64, same rows | tool vs NumPy | agreement |",
           "|---|---|---|---|---|---|---|---|"]
    for v in res["library"]:
        out.append("| library `tg8a_oct_add_block`, P = %d (host -O2) | %s | %.3f s | %s | | | | |"
                   % (v["phases"], en(v["samples"]), v["add_block_s"], msps(v["add_block_sps"])))
    for v in res.get("engine", []):
        if "error" in v:
            continue
        for key, label in (("oadev", "oadev"), ("all7", "all seven")):
            out.append("| engine alone, %s at %d octaves, %d thread%s | %s | %.3f s | %.2f ns per term | | | | |"
                       % (label, v["octaves"], v["threads"], "" if v["threads"] == 1 else "s",
                          en(int(v["samples"])), v[key + "_cpu_s"], v[key + "_ns_term"]))
        out.append("| engine alone, noise identification, %d thread%s | %s | %.3f s | %.1f ns per sample | | | | |"
                   % (v["threads"], "" if v["threads"] == 1 else "s", en(int(v["samples"])),
                      v["nid_cpu_s"], v["nid_ns_sample"]))
    if not isinstance(res["analyze"], str):
        for r in res["analyze"]:
            if "error" in r:
                continue
            name = ("`tg8a analyze --stat oadev`" if r["stats"] == ["oadev"] else
                    "`tg8a analyze`, all seven statistics")
            cpu = r["cpu_seconds"] if r["cpu_seconds"] is not None else r["seconds"]
            rss = ("%.1f MiB" % (r["peak_rss_kib"] / 1024.0)) if r["peak_rss_kib"] else ""
            npv = r.get("numpy", {})
            if "cpu_seconds" in npv:
                nps = "%.2f s" % npv["cpu_seconds"]
                ratio = "%.2fx" % npv["ratio"]
                agr = "%.1e" % npv["max_rel_diff"]
            else:
                nps, ratio, agr = "not run (about 10 GB)", "", ""
            out.append("| %s, octaves, with intervals (wall %.2f s) | %s | %.2f s | %s | %s | %s | %s | %s |"
                       % (name, r.get("wall_best", r["seconds"]), en(r["samples"]), cpu,
                          msps(r["sps"]), rss, nps, ratio, agr))
    np_ = res.get("numpy", {})
    for key, label in (("allan_ref_oavar", "ref/allan_ref.py exact oadev, octaves"),
                       ("numpy_float64_oavar", "NumPy float64 oadev, octaves")):
        v = np_.get(key)
        if isinstance(v, dict) and "seconds" in v:
            out.append("| %s | %s | %.2f s | %s | | | | |" % (label, en(v["samples"]), v["seconds"],
                                                               msps(v["sps"])))
    return "\n".join(out)


def main(argv):
    if len(argv) == 2 and argv[0] == "--markdown":
        with open(argv[1], encoding="utf-8") as f:
            print(markdown(json.load(f)))
        return 0
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default="build")
    ap.add_argument("--phases", default="1 4 16")
    ap.add_argument("--json", default="build/bench.json")
    ap.add_argument("--samples", type=int, default=10 ** 7)
    ap.add_argument("--ref-samples", type=int, default=10 ** 7,
                    help="samples for ref/allan_ref.py, the first of the 1e7 record (exact "
                    "Python sums: minutes; 0 skips it)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--repeats-long", type=int, default=2,
                    help="runs of each 1e8 job (best of them)")
    ap.add_argument("--long-only", type=int, default=0, metavar="N",
                    help="only tg8a analyze on N samples, once per job, no NumPy (make "
                    "bench-long: N = 1e9, the spool takes 4 GB of --tmpdir)")
    ap.add_argument("--numpy-long-all", action="store_true",
                    help="also all seven statistics in NumPy at 1e8 samples (about 10 GB)")
    ap.add_argument("--gyro", default=os.environ.get("TG8A_BENCH_GYRO", GYRO_DEFAULT),
                    help="local i16le 3-axis gyro record to benchmark on too, if it exists")
    a = ap.parse_args(argv)
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    bdir = os.path.join(a.build, "bench")
    os.makedirs(bdir, exist_ok=True)
    phases = [int(p) for p in a.phases.split()]
    res = {"host": host_info(), "library": [], "gyro": [], "numpy": {}, "analyze": [],
           "engine": []}
    if a.long_only > 0:
        phases = []
        a.gyro = None
        a.ref_samples = 0

    # one 1e7-sample record for the library, numpy and analyze; a 1e8 one for analyze
    white = os.path.join(bdir, "white-%d.i16" % a.samples)
    write_white(white, a.samples, 1)
    for p in phases:
        v = run_bench(os.path.join(bdir, "bench-p%d" % p), white, 1, 0, a.repeats)
        v["data"] = "white"
        res["library"].append(v)
    if a.gyro and os.path.exists(a.gyro):
        for p in phases:
            v = run_bench(os.path.join(bdir, "bench-p%d" % p), a.gyro, 3, 0, a.repeats)
            v["data"] = "gyro X, local file"
            res["gyro"].append(v)
    if a.long_only == 0:
        for threads in (1, 2):
            v = run_engine(os.path.join(bdir, "engine-bench"), a.samples, a.repeats, threads)
            v["threads"] = threads
            res["engine"].append(v)
    # the references run on the record analyze reads (white + random walk)
    wrw = os.path.join(bdir, "wrw-%d.i16" % a.samples)
    try:
        if a.long_only > 0:
            raise ImportError("not run with --long-only")
        write_wrw(wrw, a.samples, 11)
        res["numpy"]["numpy_float64_oavar"] = numpy_float(wrw, a.samples)
        if a.ref_samples > 0:
            res["numpy"]["allan_ref_oavar"] = numpy_ref(root, wrw, min(a.ref_samples,
                                                                       a.samples))
    except ImportError as e:
        res["numpy"] = {"error": "numpy not available: %s" % e}

    tg8a = os.path.join(a.build, "host", "tg8a")
    if analyze_available(tg8a):
        jobs = ((a.samples, 11, a.repeats), (10 * a.samples, 13, a.repeats_long))
        if a.long_only > 0:
            jobs = ((a.long_only, 17, 1),)
        for n, seed, reps in jobs:
            path = os.path.join(bdir, "wrw-%d.i16" % n)
            write_wrw(path, n, seed)
            for stats in (["oadev"], ALL7):
                r = best_analyze(tg8a, path, bdir, stats, reps)
                r["samples"] = n
                r["stats"] = stats
                if "error" not in r:
                    t = r["cpu_seconds"] if r["cpu_seconds"] is not None else r["seconds"]
                    r["sps"] = n / t
                    if n == a.samples and "error" not in res["numpy"]:
                        for key, v in res["numpy"].items():
                            if v["samples"] == n and stats == ["oadev"]:
                                r["max_rel_diff_" + key] = max_rel_diff(r["rows"]["oadev"],
                                                                        v["oavar"])
                    if a.long_only == 0 and (len(stats) == 1 or n == a.samples or
                                             a.numpy_long_all):
                        try:
                            want = {st: sorted(r["rows"].get(st, {})) for st in stats}
                            r["numpy"] = numpy_rows(path, n, want, reps)
                            r["numpy"]["max_rel_diff"] = max_rel_rows(r["rows"],
                                                                      r["numpy"]["rows"])
                            r["numpy"]["ratio"] = r["numpy"]["cpu_seconds"] / t
                            for key in ("max_rel_diff_allan_ref_oavar",
                                        "max_rel_diff_numpy_float64_oavar"):
                                if key in r:
                                    r["numpy"][key] = r[key]
                        except (ImportError, MemoryError) as e:
                            r["numpy"] = {"error": str(e)}
                res["analyze"].append(r)
    else:
        res["analyze"] = "not available (build/host/tg8a analyze --help failed)"

    with open(a.json, "w", encoding="utf-8") as f:
        json.dump(res, f, indent=1)
        f.write("\n")
    print(table(res, a))
    return 0


def msps(v):
    return "%.1f M/s" % (v / 1e6) if v >= 1e6 else "%.0f k/s" % (v / 1e3)


def table(res, a):
    h = res["host"]
    lines = ["tg8a bench, %s on %s (%s, %d CPUs, Python %s); best of %d runs; 'gyro X' is the "
             "ADIS16405 record, read in place if present, never copied"
             % (h["date"], h["cpu_model"], h["machine"], h["cpus"], h["python"], a.repeats), ""]
    head = "%-46s %9s %12s %12s %12s %8s %8s" % ("library (host -O2)", "samples", "sum loop",
                                                  "add_block", "add", "block/sum", "add/sum")
    lines += [head, "-" * len(head)]
    for v in res["library"] + res["gyro"]:
        name = "octave P=%d, %s" % (v["phases"], v["data"])
        if len(name) > 46:
            name = name[:43] + "..."
        lines.append("%-46s %9d %12s %12s %12s %8.3f %8.3f" % (
            name, v["samples"], msps(v["sum_sps"]), msps(v["add_block_sps"]),
            msps(v["add_sps"]), v["ratio_block"], v["ratio_add"]))
    if res.get("engine"):
        lines += ["", "engine alone (engine-bench: int16 white + random walk in the spool, every "
                  "octave; CPU time of all threads, best of the runs)", ""]
        head = "%-30s %9s %8s %9s %9s %12s" % ("job", "samples", "threads", "CPU s", "wall s",
                                              "ns per term")
        lines += [head, "-" * len(head)]
        for v in res["engine"]:
            if "error" in v:
                lines.append("engine-bench: " + v["error"])
                continue
            for key, label, unit in (("oadev", "oadev", "ns_term"),
                                     ("all7", "all seven", "ns_term"),
                                     ("nid", "noise identification", "ns_sample")):
                lines.append("%-30s %9d %8d %9.3f %9.3f %12s" % (
                    label, v["samples"], v["threads"], v[key + "_cpu_s"], v[key + "_wall_s"],
                    "%.3f%s" % (v[key + "_" + unit], "" if unit == "ns_term" else " /sample")))
    lines += ["", "%-46s %9s %12s %12s  %s" % ("reference / tool (oadev, octaves)", "samples",
                                              "seconds", "samples/s", "notes"), "-" * 100]
    np_ = res["numpy"]
    if "error" in np_:
        lines.append("numpy: " + np_["error"])
    else:
        for key, label in (("allan_ref_oavar", "ref/allan_ref.py exact sums, wrw (CPU s)"),
                           ("numpy_float64_oavar", "numpy float64 vectorised, wrw (CPU s)")):
            v = np_.get(key)
            if v is not None:
                lines.append("%-46s %9d %12.2f %12s" % (label, v["samples"], v["seconds"],
                                                        msps(v["sps"])))
    if isinstance(res["analyze"], str):
        lines.append("%-46s %9s %12s" % ("tg8a analyze", "", res["analyze"]))
        return "\n".join(lines)
    lines += ["", "tg8a analyze --m octave --csv (values with confidence intervals), white + random-walk "
              "int16 counts; CPU = user + sys of all threads, best of the runs; NumPy float64 on "
              "the same rows, thread CPU time", ""]
    head = "%-22s %9s %9s %9s %12s %10s %10s %8s %10s" % (
        "job", "samples", "CPU s", "wall s", "rate (CPU)", "peak RSS", "NumPy s", "NumPy/x",
        "agreement")
    lines += [head, "-" * len(head)]
    figures = []
    for r in res["analyze"]:
        name = "oadev" if r.get("stats") == ["oadev"] else "all seven"
        if "error" in r:
            lines.append("%-22s %9d failed: %s" % (name, r["samples"], r["error"]))
            continue
        cpu = r["cpu_seconds"] if r["cpu_seconds"] is not None else r["seconds"]
        rss = ("%.1f MiB" % (r["peak_rss_kib"] / 1024.0)) if r["peak_rss_kib"] else "?"
        npv = r.get("numpy", {})
        if "cpu_seconds" in npv:
            nps, ratio, agr = ("%.2f" % npv["cpu_seconds"], "%.2f" % npv["ratio"],
                               "%.1e" % npv["max_rel_diff"])
        else:
            nps, ratio, agr = npv.get("error", "not run")[:10], "", ""
        lines.append("%-22s %9d %9.2f %9.2f %12s %10s %10s %8s %10s" % (
            name, r["samples"], cpu, r.get("wall_best", r["seconds"]), msps(r["sps"]), rss,
            nps, ratio, agr))
        n = r["samples"]
        if name == "oadev":
            figures.append(("oadev, %.0e: >= 100 M samples/s" % n, r["sps"] >= 100e6,
                            msps(r["sps"])))
            if "ratio" in npv:
                figures.append(("oadev, %.0e: >= 20x NumPy float64" % n, npv["ratio"] >= 20,
                                "%.2fx" % npv["ratio"]))
        else:
            figures.append(("all seven with intervals, %.0e: >= 20 M samples/s" % n,
                            r["sps"] >= 20e6, msps(r["sps"])))
        if r["peak_rss_kib"]:
            figures.append(("peak RSS <= 20 MB, %s %.0e" % (name, n),
                            r["peak_rss_kib"] * 1024 <= 20e6, rss))
    for v in res["library"]:
        if v["phases"] == 1:
            figures.append(("library add_block, P = 1: >= 150 M samples/s",
                            v["add_block_sps"] >= 150e6, msps(v["add_block_sps"])))
    for r in res["analyze"]:
        for key, label in (("max_rel_diff_allan_ref_oavar", "the exact reference"),
                           ("max_rel_diff_numpy_float64_oavar", "the NumPy float64 oavar")):
            if key in r:
                lines.append("oadev %.0e agrees with %s to %.1e (relative, worst octave)"
                             % (r["samples"], label, r[key]))
    lines += ["", "issue 11 figures (CPU time; the ratio is NumPy's CPU time over the tool's):"]
    for what, ok, val in figures:
        lines.append("  %-58s %-10s %s" % (what, val, "met" if ok else "NOT met"))
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
