//! `--param KEY=VALUES`, the grid the parameters span, and `--shard I/N`.
//!
//! VALUES is one of:
//! - a list of TOML values separated by commas: `0.3,0.6,1,2,5,20`, `true,false`,
//!   `'"tool0","flange"'`, `[0.1,0.5,0.725],[0.12,0.5,0.725]` (commas inside brackets, braces
//!   and quotes do not split);
//! - an inclusive range `START:STOP:STEP`: `0.5:40:0.5` is 0.5, 1, 1.5, ..., 40 (STOP is
//!   included when it is within 1e-9 steps of the last step; STEP may be negative when STOP is
//!   below START);
//! - a log range `log:START:STOP:COUNT`: COUNT values spaced evenly in log between START and
//!   STOP, both included and both positive: `log:0.1:100:7` is 0.1, 0.316..., 1, ..., 100.
//!
//! Range values are written with 12 significant digits (`0.1:0.3:0.1` gives `0.1`, `0.2`,
//! `0.3`, not `0.30000000000000004`), as TOML numbers (`1` for one, which the scene takes as a
//! float where it expects one).

use std::str::FromStr;

use serde::{Deserialize, Serialize};

use super::SweepError;

/// Most values one `--param` may have.
pub const MAX_VALUES: usize = 10_000;
/// Most points a grid may have.
pub const MAX_POINTS: usize = 1_000_000;
/// Significant digits of a generated value.
const SIGNIFICANT_DIGITS: usize = 12;
/// How close (in steps) STOP must be to the last step of a range to be included.
const RANGE_TOLERANCE_STEPS: f64 = 1e-9;

/// One swept scene key and its values (TOML text, in sweep order).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Param {
    /// The scene key path, as `--set` takes it: `gripper.force_n`, `cubes.red.mass_kg`.
    pub key: String,
    /// The values, each a TOML value as `--set KEY=VALUE` takes it.
    pub values: Vec<String>,
}

impl Param {
    /// Parses `KEY=VALUES` (see the module documentation for VALUES).
    pub fn parse(arg: &str) -> Result<Param, SweepError> {
        let bad = |why: String| SweepError::BadArg {
            flag: "--param",
            arg: arg.to_string(),
            why,
        };
        let (key, values) = split_key(arg)
            .ok_or_else(|| bad("expected KEY=VALUES, e.g. gripper.force_n=0.5,1,2".into()))?;
        let key = key.trim();
        if key.is_empty() {
            return Err(bad("the key is empty".into()));
        }
        let values = parse_values(values).map_err(bad)?;
        Ok(Param {
            key: key.to_string(),
            values,
        })
    }

    /// The `--set` override for value `i`.
    pub fn overrides(&self, i: usize) -> Option<String> {
        self.values.get(i).map(|v| format!("{}={v}", self.key))
    }
}

/// Splits at the first `=` outside a quoted key, exactly as the scene's `--set` does.
pub(crate) fn split_key(arg: &str) -> Option<(&str, &str)> {
    scene::split_key_value(arg)
}

/// Parses VALUES: a list, a range `START:STOP:STEP` or a log range `log:START:STOP:COUNT`.
/// The error says what is wrong, for a `--param` message.
pub fn parse_values(text: &str) -> Result<Vec<String>, String> {
    let text = text.trim();
    if text.is_empty() {
        return Err(
            "no values: give a list (0.5,1,2), a range (0.5:4:0.5) or a log range (log:0.1:100:7)"
                .into(),
        );
    }
    let values = if let Some(rest) = text.strip_prefix("log:") {
        let parts = numbers(rest, 3, "a log range is log:START:STOP:COUNT")?;
        log_range(parts[0], parts[1], parts[2])?
    } else if text.contains(':') && !text.contains([',', '"', '\'', '[', '{']) {
        let parts = numbers(text, 3, "a range is START:STOP:STEP")?;
        range(parts[0], parts[1], parts[2])?
    } else {
        split_list(text)?
    };
    if values.len() > MAX_VALUES {
        return Err(format!(
            "{} values, more than the {MAX_VALUES} allowed",
            values.len()
        ));
    }
    Ok(values)
}

