//! UFF58 operating points and direction conventions: pressure/speed tokens with units on the
//! ID lines, load cases mapped in the sidecar, and responses in the global Cartesian frame
//! resolved into radial/tangential with the node coordinates.

use num_complex::Complex64;
use ringtire_ident::frf::{ChannelMeta, Direction, FrfSet, Point, Quantity, Ring};
use ringtire_ident::io::{Sidecar, parse_uff, write_uff_ascii};

/// Four belt-radial channels at 0/90/180/270°, distinct smooth FRFs, at one operating point.
fn set(p: f64, v: f64) -> FrfSet {
    let freq: Vec<f64> = (0..64).map(|k| k as f64 * 2.0).collect();
    let angles = [0.0, 90.0, 180.0, 270.0];
    FrfSet {
        channels: angles
            .iter()
            .map(|&a| ChannelMeta {
                name: format!("a{a}"),
                response: Point::belt_radial(a),
                reference: Point::belt_radial(0.0),
                quantity: Quantity::Accelerance,
                pressure_pa: p,
                speed_mps: v,
            })
            .collect(),
        data: angles
            .iter()
            .map(|a| {
                freq.iter()
                    .map(|f| Complex64::new(1.0 + a / 100.0, f / 50.0) / (1.0 + f / 30.0))
                    .collect()
            })
            .collect(),
        freq_hz: freq,
    }
}

#[test]
fn pressure_and_speed_tokens_with_units() {
    let text = write_uff_ascii(&set(8e5, 0.0));
    for (token, p, v) in [
        ("p=0.8MPa v=0", 8e5, 0.0),
        ("pressure=800kPa speed=60km/h", 8e5, 60.0 / 3.6),
        ("p=8bar v=16.5", 8e5, 16.5),
        ("pressure_Pa=600000 speed_kmh=36", 6e5, 10.0),
    ] {
        let t = text.replace("pressure_Pa=800000.0 speed_mps=0.0", token);
        let s = parse_uff(t.as_bytes(), "t.uff", None).unwrap();
        for c in &s.channels {
            assert!(
                (c.pressure_pa - p).abs() < 1e-9 * p,
                "{token}: {}",
                c.pressure_pa
            );
            assert!((c.speed_mps - v).abs() < 1e-12, "{token}: {}", c.speed_mps);
        }
    }
    // A pressure without a unit below 1000 is ambiguous (0.8 MPa? 0.8 bar?): an error.
    let t = text.replace("pressure_Pa=800000.0 speed_mps=0.0", "p=0.8");
    let e = parse_uff(t.as_bytes(), "t.uff", None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("no unit"), "{e}");
}

/// Sets the record 6 load case (columns 21-30) of every dataset 58 with a pressure of `p1`.
fn with_load_cases(text: &str) -> String {
    let mut out = String::new();
    let mut lc = 0;
    for l in text.lines() {
        if l.contains("pressure_Pa=") {
            lc = if l.contains("pressure_Pa=600000") {
                1
            } else {
                2
            };
            out.push_str(&format!("{:<80}\n", "NONE"));
            continue;
        }
        // Record 6 starts with the function type (4) in I5, then I10 function id 1.
        if l.starts_with("    4         1    1") {
            out.push_str(&format!("{}{:10}{}\n", &l[..20], lc, &l[30..]));
            continue;
        }
        out.push_str(l);
        out.push('\n');
    }
    out
}

#[test]
fn load_cases_give_the_operating_points_from_the_sidecar() {
    let mut all = set(6e5, 0.0);
    let b = set(8e5, 5.0);
    all.channels.extend(b.channels);
    all.data.extend(b.data);
    let text = with_load_cases(&write_uff_ascii(&all));
    let sc = Sidecar::from_str(
        "[load_cases.1]\npressure_Pa = 600000.0\n[load_cases.2]\npressure_Pa = 800000.0\nspeed_mps = 5.0\n",
        "t.uff.toml",
    )
    .unwrap();
    let s = parse_uff(text.as_bytes(), "t.uff", Some(&sc)).unwrap();
    let ops: Vec<(f64, f64)> = s
        .channels
        .iter()
        .map(|c| (c.pressure_pa, c.speed_mps))
        .collect();
    assert_eq!(ops[..4], [(6e5, 0.0); 4]);
    assert_eq!(ops[4..], [(8e5, 5.0); 4]);
    // Without the mapping the two load cases would silently become one operating point.
    let sc = Sidecar::from_str("pressure_Pa = 800000.0\n", "t.uff.toml").unwrap();
    let e = parse_uff(text.as_bytes(), "t.uff", Some(&sc))
        .unwrap_err()
        .to_string();
    assert!(e.contains("load case"), "{e}");
}

