"""DilatedDEM.fmu in OSP libcosim (libcosimpy), alone and coupled to SdofOscillator.fmu.

    /work/main/.venv/bin/pip install fmpy pytest libcosimpy    # libcosimpy 0.0.6: cp311 wheels
    .venv/bin/python -m pytest tests/fmu/test_libcosim.py -v

Uses $DILATEDDEM_FMU / $SDOF_OSCILLATOR_FMU if set, else builds the FMUs with
`cargo run --release -p dilateddem-fmu --bin package` and `-p sdof-oscillator --bin package`.
libcosimpy is required (the README's test command installs it): nothing here is skipped.

How libcosim's fixed-step algorithm orders things (libcosim src/cosim/algorithm/
fixed_step_algorithm.cpp and slave_simulator.cpp), which the fmpy reference master below
repeats call for call:
  * initialize: start values set via `*_initial_value` are written in the instantiated state;
    then fmi2SetupExperiment(t0 = 0, no stop time) + fmi2EnterInitializationMode, outputs read;
    then (number of slaves) iterations of "write pending inputs, read outputs, transfer the
    connections"; then write pending inputs, fmi2ExitInitializationMode, read outputs,
    transfer.
  * each step: every slave, in parallel threads, writes its pending inputs, fmi2DoStep, reads
    its outputs; only when all are done are the connections transferred (output → pending
    input of the target). So at step n every slave sees the outputs of step n-1 (a Jacobi
    exchange), and slave order does not matter.
  * time is an int64 count of nanoseconds: the communication point of step n is
    double(n * h_ns) / 1e9 and the step size is t_{n+1} - t_n in double.
Both FMUs are deterministic (DilatedDEM: 1 solver thread in the default scenario), so the
libcosim results must equal the fmpy master bit for bit; that is what is asserted.
"""

import shutil
import struct
import tempfile
from pathlib import Path


from fmpy import extract, read_model_description  # noqa: E402
from fmpy.fmi2 import FMU2Slave  # noqa: E402
from libcosimpy.CosimExecution import CosimExecution  # noqa: E402
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level  # noqa: E402
from libcosimpy.CosimManipulator import CosimManipulator  # noqa: E402
from libcosimpy.CosimObserver import CosimObserver  # noqa: E402
from libcosimpy.CosimSlave import CosimLocalSlave  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
H_NS = 10_000_000  # 0.01 s
FLOES = 30  # floes of resources/default.toml

OSC_PARAMS = {  # a stiff-ish pile: k = m (2 pi f)^2 = 3.9e5 N/m
    "modal_mass": 1.0e4,
    "natural_frequency": 1.0,
    "damping_ratio": 0.05,
    "carriage_position": 0.0,
    "carriage_velocity": 1.0,
}
OSC_OUT = ["x", "v", "a", "position", "velocity"]
DEM_OUT = ["ice.Fx", "ice.Fy", "ice.Fz", "ice.Mx", "ice.My", "ice.Mz", "ice.peak_force"]
DEM_INT_OUT = ["ice.contacts", "ice.floes"]
# (source slave, output) -> (target slave, input)
CONNECTIONS = [
    (("osc", "position"), ("dem", "structure.x")),
    (("osc", "velocity"), ("dem", "structure.vx")),
    (("dem", "ice.Fx"), ("osc", "force")),
]

log_output_level(CosimLogLevel.WARNING)


def t_of(n):
    """libcosim's communication point of step n, in seconds."""
    return (n * H_NS) / 1e9


def bits(values):
    return [struct.pack("<d", v) for v in values]