/// `n` finite numbers separated by `:`.
fn numbers(text: &str, n: usize, form: &str) -> Result<Vec<f64>, String> {
    let parts: Vec<&str> = text.split(':').map(str::trim).collect();
    if parts.len() != n {
        return Err(format!("{form}, got `{text}`"));
    }
    parts
        .iter()
        .map(|p| {
            p.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| format!("{form}: `{p}` is not a finite number"))
        })
        .collect()
}

/// START, START + STEP, ... up to STOP inclusive.
fn range(start: f64, stop: f64, step: f64) -> Result<Vec<String>, String> {
    if step == 0.0 {
        return Err("the STEP of START:STOP:STEP must not be 0".into());
    }
    let steps = (stop - start) / step;
    if steps < -RANGE_TOLERANCE_STEPS {
        return Err(format!(
            "the range {start}:{stop}:{step} is empty (STEP goes away from STOP)"
        ));
    }
    let last = (steps + RANGE_TOLERANCE_STEPS).floor();
    if !last.is_finite() || last >= MAX_VALUES as f64 {
        return Err(format!(
            "the range {start}:{stop}:{step} has more than the {MAX_VALUES} values allowed"
        ));
    }
    // `last` is a non-negative integer below MAX_VALUES here.
    let count = last as usize + 1;
    Ok((0..count)
        .map(|i| format_number(start + i as f64 * step))
        .collect())
}

/// COUNT values from START to STOP, evenly spaced in log.
fn log_range(start: f64, stop: f64, count: f64) -> Result<Vec<String>, String> {
    if start <= 0.0 || stop <= 0.0 {
        return Err("log:START:STOP:COUNT needs START and STOP above 0".into());
    }
    if count.fract() != 0.0 || count < 2.0 || count > MAX_VALUES as f64 {
        return Err(format!(
            "log:START:STOP:COUNT needs a whole COUNT from 2 to {MAX_VALUES}, got {count}"
        ));
    }
    // A whole number in 2..=MAX_VALUES here.
    let count = count as usize;
    // In log space: stop / start overflows for ranges like 1e-300..1e300.
    let (lo, hi) = (start.ln(), stop.ln());
    Ok((0..count)
        .map(|i| {
            if i + 1 == count {
                format_number(stop)
            } else {
                format_number((lo + (hi - lo) * i as f64 / (count - 1) as f64).exp())
            }
        })
        .collect())
}

/// Splits a comma-separated list at the commas outside brackets, braces and quotes.
fn split_list(text: &str) -> Result<Vec<String>, String> {
    let mut items = Vec::new();
    let mut depth = 0i32;
    let mut quote: Option<char> = None;
    let mut escaped = false;
    let mut current = String::new();
    for c in text.chars() {
        match quote {
            Some(q) => {
                if escaped {
                    escaped = false;
                } else if c == '\\' && q == '"' {
                    escaped = true;
                } else if c == q {
                    quote = None;
                }
            }
            None => match c {
                '"' | '\'' => quote = Some(c),
                '[' | '{' => depth += 1,
                ']' | '}' => depth -= 1,
                ',' if depth == 0 => {
                    items.push(std::mem::take(&mut current));
                    continue;
                }
                _ => {}
            },
        }
        current.push(c);
    }
    if quote.is_some() {
        return Err("a quote is not closed".into());
    }
    if depth != 0 {
        return Err("brackets or braces do not match".into());
    }
    items.push(current);
    let items: Vec<String> = items.iter().map(|s| s.trim().to_string()).collect();
    if let Some(i) = items.iter().position(String::is_empty) {
        return Err(format!("value {} of the list is empty", i + 1));
    }
    Ok(items)
}

