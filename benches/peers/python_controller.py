"""A Python controller in the loop against the built-in law: the 10 s step (10,001 ticks), in one
process. Run from the repository root after `pip install .` (see BENCHMARKS.md, "Python"):

    python benches/peers/python_controller.py

Three runs of the same configuration: the built-in law (`simulate("step")`, GIL released), a
Python object wrapping `quadctl.Controller` (`simulate("step", controller=obj)`: one Python call
per tick, which calls the Rust law), and a Python object returning a constant wrench (the loop's
own cost per Python call)."""
import os, statistics, timeit
import quadctl


class Wrapped:
    def __init__(self) -> None:
        self.inner = quadctl.Controller()

    def step(self, state, reference, dt):  # type: ignore[no-untyped-def]
        return self.inner.step(state, reference, dt)


class Hover:
    def step(self, state, reference, dt):  # type: ignore[no-untyped-def]
        return (9.806, (0.0, 0.0, 0.0))


def median(f, number: int) -> float:  # type: ignore[no-untyped-def]
    return statistics.median(t / number for t in timeit.repeat(f, number=number, repeat=11))


builtin = median(lambda: quadctl.simulate("step"), 5)
wrapped = median(lambda: quadctl.simulate("step", controller=Wrapped()), 1)
hover = median(lambda: quadctl.simulate("step", controller=Hover()), 1)
ticks = len(quadctl.simulate("step"))
print(f"built-in law   simulate('step')                      median {builtin * 1e3:8.2f} ms")
print(f"Python wrapper simulate('step', controller=Wrapped()) median {wrapped * 1e3:8.2f} ms  "
      f"({wrapped / builtin:.1f}x, {(wrapped - builtin) / ticks * 1e6:.2f} us per tick more)")
print(f"Python const   simulate('step', controller=Hover())   median {hover * 1e3:8.2f} ms  "
      f"({hover / builtin:.1f}x, {hover / ticks * 1e6:.2f} us per tick)")
print("load average (1, 5, 15 min):", " ".join(f"{x:.2f}" for x in os.getloadavg()))
