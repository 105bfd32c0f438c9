//! Readers and writers: round trips, rejected files, fuzzing, H1.
use num_complex::Complex64;
use proptest::prelude::*;
use ringtire_ident::ReadError;
use ringtire_ident::frf::{ChannelMeta, FrfSet, Point, Quantity};
use ringtire_ident::io::{
    H1Options, Sidecar, TimeSeries, Window, h1, parse_frf_csv, parse_timeseries_csv, parse_uff,
    write_frf_csv, write_uff_ascii,
};

fn sample_set() -> FrfSet {
    let freq: Vec<f64> = (0..40).map(|k| 2.5 + k as f64 * 0.25).collect();
    let mk = |name: &str, a: f64, q| ChannelMeta {
        name: name.into(),
        response: Point::belt_radial(a),
        reference: Point::belt_radial(0.0),
        quantity: q,
        pressure_pa: 8e5,
        speed_mps: 4.5,
    };
    FrfSet {
        data: (0..2)
            .map(|c| {
                freq.iter()
                    .map(|f| Complex64::new((f * 0.3 + c as f64).sin() / 3.0, -f.cos() * 1e-7))
                    .collect()
            })
            .collect(),
        channels: vec![
            mk("b000", 0.0, Quantity::Accelerance),
            mk("b090", 90.0, Quantity::Accelerance),
        ],
        freq_hz: freq,
    }
}

#[test]
fn frf_csv_round_trip_is_exact() {
    let set = sample_set();
    let (csv, sc) = write_frf_csv(&set);
    let side = Sidecar::from_str(&sc, "x.csv.toml").unwrap();
    let back = parse_frf_csv(&csv, "x.csv", &side).unwrap();
    assert_eq!(back, set);
}

#[test]
fn uff_ascii_round_trip() {
    let set = sample_set();
    let text = write_uff_ascii(&set);
    let back = parse_uff(text.as_bytes(), "x.uff", None).unwrap();
    assert_eq!(back.channels.len(), 2);
    for (a, b) in back.channels.iter().zip(&set.channels) {
        assert_eq!(a.quantity, b.quantity);
        assert_eq!((a.pressure_pa, a.speed_mps), (b.pressure_pa, b.speed_mps));
        assert_eq!(a.response.ring, b.response.ring);
        assert!((a.response.angle_deg - b.response.angle_deg).abs() < 1e-9);
    }
    // 12 significant digits in the data (E20.11), 6 in the abscissa (E13.5).
    for (ra, rb) in back.data.iter().zip(&set.data) {
        for (x, y) in ra.iter().zip(rb) {
            assert!((x - y).norm() <= 1e-11 * y.norm().max(1e-300), "{x} vs {y}");
        }
    }
    for (x, y) in back.freq_hz.iter().zip(&set.freq_hz) {
        assert!((x - y).abs() <= 1e-5 * y);
    }
}

fn sidecar() -> Sidecar {
    Sidecar::from_str(
        "pressure_Pa = 8e5\nquantity = \"accelerance\"\nexcitation = { ring = \"belt\", direction = \"radial\", angle_deg = 0.0 }\n[channels.a]\nring = \"belt\"\ndirection = \"radial\"\nangle_deg = 0.0\n",
        "s.toml",
    )
    .unwrap()
}

fn expect_err(r: Result<FrfSet, ReadError>, line: usize, field: &str) {
    match r {
        Err(ReadError::Parse {
            line: l,
            field: f,
            file,
            ..
        }) => {
            assert_eq!((l, f.as_str(), file.as_str()), (line, field, "f.csv"));
        }
        other => panic!("expected a parse error at line {line} field {field}, got {other:?}"),
    }
}

