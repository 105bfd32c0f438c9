//! The modal table's `# tire:` / `# frame:` markers and the plausibility checks that run before
//! anything is fitted to a table.

use proptest::prelude::*;
use ringtire::TableError;
use ringtire::modal_table::{HEADER, Limits, ModalRow, ModalTable, TableFile, TableMeta};
use ringtire::{Frame, ModelOptions, OperatingPoint, TireParams};

/// The model's own modes of the bundled tires: what a measurement of them looks like.
fn model_rows(p: &TireParams, speed_mps: f64, frame: Frame) -> Vec<ModalRow> {
    let mut rows = Vec::new();
    for pressure_pa in [0.3e6, 0.8e6] {
        let op = OperatingPoint {
            pressure_pa,
            speed_mps,
        };
        let opts = ModelOptions {
            harmonics: 12,
            frame,
            ..Default::default()
        };
        let ms = ringtire::modes(p, &op, &opts);
        rows.extend(
            ModalTable::from_modes(&op, &ms)
                .rows
                .into_iter()
                .filter(|r| r.freq_hz <= 1e4),
        );
    }
    rows
}

fn tires() -> Vec<TireParams> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/tires");
    ["gl073a.toml", "example_truck_315.toml", "st_9_5r17_5.toml"]
        .iter()
        .map(|f| TireParams::from_toml_file(&dir.join(f)).unwrap())
        .collect()
}

#[test]
fn the_models_own_modes_pass_the_checks() {
    // The full extensible model (all families, wheel and extensional modes up to 10 kHz) of three
    // different tires, at rest and at 30 m/s in both frames: every row is a possible
    // measurement, and the anti-phase family lies above the in-phase one at every n.
    for p in tires() {
        for (v, frame) in [
            (0.0, Frame::Fixed),
            (30.0, Frame::Fixed),
            (30.0, Frame::Rotating),
        ] {
            let t = ModalTable {
                rows: model_rows(&p, v, frame),
            };
            assert!(t.rows.len() > 40);
            let w = t.check_plausible(&Limits::default()).unwrap();
            assert!(w.is_empty(), "{w:?}");
        }
    }
}

fn table(rows: &str) -> TableFile {
    TableFile::from_csv_str(&format!("# rig test\n{HEADER}\n{rows}"), "m.csv").unwrap()
}

fn refused(rows: &str) -> String {
    let e = table(rows).check_plausible(&Limits::default()).unwrap_err();
    assert!(matches!(e, TableError::Implausible { .. }), "{e:?}");
    e.to_string()
}

#[test]
fn garbage_is_refused_naming_file_line_and_cause() {
    let ok = "800000,0,1,1,0,54.6,0.02\n";
    // Line 3 is the first data row (comment, header before it).
    for (row, needles) in [
        (
            "0.8,0,1,1,0,54.6,0.02",
            &["m.csv:4", "pressure_Pa", "MPa"][..],
        ),
        ("8,0,1,1,0,54.6,0.02", &["m.csv:4", "bar"]),
        ("800,0,1,1,0,54.6,0.02", &["m.csv:4", "kPa"]),
        ("0,0,1,1,0,54.6,0.02", &["m.csv:4", "pressure_Pa"]),
        ("3e6,0,1,1,0,54.6,0.02", &["m.csv:4", "pressure_Pa"]),
        (
            "800000,0,1,1,0,0.5,0.02",
            &["m.csv:4", "freq_Hz", "1..10000"],
        ),
        ("800000,0,1,1,0,1e-310,0.02", &["m.csv:4", "freq_Hz"]),
        ("800000,0,1,1,0,1e30,0.02", &["m.csv:4", "freq_Hz", "1e30"]),
        (
            "800000,1e6,1,1,1,54.6,0.02",
            &["m.csv:4", "speed_mps", "km/h"],
        ),
        ("800000,-100,1,1,1,54.6,0.02", &["m.csv:4", "speed_mps"]),
        (
            "800000,0,999999999,1,0,54.6,0.02",
            &["m.csv:4", "n = 999999999"],
        ),
        // Family labels swapped: family 2 below family 1 (line 3) at n = 1.
        ("800000,0,1,2,0,40,0.02", &["m.csv:4", "m.csv:3", "swapped"]),
    ] {
        let msg = refused(&format!("{ok}{row}\n"));
        for n in needles {
            assert!(msg.contains(n), "{row}: `{n}` not in {msg}");
        }
    }
    // The rating and the harmonic cap are limits the caller sets.
    let lim = Limits {
        max_speed_mps: 200.0,
        max_n: 8,
        ..Limits::default()
    };
    assert!(
        table("800000,100,1,1,1,54.6,\n")
            .check_plausible(&lim)
            .is_ok()
    );
    let e = table("800000,0,9,1,0,160,\n")
        .check_plausible(&lim)
        .unwrap_err()
        .to_string();
    assert!(e.contains("--harmonics"), "{e}");
    // Without a file, the row is named by its position.
    let t = ModalTable {
        rows: table(&format!("{ok}8,0,1,1,0,54.6,\n")).table.rows,
    };
    let e = t
        .check_plausible(&Limits::default())
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("row 2:"), "{e}");
}

