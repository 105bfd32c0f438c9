//! The modal-table CSV format.

use proptest::prelude::*;
use ringtire::TableError;
use ringtire::modal_table::{Direction, Family, HEADER, ModalRow, ModalTable, TableFile};

const GOOD: &str = "# measured at the test rig\n\
pressure_Pa,speed_mps,n,family,direction,freq_Hz,damping_ratio\n\
800000,0,1,1,0,54.61,0.021\n\
\n\
# unknown labels allowed\n\
800000,16.6667,,,-1,58.7,\n\
700000,0,8,2,1,226.56,0.03\n";

#[test]
fn reads_comments_blanks_and_empty_fields() {
    let t = ModalTable::from_csv_str(GOOD, "good.csv").unwrap();
    assert_eq!(t.rows.len(), 3);
    assert_eq!(
        t.rows[1],
        ModalRow {
            pressure_pa: 800000.0,
            speed_mps: 16.6667,
            n: None,
            family: None,
            direction: Direction::Backward,
            freq_hz: 58.7,
            damping_ratio: None
        }
    );
    assert_eq!(t.rows[2].family, Some(Family::AntiPhase));
    assert_eq!(t.rows[2].direction, Direction::Forward);
}

#[test]
fn write_read_round_trip_is_exact() {
    let t = ModalTable::from_csv_str(GOOD, "good.csv").unwrap();
    let s = t.to_csv_string();
    assert!(s.starts_with(HEADER));
    assert_eq!(ModalTable::from_csv_str(&s, "rt.csv").unwrap(), t);
    let p = ringtire::TireParams::gl073a();
    let op = ringtire::OperatingPoint::nominal(&p);
    let ms = ringtire::modes(
        &p,
        &op,
        &ringtire::ModelOptions {
            harmonics: 4,
            inextensible: true,
            ..Default::default()
        },
    );
    let tm = ModalTable::from_modes(&op, &ms);
    assert_eq!(tm.rows.len(), ms.len());
    assert_eq!(
        ModalTable::from_csv_str(&tm.to_csv_string(), "m.csv").unwrap(),
        tm
    );
}

fn err(s: &str) -> TableError {
    ModalTable::from_csv_str(s, "bad.csv").unwrap_err()
}

#[test]
fn errors_name_file_line_and_field() {
    let h = format!("{HEADER}\n");
    let e = err("pressure,speed\n1,2\n");
    assert!(matches!(e, TableError::Header { line: 1, .. }) && e.to_string().contains("bad.csv:1"));
    let e = err(&format!("{h}800000,0,1,1,0,54.6\n"));
    assert!(
        matches!(
            e,
            TableError::Columns {
                line: 2,
                found: 6,
                ..
            }
        ),
        "{e}"
    );
    let e = err(&format!("{h}# c\n800000,0,1,1,0,abc,0.1\n"));
    assert!(
        e.to_string().contains("bad.csv:3") && e.to_string().contains("freq_Hz"),
        "{e}"
    );
    let e = err(&format!("{h}800000,0,1,1,0,NaN,0.1\n"));
    assert!(
        e.to_string().contains("freq_Hz") && e.to_string().contains("finite"),
        "{e}"
    );
    let e = err(&format!("{h}800000,0,1,1,0,-5,0.1\n"));
    assert!(e.to_string().contains("freq_Hz"), "{e}");
    let e = err(&format!("{h}800000,0,1,3,0,5,0.1\n"));
    assert!(e.to_string().contains("family"), "{e}");
    let e = err(&format!("{h}800000,0,-1,1,0,5,0.1\n"));
    assert!(e.to_string().contains("`n`"), "{e}");
    let e = err(&format!("{h}800000,0,1,1,2,5,0.1\n"));
    assert!(e.to_string().contains("direction"), "{e}");
    assert!(matches!(err("# only comments\n"), TableError::Empty { .. }));
}

/// The same table as `GOOD`, spelt in every way the CSV format allows.
#[test]
fn accepts_bom_crlf_spaces_quotes_and_indented_comments() {
    let reference = TableFile::from_csv_str(GOOD, "good.csv").unwrap();
    let crlf = GOOD.replace('\n', "\r\n");
    let bom = format!("\u{feff}{GOOD}");
    let bom_crlf = format!("\u{feff}{crlf}");
    let spaced = GOOD.replace(',', " ,  ").replace("\n800000", "\n  800000");
    let quoted = GOOD
        .replace("54.61", "\"54.61\"")
        .replace("226.56", "\"226.56\"");
    let indented = GOOD.replace("# unknown", "   # unknown");
    for (what, text) in [
        ("CRLF", crlf.as_str()),
        ("BOM", bom.as_str()),
        ("BOM + CRLF", bom_crlf.as_str()),
        ("spaces around fields", spaced.as_str()),
        ("quoted fields", quoted.as_str()),
        ("indented comment", indented.as_str()),
    ] {
        let t = TableFile::from_csv_str(text, "good.csv").unwrap_or_else(|e| panic!("{what}: {e}"));
        assert_eq!(t.table, reference.table, "{what}");
        // Line numbers are the file's, whatever the line ends: rows on lines 3, 6, 7.
        assert_eq!(t.lines, vec![3, 6, 7], "{what}");
    }
}