#[test]
fn bad_csv_files_are_rejected_with_file_line_field() {
    let sc = sidecar();
    let good = "freq_Hz,a_re,a_im\n0,1,0\n1,1,0\n2,1,0\n3,1,0\n";
    assert!(parse_frf_csv(good, "f.csv", &sc).is_ok());
    expect_err(
        parse_frf_csv("f,a_re,a_im\n0,1,0\n", "f.csv", &sc),
        1,
        "header",
    );
    expect_err(
        parse_frf_csv("# c\nfreq_Hz,a_re,a_x\n", "f.csv", &sc),
        2,
        "a_re",
    );
    expect_err(
        parse_frf_csv("freq_Hz,a_re,a_im\n0,1,0\n1,x,0\n", "f.csv", &sc),
        3,
        "a_re",
    );
    expect_err(
        parse_frf_csv("freq_Hz,a_re,a_im\n0,1,0\n1,1,NaN\n", "f.csv", &sc),
        3,
        "a_im",
    );
    expect_err(
        parse_frf_csv("freq_Hz,a_re,a_im\n-1,1,0\n", "f.csv", &sc),
        2,
        "freq_Hz",
    );
    expect_err(
        parse_frf_csv("freq_Hz,a_re,a_im\n0,1,0\n1,1\n", "f.csv", &sc),
        3,
        "row",
    );
    expect_err(
        parse_frf_csv("freq_Hz,a_re,a_im\n0,1,0\n1,1,0\n2.5,1,0\n", "f.csv", &sc),
        4,
        "freq_Hz",
    );
    expect_err(
        parse_frf_csv(
            "freq_Hz,b_re,b_im\n0,1,0\n1,1,0\n2,1,0\n3,1,0\n",
            "f.csv",
            &sc,
        ),
        1,
        "b",
    );
    // Unknown unit in the sidecar.
    let bad = Sidecar::from_str("pressure_Pa = 8e5\nquantity = \"furlongs\"\nexcitation = { ring = \"belt\", direction = \"radial\", angle_deg = 0.0 }\n[channels.a]\nring = \"belt\"\ndirection = \"radial\"\nangle_deg = 0.0\n", "s.toml").unwrap();
    match parse_frf_csv(good, "f.csv", &bad) {
        Err(ReadError::Parse { field, reason, .. }) => {
            assert!(field == "quantity" && reason.contains("furlongs"))
        }
        other => panic!("{other:?}"),
    }
    // Unknown sidecar key, with its line.
    match Sidecar::from_str("pressure_Pa = 1\n\nbogus = 3\n", "s.toml") {
        Err(ReadError::Parse { line, file, .. }) => {
            assert_eq!((line, file.as_str()), (3, "s.toml"))
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn bad_uff_files_are_rejected() {
    let text = write_uff_ascii(&sample_set());
    // Non-numeric data value.
    let lines: Vec<&str> = text.lines().collect();
    let i = lines.iter().position(|l| l.trim() == "58").unwrap() + 12;
    let mut m = lines.clone();
    let broken = format!("{:>20}{}", "abc", &lines[i][20..]);
    m[i] = &broken;
    match parse_uff(m.join("\n").as_bytes(), "u.uff", None) {
        Err(ReadError::Parse { line, field, .. }) => {
            assert_eq!((line, field.as_str()), (i + 1, "data"))
        }
        other => panic!("{other:?}"),
    }
    // Unknown unit (ordinate specific data type 0, no sidecar).
    let mut m = lines.clone();
    let j = lines.iter().position(|l| l.trim() == "58").unwrap() + 9;
    let unknown = format!("{:10}{}", 0, &lines[j][10..]);
    m[j] = &unknown;
    match parse_uff(m.join("\n").as_bytes(), "u.uff", None) {
        Err(ReadError::Parse { field, .. }) => assert_eq!(field, "ordinate_spec_data_type"),
        other => panic!("{other:?}"),
    }
    // Truncated binary block.
    let bin = b"    -1\n    58b     1     2    11        99     0     0     0     0\n";
    let mut b = bin.to_vec();
    for l in lines[lines.iter().position(|l| l.trim() == "58").unwrap() + 1..][..11].iter() {
        b.extend_from_slice(l.as_bytes());
        b.push(b'\n');
    }
    b.extend_from_slice(&[0u8; 10]);
    assert!(parse_uff(&b, "u.uff", None).is_err());
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, ..ProptestConfig::default() })]
    // Random edits of valid files never panic (they either parse or return an error).
    #[test]
    fn fuzz_readers_never_panic(pos in 0usize..4000, len in 0usize..40, junk in proptest::collection::vec(any::<u8>(), 0..40)) {
        let set = sample_set();
        let (csv, sc) = write_frf_csv(&set);
        let side = Sidecar::from_str(&sc, "s.toml").unwrap();
        let uff = write_uff_ascii(&set);
        for text in [csv.as_bytes(), uff.as_bytes(), sc.as_bytes()] {
            let p = pos.min(text.len());
            let e = (p + len).min(text.len());
            let mut t = text[..p].to_vec();
            t.extend_from_slice(&junk);
            t.extend_from_slice(&text[e..]);
            let s = String::from_utf8_lossy(&t);
            let _ = parse_frf_csv(&s, "f.csv", &side);
            let _ = parse_uff(&t, "f.uff", None);
            let _ = Sidecar::from_str(&s, "s.toml");
            let _ = parse_timeseries_csv(&s, "t.csv", &side);
        }
    }
}