#[test]
fn unassigned_labels_are_valid_and_unusual_damping_is_a_warning() {
    // Empty n / family mean "not assigned" (the format allows it): never refused for that, and
    // not compared across families.
    let t = table(
        "800000,0,,,0,54.6,\n800000,0,1,,0,40,\n800000,0,,2,0,30,\n800000,0,1,1,0,54.6,0.5\n",
    );
    let w = t.check_plausible(&Limits::default()).unwrap();
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(w[0].at == "m.csv:6" && w[0].message.contains("damping_ratio"));
}

#[test]
fn markers_are_read_written_and_other_comments_stay_comments() {
    let text = format!(
        "# tire: ../tires/gl073a.toml\n# frame: rotating\n# tire-ish: not a marker\n#frame:rotating\n{HEADER}\n800000,16.7,1,1,1,54.6,\n"
    );
    let t = TableFile::from_csv_str(&text, "dir/sub/m.csv").unwrap();
    assert_eq!(t.meta.tire.as_deref(), Some("../tires/gl073a.toml"));
    assert_eq!(t.meta.frame, Some(Frame::Rotating));
    assert_eq!(t.lines, vec![6]);
    // Relative to the table's folder.
    assert_eq!(
        t.tire_path().unwrap(),
        std::path::Path::new("dir/sub/../tires/gl073a.toml")
    );
    // Written back, read back: the same rows and markers.
    let meta = TableMeta {
        tire: Some("tire.toml".into()),
        frame: Some(Frame::Fixed),
        ..Default::default()
    };
    let s = t.table.to_csv_string_with(&meta);
    assert!(s.starts_with("# tire: tire.toml\n# frame: fixed\n"));
    let back = TableFile::from_csv_str(&s, "m.csv").unwrap();
    assert_eq!(back.table, t.table);
    assert_eq!((back.meta.tire, back.meta.frame), (meta.tire, meta.frame));
    // The plain reader keeps accepting a table with markers.
    assert_eq!(ModalTable::from_csv_str(&text, "m.csv").unwrap(), t.table);
    // A marker with a bad value, or two that disagree, name their line.
    for (bad, line) in [
        (format!("# frame: sideways\n{HEADER}\n"), 1),
        (format!("# tire:\n{HEADER}\n"), 1),
        (format!("# frame: fixed\n{HEADER}\n# frame: rotating\n"), 3),
    ] {
        let e = TableFile::from_csv_str(&bad, "b.csv").unwrap_err();
        assert!(e.to_string().starts_with(&format!("b.csv:{line}:")), "{e}");
    }
}

#[test]
fn the_frame_of_a_moving_table_must_be_known() {
    let still = table("800000,0,1,1,0,54.6,\n");
    assert_eq!(still.resolve_frame(None, "--frame").unwrap(), Frame::Fixed);
    let moving = table("800000,0,1,1,0,54.6,\n800000,16.7,1,1,1,55.0,\n");
    let e = moving.resolve_frame(None, "--frame").unwrap_err();
    assert!(
        matches!(e, TableError::FrameUnknown { line: 4, .. }),
        "{e:?}"
    );
    assert!(e.to_string().contains("--frame"));
    assert_eq!(
        moving
            .resolve_frame(Some(Frame::Rotating), "--frame")
            .unwrap(),
        Frame::Rotating
    );
    let marked = TableFile::from_csv_str(
        &format!("{HEADER}\n# frame: fixed\n800000,16.7,1,1,1,55.0,\n"),
        "f.csv",
    )
    .unwrap();
    assert_eq!(marked.resolve_frame(None, "--frame").unwrap(), Frame::Fixed);
    let e = marked
        .resolve_frame(Some(Frame::Rotating), "--frame")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("f.csv:2") && e.contains("--frame rotating"),
        "{e}"
    );
}

