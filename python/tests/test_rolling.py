"""Free rolling of the packed FMU through fmpy.fmi2.FMU2Slave: with wheel_omega = hub_vx /
effective_rolling_radius the tyre rolls freely (|Fx_hub| < 2 % of Fz_hub) at 30 and 60 km/h;
the slip stiffness dFx/dkappa per unit load, reported with its speed dependence, is a heavy-truck
value (10-20 Fz) and nearly speed independent (the brush tread's closed form 2 c_px a^2 has no
speed in it)."""
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

R = 0.65  # GL073A belt radius (m), the FMU's default tire
H = 1e-3  # communication step (s)
Z_LOAD = -0.02  # hub position under load (m)


@pytest.fixture(scope="module")
def unpacked(ringtire_fmu, tmp_path_factory):
    d = tmp_path_factory.mktemp("rolling")
    extract(str(ringtire_fmu), unzipdir=str(d))
    md = read_model_description(str(ringtire_fmu))
    return d, md


class Tyre:
    """One FMU instance in motion-in mode rolling at v (m/s)."""

    def __init__(self, unpacked, name):
        d, md = unpacked
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.s = FMU2Slave(
            guid=md.guid,
            unzipDirectory=str(d),
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.s.instantiate()
        self.s.setupExperiment(startTime=0.0)
        self.s.enterInitializationMode()
        self.s.exitInitializationMode()
        self.t = 0.0

    def run(self, v, omega, duration):
        """Roll for `duration` s; returns the mean (Fx, Fz) over the last 20 % of it."""
        vr = self.vr
        n = int(round(duration / H))
        fx = fz = 0.0
        m = 0
        for k in range(n):
            z = Z_LOAD * min((self.t + H) / 0.1, 1.0)
            self.s.setReal(
                [vr["hub_x"], vr["hub_vx"], vr["hub_z"], vr["wheel_omega"]],
                [v * self.t, v, z, omega],
            )
            self.s.doStep(currentCommunicationPoint=self.t, communicationStepSize=H)
            self.t += H
            if k >= 0.8 * n:
                a, b = self.s.getReal([vr["Fx_hub"], vr["Fz_hub"]])
                fx += a
                fz += b
                m += 1
        return fx / m, fz / m

    def get(self, name):
        return self.s.getReal([self.vr[name]])[0]

    def close(self):
        self.s.terminate()
        self.s.freeInstance()


def free_rolling(unpacked, v, name):
    """Load at omega = v/R, then twice omega = v / effective_rolling_radius."""
    t = Tyre(unpacked, name)
    t.run(v, v / R, 0.25)
    for _ in range(2):
        re = t.get("effective_rolling_radius")
        fx, fz = t.run(v, v / re, 0.1)
    return t, t.get("effective_rolling_radius"), fx, fz


@pytest.mark.parametrize("kmh", [30.0, 60.0])
def test_free_rolling_at_effective_rolling_radius(unpacked, kmh):
    v = kmh / 3.6
    t, re, fx, fz = free_rolling(unpacked, v, f"free{kmh:.0f}")
    deflection = t.get("deflection")
    slip = t.get("longitudinal_slip")
    cx, cz = t.get("contact_point_x"), t.get("contact_point_z")
    t_length = t.get("contact_length")
    t.close()
    print(f"{kmh} km/h: r_e = {re:.5f} m = R - {(R - re) / deflection:.3f} delta, "
          f"Fx = {fx:.1f} N ({100 * fx / fz:.3f} % Fz), slip {slip:.2e}, contact ({cx:.4f}, {cz:.4f})")
    assert fz > 1e4
    # free rolling: 2 % of the load (a slip of ~0.13 % at 15 Fz slip stiffness)
    assert abs(fx) < 0.02 * fz
    # between the loaded radius and the free radius
    assert R - deflection < re < R
    assert abs(slip) < 1e-3
    # the contact point lies one loaded radius below the wheel centre (flat road), inside the
    # central half of the patch
    a = 0.5 * t_length
    assert abs(cz + (R - deflection)) < 1e-6 and abs(cx) < 0.25 * a


def test_slip_stiffness_speed_dependence(unpacked):
    """dFx/dkappa from +-0.2 % slip about free rolling, per unit load, at 30 and 60 km/h: within
    10-20 Fz and equal within 1 % (the brush tread's slip stiffness 2 c_px a^2 depends on the
    patch only, while a friction law regularised by a slip velocity v_reg would scale with v/v_reg)."""
    ratios = {}
    for kmh in (30.0, 60.0):
        v = kmh / 3.6
        f = {}
        for sign in (1.0, -1.0):
            t, re, _, _ = free_rolling(unpacked, v, f"c{kmh:.0f}{sign:+.0f}")
            # 5 m of travel, mean over the last metre: the carcass' longitudinal compliance gives
            # the force a relaxation length of the order of a metre
            fx, fz = t.run(v, (1.0 + sign * 2e-3) * v / re, 5.0 / v)
            f[sign] = (fx, fz)
            t.close()
        c = (f[1.0][0] - f[-1.0][0]) / 4e-3
        ratios[kmh] = c / f[1.0][1]
        print(f"{kmh} km/h: slip stiffness {c:.4e} N = {ratios[kmh]:.2f} Fz")
    for r in ratios.values():
        assert 10.0 < r < 20.0
    assert abs(ratios[60.0] / ratios[30.0] - 1.0) < 0.01
