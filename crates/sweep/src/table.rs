//! The summary as a text table, for a terminal.

use std::fmt::Write;

use crate::summary::{Manifest, PointSummary};

/// The summary as the `sweep` binary prints it: a header, one line per point (its values, runs,
/// distinct runs, passes, success rate, Wilson interval and failure kinds), and a note when
/// some seeds repeated the same run.
pub fn summary_table(manifest: &Manifest, summaries: &[PointSummary]) -> String {
    let mut out = String::new();
    let keys: Vec<&str> = manifest
        .spec
        .params
        .iter()
        .map(|p| p.key.as_str())
        .collect();
    let widths: Vec<usize> = keys
        .iter()
        .enumerate()
        .map(|(i, k)| {
            summaries
                .iter()
                .filter_map(|s| s.values.get(i).map(|v| v.chars().count()))
                .chain([k.chars().count()])
                .max()
                .unwrap_or(0)
        })
        .collect();
    let mut head = String::new();
    for (k, w) in keys.iter().zip(&widths) {
        head.push_str(&format!("{k:<w$}  "));
    }
    let _ = writeln!(
        out,
        "{head}{:>5} {:>8} {:>6} {:>7}  {:<16}  failures",
        "runs", "distinct", "passes", "success", "95% interval"
    );
    for s in summaries {
        let mut line = String::new();
        for (v, w) in s.values.iter().zip(&widths) {
            line.push_str(&format!("{v:<w$}  "));
        }
        let _ = writeln!(
            out,
            "{line}{:>5} {:>8} {:>6} {:>7.2}  [{:.2}, {:.2}]      {}",
            s.runs,
            s.distinct_runs,
            s.passes,
            s.success_rate(),
            s.interval.0,
            s.interval.1,
            s.failure_kinds_text()
        );
    }
    if summaries.iter().any(|s| s.distinct_runs < s.runs) {
        let _ = writeln!(
            out,
            "(the 95% interval counts distinct runs: seeds with the same state_hash ran the same \
             simulation and are one sample)"
        );
    }
    out
}
