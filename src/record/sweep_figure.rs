//! `fig_sweep.png`: a seed sweep at a glance. Left, every check's pass rate over the seeds with
//! the rate it requires; right, the distributions of the final and physics errors per named
//! context over the seeds (one dot a seed, median and 95th percentile marked, the single-run
//! threshold dashed).

use super::figures::{Area, DrawResult, FigureError, figure};
use crate::sweep::{ContextSpread, SweepReport, quantile};
use plotters::prelude::*;
use std::path::Path;

const PASS: RGBColor = RGBColor(49, 163, 84);
const FAIL: RGBColor = RGBColor(222, 45, 38);
const DOTS: RGBColor = RGBColor(49, 130, 189);

/// Draws `fig_sweep.png` for `report` at `path`.
pub fn sweep_figure(path: &Path, report: &SweepReport) -> Result<(), FigureError> {
    figure(path, |root| draw(root, report))
}

fn draw(root: &Area, r: &SweepReport) -> DrawResult {
    let (top, body) = root.split_vertically(50);
    top.titled(
        &format!(
            "{}: {} seeds ({}), {} completed, every check passed in {}",
            r.scenario,
            r.rows.len(),
            r.seeds,
            r.completed(),
            r.all_passed()
        ),
        ("sans-serif", 24),
    )?;
    let (left, right) = body.split_horizontally(600);
    rates_panel(&left, r)?;
    let (upper, lower) = right.split_vertically((body.dim_in_pixel().1 / 2) as i32);
    let t = r.thresholds;
    errors_panel(
        &upper,
        "final error |x'(T) - x_d(T)| (mm)",
        &r.contexts,
        |c| &c.final_values,
        |_| t.final_error_m,
    )?;
    errors_panel(
        &lower,
        "physics replay: object to goal (mm)",
        &r.contexts,
        |c| &c.physics_values,
        |c| {
            if c.name == crate::reproduce::DEMONSTRATED {
                t.physics_error_m
            } else {
                t.context_physics_error_m
            }
        },
    )?;
    Ok(())
}

fn rates_panel(area: &Area, r: &SweepReport) -> DrawResult {
    let n = r.checks.len().max(1);
    let names: Vec<String> = r.checks.iter().map(|c| c.check.clone()).collect();
    let mut chart = ChartBuilder::on(area)
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(270)
        .caption(
            "pass rate per check (bar) and the rate required (|)",
            ("sans-serif", 16),
        )
        .build_cartesian_2d(0.0..1.0, (0..n).into_segmented())?;
    chart
        .configure_mesh()
        .disable_y_mesh()
        .y_labels(n)
        .y_label_formatter(&|v| match v {
            SegmentValue::CenterOf(i) => names.get(*i).cloned().unwrap_or_default(),
            _ => String::new(),
        })
        .x_desc("pass rate over the seeds")
        .x_label_formatter(&|v| format!("{v:.1}"))
        .label_style(("sans-serif", 12))
        .draw()?;
    for (i, c) in r.checks.iter().enumerate() {
        let color = if c.met() { PASS } else { FAIL };
        chart.draw_series(std::iter::once(Rectangle::new(
            [
                (0.0, SegmentValue::Exact(i)),
                (c.pass_rate, SegmentValue::Exact(i + 1)),
            ],
            color.mix(0.75).filled(),
        )))?;
        chart.draw_series(std::iter::once(PathElement::new(
            vec![
                (c.required_rate, SegmentValue::Exact(i)),
                (c.required_rate, SegmentValue::Exact(i + 1)),
            ],
            BLACK.stroke_width(3),
        )))?;
    }
    Ok(())
}

/// A deterministic spread of the dots across their column, in [-0.3, 0.3].
fn jitter(k: usize) -> f64 {
    ((k as f64 * 0.618_033_988_749_895).fract() - 0.5) * 0.6
}

fn errors_panel(
    area: &Area,
    title: &str,
    contexts: &[ContextSpread],
    values: impl Fn(&ContextSpread) -> &Vec<f64>,
    threshold: impl Fn(&ContextSpread) -> Option<f64>,
) -> DrawResult {
    let n = contexts.len().max(1);
    let mm = |v: f64| (v * 1000.0).max(0.1);
    let top = contexts
        .iter()
        .flat_map(|c| values(c).iter().copied().chain(threshold(c)))
        .map(mm)
        .fold(1.0, f64::max)
        * 1.6;
    let names: Vec<String> = contexts.iter().map(|c| c.name.clone()).collect();
    let mut chart = ChartBuilder::on(area)
        .margin(12)
        .x_label_area_size(30)
        .y_label_area_size(60)
        .caption(title, ("sans-serif", 16))
        .build_cartesian_2d(-0.5..n as f64 - 0.5, (0.1..top).log_scale())?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(2 * n + 1)
        .x_label_formatter(&|v| {
            let i = v.round();
            if (v - i).abs() < 1e-6 && i >= 0.0 {
                names.get(i as usize).cloned().unwrap_or_default()
            } else {
                String::new()
            }
        })
        .y_label_formatter(&|v| format!("{v}"))
        .label_style(("sans-serif", 12))
        .draw()?;
    for (i, c) in contexts.iter().enumerate() {
        let x = i as f64;
        let v = values(c);
        chart.draw_series(
            v.iter()
                .enumerate()
                .map(|(k, e)| Circle::new((x + jitter(k), mm(*e)), 3, DOTS.mix(0.55).filled())),
        )?;
        for (q, w) in [(0.5, 4), (0.95, 2)] {
            if let Some(y) = quantile(v, q) {
                chart.draw_series(std::iter::once(PathElement::new(
                    vec![(x - 0.38, mm(y)), (x + 0.38, mm(y))],
                    BLACK.stroke_width(w),
                )))?;
            }
        }
        if let Some(t) = threshold(c) {
            let over = v.iter().filter(|e| **e > t).count();
            let color = if over == 0 { PASS } else { FAIL };
            chart.draw_series(std::iter::once(PathElement::new(
                vec![(x - 0.48, mm(t)), (x + 0.48, mm(t))],
                color.stroke_width(2),
            )))?;
            chart.draw_series(std::iter::once(Text::new(
                format!("{over} over"),
                (x + 0.2, mm(t) * 1.25),
                ("sans-serif", 12).into_font().color(&color),
            )))?;
        }
    }
    let root = area.clone();
    let (x, y) = (area.dim_in_pixel().0 as i32 - 330, 40);
    root.draw(&Text::new(
        "dot: a seed; thick: median; thin: 95th pct; coloured: threshold",
        (x - 60, y),
        ("sans-serif", 11),
    ))?;
    Ok(())
}
