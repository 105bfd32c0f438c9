//! The README's FMU variable table is the one generated from the variable table: the block
//! between the marker comments equals `ringtire pack --list-variables --markdown`, and each of
//! its rows is, verbatim, a row of the complete `ringtire pack --list-variables`.

mod common;
use common::*;

#[test]
fn readme_fmu_table_is_the_generated_one() {
    let readme = std::fs::read_to_string(repo().join("README.md")).unwrap();
    let begin = "<!-- fmu-variables:begin -->";
    let end = "<!-- fmu-variables:end -->";
    let b = readme
        .find(begin)
        .expect("README.md lacks the begin marker");
    let e = readme.find(end).expect("README.md lacks the end marker") + end.len();
    let block = format!("{}\n", &readme[b..e]);
    let generated = ok(&["pack", "--list-variables", "--markdown"]).stdout;
    assert_eq!(
        block, generated,
        "README.md's FMU table is stale: run `ringtire pack --list-variables --markdown --readme README.md`"
    );
    let full = ok(&["pack", "--list-variables"]).stdout;
    let full_rows: Vec<&str> = full.lines().collect();
    let rows: Vec<&str> = block.lines().filter(|l| l.starts_with("| `")).collect();
    assert!(rows.len() >= 30, "{} rows", rows.len());
    for r in &rows {
        assert!(full_rows.contains(r), "not in --list-variables: {r}");
    }
    // rows whose defaults or presence are easy to get out of step with the variable table
    for name in [
        "belt_load_angle",
        "belt_load_half_width",
        "contact_tread_damping",
        "inflation_pressure",
    ] {
        assert!(
            rows.iter().any(|r| r.starts_with(&format!("| `{name}` |"))),
            "{name}"
        );
    }
}

/// --readme rewrites only the marked block of a file and is idempotent; a file without the
/// markers is an error naming it.
#[test]
fn readme_option_replaces_only_the_marked_block() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("R.md");
    std::fs::write(
        &f,
        "# head\n\n<!-- fmu-variables:begin -->\nold\n<!-- fmu-variables:end -->\n\ntail\n",
    )
    .unwrap();
    let p = f.to_str().unwrap();
    ok(&["pack", "--list-variables", "--markdown", "--readme", p]);
    let once = std::fs::read_to_string(&f).unwrap();
    let generated = ok(&["pack", "--list-variables", "--markdown"]).stdout;
    assert_eq!(once, format!("# head\n\n{generated}\ntail\n"));
    ok(&["pack", "--list-variables", "--markdown", "--readme", p]);
    assert_eq!(std::fs::read_to_string(&f).unwrap(), once);
    std::fs::write(&f, "no markers\n").unwrap();
    fails(
        &["pack", "--list-variables", "--markdown", "--readme", p],
        1,
        &["R.md", "fmu-variables:begin"],
    );
}