/// Extremes that replace one number of a valid table (the file's structure kept).
const EXTREMES: [&str; 14] = [
    "0",
    "-0",
    "1e-310",
    "1e308",
    "-1e308",
    "NaN",
    "inf",
    "-inf",
    "4294967295",
    "999999999999",
    "-800000",
    "-1",
    "1e-5",
    "2.5",
];

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]
    #[test]
    fn value_mutations_are_refused_or_within_the_limits(
        row in 0usize..16, col in 0usize..7, which in 0usize..EXTREMES.len()
    ) {
        // A valid table (GL073A's in-extensible modes at 0.8 MPa) with one field replaced.
        let p = TireParams::gl073a();
        let op = OperatingPoint::nominal(&p);
        let ms = ringtire::modes(&p, &op, &ModelOptions { harmonics: 8, inextensible: true, ..Default::default() });
        let good = ModalTable::from_modes(&op, &ms).to_csv_string();
        let mut lines: Vec<String> = good.lines().map(String::from).collect();
        let k = 1 + row % (lines.len() - 1);
        let mut cols: Vec<String> = lines[k].split(',').map(String::from).collect();
        cols[col] = EXTREMES[which].to_string();
        lines[k] = cols.join(",");
        let text = lines.join("\n");
        let lim = Limits::default();
        // Never a panic; whatever passes both the reader and the checks is inside the limits.
        if let Ok(t) = TableFile::from_csv_str(&text, "fuzz.csv")
            && t.check_plausible(&lim).is_ok() {
                for r in &t.table.rows {
                    prop_assert!(r.pressure_pa >= lim.pressure_pa.0 && r.pressure_pa <= lim.pressure_pa.1);
                    prop_assert!(r.freq_hz >= lim.freq_hz.0 && r.freq_hz <= lim.freq_hz.1);
                    prop_assert!(r.speed_mps.abs() <= lim.max_speed_mps);
                    prop_assert!(r.n.is_none_or(|n| n <= lim.max_n));
                    prop_assert!(r.damping_ratio.is_none_or(|z| z.is_finite() && z >= 0.0));
                }
            }
    }
}

/// A crossing of the families caused by one wrong row is blamed on that row, not on its
/// partner of the other family: a family-1 row multiplied by 5 (a typing error) is out of line
/// with the family-1 modes at n − 1 and n + 1, its family-2 partner is not. A swap of one pair's
/// labels (both out of line) and of the whole table (neither) stays "swapped?".
#[test]
fn a_wrong_row_is_named_itself_and_a_swap_stays_a_swap() {
    let p = &tires()[0];
    let base: Vec<ModalRow> = model_rows(p, 0.0, Frame::Fixed)
        .into_iter()
        .filter(|r| r.family.is_some_and(|f| f.code() != 0) && r.freq_hz < 400.0)
        .collect();
    let find = |rows: &[ModalRow], n: u32, fam: u8| {
        rows.iter()
            .position(|r| {
                r.pressure_pa == 0.8e6 && r.n == Some(n) && r.family.map(|f| f.code()) == Some(fam)
            })
            .unwrap()
    };
    let refusal = |rows: Vec<ModalRow>| {
        ModalTable { rows }
            .check_plausible(&Limits::default())
            .unwrap_err()
            .to_string()
    };
    // (the rows are named by position: "row k:" counts from 1)
    let i1 = find(&base, 3, 1);
    let mut times5 = base.clone();
    times5[i1].freq_hz *= 5.0;
    let e = refusal(times5);
    assert!(e.starts_with(&format!("row {}:", i1 + 1)), "{e}");
    assert!(!e.contains("swapped"), "{e}");
    let i2 = find(&base, 3, 2);
    let mut one_pair = base.clone();
    let (f1, f2) = (one_pair[i1].freq_hz, one_pair[i2].freq_hz);
    one_pair[i1].freq_hz = f2;
    one_pair[i2].freq_hz = f1;
    assert!(refusal(one_pair).contains("swapped"));
    let mut whole = base.clone();
    for r in whole.iter_mut() {
        r.family = r
            .family
            .map(|f| ringtire::modal_table::Family::from_code(3 - f.code()).unwrap());
    }
    assert!(refusal(whole).contains("swapped"));
}