class Execution:
    """A libcosim fixed-step execution (step 0.01 s) with a last-value observer."""

    def __init__(self):
        self.ex = CosimExecution.from_step_size(H_NS)
        self.obs = CosimObserver.create_last_value()
        assert self.ex.add_observer(self.obs)
        self.man = CosimManipulator.create_override()
        assert self.ex.add_manipulator(self.man)
        self.index = {}
        self.vr = {}

    def add(self, fmu, name):
        i = self.ex.add_local_slave(CosimLocalSlave(fmu, name))
        assert i >= 0, f"add_local_slave {name}"
        self.index[name] = i
        self.vr[name] = {v.name.decode(): v.reference for v in self.ex.slave_variables(i)}
        return i

    def initial(self, name, values):
        for k, v in values.items():
            assert self.ex.real_initial_value(self.index[name], self.vr[name][k], float(v)), k

    def connect(self, source, target):
        (s, out), (t, inp) = source, target
        rc = self.ex.connect_real_variables(self.index[s], self.vr[s][out], self.index[t],
                                            self.vr[t][inp])
        assert rc == 0, f"connect {source} -> {target}"

    def override(self, name, values):
        names = list(values)
        assert self.man.slave_real_values(self.index[name], [self.vr[name][k] for k in names],
                                          [float(values[k]) for k in names])

    def step(self, n):
        assert self.ex.step(1), f"step {n}"
        assert self.ex.status().current_time == (n + 1) * H_NS

    def reals(self, name, names):
        return self.obs.last_real_values(self.index[name], [self.vr[name][k] for k in names])

    def ints(self, name, names):
        return self.obs.last_integer_values(self.index[name], [self.vr[name][k] for k in names])


class FmpySlave:
    """The same FMU through fmpy, for the reference master."""

    def __init__(self, fmu, name):
        self.md = read_model_description(fmu)
        self.dir = extract(fmu, unzipdir=tempfile.mkdtemp(prefix="libcosim ref "))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.s = FMU2Slave(guid=self.md.guid, unzipDirectory=self.dir,
                           modelIdentifier=self.md.coSimulation.modelIdentifier,
                           instanceName=name)
        self.s.instantiate()
        self.pending = {}

    def set_now(self, values):
        if values:
            names = list(values)
            self.s.setReal([self.vr[k] for k in names], [float(values[k]) for k in names])

    def flush(self):
        """Writes the pending inputs, as libcosim's set_variables does."""
        self.set_now(self.pending)
        self.pending = {}

    def reals(self, names):
        return self.s.getReal([self.vr[k] for k in names])

    def ints(self, names):
        return self.s.getInteger([self.vr[k] for k in names])

    def close(self):
        self.s.terminate()
        self.s.freeInstance()
        shutil.rmtree(self.dir, ignore_errors=True)


def fmpy_jacobi(slaves, connections, n_steps, record, overrides=None):
    """libcosim's fixed-step algorithm by hand (see the module docstring). `slaves`: name ->
    (FmpySlave, start values); `overrides(n)`: name -> inputs written before step n;
    `record(slaves)` is called after each step, its results are returned."""

    def transfer():
        for (s, out), (t, inp) in connections:
            slaves[t][0].pending[inp] = slaves[s][0].reals([out])[0]

    for sl, start in slaves.values():
        sl.set_now(start)
    for sl, _ in slaves.values():
        sl.s.setupExperiment(startTime=0.0)
        sl.s.enterInitializationMode()
    for _ in range(len(slaves)):
        for sl, _ in slaves.values():
            sl.flush()
        transfer()
    for sl, _ in slaves.values():
        sl.flush()
        sl.s.exitInitializationMode()
    transfer()
    rows = []
    for n in range(n_steps):
        if overrides:
            for name, values in overrides(n).items():
                slaves[name][0].pending.update(values)
        t, t_next = t_of(n), t_of(n + 1)
        for sl, _ in slaves.values():
            sl.flush()
            sl.s.doStep(currentCommunicationPoint=t, communicationStepSize=t_next - t)
        transfer()
        rows.append(record(slaves))
    return rows


def test_two_instances_at_rest(dem_fmu):
    """Two DilatedDEM slaves stepped in parallel by libcosim, nothing moves: 1 s of exactly
    zero load, all floes there, both instances alike."""
    e = Execution()
    e.add(dem_fmu, "a")
    e.add(dem_fmu, "b")
    for n in range(100):
        e.step(n)
        ra, rb = e.reals("a", DEM_OUT), e.reals("b", DEM_OUT)
        assert all(v == 0.0 for v in ra), (n, ra)
        assert bits(ra) == bits(rb)
        assert e.ints("a", DEM_INT_OUT) == [0, FLOES] == e.ints("b", DEM_INT_OUT)