#[test]
fn h1_of_sdof_matches_receptance_with_unit_coherence() {
    // x'' + 2ζω x' + ω² x = f/m, impulse response sampled; force = unit impulse at sample 0.
    let (fs, n) = (1024.0, 8192);
    let (w, z, m): (f64, f64, f64) = (2.0 * std::f64::consts::PI * 50.0, 0.02, 2.0);
    let wd = w * (1.0 - z * z).sqrt();
    let dt = 1.0 / fs;
    let mut force = vec![0.0; n];
    force[0] = 1.0 / dt; // impulse of 1 N·s
    let x: Vec<f64> = (0..n)
        .map(|k| {
            let t = k as f64 * dt;
            (-z * w * t).exp() * (wd * t).sin() / (m * wd)
        })
        .collect();
    let meta = ChannelMeta {
        name: "x".into(),
        response: Point::belt_radial(0.0),
        reference: Point::belt_radial(0.0),
        quantity: Quantity::Receptance,
        pressure_pa: 0.0,
        speed_mps: 0.0,
    };
    let ts = TimeSeries {
        dt,
        force,
        names: vec!["x".into()],
        responses: vec![x],
        meta: vec![meta],
    };
    let (set, coh) = h1(
        &ts,
        &H1Options {
            segment: 0,
            overlap: 0.0,
            window: Window::Rect,
        },
    )
    .unwrap();
    for (k, f) in set
        .freq_hz
        .iter()
        .enumerate()
        .filter(|(_, f)| **f > 10.0 && **f < 200.0)
    {
        let iw = Complex64::new(0.0, 2.0 * std::f64::consts::PI * f);
        let exact = 1.0 / (m * (w * w + 2.0 * z * w * iw + iw * iw));
        // Sampling a continuous impulse response: error O((ω dt)²) ≈ 1e-1 at 200 Hz / 1024 Hz
        // relative to the peak; compare against the peak magnitude.
        let peak = 1.0 / (m * 2.0 * z * w * w);
        assert!(
            (set.data[0][k] - exact).norm() < 0.03 * peak,
            "f = {f}: {} vs {exact}",
            set.data[0][k]
        );
        assert!((coh[0][k] - 1.0).abs() < 1e-9);
    }
}

