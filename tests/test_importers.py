"""Three independent FMI 2.0 importers run the same maneuver on both FMUs and agree.

* fmpy (fmpy.fmi2.FMU2Slave, driven step by step from Python);
* libcosimpy, the Open Simulation Platform's libcosim (a fixed-step execution with an
  override manipulator for the input and a last-value observer for the outputs);
* ecospy, the Ecos platform's ecos engine (a simulation structure with one model, set_real
  between steps).  Its native library needs libtbb.so.12, Debian's libtbb12, which
  `cargo xtask test` installs with apt-get when it runs as root.

The maneuver: 3 s at the start values (20 m/s straight ahead), a 0.02 rad step steer
(delta_f on SingleTrack, delta_fl and delta_fr on DoubleTrack) from t = 0.5 s, 10 ms
communication steps.  The step falls exactly on a communication point, so every importer
holds the same piecewise-constant input.  Each importer sets the steering input before
every doStep (the FMU treats any fmi2SetReal of an input as a possible discontinuity, so
setting it at every step or only when it changes differs by rounding).

The tolerance: none of the three is given one.  fmpy's setupExperiment gets
toleranceDefined = false; libcosim and ecos call fmi2SetupExperiment themselves and, as
measured with a copy of SingleTrack.fmu whose DefaultExperiment said tolerance="1e-4",
pass no tolerance from the modelDescription either (their results stayed those of the
FMU's own default, not those at 1e-4).  So all three run the FMU's default relative
tolerance 1e-6, and the series r, v (and DoubleTrack's roll angle phi) must agree at every
communication point within 1e-6 of each signal's range.  It is the same binary fed the same
calls, so in practice they agree to rounding: libcosim keeps time in integer nanoseconds and
passes communicationStepSize = t(k+1) - t(k) in doubles (not exactly 0.01), ecos adds up
the step size, fmpy passes k * 0.01.

DoubleTrack's options tire_model and combined_slip are Integer parameters (libcosim and
ecos ignore FMI 2.0 Enumeration variables, which they once were).
"""

from __future__ import annotations

import ctypes
import ctypes.util
from functools import lru_cache
from itertools import combinations

import numpy as np
import pytest

from conftest import fmu_dir

#: The FMU's default relative tolerance (DefaultExperiment and fmi2SetupExperiment without
#: one); the importers run at it, and it bounds their disagreement relative to the range.
TOLERANCE = 1e-6

T_END = 3.0
DT = 0.01
N_STEPS = int(round(T_END / DT))
T_STEER = 0.5
K_STEER = int(round(T_STEER / DT))  # the input changes before the doStep from t_k, k = 50
STEER = 0.02  # rad

#: The FMUs, their steering inputs and the compared outputs, with the floor of each output's
#: range (a signal that barely moves is measured against the floor instead).
FMUS = {
    "SingleTrack": {"steer": ["delta_f"], "outputs": {"r": 1e-3, "v": 0.1}},
    "DoubleTrack": {"steer": ["delta_fl", "delta_fr"], "outputs": {"r": 1e-3, "v": 0.1, "phi": 1e-4}},
}
IMPORTERS = ["fmpy", "libcosim", "ecos"]

#: Communication points t_1 .. t_N: the values each importer reports after each step.
#: (libcosim's observers only sample after a step, so t_0 is left out for all.)
T = (np.arange(N_STEPS) + 1) * DT


def fmu_file(name):
    path = fmu_dir() / f"{name}.fmu"
    if not path.is_file():
        pytest.fail(f"{path} not found: build it with `cargo xtask fmu` or set VEHICLE_FMU_DIR")
    return str(path)


def steer_at(k):
    """The input held on [t_k, t_k+1)."""
    return STEER if k >= K_STEER else 0.0


# ----- the three importers -------------------------------------------------------------------

def run_fmpy(name):
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave
    import shutil

    spec = FMUS[name]
    path = fmu_file(name)
    md = read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzipdir = extract(path)
    try:
        s = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="car")
        s.instantiate()
        s.setupExperiment(tolerance=None, startTime=0.0)  # toleranceDefined = false
        s.enterInitializationMode()
        s.exitInitializationMode()
        steer = [vr[k] for k in spec["steer"]]
        out = [vr[k] for k in spec["outputs"]]
        t, res = [], []
        for k in range(N_STEPS):
            s.setReal(steer, [steer_at(k)] * len(steer))
            s.doStep(k * DT, DT)
            t.append((k + 1) * DT)
            res.append(s.getReal(out))
        s.terminate()
        s.freeInstance()
    finally:
        shutil.rmtree(unzipdir, ignore_errors=True)
    return np.array(t), np.array(res)


