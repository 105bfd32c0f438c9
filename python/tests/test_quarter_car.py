"""A vehicle master couples the packed FMU through fmpy's FMU2Slave, motion in, force out, as
crates/ringtire-sim/tests/quarter_car.rs does with the Rust engine: a quarter car (sprung
3000 kg, unsprung 400 kg, suspension 300 kN/m and 20 kN.s/m) whose unsprung mass is the wheel
centre, integrated by RK4 with Fz_hub held over each communication step; hub_z, hub_vz go to the
tyre. GL073A at 0.8 MPa (the FMU's defaults), flat road and the bundled cleat, 30 and 60 km/h,
communication steps 0.25 ... 5 ms, Gauss-Seidel (tyre first; the other order is the same
sequence of exchanges shifted by one step), the master's time formed as t = k*h.

Each run: the hub is lowered smoothly onto the road with the car held (0.25 s), the car is
released at its static position, the cleat's leading edge (2 m of travel) is reached at 0.6 s,
the run ends at 0.95 s. Plus: the directional derivatives agree with finite differences of what
fmi2GetReal returns."""
import math

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

M_SPRUNG = 3000.0
M_UNSPRUNG = 400.0
K_SUSP = 300e3
C_SUSP = 20e3
G = 9.81
WEIGHT = (M_SPRUNG + M_UNSPRUNG) * G
T_RELEASE, T_CLEAT, T_END = 0.25, 0.6, 0.95
CLEAT_AT_M = 2.0
STEPS = [0.25e-3, 0.5e-3, 1e-3, 2e-3, 5e-3]


@pytest.fixture(scope="module")
def unpacked(ringtire_fmu, tmp_path_factory):
    d = tmp_path_factory.mktemp("quarter_car")
    extract(str(ringtire_fmu), unzipdir=str(d))
    md = read_model_description(str(ringtire_fmu))
    return d, md, {v.name: v.valueReference for v in md.modelVariables}


class Tyre:
    """One FMU instance, initialised, on a flat road or the bundled cleat."""

    def __init__(self, unpacked, flat, name="tyre"):
        d, md, self.vr = unpacked
        self.s = FMU2Slave(
            guid=md.guid,
            unzipDirectory=str(d),
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.s.instantiate()
        if flat:
            self.s.setString([self.vr["road_profile_file"]], [""])
        self.s.setupExperiment(startTime=0.0)
        self.s.enterInitializationMode()
        self.s.exitInitializationMode()
        self.r = self.s.getReal([self.vr["R"]])[0]
        self.ins = [self.vr[n] for n in ("hub_x", "hub_vx", "wheel_omega", "hub_z", "hub_vz")]
        self.fz = self.vr["Fz_hub"]
        self.my = self.vr["My_hub"]

    def step(self, t, h, x, vx, omega, z, vz):
        """Returns the fmi2Status (fmpy raises on fmi2Error/fmi2Discard: returned as the text)."""
        self.s.setReal(self.ins, [x, vx, omega, z, vz])
        try:
            self.s.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        except Exception as e:  # fmpy's FMICallException
            return str(e)
        return None

    def close(self):
        self.s.terminate()
        self.s.freeInstance()


def smooth(t, ramp):
    return 1.0 if t >= ramp else 0.5 - 0.5 * math.cos(math.pi * t / ramp)


def operating_point(unpacked, v):
    """Free-rolling spin (secant on the mean My of the rolling tyre from one settled state)
    and the hub height at which it carries the weight (secant on the mean Fz), 1 ms steps."""
    h = 1e-3
    ty = Tyre(unpacked, flat=True, name="op")
    w0 = v / ty.r
    for k in range(600):
        assert ty.step(k * h, h, v * k * h, v, w0, -0.015 * smooth(k * h, 0.2), 0.0) is None
    settled = ty.s.getFMUstate()

    def mean_after(w, z, col):
        ty.s.setFMUstate(settled)
        acc = []
        for k in range(600, 1100):
            t = k * h
            assert ty.step(t, h, v * t, v, w, z, 0.0) is None
            if k >= 1000:
                acc.append(ty.s.getReal([col])[0])
        return float(np.mean(acc))

    def secant(f, a, b, tol, n=6):
        fa, fb = f(a), f(b)
        for _ in range(n):
            if abs(fb) < tol or fb == fa:
                break
            a, b, fa = b, b - fb * (b - a) / (fb - fa), fb
            fb = f(b)
        return b

    w = secant(lambda w: mean_after(w, -0.015, ty.my), w0, w0 * 1.002, 2.0)
    z = secant(lambda z: mean_after(w, z, ty.fz) - WEIGHT, -0.02, -0.025, 1e-4 * WEIGHT)
    ty.s.freeFMUstate(settled)
    ty.close()
    return w, z


def rates(c, fz):
    zs, vs, zu, vu = c
    susp = K_SUSP * (zs - zu) + C_SUSP * (vs - vu)
    return np.array(
        [vs, -susp / M_SPRUNG, vu, (susp - M_SPRUNG * G + fz - M_UNSPRUNG * G) / M_UNSPRUNG]
    )


def rk4(c, fz, h):
    k1 = rates(c, fz)
    k2 = rates(c + 0.5 * h * k1, fz)
    k3 = rates(c + 0.5 * h * k2, fz)
    k4 = rates(c + h * k3, fz)
    return c + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)