#[test]
fn timeseries_csv_and_mag_phase_csv_parse() {
    let sc = sidecar();
    // Time series: a decaying response to an impulse; H1 from the parsed file equals H1 from
    // the arrays (the reader keeps every sample).
    let dt = 1e-3;
    let mut text = String::from("# impact\ntime_s,force_N,a\n");
    for k in 0..256 {
        let t = k as f64 * dt;
        let f = if k == 0 { 1.0 / dt } else { 0.0 };
        let x = (-20.0 * t).exp() * (2.0 * std::f64::consts::PI * 40.0 * t).sin();
        text.push_str(&format!("{t:?},{f:?},{x:?}\n"));
    }
    let ts = parse_timeseries_csv(&text, "t.csv", &sc).unwrap();
    assert_eq!(ts.force.len(), 256);
    assert!((ts.dt - dt).abs() < 1e-15);
    assert_eq!(ts.meta[0].quantity, Quantity::Accelerance);
    let (set, coh) = h1(
        &ts,
        &H1Options {
            segment: 0,
            overlap: 0.0,
            window: Window::Rect,
        },
    )
    .unwrap();
    assert_eq!(set.freq_hz.len(), 129);
    assert!(coh[0].iter().skip(1).all(|c| (c - 1.0).abs() < 1e-9));
    match parse_timeseries_csv("time_s,force_N,a\n0,1,1\n0.001,1,x\n", "t.csv", &sc) {
        Err(ReadError::Parse { line, field, .. }) => assert_eq!((line, field.as_str()), (3, "a")),
        other => panic!("{other:?}"),
    }
    // Magnitude/phase columns.
    let mp = "freq_Hz,a_mag,a_phase_deg\n0,1,0\n1,2,90\n2,1,180\n3,1,-90\n";
    let s = parse_frf_csv(mp, "f.csv", &sc).unwrap();
    assert!((s.data[0][1] - Complex64::new(0.0, 2.0)).norm() < 1e-15);
    assert!((s.data[0][2] - Complex64::new(-1.0, 0.0)).norm() < 1e-15);
    expect_err(
        parse_frf_csv("freq_Hz,a_mag,a_phase_deg\n0,-1,0\n", "f.csv", &sc),
        2,
        "a_mag",
    );
}

/// The same data in the other spellings CSV allows (a byte-order mark, CRLF line ends, spaces
/// after commas, quoted fields, blank and indented comment lines) reads to the same FRF set and
/// the same time series, and a bad value still names its physical line and its column.
#[test]
fn csv_dialects_read_alike_and_keep_line_numbers() {
    let set = sample_set();
    let (csv, sc) = write_frf_csv(&set);
    let side = Sidecar::from_str(&sc, "x.csv.toml").unwrap();
    let dressed: String = std::iter::once("\u{feff}\r\n  # dressed\r\n".to_string())
        .chain(csv.lines().map(|l| {
            if l.starts_with('#') {
                return format!("{l}\r\n");
            }
            // Every other field quoted (a quote opens a field only right after the comma),
            // the others after a space.
            let f: Vec<String> = l
                .split(',')
                .enumerate()
                .map(|(i, v)| {
                    if i % 2 == 0 {
                        format!("\"{v}\"")
                    } else {
                        format!(" {v}")
                    }
                })
                .collect();
            format!("{}\r\n", f.join(","))
        }))
        .collect();
    assert_eq!(parse_frf_csv(&dressed, "x.csv", &side).unwrap(), set);
    // Line 5 of the dressed text (BOM line, two comments, header) is the first data row; its
    // first response value (field 1, unquoted) made bad.
    let mut lines: Vec<String> = dressed.split("\r\n").map(str::to_string).collect();
    let mut row: Vec<String> = lines[4].split(',').map(str::to_string).collect();
    row[1] = " x".into();
    lines[4] = row.join(",");
    let bad = lines.join("\r\n");
    let name = &set.channels[0].name;
    expect_err(
        parse_frf_csv(&bad, "f.csv", &side),
        5,
        &format!("{name}_re"),
    );

    let sc = sidecar();
    let plain = "time_s,force_N,a\n0,1,0\n0.001,0,1\n0.002,0,2\n0.003,0,3\n0.004,0,4\n0.005,0,5\n0.006,0,6\n0.007,0,7\n";
    let dressed = format!(
        "\u{feff}# impact\r\n\r\n{}",
        plain.replace(',', " , ").replace('\n', "\r\n")
    );
    assert_eq!(
        parse_timeseries_csv(&dressed, "t.csv", &sc).unwrap(),
        parse_timeseries_csv(plain, "t.csv", &sc).unwrap()
    );
    match parse_timeseries_csv(&dressed.replace("0.005 ,", "0.0051 ,"), "t.csv", &sc) {
        Err(ReadError::Parse { line, field, .. }) => {
            assert_eq!((line, field.as_str()), (9, "time_s"))
        }
        other => panic!("{other:?}"),
    }
}
