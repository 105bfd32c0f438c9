//! Benchmark: all modal frequencies n = 0..16 of the full (extensible) model, one operating
//! point. Target < 50 µs. The `inextensible` group times the fitters' fast path (the real
//! half-size solves of the in-extensible model, bare and with cavity and hub compliance).
//! Run: `cargo bench -p ringtire --bench modes`.
use criterion::{Criterion, black_box, criterion_group, criterion_main};
use ringtire::harmonic::{Frame, ModelOptions, WheelBc};
use ringtire::modal::{modes, structural_frequencies};
use ringtire::params::{OperatingPoint, TireParams};

fn bench(c: &mut Criterion) {
    let p = TireParams::gl073a();
    let opts = ModelOptions {
        harmonics: 16,
        frame: Frame::Rotating,
        wheel: WheelBc::Fixed,
        inextensible: false,
    };
    let mut out = Vec::new();
    for (name, v) in [("omega0", 0.0), ("60kmh", 60.0 / 3.6)] {
        let op = OperatingPoint {
            pressure_pa: 0.8e6,
            speed_mps: v,
        };
        c.bench_function(&format!("structural_frequencies_n0-16_{name}"), |b| {
            b.iter(|| {
                structural_frequencies(black_box(&p), black_box(&op), &opts, &mut out);
                black_box(out.len())
            })
        });
        c.bench_function(&format!("modes_with_shapes_n0-16_{name}"), |b| {
            b.iter(|| black_box(modes(black_box(&p), black_box(&op), &opts).len()))
        });
    }
    bench_inextensible(c);
}

/// The fitters' fast path: eigenvalues only at rest (2×2) and spinning (4×4 linearisation),
/// and with cavity and hub compliance the extra coordinates (eigenvectors, up to 8×8).
fn bench_inextensible(c: &mut Criterion) {
    let bare = TireParams::gl073a();
    let mut extended = TireParams::gl073a();
    for (symbol, value) in [("cav_k", 3e5), ("k_hub", 5e7), ("k_hub_rot", 2e6)] {
        extended
            .set_symbol(symbol, value)
            .expect("cavity and hub symbols exist");
    }
    let opts = ModelOptions {
        harmonics: 16,
        frame: Frame::Fixed,
        wheel: WheelBc::Fixed,
        inextensible: true,
    };
    let mut out = Vec::new();
    let mut group = c.benchmark_group("inextensible");
    for (model, p) in [("bare", &bare), ("cavity_hub", &extended)] {
        for (name, v) in [("omega0", 0.0), ("60kmh", 60.0 / 3.6)] {
            let op = OperatingPoint {
                pressure_pa: 0.8e6,
                speed_mps: v,
            };
            group.bench_function(
                format!("structural_frequencies_n0-16_{model}_{name}"),
                |b| {
                    b.iter(|| {
                        structural_frequencies(black_box(p), black_box(&op), &opts, &mut out);
                        black_box(out.len())
                    })
                },
            );
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
