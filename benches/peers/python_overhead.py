"""Python vs Rust overhead: the 10 s step and the 4x4 CARE. Run from the repository root after
`cargo build --release` and `pip install .`, in the same session as
`cargo bench --bench sim -- "step scenario"` and `cargo bench --bench care -- "care 4x4"`
(see BENCHMARKS.md)."""
import statistics, subprocess, time, timeit
import numpy as np
import quadctl
py = statistics.median(t / 5 for t in timeit.repeat(lambda: quadctl.simulate("step"), number=5, repeat=15))
cli = []
for _ in range(15):
    t0 = time.perf_counter()
    subprocess.run(["target/release/quadctl", "simulate", "--scenario", "step"], check=True, capture_output=True)
    cli.append(time.perf_counter() - t0)
print(f"python quadctl.simulate('step') median {py*1e3:.2f} ms; CLI process 'quadctl simulate --scenario step' median {statistics.median(cli)*1e3:.2f} ms")
# The 4x4 double integrator of the position law (20), gamma_p = 0.001: benches/care.rs "care 4x4 f64".
A = np.zeros((4, 4)); A[0, 2] = A[1, 3] = 1.0
B = np.zeros((4, 2)); B[2, 0] = B[3, 1] = 1.0
Q, R = np.eye(4), 0.001 * np.eye(2)
care = statistics.median(t / 2000 for t in timeit.repeat(lambda: quadctl.solve_care(A, B, Q, R), number=2000, repeat=15))
print(f"python quadctl.solve_care(4x4) median {care*1e6:.2f} us")
# The same solve with Fortran-ordered inputs: they take the general path (numpy's borrow
# bookkeeping and an element-wise copy) that a C-ordered float64 array skips.
Af, Bf, Qf, Rf = (np.asfortranarray(m) for m in (A, B, Q, R))
care_f = statistics.median(t / 2000 for t in timeit.repeat(lambda: quadctl.solve_care(Af, Bf, Qf, Rf), number=2000, repeat=15))
print(f"python quadctl.solve_care(4x4, Fortran-ordered inputs) median {care_f*1e6:.2f} us")
