//! Identification alone on independent FRFs: `ringtire-testgen` hammer FRFs (the same set-up as
//! the FRF hit table of `independent.rs`) through UFF58 → `parse_uff` → `ema::identify`, the
//! identified modes compared with the generator's true ring modes of the same pressure.

use ringtire_ident::ema::{EmaOptions, Estimator, identify_any, split_operating_points};
use ringtire_ident::lsce::LsceOptions;
use ringtire_testgen::frf::{hammer_test, to_uff58};
use ringtire_testgen::{Case, CaseOptions, Cause, ModeKind, generate};

const SENSORS_PER_RING: usize = 32;
const FRF_BAND_HZ: f64 = 300.0;
const FRF_LINE_HZ: f64 = 0.2;
const FRF_NOISE: f64 = 0.005;
const LSCE_MAX_ORDER: usize = 80;

fn ema_options(spatial_harmonics: bool) -> EmaOptions {
    EmaOptions {
        spatial_harmonics,
        estimator: Estimator::Lsce,
        poles: LsceOptions {
            max_order: LSCE_MAX_ORDER,
            f_lower: 20.0,
            ..Default::default()
        },
        ..Default::default()
    }
}

/// (n, family, frequency) of the generator's ring modes of pressure index `pi` in the band,
/// one entry per doublet.
fn true_modes(case: &Case, pi: usize, f_lo: f64, f_hi: f64) -> Vec<(usize, u8, f64)> {
    let mut out: Vec<(usize, u8, f64)> = Vec::new();
    for m in &case.modes[pi].1 {
        if let ModeKind::Ring { family } = m.kind
            && m.freq_hz >= f_lo
            && m.freq_hz <= f_hi
            && !out
                .iter()
                .any(|o| o.0 == m.n && o.1 == family && (o.2 / m.freq_hz - 1.0).abs() < 1e-3)
        {
            out.push((m.n, family, m.freq_hz));
        }
    }
    out.sort_by(|a, b| a.2.total_cmp(&b.2));
    out
}

#[test]
#[ignore = "diagnostic print: RINGTIRE_FRF_SEED, RINGTIRE_FRF_CAUSE"]
fn print_identified_vs_true_modes() {
    let seed: u64 = std::env::var("RINGTIRE_FRF_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1000);
    let cause_name = std::env::var("RINGTIRE_FRF_CAUSE").unwrap_or_else(|_| "none".into());
    let cause = std::iter::once(Cause::Null)
        .chain(Cause::EFFECTS)
        .find(|c| c.name() == cause_name)
        .expect("cause name");
    let case = generate(seed, cause, &CaseOptions::default());
    let frf = hammer_test(&case, SENSORS_PER_RING, FRF_BAND_HZ, FRF_LINE_HZ, FRF_NOISE);
    let set =
        ringtire_ident::io::uff::parse_uff(to_uff58(&frf).as_bytes(), "testgen.uff", None).unwrap();
    let harmonics = std::env::var("RINGTIRE_FRF_HARMONICS").is_ok_and(|v| v == "1");
    let opts = ema_options(harmonics);
    for (pi, sub) in split_operating_points(&set).iter().enumerate() {
        let r = identify_any(sub, &opts).unwrap();
        println!(
            "seed {seed} {cause_name} p = {} Pa: {:?}",
            sub.channels[0].pressure_pa, r.summary
        );
        if std::env::var("RINGTIRE_FRF_ALL").is_ok() {
            for m in case.modes[pi].1.iter().filter(|m| m.freq_hz < FRF_BAND_HZ) {
                if m.n == 0 || m.n > 15 || !matches!(m.kind, ModeKind::Ring { .. }) {
                    println!(
                        "  other n={} kind={:?} f={:.3} ring_share={:.3}",
                        m.n, m.kind, m.freq_hz, m.ring_share
                    );
                }
            }
        }
        let truth = true_modes(&case, pi, 20.0, FRF_BAND_HZ);
        for t in &truth {
            println!("  true  n={:2} fam={} f={:8.3}", t.0, t.1, t.2);
        }
        for (k, (row, lab)) in r.table.rows.iter().zip(&r.labels).enumerate() {
            let sp = &r.selected[k];
            let near = truth
                .iter()
                .min_by(|a, b| {
                    (a.2 - row.freq_hz)
                        .abs()
                        .total_cmp(&(b.2 - row.freq_hz).abs())
                })
                .unwrap();
            let ok = row.n == Some(near.0 as u32) && row.family.map(|f| f.code()) == Some(near.1);
            println!(
                "  ident f={:8.3} z={:.4} sd={:.3} n={:?} fam={:?} nq={:.3} fq={:.3} mult={} | nearest true n={} fam={} f={:.3} {}",
                row.freq_hz,
                row.damping_ratio.unwrap_or(f64::NAN),
                sp.freq_std_hz,
                row.n,
                row.family.map(|f| f.code()),
                lab.n_quality,
                lab.family_quality,
                r.multiplicity[k],
                near.0,
                near.1,
                near.2,
                if ok { "" } else { "<-- WRONG" }
            );
        }
    }
}
