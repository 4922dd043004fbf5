/// How far a cost-map cell out of the arm's reach is blended towards white, in the PNG and the
/// recording alike.
pub const OUT_OF_REACH_VEIL: f64 = 0.65;

/// A colour for a cost on a log scale between `lo` and `hi`: a short viridis-like ramp from
/// dark blue (cheap) to yellow (dear), shared by the recording and the figures.
pub fn cost_color_plain(v: f64, lo: f64, hi: f64) -> [u8; 3] {
    let (l, h) = (lo.max(1e-9).ln(), hi.max(lo * 1.0001).max(1e-9).ln());
    let u = ((v.max(1e-9).ln() - l) / (h - l)).clamp(0.0, 1.0);
    let stops = [
        [68.0, 1.0, 84.0],
        [59.0, 82.0, 139.0],
        [33.0, 145.0, 140.0],
        [94.0, 201.0, 98.0],
        [253.0, 231.0, 37.0],
    ];
    let x = u * 4.0;
    let i = (x.floor() as usize).min(3);
    let w = x - i as f64;
    let c = |k: usize| (stops[i][k] + w * (stops[i + 1][k] - stops[i][k])).round() as u8;
    [c(0), c(1), c(2)]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ends_of_the_scale() {
        assert_eq!(cost_color_plain(1.0, 1.0, 100.0), [68, 1, 84]);
        assert_eq!(cost_color_plain(100.0, 1.0, 100.0), [253, 231, 37]);
    }
}