def test_two_instances_driven_by_override_match_fmpy(dem_fmu):
    """Two DilatedDEM slaves, each pile driven at +1 m/s from x = 0 by libcosim's override
    manipulator (structure.x = t, structure.vx = 1 before every step), 2.5 s: they meet the
    ice, feel a mean load against the motion, and are bit-identical to each other and to the
    same inputs given through fmpy."""
    n_steps = 250
    drive = lambda n: {"structure.x": t_of(n), "structure.vx": 1.0}  # noqa: E731
    e = Execution()
    e.add(dem_fmu, "a")
    e.add(dem_fmu, "b")
    rows = []
    for n in range(n_steps):
        e.override("a", drive(n))
        e.override("b", drive(n))
        e.step(n)
        ra, rb = e.reals("a", DEM_OUT), e.reals("b", DEM_OUT)
        assert bits(ra) == bits(rb), n
        assert e.ints("a", DEM_INT_OUT) == e.ints("b", DEM_INT_OUT)
        assert e.reals("a", ["structure.x"]) == [t_of(n)]
        rows.append((ra, e.ints("a", DEM_INT_OUT)))
    fx = [r[0][0] for r in rows]
    assert all(f == 0.0 for f in fx[:140]), "no load before the pile reaches the floes (~1.5 s)"
    assert max(r[1][0] for r in rows) > 0
    assert all(r[1][1] == FLOES for r in rows)
    assert sum(fx) / len(fx) < 0.0, "the ice pushes back on a pile moving +x"

    ref = FmpySlave(dem_fmu, "ref")
    expected = fmpy_jacobi({"dem": (ref, {})}, [], n_steps,
                           lambda s: (s["dem"][0].reals(DEM_OUT), s["dem"][0].ints(DEM_INT_OUT)),
                           overrides=lambda n: {"dem": drive(n)})
    ref.close()
    assert [bits(r[0]) for r in rows] == [bits(r[0]) for r in expected]
    assert [r[1] for r in rows] == [r[1] for r in expected]


def test_coupled_to_sdof_oscillator_matches_fmpy_jacobi(dem_fmu, osc_fmu):
    """The pile on a carriage at 1 m/s (SdofOscillator) coupled to DilatedDEM: position and
    velocity drive the structure, ice.Fx loads the oscillator. 3 s; contact from ~1.5 s."""
    n_steps = 300
    e = Execution()
    e.add(dem_fmu, "dem")
    e.add(osc_fmu, "osc")
    e.initial("osc", OSC_PARAMS)
    for source, target in CONNECTIONS:
        e.connect(source, target)
    rows = []
    for n in range(n_steps):
        e.step(n)
        rows.append((e.reals("dem", ["ice.Fx"])[0], e.ints("dem", ["ice.contacts"])[0],
                     e.reals("osc", OSC_OUT)))
    t = [t_of(n + 1) for n in range(n_steps)]
    fx = [r[0] for r in rows]
    x = [r[2][0] for r in rows]
    position = [r[2][3] for r in rows]
    first = next(i for i, f in enumerate(fx) if f != 0.0)
    print(f"first load at t = {t[first]:.2f} s; mean Fx after it {sum(fx[first:]) / len(fx[first:]):.4g} N; "
          f"min x {min(x):.4g} m, x(3 s) {x[-1]:.4g} m")
    assert 1.4 <= t[first] <= 2.0, "contact starts when the pile (r = 1 m) reaches x = 2.5 m"
    assert all(xi == 0.0 for xi in x[:first + 1]), "no load, no deflection before contact"
    assert all(abs(p - ti) < 1e-12 for p, ti in zip(position[:first + 1], t)), \
        "before contact the pile moves with the carriage"
    after = fx[first:]
    assert sum(after) / len(after) < 0.0, "the ice pushes the pile back (-x)"
    assert min(x) < 0.0 and sum(x[first:]) / len(x[first:]) < 0.0, "the pile is deflected -x"
    assert max(r[1] for r in rows) > 0

    dem, osc = FmpySlave(dem_fmu, "dem"), FmpySlave(osc_fmu, "osc")
    expected = fmpy_jacobi(
        {"dem": (dem, {}), "osc": (osc, OSC_PARAMS)}, CONNECTIONS, n_steps,
        lambda s: (s["dem"][0].reals(["ice.Fx"])[0], s["dem"][0].ints(["ice.contacts"])[0],
                   s["osc"][0].reals(OSC_OUT)))
    dem.close()
    osc.close()
    # Same calls in the same order on deterministic FMUs: equal to the last bit.
    assert bits(fx) == bits([r[0] for r in expected])
    assert [r[1] for r in rows] == [r[1] for r in expected]
    assert [bits(r[2]) for r in rows] == [bits(r[2]) for r in expected]
