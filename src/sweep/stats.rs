use serde::Serialize;

/// The `p`-th quantile (0..=1) of `values` by linear interpolation between order statistics
/// (Hyndman & Fan's definition 7, numpy's default): position `p (n - 1)` in the sorted values.
/// `None` for no values.
pub fn quantile(values: &[f64], p: f64) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let pos = p.clamp(0.0, 1.0) * (v.len() - 1) as f64;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    Some(v[lo] + (v[hi] - v[lo]) * (pos - lo as f64))
}

/// Median, 95th percentile and largest value of a sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Spread {
    /// Values the figures are over.
    pub n: usize,
    /// Median.
    pub median: f64,
    /// 95th percentile.
    pub p95: f64,
    /// Largest value.
    pub max: f64,
}

impl Spread {
    /// The spread of `values`, `None` when there are none.
    pub fn of(values: &[f64]) -> Option<Self> {
        Some(Self {
            n: values.len(),
            median: quantile(values, 0.5)?,
            p95: quantile(values, 0.95)?,
            max: values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        })
    }
}

/// The value of a sample farthest on the failing side of `threshold`: the largest for an upper
/// bound (a number), the smallest for a lower bound (`{"at_least": t}`), the one farthest
/// outside (or nearest the edge of) a range `[lo, hi]`, and for a required boolean a value that
/// differs from it if any does.
pub fn worst(
    values: &[serde_json::Value],
    threshold: &serde_json::Value,
) -> Option<serde_json::Value> {
    use serde_json::Value;
    let numbers: Vec<f64> = values.iter().filter_map(Value::as_f64).collect();
    match threshold {
        Value::Number(_) => numbers
            .iter()
            .copied()
            .reduce(f64::max)
            .map(|v| worst_number(values, v)),
        Value::Array(r) if r.len() == 2 => {
            let (lo, hi) = (r[0].as_f64()?, r[1].as_f64()?);
            // Signed distance past the nearer edge: positive outside, negative inside.
            let badness = |v: f64| (lo - v).max(v - hi);
            numbers
                .iter()
                .copied()
                .reduce(|a, b| if badness(b) > badness(a) { b } else { a })
                .map(|v| worst_number(values, v))
        }
        Value::Object(o) if o.contains_key("at_least") => numbers
            .iter()
            .copied()
            .reduce(f64::min)
            .map(|v| worst_number(values, v)),
        Value::Bool(want) => values
            .iter()
            .find(|v| v.as_bool() != Some(*want))
            .or(values.first())
            .cloned(),
        _ => values.first().cloned(),
    }
}

/// The JSON value among `values` equal to `v` (keeps integers integers).
fn worst_number(values: &[serde_json::Value], v: f64) -> serde_json::Value {
    values
        .iter()
        .find(|x| x.as_f64() == Some(v))
        .cloned()
        .unwrap_or(serde_json::json!(v))
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn quantiles_match_numpy_linear() {
        // numpy.percentile([1, 2, 3, 4, 10], [50, 95]) = [3.0, 8.8]
        let v = [10.0, 2.0, 4.0, 1.0, 3.0];
        assert_eq!(quantile(&v, 0.5), Some(3.0));
        assert!((quantile(&v, 0.95).unwrap() - 8.8).abs() < 1e-12);
        assert_eq!(quantile(&v, 0.0), Some(1.0));
        assert_eq!(quantile(&v, 1.0), Some(10.0));
        // numpy.percentile([1, 2, 3, 4], 50) = 2.5
        assert_eq!(quantile(&[4.0, 1.0, 3.0, 2.0], 0.5), Some(2.5));
        assert_eq!(quantile(&[], 0.5), None);
        assert_eq!(quantile(&[7.0], 0.95), Some(7.0));
    }

    #[test]
    fn worst_is_on_the_failing_side() {
        let vals = [json!(0.004), json!(0.03), json!(0.01)];
        assert_eq!(worst(&vals, &json!(0.02)), Some(json!(0.03)));
        let ks = [json!(3), json!(15), json!(1), json!(8)];
        // Range [2, 15]: 1 is 1 outside, 15 is on the edge; 1 is the worst.
        assert_eq!(worst(&ks, &json!([2, 15])), Some(json!(1)));
        assert_eq!(
            worst(&[json!(5), json!(9)], &json!([2, 10])),
            Some(json!(9))
        );
        let flags = [json!(true), json!(false), json!(true)];
        assert_eq!(worst(&flags, &json!(true)), Some(json!(false)));
        assert_eq!(worst(&flags[..1], &json!(true)), Some(json!(true)));
        assert_eq!(worst(&[], &json!(1.0)), None);
        // A lower bound: the smallest.
        assert_eq!(
            worst(
                &[json!(3.5), json!(2.5), json!(9.0)],
                &json!({"at_least": 2.0})
            ),
            Some(json!(2.5))
        );
    }
}