/// `x` rounded to 12 significant digits, as TOML and `--set` take it (`0.3`, `1`, `-2.5`,
/// `0.0001`): no exponent, no trailing zeros.
pub fn format_number(x: f64) -> String {
    if x.is_nan() {
        return "nan".into();
    }
    if x.is_infinite() {
        return if x > 0.0 { "inf" } else { "-inf" }.into();
    }
    let rounded = format!("{:.*e}", SIGNIFICANT_DIGITS - 1, x)
        .parse::<f64>()
        .unwrap_or(x);
    let rounded = if rounded == 0.0 { 0.0 } else { rounded };
    // Very large or small magnitudes in exponent form: Display writes 1e300 as 301 digits,
    // which TOML reads as an integer and refuses as too large.
    let magnitude = rounded.abs();
    if magnitude != 0.0 && !(1e-6..1e15).contains(&magnitude) {
        format!("{rounded:e}")
    } else {
        format!("{rounded}")
    }
}

/// The grid of a sweep: every combination of its parameters' values. Point `i` takes the
/// parameters' values in mixed radix, the first parameter varying slowest (nested loops in
/// `--param` order). No parameters: one point, the scene as it is.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Grid {
    /// The parameters, in `--param` order.
    pub params: Vec<Param>,
}

impl Grid {
    /// A grid; fails on a repeated key or more than [`MAX_POINTS`] points.
    pub fn new(params: Vec<Param>) -> Result<Grid, SweepError> {
        for (i, p) in params.iter().enumerate() {
            if params[..i].iter().any(|q| q.key == p.key) {
                return Err(SweepError::BadArg {
                    flag: "--param",
                    arg: p.key.clone(),
                    why: "the key is swept twice".into(),
                });
            }
            if p.values.is_empty() {
                return Err(SweepError::BadArg {
                    flag: "--param",
                    arg: p.key.clone(),
                    why: "no values".into(),
                });
            }
        }
        let mut points: usize = 1;
        for p in &params {
            points = points
                .checked_mul(p.values.len())
                .filter(|&n| n <= MAX_POINTS)
                .ok_or_else(|| SweepError::BadArg {
                    flag: "--param",
                    arg: p.key.clone(),
                    why: format!("the grid has more than the {MAX_POINTS} points allowed"),
                })?;
        }
        Ok(Grid { params })
    }

    /// The number of points.
    pub fn len(&self) -> usize {
        self.params.iter().map(|p| p.values.len()).product()
    }

    /// True when the grid has no point (never: a grid has at least one).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The index of each parameter's value at `point` (out-of-range points wrap).
    pub fn digits(&self, point: usize) -> Vec<usize> {
        let mut rest = point;
        let mut digits = vec![0; self.params.len()];
        for (d, p) in digits.iter_mut().zip(&self.params).rev() {
            let n = p.values.len().max(1);
            *d = rest % n;
            rest /= n;
        }
        digits
    }

    /// Each parameter's value at `point`, in parameter order.
    pub fn values(&self, point: usize) -> Vec<String> {
        self.digits(point)
            .iter()
            .zip(&self.params)
            .map(|(&d, p)| p.values.get(d).cloned().unwrap_or_default())
            .collect()
    }

    /// The `--set` overrides of `point`, in parameter order.
    pub fn overrides(&self, point: usize) -> Vec<String> {
        self.digits(point)
            .iter()
            .zip(&self.params)
            .filter_map(|(&d, p)| p.overrides(d))
            .collect()
    }
}

/// `--shard I/N`: the I-th (1-based) of N slices of a grid. Grid point `i` belongs to the
/// shard with `i % N == I - 1` (round robin, so that neighbouring points, which cost about
/// the same, spread over the shards).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// Which slice, 1-based.
    pub index: usize,
    /// How many slices.
    pub count: usize,
}