def run(unpacked, v, w, z0, h, flat):
    """(t, Fz) per step, or the refusal's text."""
    ty = Tyre(unpacked, flat=flat)
    x0 = CLEAT_AT_M - v * T_CLEAT
    car = np.array([z0, 0.0, z0, 0.0])
    out = []
    try:
        for k in range(int(round(T_END / h))):
            t = k * h
            if t + 0.5 * h < T_RELEASE:
                err = ty.step(t, h, x0 + v * t, v, w, z0 * smooth(t, 0.2), 0.0)
            else:
                err = ty.step(t, h, x0 + v * t, v, w, car[2], car[3])
            if err is not None:
                return err
            fz = ty.s.getReal([ty.fz])[0]
            if t + 0.5 * h >= T_RELEASE:
                car = rk4(car, fz, h)
            out.append(((k + 1) * h, fz))
    finally:
        ty.close()
    return np.array(out)


def window(tr, a, b):
    m = (tr[:, 0] > a) & (tr[:, 0] <= b)
    return tr[m, 1]


def assert_stable(tr, what):
    # as in quarter_car.rs: bounded (3 W; a diverging coupling reaches 1e6-1e98 N), the swing
    # |Fz - W| over the last 0.1 s below half of that after the cleat (the wheel hop decays by
    # e^-5 in 0.2 s, the sprung motion by 0.55), the end mean within 3 % of W
    after = np.max(np.abs(window(tr, T_CLEAT, T_CLEAT + 0.1) - WEIGHT))
    last = np.max(np.abs(window(tr, T_END - 0.1, T_END) - WEIGHT))
    assert np.all(np.isfinite(tr[:, 1])) and np.max(np.abs(window(tr, T_RELEASE, T_END))) < 3 * WEIGHT, what
    assert last <= 0.5 * max(after, 0.002 * WEIGHT), f"{what}: swing {last:.1f} N vs {after:.1f} N"
    end = np.mean(window(tr, T_END - 0.1, T_END))
    assert abs(end / WEIGHT - 1) < 0.03, f"{what}: end mean {end:.1f} N"


@pytest.mark.parametrize("speed_kmh", [30.0, 60.0])
def test_quarter_car_is_stable_and_converges(unpacked, speed_kmh):
    v = speed_kmh / 3.6
    w, z0 = operating_point(unpacked, v)
    print(f"\n{speed_kmh} km/h: spin {w:.4f} rad/s, static hub z {z0:.5f} m")
    dyn = {}
    for h in STEPS:
        what = f"{speed_kmh} km/h, h = {h * 1e3} ms"
        flat = run(unpacked, v, w, z0, h, flat=True)
        cleat = run(unpacked, v, w, z0, h, flat=False)
        if isinstance(flat, str) or isinstance(cleat, str):
            msg = flat if isinstance(flat, str) else cleat
            print(f"  {h * 1e3:5.2f} ms refused: {msg}")
            assert h > 2e-3, f"{what}: refused: {msg}"
            continue
        stat = np.mean(window(flat, T_CLEAT - 0.2, T_CLEAT)) / WEIGHT - 1
        assert abs(stat) < 0.005, f"{what}: static Fz/W - 1 = {stat:.5f}"
        assert_stable(flat, what + ", flat")
        assert_stable(cleat, what + ", cleat")
        peak = np.max(window(cleat, T_CLEAT - 0.05, T_END))
        print(f"  {h * 1e3:5.2f} ms  static {stat:+.5f}  cleat peak {peak:.1f} N  (peak - W {peak - WEIGHT:.1f} N)")
        if h <= 2e-3:
            dyn[h] = peak - WEIGHT
    # the cleat's dynamic load converges as the step shrinks (first-order coupling error): the
    # deviation from 0.25 ms is larger at 2 ms than at 0.5 ms, and within 5 % at <= 1 ms
    fine = dyn[0.25e-3]
    dev = {h: abs(d - fine) for h, d in dyn.items()}
    print(f"  deviation of the dynamic load from 0.25 ms: {dev}")
    assert fine > 0.02 * WEIGHT
    assert dev[2e-3] > dev[0.5e-3]
    assert dev[0.5e-3] < 0.05 * fine and dev[1e-3] < 0.05 * fine


