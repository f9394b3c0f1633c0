#!/usr/bin/python3
"""Time per step against the number of spheres, on 1 and 2 threads: the
quick scene's settled bed (pipelines/quick.toml, mu = 0.4, AR 1 and AR 5;
made once with lsc-generate and lsc-fill) tiled 1 ... 1024 times along its
periodic x axis by bench_scale, so every size does the same work per sphere.
Each size runs in its own process, whose peak memory (ru_maxrss) gives the
memory per sphere. Prints a table and writes the figure (log-log time per
step with the linear law through the middle size, and time per sphere-step).

Usage: bench/scale.py [BUILD_DIR] [FIGURE]
  env: COPIES="1 4 16 ...", SHAPES="1 5", MAX_SPHERES=1.3e6 (larger sizes are left out)
A benchmark, not a test: nothing here is asserted."""
import json
import os
import subprocess
import sys

BUILD = sys.argv[1] if len(sys.argv) > 1 else "build"
FIGURE = sys.argv[2] if len(sys.argv) > 2 else "docs/figures/scale.png"
COPIES = [int(c) for c in os.environ.get("COPIES", "1 2 4 8 16 32 64 128 256 512 1024").split()]
SHAPES = [int(a) for a in os.environ.get("SHAPES", "1 5").split()]
MAX_SPHERES = float(os.environ.get("MAX_SPHERES", "1.3e6"))


def bed(ar):
    """The quick cell's filled bed of aspect ratio ar (made once)."""
    data = f"{BUILD}/bench-data"
    os.makedirs(data, exist_ok=True)
    filled = f"{data}/scale_AR{ar}.h5"
    if not os.path.exists(filled):
        particles = f"{data}/scale_particles_AR{ar}.h5"
        subprocess.run([f"{BUILD}/bin/lsc-generate", "--config", "pipelines/quick.toml", "--aspect-ratio", str(ar),
                        "-o", particles], check=True)
        subprocess.run([f"{BUILD}/bin/lsc-fill", "-q", "-i", particles, "-o", filled, "--mu", "0.4"], check=True)
    return filled


def run(filled, copies, threads):
    """One size in its own process: the benchmark's counters and the peak RSS [bytes]."""
    env = dict(os.environ, LSC_BENCH_SCALE_BED=filled)
    p = subprocess.Popen([f"{BUILD}/bin/bench_scale", f"--benchmark_filter=^scale/{copies}/{threads}/",
                          "--benchmark_format=json", "--benchmark_min_time=1"],
                         stdout=subprocess.PIPE, env=env, text=True)
    out = p.stdout.read()
    _, status, usage = os.wait4(p.pid, 0)
    if status != 0:
        sys.exit(f"scale.py: bench_scale failed for {copies} copies, {threads} threads")
    b = json.loads(out)["benchmarks"][0]
    return b, usage.ru_maxrss * 1024


def main():
    rows = []
    print("| AR | copies | spheres | threads | pairs/sphere | ms per step | ns per sphere-step | peak RSS [MB] |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for ar in SHAPES:
        filled = bed(ar)
        per_copy = None
        for copies in COPIES:
            if per_copy and copies * per_copy > MAX_SPHERES:
                break
            for threads in (1, 2):
                b, rss = run(filled, copies, threads)
                n = b["spheres"]
                per_copy = n / copies
                rows.append((ar, copies, n, threads, b["s_per_step"], rss))
                print(f"| {ar} | {copies} | {n:.0f} | {threads} | {b['pairs_per_sphere']:.2f} | "
                      f"{b['s_per_step'] * 1e3:.4g} | {b['s_per_step'] / n * 1e9:.4g} | {rss / 1e6:.1f} |", flush=True)
    for ar in SHAPES:
        one = [r for r in rows if r[0] == ar and r[3] == 1]
        (n0, m0), (n1, m1) = (one[len(one) // 2][2], one[len(one) // 2][5]), (one[-1][2], one[-1][5])
        if n1 > n0:
            print(f"AR {ar}: memory per sphere (peak RSS growth from {n0:.0f} to {n1:.0f} spheres): "
                  f"{(m1 - m0) / (n1 - n0):.0f} bytes")
    plot(rows)


def plot(rows):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(10, 4))
    for ar in SHAPES:
        for threads, style in ((1, "o-"), (2, "s--")):
            r = [x for x in rows if x[0] == ar and x[3] == threads]
            n = [x[2] for x in r]
            t = [x[4] for x in r]
            label = f"AR {ar}, {threads} thread{'s' if threads > 1 else ''}"
            line, = ax.loglog(n, t, style, label=label)
            mid = len(r) // 2
            ax.loglog(n, [t[mid] * x / n[mid] for x in n], ":", color=line.get_color(), lw=0.8)
            bx.semilogx(n, [ti / ni * 1e9 for ti, ni in zip(t, n)], style, label=label)
    ax.set(xlabel="spheres", ylabel="wall time per step [s]", title="time per step (dotted: linear)")
    bx.set(xlabel="spheres", ylabel="ns per sphere-step", title="time per sphere-step")
    bx.set_ylim(bottom=0)
    for a in (ax, bx):
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    fig.tight_layout()
    os.makedirs(os.path.dirname(FIGURE) or ".", exist_ok=True)
    fig.savefig(FIGURE, dpi=120)
    print(f"figure: {FIGURE}")


main()
