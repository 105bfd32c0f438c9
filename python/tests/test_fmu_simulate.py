"""fmpy.simulate_fmu runs the hammer, static-load and cleat scenarios at several output
intervals and reproduces the plain Rust step loop (crates/ringtire-fmi/tests/reference.rs, which
writes this machine's run to target/ringtire-fmi-reference/, see conftest.py).

The inputs below are the fmpy form of the Rust scenario inputs: fmpy samples an input table by
linear interpolation at each communication point and holds it over the step, so
- hammer: -1000 N on [0, 0.9 ms], ramping to 0 by 0.95 ms -> every grid used here samples -1000 N
  at t = 0 (and at 0.5 ms) and 0 from 1 ms on, the same impulse as the Rust loop's 1 ms pulse;
- cleat: hub_x = 5 t is linear, so interpolation is exact.
Output intervals are multiples of internal_step (1e-4 s), so the internal sub-steps are the same
as in the Rust loop and results agree to rounding. The hub forces (Fx_hub, Fz_hub, My_hub) are
means over each communication step, so they are compared as means over the coarser of the two
grids (impulses add up over the steps). Two checks:
- against the Rust step loop's CSV, 1e-5 of each signal's range: far below any modelling or coupling
  error (a wrong sign, unit or a one-step delay is >1e-2) while tolerating a numerically
  equivalent engine revision (FP reassociation amplified by contact switching, ~1e-6);
- across output intervals of the same FMU, 1e-9 of the range: sub-stepping is exact.
"""
import numpy as np
import pytest
from fmpy import simulate_fmu

from conftest import reference_csv

# The hammer pulse lasts one 1 ms reference step, so its grids must resolve 1 ms.
INTERVALS = {"hammer": [2e-4, 5e-4, 1e-3], "static": [5e-4, 1e-3, 2e-3], "cleat": [5e-4, 1e-3, 2e-3]}


# outputs that are means over the communication step
MEAN_COLS = {"Fx_hub", "Fz_hub", "My_hub"}


def window_means(t, v, w):
    """Means over the windows (T - w, T], T = w, 2w, ... of step means v at their step ends t
    (t = 0, the initial output, left out), for the complete windows."""
    mask = t > 1e-12
    idx = np.ceil(t[mask] / w - 1e-6).astype(int)
    sums = np.bincount(idx, weights=v[mask])
    counts = np.bincount(idx)
    full = counts[1:] == np.max(counts[1:])
    return (sums[1:] / np.maximum(counts[1:], 1))[full]


def reference(name):
    data = np.genfromtxt(reference_csv(name), delimiter=",", names=True)
    return data


def signal_table(stop, **columns):
    names = list(columns)
    times = None
    for v in columns.values():
        times = v[0]
    dtype = [("time", np.float64)] + [(n, np.float64) for n in names]
    rows = [tuple([t] + [columns[n][1][i] for n in names]) for i, t in enumerate(times)]
    return np.array(rows, dtype=dtype)


SCENARIOS = {
    "hammer": dict(
        stop=0.1,
        start_values={"contact_enabled": False, "road_profile_file": ""},
        input=lambda stop: signal_table(
            stop, belt_load_radial=([0.0, 0.9e-3, 0.95e-3, stop], [-1000.0, -1000.0, 0.0, 0.0])
        ),
    ),
    "static": dict(
        stop=0.3,
        start_values={"hub_z": -0.02, "road_profile_file": ""},
        input=lambda stop: None,
    ),
    "cleat": dict(
        stop=0.8,
        start_values={"hub_z": -0.02, "hub_vx": 5.0, "wheel_omega": 5.0 / 0.65},
        input=lambda stop: signal_table(stop, hub_x=([0.0, stop], [0.0, 5.0 * stop])),
    ),
}


@pytest.mark.parametrize(
    "name,interval", [(n, dt) for n in ("hammer", "static", "cleat") for dt in INTERVALS[n]]
)
def test_simulate_reproduces_rust_step_loop(ringtire_fmu, name, interval):
    sc = SCENARIOS[name]
    ref = reference(name)
    outputs = [n for n in ref.dtype.names if n != "time"]
    # fmpy's structured arrays mangle names like "sensor[5].belt_ur"; map by position
    ref_cols = [ref[n] for n in ref.dtype.names[1:]]
    with open(reference_csv(name)) as f:
        header = f.readline().strip().split(",")[1:]
    res = simulate_fmu(
        str(ringtire_fmu),
        stop_time=sc["stop"],
        output_interval=interval,
        start_values=sc["start_values"],
        input=sc["input"](sc["stop"]),
        output=header,
    )
    t_ref = ref["time"]
    # common times: reference rows on the result grid
    idx = np.rint(res["time"] / 1e-3)
    on_grid = np.abs(res["time"] - idx * 1e-3) < 1e-9
    k = idx[on_grid].astype(int)
    assert len(k) >= len(t_ref) * min(1.0, 1e-3 / interval) - 1
    np.testing.assert_allclose(res["time"][on_grid], t_ref[k], atol=1e-9)
    for col_name, ref_col in zip(header, ref_cols):
        got = res[col_name][on_grid]
        want = ref_col[k]
        if col_name in MEAN_COLS:
            w = max(interval, 1e-3)
            got = window_means(res["time"], res[col_name], w)
            want = window_means(t_ref, ref_col, w)
            n = min(len(got), len(want))
            got, want = got[:n], want[:n]
        rng = max(np.max(np.abs(ref_col)), 1e-30)
        err = np.max(np.abs(got - want))
        assert err <= 1e-5 * rng, f"{name} {col_name} dt={interval}: max error {err} vs range {rng}"
    assert len(outputs) == len(header)


@pytest.mark.parametrize("name", ["hammer", "static", "cleat"])
def test_output_interval_does_not_change_results(ringtire_fmu, name):
    sc = SCENARIOS[name]
    with open(reference_csv(name)) as f:
        header = f.readline().strip().split(",")[1:]
    runs = {}
    for dt in INTERVALS[name]:
        runs[dt] = simulate_fmu(
            str(ringtire_fmu),
            stop_time=sc["stop"],
            output_interval=dt,
            start_values=sc["start_values"],
            input=sc["input"](sc["stop"]),
            output=header,
        )
    coarse = max(INTERVALS[name])
    base = runs[coarse]
    for dt, res in runs.items():
        stride = int(round(coarse / dt))
        sub = res[::stride]
        n = min(len(sub), len(base))
        np.testing.assert_allclose(sub["time"][:n], base["time"][:n], atol=1e-9)
        for col in header:
            rng = max(np.max(np.abs(base[col])), 1e-30)
            if col in MEAN_COLS:
                got = window_means(res["time"], res[col], coarse)
                want = base[col][1:]
                m = min(len(got), len(want))
                err = np.max(np.abs(got[:m] - want[:m]))
            else:
                err = np.max(np.abs(sub[col][:n] - base[col][:n]))
            assert err <= 1e-9 * rng, f"{name} {col}: dt={dt} vs {coarse}: {err} (range {rng})"


def test_static_load_is_physical(ringtire_fmu):
    res = simulate_fmu(
        str(ringtire_fmu),
        stop_time=0.3,
        output_interval=1e-3,
        start_values={"hub_z": -0.02, "road_profile_file": ""},
        output=["Fz_hub", "contact_length", "deflection"],
    )
    # the tyre pushes the hub up when the hub is 20 mm below the touching height
    assert res["Fz_hub"][-1] > 0.0
    assert res["deflection"][-1] == pytest.approx(0.02, rel=1e-9)
    assert res["contact_length"][-1] > 0.05