def test_directional_derivatives_match_finite_differences_of_get_real(unpacked):
    ty = Tyre(unpacked, flat=True, name="dd")
    h = 1e-3
    for k in range(50):
        t = k * h
        assert ty.step(t, h, 5.0 * t, 5.0, 5.0 / ty.r, -0.02 * smooth(t, 0.03), 0.0) is None
    vr = ty.vr
    unknown = [vr[n] for n in ("Fz_hub", "Fx_hub", "My_hub", "sensor[1].belt_ur", "deflection")]
    for name in ("hub_z", "hub_vz", "hub_x", "wheel_omega"):
        known = [vr[name]]
        dd = np.array(ty.s.getDirectionalDerivative(unknown, known, [1.0]))
        u0 = ty.s.getReal(known)[0]
        d = 1e-6 * max(1.0, abs(u0))
        ty.s.setReal(known, [u0 + d])
        plus = np.array(ty.s.getReal(unknown))
        ty.s.setReal(known, [u0 - d])
        minus = np.array(ty.s.getReal(unknown))
        ty.s.setReal(known, [u0])
        fd = (plus - minus) / (2 * d)
        # both are exact statements about the same outputs (no rounding in between): equal
        np.testing.assert_array_equal(dd, fd, err_msg=name)
    # the inputs act through the step: one step with hub_z lowered by 0.1 mm raises Fz_hub
    state = ty.s.getFMUstate()
    t = 50 * h
    z = ty.s.getReal([vr["hub_z"]])[0]
    forces = []
    for dz in (0.0, -1e-4):
        ty.s.setFMUstate(state)
        assert ty.step(t, h, 5.0 * t, 5.0, 5.0 / ty.r, z + dz, 0.0) is None
        forces.append(ty.s.getReal([vr["Fz_hub"]])[0])
    ty.s.freeFMUstate(state)
    assert forces[1] - forces[0] > 1e6 * 1e-4 * 0.1, forces
    ty.close()


def test_runaway_is_fmi2error_and_rollback_works(unpacked):
    """A Jacobi master at 5 ms (the force applied one step late) runs away over the cleat: the
    FMU must answer fmi2Error (never fmi2OK with a runaway state), and an FMU state saved
    before lets the master continue, here with Gauss-Seidel at 1 ms."""
    from fmpy.fmi1 import FMICallException

    v = 30.0 / 3.6
    w, z0 = operating_point(unpacked, v)
    ty = Tyre(unpacked, flat=False, name="runaway")
    x0 = CLEAT_AT_M - v * T_CLEAT
    h = 5e-3
    k = 0
    while k * h + 0.5 * h < T_RELEASE:
        t = k * h
        assert ty.step(t, h, x0 + v * t, v, w, z0 * smooth(t, 0.2), 0.0) is None
        k += 1
    saved, t_saved = ty.s.getFMUstate(), k * h
    car = np.array([z0, 0.0, z0, 0.0])
    fz, status = WEIGHT, None
    while k * h < 3.0 and status is None:
        t = k * h
        ty.s.setReal(ty.ins, [x0 + v * t, v, w, car[2], car[3]])
        try:
            ty.s.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        except FMICallException as e:
            status = e.status
            break
        car = rk4(car, fz, h)  # the force of the previous step: Jacobi
        fz = ty.s.getReal([ty.fz])[0]
        assert abs(fz) < 1e8, f"fmi2OK with Fz_hub = {fz} N at t = {t}"
        k += 1
    assert status == 3, f"expected fmi2Error (3), got {status}"
    ty.s.setFMUstate(saved)
    ty.s.freeFMUstate(saved)
    car = np.array([z0, 0.0, z0, 0.0])
    h = 1e-3
    for j in range(100):
        t = t_saved + j * h
        assert ty.step(t, h, x0 + v * t, v, w, car[2], car[3]) is None
        fz = ty.s.getReal([ty.fz])[0]
        car = rk4(car, fz, h)
    assert abs(fz / WEIGHT - 1) < 0.05, fz
    ty.close()