#[test]
fn global_cartesian_directions_are_resolved_with_the_node_angles() {
    // Nodes on the belt at φ = 30° and 120° (tire plane X-Z); response in X and Z, force along
    // global Z at the node at 90° (radial there). The radial FRF is cos φ H_x + sin φ H_z, the
    // tangential −sin φ H_x + cos φ H_z (exact arithmetic on E20.11 values: 1e-10).
    let freq: Vec<f64> = (0..32).map(|k| k as f64).collect();
    let hx: Vec<Complex64> = freq.iter().map(|f| Complex64::new(1.0, f / 10.0)).collect();
    let hz: Vec<Complex64> = freq.iter().map(|f| Complex64::new(-0.5, f / 7.0)).collect();
    let mut u = String::from("    -1\n  2411\n");
    for (n, phi) in [(1, 30.0f64), (2, 120.0), (3, 90.0)] {
        let (s, c) = phi.to_radians().sin_cos();
        u.push_str(&format!("{n:10}{:10}{:10}{:10}\n", 0, 0, 0));
        u.push_str(&format!("{:25.16E}{:25.16E}{:25.16E}\n", c, 0.0, s));
    }
    u.push_str("    -1\n");
    let ds58 = |node: i64, dir: i64, h: &[Complex64]| {
        let mut s = String::from("    -1\n    58\n");
        for l in [
            "x",
            "ringtire-ident",
            "NONE",
            "pressure_Pa=800000 speed_mps=0",
            "NONE",
        ] {
            s.push_str(&format!("{l:<80}\n"));
        }
        s.push_str(&format!(
            "{:5}{:10}{:5}{:10} {:>10}{:10}{:4} {:>10}{:10}{:4}\n",
            4, 1, 1, 0, "NONE", node, dir, "NONE", 3, 3
        ));
        s.push_str(&format!(
            "{:10}{:10}{:10}{:>13}{:>13}{:>13}\n",
            6,
            h.len(),
            1,
            "0.00000e+00",
            "1.00000e+00",
            "0.00000e+00"
        ));
        for (spec, name) in [
            (18, "Frequency"),
            (12, "Response"),
            (13, "Force"),
            (0, "NONE"),
        ] {
            s.push_str(&format!(
                "{spec:10}{:5}{:5}{:5} {name:<20} {:<20}\n",
                0, 0, 0, "SI"
            ));
        }
        for v in h {
            s.push_str(&format!("{:20.11e}{:20.11e}\n", v.re, v.im));
        }
        s.push_str("    -1\n");
        s
    };
    for node in [1, 2] {
        u.push_str(&ds58(node, 1, &hx));
        u.push_str(&ds58(node, 3, &hz));
    }
    let s = parse_uff(u.as_bytes(), "g.uff", None).unwrap();
    assert_eq!(s.channels.len(), 4);
    for (c, d) in s.channels.iter().zip(&s.data) {
        assert_eq!(c.reference.direction, Direction::Radial);
        assert!((c.reference.angle_deg - 90.0).abs() < 1e-9);
        assert_eq!(c.response.ring, Ring::Belt);
        let phi = c.response.angle_deg.to_radians();
        let (sn, cs) = phi.sin_cos();
        let (wx, wz) = match c.response.direction {
            Direction::Radial => (cs, sn),
            Direction::Tangential => (-sn, cs),
        };
        for k in 0..freq.len() {
            let want = hx[k] * wx + hz[k] * wz;
            assert!(
                (d[k] - want).norm() < 1e-10 * want.norm().max(1.0),
                "{c:?} line {k}"
            );
        }
    }
    // X alone at 30° is neither radial nor tangential: an error naming the node.
    let mut only_x = String::from(&u[..u.find("    -1\n    58").unwrap()]);
    only_x.push_str(&ds58(1, 1, &hx));
    let e = parse_uff(only_x.as_bytes(), "g.uff", None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("node 1") && e.contains("both X and Z"), "{e}");
}
