#!/usr/bin/python3
"""The benchmark study of issue 6: runs fctlab_bench, derives per kernel the bytes moved per
item, the achieved fraction of the BM_Stream bandwidth at the same N and the cost per point per
step from N = 1e3 to 1e7, checks the issue's targets, and writes studies/bench/RESULTS.md and
studies/bench/figures/scaling.png.

    /usr/bin/python3 studies/bench/run_bench_study.py --bench build/fctlab_bench
    /usr/bin/python3 studies/bench/run_bench_study.py --bench build/fctlab_bench --quick

Timings: every benchmark is repeated (--repetitions, default 5) and the MINIMUM real time per
iteration over the repetitions is used (the least disturbed run: the machine may be shared),
with the median beside it. The bytes a kernel must move per item are stated in
studies/bench/bench.cpp (counter bytes_per_item) from the arrays it reads and writes.
Hand-written notes (why a target is or is not met) are kept in studies/bench/notes.md and
copied into RESULTS.md verbatim.

Uses /usr/bin/python3 (Debian's, with matplotlib); needs nothing else.
"""
import argparse
import datetime
import json
import os
import platform
import re
import statistics
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))

# Issue 6 targets.
FCT_STREAM_FACTOR = 2.0      # FCT step within 2x the streaming time of its arrays
SPH_OVER_FD = 3.0            # SPH rhs within 3x the FD rhs per point
ARKODE_OVER_BUILTIN = 1.15   # ARKODE step within 15 % of the built-in step at N = 1e5
SCALING_FLATNESS = 2.0       # cost per point per step 1e3 .. 1e7: max / min below this ("flat")


TIME_UNIT_NS = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}  # Google Benchmark's time_unit


def run(bench, args, out_json):
    cmd = [bench, "--benchmark_format=json", "--benchmark_out_format=json",
           f"--benchmark_out={out_json}"] + args
    print("running:", " ".join(cmd), flush=True)
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    with open(out_json) as f:
        return json.load(f)


# The two targets that are ratios of two benchmarks, measured again in alternation (see
# paired()): on a shared machine whose speed moves between phases (up to 2x on the Zen 1 of
# 2026-12-17), the main run's back-to-back repetitions of one benchmark and then the other
# can land in different phases, and their ratio with them.
PAIRS = {"sph_over_fd": ("BM_FdRhs", "BM_SphRhs"),
         "arkode_over_builtin": ("BM_StepBuiltinSsprk3", "BM_StepSundialsSsprk3")}
PAIR_SIZES = (1000, 10000, 100000, 1000000)
# The ARKODE target's pair again, interleaved in one process (bench.cpp, BM_StepPairSsprk3):
# blocks of steps of the two, adjacent blocks compared; the verdict where a run has it.
INTERLEAVED = "BM_StepPairSsprk3"


INTERLEAVED_RUNS = 3  # before the main run, after it, after the alternating rounds


def interleaved_by_n(doc):
    """{N: [counters of BM_StepPairSsprk3/N, one per interleaved run]} (empty without it)."""
    out = {}
    for b in doc.get("interleaved") or []:
        m = re.match(rf"{INTERLEAVED}/(\d+)", b.get("run_name", b["name"]))
        if m:
            out.setdefault(int(m.group(1)), []).append(b)
    return out


def paired(bench, rounds, min_time):
    """{pair: {N: {benchmark: [ns per iteration, one per round]}}}: each round runs the two
    benchmarks of a pair at one N in separate processes, one right after the other, the
    first of them alternating between rounds."""
    out = {}
    for pair, (a, b) in PAIRS.items():
        print(f"paired: {a} / {b}, {rounds} alternating rounds per N", flush=True)
        for n in PAIR_SIZES:
            times = {a: [], b: []}
            for r in range(rounds):
                for k in ((a, b) if r % 2 == 0 else (b, a)):
                    res = subprocess.run([bench, f"--benchmark_filter=^{k}/{n}$",
                                          f"--benchmark_min_time={min_time}",
                                          "--benchmark_format=json"],
                                         capture_output=True, text=True, check=True)
                    for x in json.loads(res.stdout)["benchmarks"]:
                        if x.get("run_type") == "iteration":
                            times[k].append(x["real_time"] * TIME_UNIT_NS[x["time_unit"]])
            out.setdefault(pair, {})[str(n)] = times
    return out