impl Shard {
    /// Whether grid point `point` (0-based) is in this shard.
    pub fn contains(&self, point: usize) -> bool {
        self.count > 0 && point % self.count == self.index.wrapping_sub(1)
    }
}

impl FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let form = || format!("expected I/N with 1 <= I <= N, e.g. 1/4, got `{s}`");
        let (i, n) = s.split_once('/').ok_or_else(form)?;
        let index: usize = i.trim().parse().map_err(|_| form())?;
        let count: usize = n.trim().parse().map_err(|_| form())?;
        if index == 0 || index > count {
            return Err(form());
        }
        Ok(Shard { index, count })
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn values(text: &str) -> Vec<String> {
        parse_values(text).expect("valid VALUES")
    }

    #[test]
    fn lists_keep_their_text_and_split_outside_brackets_and_quotes() {
        assert_eq!(
            values("0.3,0.6, 1,2,5,20"),
            ["0.3", "0.6", "1", "2", "5", "20"]
        );
        assert_eq!(values("true,false"), ["true", "false"]);
        assert_eq!(
            values("[0.1,0.5,0.725],[0.12, 0.5,0.725]"),
            ["[0.1,0.5,0.725]", "[0.12, 0.5,0.725]"]
        );
        assert_eq!(values(r#""a,b","c""#), [r#""a,b""#, r#""c""#]);
        assert_eq!(values("{ x = 1, y = 2 }"), ["{ x = 1, y = 2 }"]);
        assert_eq!(values("7"), ["7"]);
    }

    #[test]
    fn bad_lists_say_why() {
        assert!(parse_values("").is_err());
        assert!(parse_values("1,,2").is_err_and(|e| e.contains("value 2")));
        assert!(parse_values("[1,2").is_err());
        assert!(parse_values("\"open").is_err());
    }

    #[test]
    fn ranges_are_inclusive_with_a_float_tolerance() {
        assert_eq!(values("0.1:0.3:0.1"), ["0.1", "0.2", "0.3"]);
        assert_eq!(values("1:2:0.25"), ["1", "1.25", "1.5", "1.75", "2"]);
        let long = values("0.5:40:0.5");
        assert_eq!(long.len(), 80);
        assert_eq!(long[0], "0.5");
        assert_eq!(long[79], "40");
        // STOP not on a step: the last step below it.
        assert_eq!(values("0:1:0.3"), ["0", "0.3", "0.6", "0.9"]);
        // Descending with a negative step; a single-value range.
        assert_eq!(values("3:1:-1"), ["3", "2", "1"]);
        assert_eq!(values("2:2:1"), ["2"]);
    }

    #[test]
    fn bad_ranges_say_why() {
        assert!(parse_values("0:1:0").is_err_and(|e| e.contains("must not be 0")));
        assert!(parse_values("1:0:0.5").is_err_and(|e| e.contains("empty")));
        assert!(parse_values("0:1").is_err_and(|e| e.contains("START:STOP:STEP")));
        assert!(parse_values("0:x:1").is_err_and(|e| e.contains("`x`")));
        assert!(parse_values("0:1e9:1e-3").is_err_and(|e| e.contains("more than")));
    }

    #[test]
    fn log_ranges_are_log_spaced_with_both_ends() {
        let v = values("log:0.1:100:7");
        assert_eq!(v.len(), 7);
        assert_eq!(v[0], "0.1");
        assert_eq!(v[2], "1");
        assert_eq!(v[4], "10");
        assert_eq!(v[6], "100");
        let x: Vec<f64> = v.iter().map(|s| s.parse().expect("a number")).collect();
        for w in x.windows(2) {
            assert!((w[1] / w[0] - 10f64.sqrt()).abs() < 1e-9, "{x:?}");
        }
        assert!(parse_values("log:0:1:3").is_err());
        assert!(parse_values("log:1:10:1").is_err());
        assert!(parse_values("log:1:10:2.5").is_err());
        assert!(parse_values("log:1:10").is_err());
        assert_eq!(
            parse_values("log:1e-300:1e300:3").expect("a wide log range"),
            ["1e-300", "1", "1e300"]
        );
    }

    #[test]
    fn numbers_are_written_short() {
        assert_eq!(format_number(0.1 + 0.2), "0.3");
        assert_eq!(format_number(20.0), "20");
        assert_eq!(format_number(-0.0), "0");
        assert_eq!(format_number(1e-4), "0.0001");
        assert_eq!(format_number(1.0 / 3.0), "0.333333333333");
        assert_eq!(format_number(2.0 / 3.0 * 1e6), "666666.666667");
    }

    #[test]
    fn every_number_is_written_as_toml_reads_it() {
        assert_eq!(format_number(1e300), "1e300");
        assert_eq!(format_number(1e19), "1e19");
        assert_eq!(format_number(-2.5e-300), "-2.5e-300");
        assert_eq!(format_number(f64::NAN), "nan");
        assert_eq!(format_number(f64::NEG_INFINITY), "-inf");
        for x in [1e300, 1e19, 1e15, 1e-7, 123.456, f64::INFINITY] {
            let text = format!("v = {}", format_number(x));
            let back: toml::Table = text.parse().unwrap_or_else(|e| panic!("{text}: {e}"));
            assert_eq!(back["v"].as_float(), Some(x), "{text}");
        }
    }

    #[test]
    fn params_split_at_the_first_equals() {
        let p = Param::parse("gripper.force_n=0.5:1:0.25").expect("valid");
        assert_eq!(p.key, "gripper.force_n");
        assert_eq!(p.values, ["0.5", "0.75", "1"]);
        assert_eq!(p.overrides(1).as_deref(), Some("gripper.force_n=0.75"));
        let p = Param::parse("robot.flange_link=\"a=b\",\"c\"").expect("valid");
        assert_eq!(p.values, ["\"a=b\"", "\"c\""]);
        assert!(Param::parse("gripper.force_n").is_err());
        assert!(Param::parse("=1,2").is_err());
        let e = Param::parse("gripper.force_n=1:")
            .err()
            .map(|e| e.to_string());
        assert!(e.is_some_and(|e| e.starts_with("--param gripper.force_n=1:: ")));
    }

    #[test]
    fn grid_points_run_the_first_parameter_slowest() {
        let grid = Grid::new(vec![
            Param::parse("a=1,2").expect("valid"),
            Param::parse("b=x,y,z").expect("valid"),
        ])
        .expect("a grid");
        assert_eq!(grid.len(), 6);
        assert_eq!(grid.values(0), ["1", "x"]);
        assert_eq!(grid.values(2), ["1", "z"]);
        assert_eq!(grid.values(3), ["2", "x"]);
        assert_eq!(grid.overrides(5), ["a=2", "b=z"]);
        assert_eq!(Grid::new(Vec::new()).expect("empty grid").len(), 1);
        assert!(
            Grid::new(vec![
                Param::parse("a=1").expect("valid"),
                Param::parse("a=2").expect("valid")
            ])
            .is_err()
        );
    }

    #[test]
    fn shards_take_every_nth_point() {
        let s: Shard = "2/3".parse().expect("valid");
        assert_eq!(s, Shard { index: 2, count: 3 });
        let mine: Vec<usize> = (0..8).filter(|&i| s.contains(i)).collect();
        assert_eq!(mine, [1, 4, 7]);
        assert_eq!(s.to_string(), "2/3");
        for bad in ["0/2", "3/2", "1", "a/b", "1/0"] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
        // Every point in exactly one shard.
        for i in 0..10 {
            let n = (1..=3)
                .filter(|&k| Shard { index: k, count: 3 }.contains(i))
                .count();
            assert_eq!(n, 1);
        }
    }
}
