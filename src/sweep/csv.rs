//! The little CSV the sweep writes and reads back (RFC 4180: comma-separated, a field with a
//! comma, quote, line break or surrounding space quoted, quotes doubled, `\n` line ends).

/// `field` as a CSV field: quoted (with its quotes doubled) when it holds a comma, a quote, a
/// line break or leading or trailing space, as it is otherwise.
pub fn csv_field(field: &str) -> String {
    let needs_quotes = field.contains([',', '"', '\n', '\r'])
        || field.starts_with(char::is_whitespace)
        || field.ends_with(char::is_whitespace);
    if needs_quotes {
        format!("\"{}\"", field.replace('"', "\"\""))
    } else {
        field.to_string()
    }
}

/// One CSV record with its `\n`.
pub fn csv_line<S: AsRef<str>>(fields: &[S]) -> String {
    let mut line = fields
        .iter()
        .map(|f| csv_field(f.as_ref()))
        .collect::<Vec<_>>()
        .join(",");
    line.push('\n');
    line
}

/// Parses CSV text into records of fields (quoted fields may hold commas, quotes and line
/// breaks). A final line break is optional; `\r\n` line ends are accepted.
pub fn parse_csv(text: &str) -> Result<Vec<Vec<String>>, String> {
    let mut records = Vec::new();
    let mut record = Vec::new();
    let mut field = String::new();
    let mut chars = text.chars().peekable();
    let mut line = 1;
    let mut at_field_start = true;
    while let Some(c) = chars.next() {
        match c {
            '"' if at_field_start => {
                at_field_start = false;
                loop {
                    match chars.next() {
                        Some('"') if chars.peek() == Some(&'"') => {
                            chars.next();
                            field.push('"');
                        }
                        Some('"') => break,
                        Some(c) => {
                            if c == '\n' {
                                line += 1;
                            }
                            field.push(c);
                        }
                        None => return Err(format!("line {line}: a quoted field is not closed")),
                    }
                }
                if !matches!(chars.peek(), None | Some(',' | '\n' | '\r')) {
                    return Err(format!("line {line}: text after a closing quote"));
                }
            }
            ',' => {
                record.push(std::mem::take(&mut field));
                at_field_start = true;
            }
            '\r' if chars.peek() == Some(&'\n') => {}
            '\n' => {
                record.push(std::mem::take(&mut field));
                records.push(std::mem::take(&mut record));
                at_field_start = true;
                line += 1;
            }
            c => {
                at_field_start = false;
                field.push(c);
            }
        }
    }
    if !at_field_start || !field.is_empty() || !record.is_empty() {
        record.push(field);
        records.push(record);
    }
    Ok(records)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quotes_only_what_needs_it() {
        assert_eq!(csv_field("0.5"), "0.5");
        assert_eq!(csv_field(""), "");
        assert_eq!(csv_field("[0.1,0.5]"), "\"[0.1,0.5]\"");
        assert_eq!(csv_field("say \"hi\""), "\"say \"\"hi\"\"\"");
        assert_eq!(csv_field("two\nlines"), "\"two\nlines\"");
        assert_eq!(csv_field(" padded"), "\" padded\"");
        assert_eq!(csv_line(&["a", "b,c", ""]), "a,\"b,c\",\n");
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
        let text: String = records.iter().map(|r| csv_line(r)).collect();
        assert_eq!(parse_csv(&text), Ok(records.clone()));
        assert_eq!(
            parse_csv("a,b\r\n1,2"),
            Ok(vec![
                vec!["a".to_string(), "b".to_string()],
                vec!["1".to_string(), "2".to_string()]
            ])
        );
        assert!(parse_csv("a,\"b").is_err());
        assert!(parse_csv("\"a\"b,c\n").is_err());
    }
}