def collect(doc):
    """{(kernel, N): {"min": ns/iter, "median": ns/iter, "counters": {...}}} from iteration runs."""
    runs = {}
    for b in doc["benchmarks"]:
        if b.get("run_type") != "iteration":
            continue
        name = b.get("run_name", b["name"])
        m = re.match(r"(BM_\w+)/(\d+)", name)
        if not m:
            continue
        key = (m.group(1), int(m.group(2)))
        t = b["real_time"] * TIME_UNIT_NS[b["time_unit"]]
        r = runs.setdefault(key, {"times": [], "counters": {}})
        r["times"].append(t)
        for c in ("bytes_per_item", "copy_bytes_per_item", "bytes_per_point", "pairs_per_item"):
            if c in b:
                r["counters"][c] = b[c]
    for r in runs.values():
        r["min"] = min(r["times"])
        r["median"] = statistics.median(r["times"])
    return runs


def machine(context):
    info = {}
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True).stdout
        for line in out.splitlines():
            k, _, v = line.partition(":")
            info[k.strip()] = v.strip()
    except OSError:
        pass
    caches = {}
    try:
        out = subprocess.run(["getconf", "-a"], capture_output=True, text=True).stdout
        for line in out.splitlines():
            parts = line.split()
            if len(parts) == 2 and parts[0].endswith("CACHE_SIZE"):
                caches[parts[0]] = int(parts[1])
    except (OSError, ValueError):
        pass
    mem = ""
    try:
        with open("/proc/meminfo") as f:
            mem = f.readline().split(":")[1].strip()
    except OSError:
        pass
    cxx = subprocess.run(["c++", "--version"], capture_output=True, text=True).stdout.splitlines()
    return {
        "model": info.get("Model name", platform.processor()),
        "family": info.get("CPU family", "?"),  # with model_number: which core (23/1: Zen 1)
        "model_number": info.get("Model", "?"),
        "avx512": "avx512f" in info.get("Flags", "").split(),
        "cpus": info.get("CPU(s)", str(os.cpu_count())),
        "threads_per_core": info.get("Thread(s) per core", "?"),
        "caches": caches,
        "memory": mem,
        "compiler": cxx[0] if cxx else "?",
        "kernel": platform.release(),
        "date": context.get("date", datetime.datetime.now().isoformat()),
        "mhz": context.get("mhz_per_cpu", "?"),
        "load_avg": context.get("load_avg", []),
        "fct_isa": context.get("fct_kernel_isa", "?"),
        "simd_isa": context.get("simd_isa", "?"),
    }


