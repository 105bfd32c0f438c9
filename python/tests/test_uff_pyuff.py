"""UFF58 files written by pyuff 2.5.8 (ASCII and binary 58b) are read correctly by our reader.

The ringtire-ident-cli `read` subcommand prints the parsed FRF set as JSON. Node angles and
rings come from the sidecar `[nodes.N]`, the pressure and speed from the ID lines.
pyuff 2.5.8 truncates binary sets written with mode="overwrite" (it closes and reopens the
file in overwrite mode after the header), so the files are created empty and written with
mode="add", one write_sets call per set; pyuff reads those back correctly.
"""
import numpy as np
import pytest

from _ident_cli import run

pyuff = pytest.importorskip("pyuff")

SIDECAR = ('[nodes.1]\nring = "belt"\nangle_deg = 0.0\n'
           '[nodes.2]\nring = "belt"\nangle_deg = 90.0\n'
           '[nodes.3]\nring = "sidewall"\nangle_deg = 180.0\n')


@pytest.mark.parametrize("binary", [0, 1])
def test_pyuff_58_read(tmp_path, binary):
    freq = np.arange(0, 1001) * 0.25
    path = tmp_path / f"frf_{binary}.uff"
    path.write_text("")
    data = []
    for k in range(3):
        d = (1.0 + k) / (1.0 + 1j * freq / 50.0) * np.exp(-1j * 0.01 * k * freq)
        data.append(d)
        pyuff.UFF(str(path)).write_sets([pyuff.prepare_58(
            binary=binary, func_type=4, rsp_node=k + 1, rsp_dir=1 if k != 2 else -2,
            ref_node=1, ref_dir=1, data=d, x=freq,
            id1=f"chan{k}", id4="pressure_Pa=600000 speed_mps=5.5",
            ordinate_spec_data_type=12, orddenom_spec_data_type=13,
            abscissa_spec_data_type=18, abscissa_spacing=1)], mode="add")
    (tmp_path / f"frf_{binary}.uff.toml").write_text(SIDECAR)
    sets = pyuff.UFF(str(path)).read_sets()
    assert [int(s["rsp_node"]) for s in sets] == [1, 2, 3]  # pyuff reads its own file back
    got = run("read", path)
    assert np.allclose(got["freq_hz"], freq, rtol=1e-5, atol=0)
    assert len(got["channels"]) == 3
    for k, ch in enumerate(got["channels"]):
        meta = ch["meta"]
        assert meta["quantity"] == "accelerance"
        assert meta["pressure_pa"] == 600000.0 and meta["speed_mps"] == 5.5
        assert meta["reference"] == {"ring": "belt", "direction": "radial", "angle_deg": 0.0}
        assert meta["response"]["angle_deg"] == [0.0, 90.0, 180.0][k]
        assert meta["response"]["ring"] == ("sidewall" if k == 2 else "belt")
        assert meta["response"]["direction"] == ("tangential" if k == 2 else "radial")
        z = np.array(ch["re"]) + 1j * np.array(ch["im"])
        sign = -1.0 if k == 2 else 1.0  # rsp_dir -2: negative tangential flips the sign
        # ASCII: E20.11 (12 significant digits); binary: exact doubles.
        tol = 0 if binary else 1e-11
        assert np.allclose(z, sign * data[k], rtol=tol, atol=tol * np.abs(data[k]).max())
        assert np.allclose(z, sign * sets[k]["data"], rtol=tol, atol=0)


def test_ours_written_read_by_pyuff(tmp_path):
    prefix = tmp_path / "m"
    run("synth", prefix, "--lines", 256, "--sensors", 4)
    sets = pyuff.UFF(f"{prefix}.uff").read_sets()
    sets = sets if isinstance(sets, list) else [sets]
    s58 = [s for s in sets if s["type"] == 58]
    assert len(s58) == 4
    ours = run("read", f"{prefix}.uff")
    for s, ch in zip(s58, ours["channels"]):
        z = np.array(ch["re"]) + 1j * np.array(ch["im"])
        assert np.allclose(s["data"], z, rtol=1e-10)


def test_pyuff_global_frame_resolved_to_radial_tangential(tmp_path):
    """Nodes (dataset 2411, written by pyuff) on the belt in the tire plane X-Z; responses along
    global X (dir 1) and Z (dir 3), force along Z at the node at 90 deg (radial there). Our reader
    resolves u_r = cos(phi) u_x + sin(phi) u_z, u_t = -sin(phi) u_x + cos(phi) u_z."""
    freq = np.arange(0, 257) * 1.0
    path = tmp_path / "global.uff"
    phis = {1: 30.0, 2: 135.0, 3: 90.0}
    rad = np.radians(np.array(list(phis.values())))
    pyuff.UFF(str(path)).write_sets([pyuff.prepare_2411(
        node_nums=np.array(list(phis)), def_cs=np.zeros(3, dtype=int), disp_cs=np.zeros(3, dtype=int),
        color=np.zeros(3, dtype=int),
        x=np.cos(rad), y=np.zeros(3), z=np.sin(rad))], mode="overwrite")
    hx = (1.0 + 1j * freq / 10) / (1 + freq / 40)
    hz = (-0.5 + 1j * freq / 7) / (1 + freq / 60)
    for node in (1, 2):
        for d, h in ((1, hx), (3, hz)):
            pyuff.UFF(str(path)).write_sets([pyuff.prepare_58(
                binary=0, func_type=4, rsp_node=node, rsp_dir=d, ref_node=3, ref_dir=3, data=h * node, x=freq,
                id1=f"n{node}d{d}", id4="p=0.8MPa v=0", ordinate_spec_data_type=12,
                orddenom_spec_data_type=13, abscissa_spec_data_type=18, abscissa_spacing=1)], mode="add")
    got = run("read", path)
    assert len(got["channels"]) == 4
    for ch in got["channels"]:
        meta = ch["meta"]
        assert meta["pressure_pa"] == 800000.0 and meta["speed_mps"] == 0.0
        assert meta["reference"]["direction"] == "radial"
        assert abs(meta["reference"]["angle_deg"] - 90.0) < 1e-9
        node = 1 if abs(meta["response"]["angle_deg"] - 30.0) < 1e-9 else 2
        phi = np.radians(phis[node])
        wx, wz = ((np.cos(phi), np.sin(phi)) if meta["response"]["direction"] == "radial"
                  else (-np.sin(phi), np.cos(phi)))
        z = np.array(ch["re"]) + 1j * np.array(ch["im"])
        want = node * (wx * hx + wz * hz)
        # ASCII E20.11: 12 significant digits per value.
        assert np.allclose(z, want, rtol=1e-10, atol=1e-10 * np.abs(want).max())
