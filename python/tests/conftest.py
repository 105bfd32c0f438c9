"""Shared fixtures for the RingTire FMU tests (python/tests/test_fmu*.py).

The FMU comes from the environment variable RINGTIRE_FMU (scripts/test-all sets it), default
fmu/RingTire.fmu relative to the repository root. Build it with
    cargo build --release -p ringtire-fmi && cargo run --release -p ringtire-fmi --bin pack-fmu
"""
import os
import pathlib

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
# Rust step-loop reference trajectories of this machine, written by
# `cargo test -p ringtire-fmi --test reference` (scripts/test-all runs cargo before pytest) with the
# step kernels the FMU picks on this CPU. The committed copies in crates/ringtire-fmi/tests/data are
# computed with the baseline kernels (machine-independent), which differ from the vector kernels at
# round-off, amplified to ~6e-5 of range by the tyre drop: they are not a valid fallback here.
# RINGTIRE_REFERENCE_DIR overrides the directory.
REFERENCE_DIR = pathlib.Path(
    os.environ.get("RINGTIRE_REFERENCE_DIR", REPO / "target" / "ringtire-fmi-reference")
)


def reference_csv(name):
    """Path of reference_<name>.csv; a clear failure when the Rust reference run is missing."""
    path = REFERENCE_DIR / f"reference_{name}.csv"
    if not path.is_file():
        pytest.fail(
            f"{path} missing: run `cargo test -p ringtire-fmi --test reference` first "
            "(it writes this machine's Rust step-loop reference), or set RINGTIRE_REFERENCE_DIR"
        )
    return path


@pytest.fixture(scope="session")
def ringtire_fmu():
    path = pathlib.Path(os.environ.get("RINGTIRE_FMU", REPO / "fmu" / "RingTire.fmu"))
    if not path.is_absolute():
        path = REPO / path
    if not path.is_file():
        pytest.fail(f"FMU not found: {path} (build and pack it first, or set RINGTIRE_FMU)")
    return path
