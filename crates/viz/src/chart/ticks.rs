//! Axis ticks at round values, and tick labels staggered over rows so that none touch.

/// About 8 ticks at 1, 2 or 5 times a power of ten.
pub fn nice_ticks(lo: f64, hi: f64) -> Vec<f64> {
    let span = hi - lo;
    if span <= 0.0 || !span.is_finite() {
        return vec![lo];
    }
    let raw = span / 8.0;
    let magnitude = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * magnitude)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * magnitude);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|i| i as f64 * step).collect()
}

/// Ticks at 1, 2 and 5 times the powers of ten between 10^lo and 10^hi (x = log10 value),
/// or only at the powers of ten when that is more than `most`; each value written by `label`.
pub fn log_ticks(
    lo: f64,
    hi: f64,
    most: usize,
    label: &dyn Fn(f64) -> String,
) -> Vec<(f64, String)> {
    let decades = (lo.floor() as i32)..=(hi.ceil() as i32);
    let at = |mantissas: &[f64]| -> Vec<(f64, String)> {
        decades
            .clone()
            .flat_map(|d| mantissas.iter().map(move |m| m * 10f64.powi(d)))
            .map(|v| (v.log10(), label(v)))
            .filter(|(x, _)| *x >= lo - 1e-9 && *x <= hi + 1e-9)
            .collect()
    };
    let fine = at(&[1.0, 2.0, 5.0]);
    if fine.len() <= most { fine } else { at(&[1.0]) }
}

/// The row of each tick's label, for `ticks` as (pixel x of the tick, label width px, major),
/// the majors first in x order: a major label goes in the first of `rows` rows where it is at
/// least `gap` px from the previous one (in the row that ends first when none has room); a
/// lighter tick's label goes in the first row only, and only where it is `gap` px clear of
/// every other label (else `None`: a mark without a label).
pub fn label_rows(ticks: &[(i32, i32, bool)], rows: usize, gap: i32) -> Vec<Option<usize>> {
    let mut row_end = vec![i32::MIN; rows];
    let mut taken: Vec<(i32, i32)> = Vec::new();
    ticks
        .iter()
        .map(|&(x, width, major)| {
            let (left, right) = (x - width / 2, x + width - width / 2);
            if major {
                let row = (0..rows)
                    .find(|r| row_end[*r].saturating_add(gap) <= left)
                    .or_else(|| (0..rows).min_by_key(|r| row_end[*r]))
                    .unwrap_or(0);
                row_end[row] = right;
                taken.push((left, right));
                Some(row)
            } else {
                let clear = taken
                    .iter()
                    .all(|(l, r)| right + gap <= *l || *r + gap <= left);
                clear.then(|| {
                    taken.push((left, right));
                    0
                })
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_ticks_linear_and_log() {
        assert_eq!(
            nice_ticks(0.5, 40.0),
            [5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0]
        );
        let label = |v: f64| format!("{v}");
        let t: Vec<String> = log_ticks(-1.0, 2.0, 12, &label)
            .into_iter()
            .map(|t| t.1)
            .collect();
        assert_eq!(
            t,
            ["0.1", "0.2", "0.5", "1", "2", "5", "10", "20", "50", "100"]
        );
        assert_eq!(
            log_ticks(-1.0, 2.0, 5, &label).len(),
            4,
            "powers of ten only"
        );
    }

    #[test]
    fn close_labels_are_staggered_and_light_ones_only_where_clear() {
        let rows = label_rows(
            &[
                (100, 20, true),
                (110, 20, true),
                (300, 20, true),
                (200, 20, false),
                (305, 20, false),
            ],
            3,
            6,
        );
        assert_eq!(rows, [Some(0), Some(1), Some(0), Some(0), None]);
    }
}
