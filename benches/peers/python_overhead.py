"""Python vs CLI overhead for the 10 s step: run from the repository root after
`cargo build --release` and `pip install .` (see BENCHMARKS.md)."""
import statistics, subprocess, time, timeit
import quadctl
py = statistics.median(t / 5 for t in timeit.repeat(lambda: quadctl.simulate("step"), number=5, repeat=15))
cli = []
for _ in range(15):
    t0 = time.perf_counter()
    subprocess.run(["target/release/quadctl", "simulate", "--scenario", "step"], check=True, capture_output=True)
    cli.append(time.perf_counter() - t0)
print(f"python quadctl.simulate('step') median {py*1e3:.2f} ms; CLI process 'quadctl simulate --scenario step' median {statistics.median(cli)*1e3:.2f} ms")
