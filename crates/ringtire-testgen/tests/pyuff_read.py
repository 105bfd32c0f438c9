"""Outside-tool check of the generator's UFF58 writer with pyuff (run by hand):

    target/release/testgen --cause none --seed 3 --out /tmp/tg --frf
    python crates/ringtire-testgen/tests/pyuff_read.py /tmp/tg/hammer.uff

pyuff must read one dataset 15 and one complex dataset 58 per channel on a common even axis,
with the pressure on ID line 4, receptance (ordinate type 8), radial directions, and a
drive-point FRF whose imaginary part is negative at its largest peak (receptance of a
passive structure).
"""

import sys

import numpy as np
import pyuff

sets = pyuff.UFF(sys.argv[1]).read_sets()
d58 = [s for s in sets if s["type"] == 58]
d15 = [s for s in sets if s["type"] == 15]
assert len(d15) == 1 and d58, "need one dataset 15 and datasets 58"
x = d58[0]["x"]
for s in d58:
    assert s["ord_data_type"] == 6 and s["ordinate_spec_data_type"] == 8
    assert s["rsp_dir"] == 1 and s["ref_dir"] == 1
    assert s["id4"].startswith("pressure_Pa=")
    assert np.iscomplexobj(s["data"]) and len(s["data"]) == len(x)
    assert np.allclose(s["x"], x)
drive = next(s for s in d58 if s["rsp_node"] == s["ref_node"])
k = np.argmax(np.abs(drive["data"]))
assert drive["data"][k].imag < 0, drive["data"][k]
print(f"ok: {len(d58)} FRFs, {len(d15[0]['node_nums'])} nodes, drive-point peak {x[k]:.1f} Hz")