/// A BOM before a `# tire:` marker, CRLF ends and spaces keep the markers and their lines; an
/// error after them still names the right line.
#[test]
fn markers_survive_bom_and_crlf() {
    let text = "\u{feff}# tire: gl073a.toml\r\n  # frame: fixed \r\n\
pressure_Pa, speed_mps, n, family, direction, freq_Hz, damping_ratio\r\n\
800000, 16.67, 2, 1, +1, 64.1, \r\n\
800000, 16.67, 2, 1, 5, 64.1, \r\n";
    let e = TableFile::from_csv_str(text, "m.csv").unwrap_err();
    assert!(
        matches!(
            e,
            TableError::Field {
                line: 5,
                field: "direction",
                ..
            }
        ),
        "{e}"
    );
    let ok: String = text.lines().take(4).map(|l| format!("{l}\n")).collect();
    let t = TableFile::from_csv_str(&ok, "m.csv").unwrap();
    assert_eq!(t.meta.tire.as_deref(), Some("gl073a.toml"));
    assert_eq!((t.meta.tire_line, t.meta.frame_line), (1, 2));
    assert_eq!(t.meta.frame, Some(ringtire::Frame::Fixed));
    assert_eq!(t.table.rows[0].direction, Direction::Forward);
    assert_eq!(t.table.rows[0].damping_ratio, None);
}

/// A quote that never closes swallows the rest of the file into one field: the record is short
/// and the error names the line it starts on.
#[test]
fn broken_quoting_names_file_and_line() {
    let e = err(&format!(
        "{HEADER}\n800000,0,1,1,0,\"54.6,0.1\n800000,0,2,1,0,60,0.1\n"
    ));
    assert!(
        matches!(
            e,
            TableError::Columns {
                line: 2,
                found: 6,
                ..
            }
        ),
        "{e}"
    );
}

/// The enums' codes are the modal-table integers, both ways, in files and in JSON.
#[test]
fn family_and_direction_codes_round_trip() {
    for (code, f) in [
        (0u8, Family::Other),
        (1, Family::InPhase),
        (2, Family::AntiPhase),
    ] {
        assert_eq!(f.code(), code);
        assert_eq!(Family::from_code(code), Some(f));
        assert_eq!(Family::try_from(code), Ok(f));
        assert_eq!(u8::from(f), code);
        assert_eq!(f.to_string(), code.to_string());
        assert_eq!(serde_json::to_string(&f).unwrap(), code.to_string());
        assert_eq!(
            serde_json::from_str::<Family>(&code.to_string()).unwrap(),
            f
        );
    }
    for (code, d) in [
        (-1i8, Direction::Backward),
        (0, Direction::Standing),
        (1, Direction::Forward),
    ] {
        assert_eq!(d.code(), code);
        assert_eq!(Direction::from_code(code), Some(d));
        assert_eq!(Direction::try_from(code), Ok(d));
        assert_eq!(i8::from(d), code);
        assert_eq!(d.to_string(), code.to_string());
        assert_eq!(Direction::from_table_text(&d.to_string()), Some(d));
        assert_eq!(serde_json::to_string(&d).unwrap(), code.to_string());
        assert_eq!(
            serde_json::from_str::<Direction>(&code.to_string()).unwrap(),
            d
        );
    }
    assert_eq!(Direction::from_table_text("+1"), Some(Direction::Forward));
    for bad in [3u8, 255] {
        assert_eq!(Family::from_code(bad), None);
        assert!(serde_json::from_str::<Family>(&bad.to_string()).is_err());
    }
    for bad in [-2i8, 2] {
        assert_eq!(Direction::from_code(bad), None);
        assert!(serde_json::from_str::<Direction>(&bad.to_string()).is_err());
    }
    // Sorting by the enums sorts as the integer codes do.
    let mut fams = Family::ALL;
    fams.sort_by_key(|f| std::cmp::Reverse(*f));
    fams.sort();
    assert!(fams.windows(2).all(|w| w[0].code() < w[1].code()));
    let mut dirs = Direction::ALL;
    dirs.reverse();
    dirs.sort();
    assert!(dirs.windows(2).all(|w| w[0].code() < w[1].code()));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]
    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..300)) {
        let s = String::from_utf8_lossy(&bytes);
        let _ = ModalTable::from_csv_str(&s, "fuzz.csv");
        let _ = ModalTable::from_csv_str(&format!("{HEADER}\n{s}"), "fuzz.csv");
    }

    #[test]
    fn random_lines_never_panic(lines in proptest::collection::vec("[-0-9a-zA-Z.,#eE+ ]{0,40}", 0..10)) {
        let s = format!("{HEADER}\n{}", lines.join("\n"));
        if let Ok(t) = ModalTable::from_csv_str(&s, "fuzz.csv") {
            for r in &t.rows {
                prop_assert!(r.freq_hz.is_finite() && r.freq_hz >= 0.0);
            }
        }
    }
}