def run_libcosim(name):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.WARNING)
    spec = FMUS[name]
    ex = CosimExecution.from_step_size(int(round(DT * 1e9)))  # nanoseconds
    slave = CosimLocalSlave(fmu_path=fmu_file(name), instance_name="car")
    idx = ex.add_local_slave(slave)
    assert idx >= 0, f"libcosim could not add {name}.fmu"
    vr = {v.name.decode(): v.reference for v in ex.slave_variables(idx)}
    manipulator = CosimManipulator.create_override()
    observer = CosimObserver.create_last_value()
    assert ex.add_manipulator(manipulator) and ex.add_observer(observer)
    steer = [vr[k] for k in spec["steer"]]
    out = [vr[k] for k in spec["outputs"]]
    t, res = [], []
    for k in range(N_STEPS):
        # An override holds until it is changed; it is set with fmi2SetReal before the next
        # doStep.  Given at every step, like the other two importers' inputs.
        assert manipulator.slave_real_values(idx, steer, [steer_at(k)] * len(steer))
        assert ex.step(), f"libcosim step {k} of {name}.fmu failed: {ex.status()}"
        t.append(ex.status().current_time * 1e-9)
        res.append(observer.last_real_values(idx, out))
    return np.array(t), np.array(res)


def ecospy_or_skip():
    """ecospy, or a skip when libtbb.so.12 (Debian's libtbb12) is not installed here."""
    try:
        ctypes.CDLL("libtbb.so.12")
    except OSError as e:
        pytest.skip(
            f"ecospy's native library needs libtbb.so.12, which is not installed ({e}); "
            "install Debian's libtbb12 (`cargo xtask test` does so with apt-get when run as root)"
        )
    import ecospy  # a failure with libtbb present is a real failure

    return ecospy


def run_ecos(name):
    ecospy = ecospy_or_skip()
    spec = FMUS[name]
    structure = ecospy.EcosSimulationStructure()
    structure.add_model("car", fmu_file(name))
    sim = ecospy.EcosSimulation(structure=structure, step_size=DT)
    try:
        assert sim.init(), f"ecos could not initialise {name}.fmu: {ecospy.EcosLib.get_last_error()}"
        t, res = [], []
        for k in range(N_STEPS):
            for inp in spec["steer"]:
                sim.set_real(f"car::{inp}", steer_at(k))
            t.append(sim.step())
            res.append([sim.get_real(f"car::{o}") for o in spec["outputs"]])
        sim.terminate()
    finally:
        sim.free()
        structure.free()
    return np.array(t), np.array(res)


RUNNERS = {"fmpy": run_fmpy, "libcosim": run_libcosim, "ecos": run_ecos}


@lru_cache(maxsize=None)
def _trajectory(importer, name):
    t, res = RUNNERS[importer](name)
    return t, {k: res[:, j] for j, k in enumerate(FMUS[name]["outputs"])}


def trajectory(importer, name):
    """{output: values at t_1 .. t_N}, reported by the importer; checks its time grid."""
    t, y = _trajectory(importer, name)
    assert len(t) == N_STEPS and np.max(np.abs(t - T)) < 1e-9, \
        f"{importer} did not step on the 10 ms grid: t from {t[0]} to {t[-1]}"
    return y


def finals(y):
    return ", ".join(f"{k}(3 s) = {v[-1]:.17g}" for k, v in y.items())


# ----- the tests ---------------------------------------------------------------------------------

@pytest.mark.parametrize("importer", IMPORTERS)
@pytest.mark.parametrize("name", list(FMUS))
def test_importer_runs_the_maneuver(name, importer):
    """Each importer loads the FMU, runs it to 3 s, and the step steer acts from t = 0.5 s."""
    y = trajectory(importer, name)
    print(f"\n[{name} / {importer}] {finals(y)}")
    r = y["r"]
    before, after = T <= T_STEER + 1e-9, T >= T_STEER + DT - 1e-9
    assert np.all(np.abs(r[before]) < 1e-12), f"{importer}: yaw rate before the steer: {r[before]}"
    assert np.all(r[after] > 0), f"{importer}: no yaw from t = {T_STEER + DT} s on"
    assert 0.05 < r[-1] < 0.5, f"{importer}: implausible final yaw rate {r[-1]}"


@pytest.mark.parametrize("a,b", list(combinations(IMPORTERS, 2)))
@pytest.mark.parametrize("name", list(FMUS))
def test_importers_agree(name, a, b):
    """Each pair agrees on r, v (and phi) at all 300 communication points within the FMU's
    relative tolerance times the signal's range."""
    ya, yb = trajectory(a, name), trajectory(b, name)
    errs = {}
    for k, floor in FMUS[name]["outputs"].items():
        scale = max(float(np.ptp(ya[k])), floor)
        errs[k] = float(np.max(np.abs(ya[k] - yb[k]))) / scale
    msg = ", ".join(f"{k} {v:.1e}" for k, v in errs.items())
    print(f"\n[{name}] {a} vs {b}: max |difference| / range: {msg}")
    assert max(errs.values()) <= TOLERANCE, f"{a} and {b} disagree on {name}.fmu: {msg}"
