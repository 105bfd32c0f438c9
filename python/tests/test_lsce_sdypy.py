"""Our LSCE against sdypy-EMA's LSCE on the same GL073A model FRFs.

Data: 16 belt-radial accelerances of the core model (ringtire-ident-cli synth), 1024 lines to
400 Hz. Both estimators use model orders up to 40 (sdypy with lower=0: its band shift for lower > 0 is approximate; we drop poles below 20 Hz); sdypy's stable
poles are picked nearest to our identified frequencies (select_closest_poles). Tolerances
(issue 7): frequencies within 0.1 %, damping within 10 % relative.
"""
import numpy as np
import pytest

from _ident_cli import read_frf_csv, run

sdypy = pytest.importorskip("sdypy.EMA")


def test_lsce_matches_sdypy(tmp_path):
    prefix = tmp_path / "gl073a"
    run("synth", prefix, "--lines", 1024, "--fmax", 400)
    ours = run("ema", f"{prefix}.csv", "--max-order", 40, "--f-lower", 20)
    f_ours = np.array([m["freq_hz"] for m in ours["modes"]])
    z_ours = np.array([m["damping_ratio"] for m in ours["modes"]])
    assert len(f_ours) == 16
    freq, frf = read_frf_csv(f"{prefix}.csv")
    model = sdypy.Model(frf=frf, freq=freq, lower=0, upper=400, pol_order_high=40, frf_form="accelerance")
    model.get_poles(method="lsce", show_progress=False)
    model.select_closest_poles(list(f_ours), f_window=5)
    f_s = np.asarray(model.nat_freq)
    z_s = np.asarray(model.nat_xi)
    assert np.all(np.abs(f_s / f_ours - 1) < 1e-3), (f_s, f_ours)
    assert np.all(np.abs(z_s / z_ours - 1) < 0.10), (z_s, z_ours)
    # Both against the model truth (structural frequencies, modal damping 0.02).
    truth = np.loadtxt(f"{prefix}_modes.csv", delimiter=",", skiprows=1, usecols=(5,))
    for f in truth:
        assert np.min(np.abs(f_ours / f - 1)) < 1e-4


# Sum of modes written here (not by the core): 12 sensors on a ring, drive at sensor 0, a close
# pair 2.3 % apart at zeta = 2 % (150 / 153.45 Hz) and a heavily damped mode (zeta = 3.7 %).
MODES = [(48.0, 0.015, 1, 0.0), (75.0, 0.02, 2, 0.3), (112.0, 0.037, 1, 1.1), (150.0, 0.02, 3, 0.2),
         (153.45, 0.02, 2, 0.9), (205.0, 0.015, 4, 0.5), (260.0, 0.02, 3, 0.7), (310.0, 0.012, 5, 0.1)]


def _sum_of_modes(prefix, noise, seed):
    """Accelerance, 2048 lines to 400 Hz; residue psi_c psi_0 (-i w_r/2)(150/f_r)^2 (unit modal
    mass, peaks of one order); complex noise = noise x channel rms (as ringtire-ident's add_noise)."""
    f = np.arange(1, 2049) * 400.0 / 2048
    w = 2 * np.pi * f
    ang = np.arange(12) * 2 * np.pi / 12
    H = np.zeros((12, f.size), complex)
    for fr, z, k, ph in MODES:
        wr = 2 * np.pi * fr
        s = -z * wr + 1j * wr * np.sqrt(1 - z * z)
        psi = np.cos(k * ang + ph)
        A = psi * psi[0] * (-1j) * wr / 2 * (150.0 / fr) ** 2
        H += A[:, None] / (1j * w - s) + np.conj(A)[:, None] / (1j * w - np.conj(s))
    H *= (1j * w) ** 2
    rng = np.random.default_rng(seed)
    rms = np.sqrt(np.mean(np.abs(H) ** 2, axis=1, keepdims=True))
    H += noise * rms * (rng.standard_normal(H.shape) + 1j * rng.standard_normal(H.shape)) / np.sqrt(2)
    names = [f"c{i:02d}" for i in range(12)]
    with open(f"{prefix}.csv", "w") as fh:
        fh.write("freq_Hz," + ",".join(f"{n}_re,{n}_im" for n in names) + "\n")
        for j in range(f.size):
            fh.write(f"{float(f[j])!r}," + ",".join(f"{float(H[i, j].real)!r},{float(H[i, j].imag)!r}"
                                                    for i in range(12)) + "\n")
    with open(f"{prefix}.csv.toml", "w") as fh:
        fh.write('pressure_Pa = 800000.0\nquantity = "accelerance"\n'
                 'excitation = { ring = "belt", direction = "radial", angle_deg = 0.0 }\n')
        for i, n in enumerate(names):
            fh.write(f'[channels.{n}]\nring = "belt"\ndirection = "radial"\nangle_deg = {float(np.degrees(ang[i]))!r}\n')
    return f, H


# sdypy's order-60 LSCE on 12 x 2048 lines takes minutes: the side-by-side runs at the hardest
# noise level only (ours at 0 and 1 % is covered by crates/ringtire-ident/tests/ema_selection.rs).
@pytest.mark.parametrize("noise,seed", [(0.03, 2)])
def test_selection_side_by_side_with_sdypy(tmp_path, noise, seed):
    """Ours: exactly the 8 modes (no spurious one, the pair resolved, the zeta = 3.7 % mode kept),
    f within 1e-3 and zeta within 10 % of the truth. sdypy-EMA's LSCE at the same order 60 has
    poles near each of ours (its own stable poles, picked by select_closest_poles) within 0.5 %:
    both estimators see the same modes."""
    prefix = tmp_path / "sum"
    freq, frf = _sum_of_modes(prefix, noise, seed)
    ours = run("ema", f"{prefix}.csv", "--max-order", 60, "--f-lower", 20)
    f_ours = np.array([m["freq_hz"] for m in ours["modes"]])
    z_ours = np.array([m["damping_ratio"] for m in ours["modes"]])
    f_true = np.array([m[0] for m in MODES])
    z_true = np.array([m[1] for m in MODES])
    assert f_ours.size == len(MODES), (f_ours, ours["dropped"])
    assert np.all(np.abs(f_ours / f_true - 1) < 1e-3), f_ours
    assert np.all(np.abs(z_ours / z_true - 1) < 0.10), z_ours
    assert all(np.isfinite(m["freq_std_hz"]) and np.isfinite(m["damping_std"]) for m in ours["modes"])
    model = sdypy.Model(frf=frf, freq=freq, lower=0, upper=400, pol_order_high=60, frf_form="accelerance")
    model.get_poles(method="lsce", show_progress=False)
    model.select_closest_poles(list(f_ours), f_window=5)
    f_s = np.asarray(model.nat_freq)
    assert np.all(np.abs(f_s / f_ours - 1) < 5e-3), (f_s, f_ours)
