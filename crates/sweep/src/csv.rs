//! The sweep's CSV, written and read with the `csv` crate: RFC 4180, comma-separated, `\n`
//! line ends, a field quoted (its quotes doubled) only when it holds a comma, a quote or a
//! line break; ragged records are written as they are, and checked by whoever reads them.

use crate::SweepError;

/// The text of `records`, one line each; `file` names the file in an error.
pub(crate) fn write_csv<I, R, F>(file: &'static str, records: I) -> Result<String, SweepError>
where
    I: IntoIterator<Item = R>,
    R: IntoIterator<Item = F>,
    F: AsRef<[u8]>,
{
    let bad = |why: String| SweepError::Csv { file, why };
    let mut writer = ::csv::WriterBuilder::new()
        .terminator(::csv::Terminator::Any(b'\n'))
        .quote_style(::csv::QuoteStyle::Necessary)
        .flexible(true)
        .from_writer(Vec::new());
    for record in records {
        writer
            .write_record(record)
            .map_err(|e| bad(e.to_string()))?;
    }
    let bytes = writer.into_inner().map_err(|e| bad(e.to_string()))?;
    String::from_utf8(bytes).map_err(|e| bad(e.to_string()))
}

/// A reader of CSV `text` that takes every record, the header included, as it is (a final
/// line break is optional, `\r\n` line ends are accepted, quoted fields may hold commas,
/// quotes and line breaks).
pub(crate) fn reader(text: &str) -> ::csv::Reader<&[u8]> {
    ::csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .from_reader(text.as_bytes())
}

/// Parses CSV `text` into records of fields, as the sweep reads its files.
pub fn parse_csv(text: &str) -> Result<Vec<Vec<String>>, String> {
    reader(text)
        .records()
        .map(|record| {
            record
                .map(|r| r.iter().map(str::to_string).collect())
                .map_err(|e| e.to_string())
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(fields: &[&str]) -> String {
        write_csv("test.csv", [fields]).unwrap_or_default()
    }

    /// The bytes the sweep wrote before it used the `csv` crate (`runs.csv` of the sweeps
    /// in `tests/` are compared byte for byte).
    #[test]
    fn quotes_only_what_needs_it() {
        assert_eq!(line(&["0.5"]), "0.5\n");
        assert_eq!(line(&["[0.1,0.5]"]), "\"[0.1,0.5]\"\n");
        assert_eq!(line(&["say \"hi\""]), "\"say \"\"hi\"\"\"\n");
        assert_eq!(line(&["two\nlines"]), "\"two\nlines\"\n");
        assert_eq!(line(&["cr\rhere"]), "\"cr\rhere\"\n");
        assert_eq!(line(&["a", "b,c", ""]), "a,\"b,c\",\n");
        assert_eq!(line(&["[0.1, 0.5]", "x y"]), "\"[0.1, 0.5]\",x y\n");
        assert_eq!(
            write_csv("test.csv", [vec!["a", "b"], vec!["1"]]).unwrap_or_default(),
            "a,b\n1\n",
            "ragged records are written as they are"
        );
        // Surrounding space is not quoted (RFC 4180 keeps it), and reads back as it was.
        assert_eq!(line(&[" padded "]), " padded \n");
        assert_eq!(
            parse_csv(&line(&[" padded "])),
            Ok(vec![vec![" padded ".to_string()]])
        );
    }

    #[test]
    fn parses_what_it_writes() {
        let records = vec![
            vec!["point".to_string(), "value".to_string(), "note".to_string()],
            vec![
                "0".to_string(),
                "[0.1,0.5]".to_string(),
                "say \"hi\"".to_string(),
            ],
            vec![
                "1".to_string(),
                String::new(),
                "two\nlines, and more".to_string(),
            ],
        ];
        let text = write_csv("test.csv", &records).unwrap_or_default();
        assert_eq!(parse_csv(&text), Ok(records.clone()));
        assert_eq!(
            parse_csv("a,b\r\n1,2"),
            Ok(vec![
                vec!["a".to_string(), "b".to_string()],
                vec!["1".to_string(), "2".to_string()]
            ])
        );
    }
}