def kib(n):
    return f"{n // 1024} KiB" if n < 1 << 20 else f"{n / (1 << 20):.0f} MiB"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bench", default=os.path.join(REPO, "build", "fctlab_bench"),
                    help="the fctlab_bench executable (default: <repo>/build/fctlab_bench)")
    ap.add_argument("--repetitions", type=int, default=5)
    ap.add_argument("--min-time", type=float, default=0.2, help="seconds per repetition")
    ap.add_argument("--quick", action="store_true", help="1 repetition, 0.05 s (a smoke run)")
    ap.add_argument("--pair-rounds", type=int, default=6,
                    help="alternating rounds of the ratio targets' benchmark pairs (0: none)")
    ap.add_argument("--out", default=HERE, help="where RESULTS.md and figures/ go")
    ap.add_argument("--json", help="reuse a fctlab_bench JSON file instead of running")
    ap.add_argument("--before", help="a JSON file of an earlier build's run (e.g. the "
                    "bench_last.json of the code before a change): adds a before/after table")
    a = ap.parse_args()
    reps, min_time = (1, 0.05) if a.quick else (a.repetitions, a.min_time)
    os.makedirs(a.out, exist_ok=True)  # before the runs: a missing --out lost a whole run

    with tempfile.TemporaryDirectory() as tmp:
        if a.json:
            with open(a.json) as f:
                doc = json.load(f)
            mem_doc = doc
        else:
            # The interleaved pair at three moments of the study (once in --quick), since
            # even its ratio moves with the phase of the host between runs minutes apart.
            interleaved = []

            def interleave(k):
                inter = run(a.bench, [f"--benchmark_filter={INTERLEAVED}"],
                            os.path.join(tmp, f"interleaved{k}.json"))
                interleaved.extend(b for b in inter["benchmarks"]
                                   if b.get("run_type") == "iteration")

            interleave(0)
            doc = run(a.bench, [f"--benchmark_filter=-BM_Memory|{INTERLEAVED}",
                                f"--benchmark_repetitions={reps}",
                                f"--benchmark_min_time={min_time}"],
                      os.path.join(tmp, "bench.json"))
            mem_doc = run(a.bench, ["--benchmark_filter=BM_Memory"], os.path.join(tmp, "mem.json"))
            if not a.quick:
                interleave(1)
            doc["interleaved"] = interleaved
            # The machine is saved with the numbers, so that tables made again from this file
            # (--json) on another machine still name the one that ran them.
            doc["machine"] = machine(doc["context"])
            rounds = 2 if a.quick else a.pair_rounds
            doc["paired"] = paired(a.bench, rounds, 0.05 if a.quick else 0.1) if rounds else {}
            if not a.quick:
                interleave(2)
            with open(os.path.join(a.out, "bench_last.json"), "w") as f:
                json.dump({"benchmarks": doc["benchmarks"] + mem_doc["benchmarks"],
                           "context": doc["context"], "machine": doc["machine"],
                           "paired": doc["paired"], "interleaved": doc["interleaved"]},
                          f, indent=1)
    runs = collect(doc)
    runs.update(collect(mem_doc))
    mach = doc.get("machine") or machine(doc.get("context", {}))

    def t(kernel, n, which="min"):
        r = runs.get((kernel, n))
        return None if r is None else r[which]

    def per_item(kernel, n, which="min"):
        v = t(kernel, n, which)
        return None if v is None else v / n

    sizes = sorted({n for (k, n) in runs if k == "BM_Stream"})
    lines = []
    w = lines.append
    w("# fctlab performance: benchmark study (issue 6)\n")
    w("Generated by `studies/bench/run_bench_study.py` from `fctlab_bench` (Google Benchmark); "
      "rerun: see the end of this file.\n")
    w("## Machine\n")
    c = mach["caches"]
    w(f"- CPU: {mach['model']} (family {mach.get('family', '?')}, model "
      f"{mach.get('model_number', '?')}, AVX-512 "
      f"{ {True: 'yes', False: 'no'}.get(mach.get('avx512'), '?') }), {mach['cpus']} CPUs ({mach['threads_per_core']} "
      f"thread per core), {mach['mhz']} MHz nominal")
    w(f"- caches (getconf): L1d {kib(c.get('LEVEL1_DCACHE_SIZE', 0))}, "
      f"L2 {kib(c.get('LEVEL2_CACHE_SIZE', 0))}, L3 {kib(c.get('LEVEL3_CACHE_SIZE', 0))} "
      "(as the virtual machine reports them)")
    w(f"- memory: {mach['memory']}; Linux {mach['kernel']}")
    w(f"- compiler: {mach['compiler']}, CMake Release (-O3, x86-64 baseline ISA; the FCT and "
      f"Zalesak chain kernels have AVX2 and AVX-512 variants chosen at run time, this run: "
      f"{mach['fct_isa']}; the loops dispatched by core/simd.hpp: {mach['simd_isa']}, the SPH "
      "operator's own passes at most AVX2)")
    w(f"- date: {mach['date']}; load average at start: "
      f"{', '.join(f'{x:.2f}' for x in mach['load_avg'])}")
    w(f"- timing: {reps} repetitions of >= {min_time} s each, the minimum per iteration "
      "(median in brackets where shown)\n")

    # --- bandwidth reference
    w("## Bandwidth reference (BM_Stream: b = s a, 16 bytes per item)\n")
    w("| N | ns per item | GB/s |")
    w("|---|---|---|")
    stream_bw = {}
    for n in sizes:
        ns = per_item("BM_Stream", n)
        stream_bw[n] = 16.0 / ns  # bytes per ns = GB/s
        w(f"| {n:.0e} | {ns:.3f} | {stream_bw[n]:.1f} |")
    w("")

    # --- per-kernel bandwidth table
    w("## Kernels: bytes per item, achieved bandwidth, fraction of BM_Stream\n")
    w("Bytes per item are what the kernel must read and write (bench.cpp states them per kernel). "
      "FCT and Zalesak restore their input before every call inside the timed loop (a 16-byte "
      "copy per item): the net time below subtracts the BM_Stream time of the same N, which "
      "moves the same bytes. `x stream` is the net time over the streaming time of the "
      "kernel's own bytes at the BM_Stream bandwidth of that N (1 = at the bandwidth limit).\n")
    w("| kernel | bytes/item | N | ns/item (median) | net ns/item | GB/s | fraction of stream | x stream |")
    w("|---|---|---|---|---|---|---|---|")
    kernels = ["BM_FctStep", "BM_FctStepWidened", "BM_FctStepZalesak", "BM_ZalesakStep", "BM_FdRhs",
               "BM_SphRhs"]
    fct_ratio = {}
    for k in kernels:
        for n in sizes:
            r = runs.get((k, n))
            if not r:
                continue
            b = r["counters"].get("bytes_per_item")
            ns = r["min"] / n
            med = r["median"] / n
            net = ns - (per_item("BM_Stream", n) if r["counters"].get("copy_bytes_per_item") else 0.0)
            gbs = b / net if b else float("nan")
            frac = gbs / stream_bw[n]
            x = net / (b / stream_bw[n])
            if k in ("BM_FctStep", "BM_FctStepWidened", "BM_FctStepZalesak", "BM_ZalesakStep"):
                fct_ratio[(k, n)] = x
            w(f"| {k[3:]} | {b:.0f} | {n:.0e} | {ns:.3f} ({med:.3f}) | {net:.3f} | {gbs:.1f} | "
              f"{frac:.2f} | {x:.1f} |")
    w("")

    # --- the division floor of Zalesak's limiter
    dv = per_item("BM_Divide", 1000)
    if dv is not None:
        w("## Zalesak's limiter: the floor its two divisions set\n")
        w("R+ = min(1, Q+/P+) and R- = min(1, Q-/P-) take two divisions per entry, which no exact "
          "rewrite removes. BM_Divide times b = a / c in vectors of the FCT kernels' width "
          f"({mach['fct_isa']}); at N = 1e3 its arrays sit in L1 and the division unit is its "
          f"limit: {dv:.3f} ns per division in this run (larger N add its own memory traffic: "
          + ", ".join(f"{per_item('BM_Divide', n):.3f} at {n:.0e}" for n in sizes
                      if n != 1000 and per_item("BM_Divide", n) is not None) + "). "
          "Twice the 1e3 figure is a floor under both Zalesak kernels at every N; `floor x "
          "stream` sets it against the streaming time of the kernel's bytes, as in the table "
          "above: the 2x target is out of reach wherever it exceeds 2.\n")
        w("| kernel | bytes/item | N | floor ns/item | floor x stream | measured x stream |")
        w("|---|---|---|---|---|---|")
        for k, b in (("BM_FctStepZalesak", 24), ("BM_ZalesakStep", 32)):
            for n in sizes:
                meas = fct_ratio.get((k, n))
                w(f"| {k[3:]} | {b} | {n:.0e} | {2 * dv:.3f} | "
                  f"{2 * dv / (b / stream_bw[n]):.1f} | "
                  f"{'-' if meas is None else f'{meas:.1f}'} |")
        w("")

    # --- before / after
    if a.before:
        with open(a.before) as f:
            old = collect(json.load(f))
        w("## Before / after\n")
        w(f"`before`: {os.path.basename(a.before)} (an earlier build, same benchmarks); ns per item, "
          "minimum over the repetitions.\n")
        w("| benchmark | N | before | after | speed-up |")
        w("|---|---|---|---|---|")
        for k in ["BM_FctStep", "BM_FctStepWidened", "BM_FctStepZalesak", "BM_ZalesakStep",
                  "BM_FdRhs", "BM_SphRhs",
                  "BM_StepBuiltinSsprk3", "BM_StepSundialsSsprk3", "BM_StepFd", "BM_StepSph"]:
            for n in sorted({n for (kk, n) in runs if kk == k}):
                if (k, n) in old and n in (1000, 100000, 1000000, 10000000):
                    b, af = old[(k, n)]["min"] / n, runs[(k, n)]["min"] / n
                    w(f"| {k[3:]} | {n:.0e} | {b:.2f} | {af:.2f} | {b / af:.2f}x |")
        w("")

    # --- SUNDIALS vector operations
    w("## SUNDIALS serial vector operations: packaged library vs compiled replacement\n")
    w("The ERK adapter installs `sundials::use_fast_serial_ops` (core/nvector_span.hpp) over "
      "the packaged SUNDIALS 6.4.1 serial operations (fused operations enabled in both).\n")
    w("| operation | bytes/item | N | packaged ns/item | replacement ns/item | speed-up |")
    w("|---|---|---|---|---|---|")
    for op in ("LinearCombination", "WrmsNorm"):
        for n in sorted({n for (k, n) in runs if k == f"BM_NV{op}Packaged"}):
            pk, fa = per_item(f"BM_NV{op}Packaged", n), per_item(f"BM_NV{op}Fast", n)
            b = runs[(f"BM_NV{op}Packaged", n)]["counters"].get("bytes_per_item", 0)
            if pk and fa:
                w(f"| N_V{op} ({'4 terms' if op == 'LinearCombination' else 'x, w'}) | {b:.0f} | "
                  f"{n:.0e} | {pk:.3f} | {fa:.3f} | {pk / fa:.1f}x |")
    w("")

    # --- scaling
    w("## Cost per point per step, N = 1e3 .. 1e7 (O(N) check)\n")
    w("BM_StepFd / BM_StepSph: one full leapfrog + widened-FCT step of the bar through the "
      "integrator (SPH: both right-hand-side halves with the neighbour list's validity check, "
      "ghosts, FCT). BM_SphNeighbourBuild: a full rebuild of the neighbour list. ns per point "
      "per step (minimum over the repetitions).\n")
    scal = ["BM_StepFd", "BM_StepSph", "BM_SphNeighbourBuild", "BM_FdRhs", "BM_SphRhs"]
    all_n = sorted({n for (k, n) in runs if k in scal})
    w("| N | " + " | ".join(k[3:] for k in scal) + " |")
    w("|---|" + "---|" * len(scal))
    for n in all_n:
        cells = []
        for k in scal:
            v = per_item(k, n)
            cells.append("-" if v is None else f"{v:.2f}")
        w(f"| {n:.0e} | " + " | ".join(cells) + " |")
    flat = {}
    for k in ("BM_StepFd", "BM_StepSph", "BM_SphNeighbourBuild"):
        vals = [per_item(k, n) for n in all_n if per_item(k, n) is not None]
        if vals:
            flat[k] = max(vals) / min(vals)
    w("")
    w("max/min over N: " + ", ".join(f"{k[3:]} {v:.2f}" for k, v in flat.items()) + "\n")

    # --- memory
    w("## Memory per point (heap bytes of construction + init + one step, N = 1e6)\n")
    w("| discretisation | bytes per point | doubles per point |")
    w("|---|---|---|")
    for k, label in (("BM_MemoryFd", "fd (per cell)"), ("BM_MemorySph", "sph (per particle)"),
                     ("BM_MemoryFv", "fv (per cell)")):
        for (kk, n), r in sorted(runs.items()):
            if kk == k and "bytes_per_point" in r["counters"]:
                bpp = r["counters"]["bytes_per_point"]
                w(f"| {label}, N = {n:.0e} | {bpp:.0f} | {bpp / 8:.1f} |")
    w("")

    # --- targets
    w("## Targets of issue 6\n")
    if doc.get("paired"):
        rounds = max(len(v) for p in doc["paired"].values() for d in p.values()
                     for v in d.values())
        w("The two ratio targets are judged on their benchmark pairs measured again after the "
          f"main run in {rounds} alternating rounds per N (each benchmark in its own process, "
          "the first of the pair alternating; the minimum of each), since the "
          "main run's repetitions of two benchmarks can fall in different phases of the "
          "shared machine. Where the run has it, the ARKODE target is judged on "
          f"`{INTERLEAVED}` instead: the two steps in one process, in alternating blocks of "
          "about 25 ms (one untimed step opening each), the ratio of each pair of adjacent "
          "blocks, its median and quartiles over the pairs; run up to "
          f"{INTERLEAVED_RUNS} times (before the main run, after it, after the alternating "
          "rounds), judged on the median of the runs' medians.\n")
    w("| target | measured | met |")
    w("|---|---|---|")
    for k in ("BM_FctStep", "BM_FctStepWidened", "BM_FctStepZalesak", "BM_ZalesakStep"):
        xs = [fct_ratio[(k, n)] for n in sizes if (k, n) in fct_ratio]
        worst = max(xs) if xs else float("nan")
        best = min(xs) if xs else float("nan")
        ns_k = [n for n in sizes if (k, n) in fct_ratio]
        span = f"over N = {ns_k[0]:.0e} .. {ns_k[-1]:.0e}" if ns_k else ""
        largest = (f"; {fct_ratio[(k, ns_k[-1])]:.1f}x at N = {ns_k[-1]:.0e}, arrays beyond the "
                   "caches" if ns_k and ns_k[-1] >= 10000000 else "")
        w(f"| {k[3:]} within {FCT_STREAM_FACTOR:g}x the streaming time of its arrays | "
          f"{best:.1f}x .. {worst:.1f}x {span}{largest} | "
          f"{'yes' if worst <= FCT_STREAM_FACTOR else 'no'} |")
    # The ratio targets: from the alternating rounds (paired) where the run has them, the
    # verdict on them; the main run's ratio beside it.
    pr = doc.get("paired") or {}

    def pair_min(pair, kernel, n):
        v = pr.get(pair, {}).get(str(n), {}).get(kernel)
        return min(v) if v else None

    ratios = [per_item("BM_SphRhs", n) / per_item("BM_FdRhs", n) for n in sizes
              if per_item("BM_SphRhs", n) and per_item("BM_FdRhs", n)]
    pratios = [pair_min("sph_over_fd", "BM_SphRhs", n) / pair_min("sph_over_fd", "BM_FdRhs", n)
               for n in PAIR_SIZES if pair_min("sph_over_fd", "BM_FdRhs", n)]
    judged = pratios or ratios
    w(f"| SPH rhs within {SPH_OVER_FD:g}x the FD rhs per point (h = 1.2 dx) | "
      + (f"{min(pratios):.1f}x .. {max(pratios):.1f}x in alternating rounds; main run "
         if pratios else "")
      + f"{min(ratios):.1f}x .. {max(ratios):.1f}x | "
      f"{'yes' if max(judged) <= SPH_OVER_FD else 'no'} |")
    inter = interleaved_by_n(doc)
    for n in sizes:
        b, s = t("BM_StepBuiltinSsprk3", n), t("BM_StepSundialsSsprk3", n)
        if b and s:
            pb = pair_min("arkode_over_builtin", "BM_StepBuiltinSsprk3", n)
            ps = pair_min("arkode_over_builtin", "BM_StepSundialsSsprk3", n)
            ivs = inter.get(n, [])
            med = statistics.median(x["ratio_median"] for x in ivs) if ivs else None
            ratio = med if ivs else ps / pb if pb and ps else s / b
            mark = " (the target's N)" if n == 100000 else ""
            ok = ("yes" if ratio <= ARKODE_OVER_BUILTIN else "no") if n == 100000 else ""

            def one(iv):
                return (f"{(iv['ratio_median'] - 1) * 100:+.0f} % (quartiles "
                        f"{(iv['ratio_q25'] - 1) * 100:+.0f} to {(iv['ratio_q75'] - 1) * 100:+.0f}; "
                        f"{iv['sundials_ns_per_point']:.2f} vs {iv['builtin_ns_per_point']:.2f} "
                        "ns/point)")

            il = (f"{(med - 1) * 100:+.0f} % interleaved, median of {len(ivs)} runs of "
                  f"{ivs[0]['pairs']:.0f} block pairs: " + ", ".join(one(x) for x in ivs) + "; "
                  if ivs else "")
            alt = (f"{(ps / pb - 1) * 100:+.0f} % in alternating rounds ({ps / n:.2f} vs "
                   f"{pb / n:.2f} ns/point); main run " if pb and ps else "")
            w(f"| ARKODE ssprk3 step within 15 % of built-in, N = {n:.0e}{mark} | "
              f"{il}{alt}{(s / b - 1) * 100:+.0f} % ({s / n:.2f} vs {b / n:.2f} ns/point) | {ok} |")
    for n in sizes:
        b, e = t("BM_StepBuiltinSsprk3", n), t("BM_StepSundialsSsprk3EagerCopies", n)
        if b and e:
            w(f"| (for reference: the ARKODE step with eager copies, N = {n:.0e}) | "
              f"{(e / b - 1) * 100:+.0f} % ({e / n:.2f} ns/point) | |")
    for k, v in flat.items():
        w(f"| {k[3:]} cost per point flat from 1e3 to 1e7 (max/min < {SCALING_FLATNESS:g}) | "
          f"{v:.2f} | {'yes' if v < SCALING_FLATNESS else 'no'} |")
    w("| no allocation inside the time loop | tests/test_no_alloc.cpp (operator new and malloc "
      "counted, fd/sph/fv/ARKODE) | see ctest |")
    w("")

    notes = os.path.join(HERE, "notes.md")
    if os.path.exists(notes):
        with open(notes) as f:
            w(f.read().rstrip() + "\n")

    w("## How to rerun\n")
    w("```sh")
    w("cmake -S . -B build -DCMAKE_BUILD_TYPE=Release && cmake --build build -j 2")
    w("/usr/bin/python3 studies/bench/run_bench_study.py --bench build/fctlab_bench   # 4-9 min")
    w("/usr/bin/python3 studies/bench/run_bench_study.py --bench build/fctlab_bench --quick  # smoke")
    w("# tables again from saved runs, with the before/after table (bench_before.json: the")
    w("# committed code cce18e4 before these changes, built and run the same way, on the")
    w("# AVX-512 machine of 2026-12-16: compare it only with runs of that machine):")
    w("/usr/bin/python3 studies/bench/run_bench_study.py --json studies/bench/bench_last.json \\")
    w("        --before studies/bench/bench_before.json")
    w("build/fctlab_bench --benchmark_filter=FctStep --benchmark_repetitions=5   # one kernel")
    w("ctest --test-dir build -R NoAllocation                                  # allocation test")
    w("```")
    w("The raw numbers of the last run are in `studies/bench/bench_last.json`.")

    with open(os.path.join(a.out, "RESULTS.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("wrote", os.path.join(a.out, "RESULTS.md"))

    # --- plot
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib missing: no plot (use /usr/bin/python3)", file=sys.stderr)
        return
    os.makedirs(os.path.join(a.out, "figures"), exist_ok=True)
    fig, ax = plt.subplots(figsize=(7, 5.5))
    labels = {"BM_StepFd": "FD step (leapfrog + widened FCT)",
              "BM_StepSph": "SPH step (leapfrog + widened FCT, neighbour check)",
              "BM_SphNeighbourBuild": "SPH neighbour list rebuild",
              "BM_FdRhs": "FD right-hand side", "BM_SphRhs": "SPH right-hand side"}
    for k in scal:
        ns = [n for n in all_n if per_item(k, n) is not None]
        if ns:
            ax.plot(ns, [per_item(k, n) for n in ns], "o-", label=labels[k])
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("N (cells or particles)")
    ax.set_ylabel("ns per point per step (or per call)")
    ax.set_title(f"Cost per point: O(N) if flat ({mach['model']}, 1 core)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2)
    fig.tight_layout()
    path = os.path.join(a.out, "figures", "scaling.png")
    fig.savefig(path, dpi=120)
    print("wrote", path)


if __name__ == "__main__":
    main()
