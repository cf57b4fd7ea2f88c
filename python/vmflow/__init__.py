"""vmflow from Python: read runs, run pipelines, step simulations in process, plot.

    import vmflow
    r = vmflow.run("configs/quickstart.yaml", "out/q")      # the command line, a Run back
    r.summary, r.table("msd"), r.states(), r.final           # dicts, DataFrames, States
    with vmflow.Simulation("configs/quickstart.yaml") as sim:  # in process (libvmflow.so)
        sim.step(100); f, v = sim.evaluate(); s = sim.state
    vmflow.plot.state(s)                                     # matplotlib

docs/python.md has the whole interface."""
from .errors import Error
from .state import State
from .run import Run, Sweep, run
from ._find import executable, library
from .simulation import Simulation
from . import plot

__version__ = "0.3.0"
__all__ = ["Error", "State", "Run", "Sweep", "run", "Simulation", "plot", "executable", "library"]
