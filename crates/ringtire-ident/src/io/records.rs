//! The CSV layer under the FRF and time-series readers: records with their 1-based line
//! numbers, by the `csv` crate (quoted fields, CRLF, a UTF-8 byte-order mark, spaces around
//! fields). Blank lines and `#` comment lines (a `#` first on the line, after any spaces), which
//! both formats document, are skipped.

use crate::error::ReadError;

/// One non-blank, non-comment CSV record and the line it starts on.
pub(crate) struct Record {
    pub line: usize,
    pub fields: csv::StringRecord,
}

impl Record {
    /// Field `i` (trimmed), "" past the end.
    pub fn get(&self, i: usize) -> &str {
        self.fields.get(i).unwrap_or("")
    }

    pub fn len(&self) -> usize {
        self.fields.len()
    }
}

/// The records of `text` (named `file` in errors). Rows of any width are returned: each reader
/// checks them against its header and names the line.
pub(crate) fn records(text: &str, file: &str) -> Result<Vec<Record>, ReadError> {
    // The reader skips comment and blank lines without counting them in its positions, and
    // counts a CRLF line end short: so comment and blank lines reach it as one empty quoted
    // field each (dropped below) and line ends as LF. Every physical line is then a record and
    // the reader's line numbers are the editor's.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut masked = String::with_capacity(text.len() + 64);
    for line in text.split_inclusive('\n') {
        let body = line.trim_end_matches(['\r', '\n']);
        if body.trim().is_empty() || body.trim_start().starts_with('#') {
            masked.push_str("\"\"");
        } else {
            masked.push_str(body);
        }
        if line.ends_with('\n') {
            masked.push('\n');
        }
    }
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(masked.as_bytes());
    let mut out = Vec::new();
    for rec in reader.records() {
        let fields = rec.map_err(|e| {
            let line = e.position().map_or(0, |p| p.line() as usize);
            ReadError::parse(file, line, "row", format!("not CSV: {e}"))
        })?;
        if fields.iter().all(str::is_empty) {
            continue;
        }
        let line = fields.position().map_or(0, |p| p.line() as usize);
        out.push(Record { line, fields });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Line numbers count every physical line (comments, blanks, CRLF ends), as an editor does.
    #[test]
    fn lines_bom_crlf_comments_and_spaces() {
        let text =
            "\u{feff}# comment\r\n\r\na, b\r\n   \r\n  # indented comment\r\n1,  2 \r\n\"3\",4\r\n";
        let r = records(text, "t.csv").unwrap();
        let got: Vec<(usize, Vec<&str>)> = r
            .iter()
            .map(|r| (r.line, r.fields.iter().collect()))
            .collect();
        assert_eq!(
            got,
            vec![
                (3, vec!["a", "b"]),
                (6, vec!["1", "2"]),
                (7, vec!["3", "4"])
            ]
        );
    }
}
