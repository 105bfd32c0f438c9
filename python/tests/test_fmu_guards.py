"""Validity guards of the FMU through fmpy: the declared inflation_pressure range, fmi2Error with a
log line naming the range for a pressure outside it, and fmi2Warning with a log line naming input,
value and limit for a deflection beyond the section height or a speed beyond the rating."""
import ctypes

import pytest
from fmpy import calloc, extract, free, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)

# The FMU calls the (variadic) logger as logger(env, name, status, category, "%s", text). A
# six-argument C callback reads `text` directly (x86-64 passes variadic pointers like fixed ones);
# fmpy.logging.addLoggerProxy is not used because it keeps one process-wide logger pointer, which
# would outlive these instances and break the default logger of later tests.
LOGGER6 = ctypes.CFUNCTYPE(
    None, ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p,
    ctypes.c_char_p,
)

# GL073A, Table 3 as printed: k_stheta1 = 1.087e6 - 1.537 (p - 0.8e6) keeps 10 % of its p0 value
# up to p0 + 0.9 * 1.087e6 / 1.537 (hand-derived; the FMU's max must be this number).
P_MAX = 0.8e6 + 0.9 * 1.087e6 / 1.537


@pytest.fixture(scope="module")
def unpacked(ringtire_fmu, tmp_path_factory):
    d = tmp_path_factory.mktemp("guards")
    extract(str(ringtire_fmu), unzipdir=str(d))
    return d, read_model_description(str(ringtire_fmu))


class Logged:
    """An FMU2Slave whose log lines (status, category, message) are collected."""

    def __init__(self, unpacked):
        d, md = unpacked
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.lines = []

        def log(env, name, status, category, fmt, text):
            msg = text if fmt == b"%s" else fmt
            self.lines.append((status, category.decode(), msg.decode()))

        self._log = LOGGER6(log)  # kept alive as long as the instance
        self.cb = fmi2CallbackFunctions()
        self.cb.logger = ctypes.cast(self._log, fmi2CallbackLoggerTYPE)
        self.cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self.cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        self.s = FMU2Slave(
            guid=md.guid,
            unzipDirectory=str(d),
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName="guard",
        )
        self.s.instantiate(callbacks=self.cb)

    def set(self, **kw):
        self.s.setReal([self.vr[k] for k in kw], list(kw.values()))

    def init(self):
        self.s.setupExperiment(startTime=0.0)
        self.s.enterInitializationMode()
        self.s.exitInitializationMode()

    def warnings(self):
        return [m for st, _, m in self.lines if st == 1]


def test_declared_pressure_range_is_the_law_range(unpacked):
    _, md = unpacked
    v = next(v for v in md.modelVariables if v.name == "inflation_pressure")
    assert float(v.min) == 0.0
    assert abs(float(v.max) / P_MAX - 1.0) < 1e-12
    assert float(v.min) <= float(v.start) <= float(v.max)


def test_pressure_outside_the_range_is_an_error_naming_it(unpacked):
    f = Logged(unpacked)
    f.set(inflation_pressure=2.0e6)
    with pytest.raises(FMICallException) as e:
        f.init()
    assert e.value.status == 3  # fmi2Error
    st, cat, msg = f.lines[-1]
    assert st == 3 and cat == "logStatusError"
    assert "inflation_pressure" in msg and "2000000" in msg and "1.436500e6" in msg, msg
    f.s.freeInstance()


def test_deflection_beyond_the_section_height_warns_and_the_step_runs(unpacked):
    f = Logged(unpacked)
    f.init()
    f.set(hub_z=-0.45)
    f.s.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)  # no exception
    w = f.warnings()
    assert w and "deflection 0.45" in w[-1] and "h_sec = 0.396" in w[-1], f.lines
    fz, d = f.s.getReal([f.vr["Fz_hub"], f.vr["deflection"]])
    assert fz > 0.0 and abs(d - 0.45) < 1e-9
    f.s.freeInstance()


def test_speed_beyond_the_rating_warns(unpacked):
    f = Logged(unpacked)
    f.init()
    f.set(hub_z=-0.02, wheel_omega=60.0, hub_vx=39.0)  # 60 rad/s * 0.65 m = 39 m/s > 33.33
    f.s.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)
    w = f.warnings()
    assert w and "wheel_omega 60 rad/s" in w[-1] and "v_rated = 33.33" in w[-1], f.lines
    assert "hub_vx 39 m/s" in w[-1]
    n = len(f.warnings())
    f.set(wheel_omega=20.0, hub_vx=13.0)
    f.s.doStep(currentCommunicationPoint=1e-3, communicationStepSize=1e-3)
    assert len(f.warnings()) == n  # back within the rating: fmi2OK, no new warning
    f.s.freeInstance()
