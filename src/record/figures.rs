//! PNG figures beside the recording (plotters, bitmap backend, an embedded DejaVu Sans so the
//! output is the same on every machine):
//! - `fig_demos_theta.png`: paper Fig. 7 left, joint-angle demonstrations, the GMR mean with a
//!   1-sigma band, and the states as ellipses in time x angle;
//! - `fig_demos_x.png`: Fig. 7 right, the same for the hand path relative to the goal;
//! - `fig_costmap.png`: Fig. 8/9, the cost map with its colour scale and the named contexts, and
//!   three example hand paths (reproduced, desired at the goal, f(theta_d));
//! - `fig_costmap_avoid.png`: the same for the collision-aware reproduction;
//! - `fig_bic.png`: the BIC curves with the chosen K.

use super::Artifacts;
use super::cost_color_plain as cost_color;
use crate::data::Modality;
use crate::reproduce::{Method, Reproduction};
use crate::task::Task;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Figure size in pixels.
pub const FIGURE_SIZE: (u32, u32) = (1200, 800);

/// Why a figure could not be drawn.
#[derive(Debug, thiserror::Error)]
#[error("{}: cannot draw the figure: {message}", path.display())]
pub struct FigureError {
    /// The figure.
    pub path: std::path::PathBuf,
    /// What plotters or the file system said.
    pub message: String,
}

static FONT: std::sync::Once = std::sync::Once::new();

fn register_font() {
    FONT.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("../../assets/DejaVuSans.ttf");
        // The embedded font is a valid TrueType file; were it not, text would be missing, not wrong.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, bytes);
    });
}

pub(super) type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;
pub(super) type DrawResult = Result<(), Box<dyn std::error::Error>>;

/// Draws into a temporary PNG beside `path`, then renames it.
pub(super) fn figure(
    path: &Path,
    draw: impl FnOnce(&Area) -> DrawResult,
) -> Result<(), FigureError> {
    register_font();
    let err = |message: String| FigureError {
        path: path.into(),
        message,
    };
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.tmp-{}.png", std::process::id()));
    {
        let root = BitMapBackend::new(&tmp, FIGURE_SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
        draw(&root).map_err(|e| err(e.to_string()))?;
        root.present().map_err(|e| err(e.to_string()))?;
    }
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        err(e.to_string())
    })
}

const DEMO_COLORS: [RGBColor; 6] = [
    RGBColor(230, 85, 13),
    RGBColor(49, 130, 189),
    RGBColor(49, 163, 84),
    RGBColor(117, 107, 177),
    RGBColor(222, 45, 38),
    RGBColor(99, 99, 99),
];

/// Points of the 1-sigma ellipse of a 2x2 covariance [[a, b], [b, c]] around (x, y).
fn ellipse(x: f64, y: f64, a: f64, b: f64, c: f64) -> Vec<(f64, f64)> {
    let m = nalgebra::Matrix2::new(a, b, b, c);
    let e = nalgebra::SymmetricEigen::new(m);
    (0..=48)
        .map(|i| {
            let th = i as f64 / 48.0 * std::f64::consts::TAU;
            let v = e.eigenvectors
                * nalgebra::Vector2::new(
                    e.eigenvalues[0].max(0.0).sqrt() * th.cos(),
                    e.eigenvalues[1].max(0.0).sqrt() * th.sin(),
                );
            (x + v.x, y + v.y)
        })
        .collect()
}

/// One panel per signal: demonstrations, GMR mean with a 1-sigma band, state ellipses.
fn demos_figure(root: &Area, a: &Artifacts, modality: Modality) -> DrawResult {
    let model = &a.models[modality];
    let names = model.signals();
    let title = match modality {
        Modality::Theta => "Joint angles: demonstrations, GMR and states",
        Modality::X => "Hand path: demonstrations, GMR and states",
    };
    let (top, body) = root.split_vertically(50);
    top.titled(title, ("sans-serif", 28))?;
    // A row of up to three panels; beyond, a near-square grid (2 x 2 for four joints, 3 x 3
    // for seven).
    let n = names.len().max(1);
    let grid = if n <= 3 {
        (1, 3)
    } else {
        let cols = (n as f64).sqrt().ceil() as usize;
        (n.div_ceil(cols), cols)
    };
    let panels = body.split_evenly(grid);
    let times: Vec<f64> = (0..101)
        .map(|i| {
            model.time_range[0] + (model.time_range[1] - model.time_range[0]) * i as f64 / 100.0
        })
        .collect();
    let regression = model.regress(&times);
    for (j, (panel, name)) in panels.iter().zip(names).enumerate() {
        let series: Vec<Vec<(f64, f64)>> = a
            .demos
            .train
            .iter()
            .map(|d| {
                let s = d.normalized(modality, None);
                (0..s.len()).map(|n| (s.times[n], s.row(n)[j])).collect()
            })
            .collect();
        let signal = Signal {
            index: j,
            name,
            unit: modality.unit(),
        };
        signal_panel(panel, &signal, model, &series, &times, &regression)?;
    }
    Ok(())
}

/// A chart on the bitmap with f64 axes.
type Chart<'a, 'b> = ChartContext<
    'a,
    BitMapBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// One signal of a modality: its column among the model's signals, name and unit.
struct Signal<'a> {
    index: usize,
    name: &'a str,
    unit: &'a str,
}

/// The panel of one signal: the states as 1-sigma ellipses, the GMR band, the demonstrations
/// `series` dashed, the GMR mean; the legend on the first panel.
fn signal_panel(
    panel: &Area,
    signal: &Signal,
    model: &crate::learn::TaskModel,
    series: &[Vec<(f64, f64)>],
    times: &[f64],
    regression: &[crate::learn::Regression],
) -> DrawResult {
    let j = signal.index;
    let (mut lo, mut hi) = series
        .iter()
        .flatten()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.1), b.max(p.1))
        });
    let pad = 0.1 * (hi - lo).max(1e-6);
    lo -= pad;
    hi += pad;
    let mut chart = ChartBuilder::on(panel)
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .caption(signal.name, ("sans-serif", 20))
        .build_cartesian_2d(0.0..1.0, lo..hi)?;
    chart
        .configure_mesh()
        .x_desc("t (normalised time)")
        .y_desc(format!("{} ({})", signal.name, signal.unit))
        .label_style(("sans-serif", 14))
        .draw()?;
    draw_states(&mut chart, model, j)?;
    let sd = |r: &crate::learn::Regression| r.covariance[(j, j)].max(0.0).sqrt();
    let upper = times
        .iter()
        .zip(regression)
        .map(|(t, r)| (*t, r.mean[j] + sd(r)));
    let lower: Vec<(f64, f64)> = times
        .iter()
        .zip(regression)
        .map(|(t, r)| (*t, r.mean[j] - sd(r)))
        .collect();
    let band: Vec<(f64, f64)> = upper.chain(lower.iter().rev().copied()).collect();
    chart
        .draw_series(std::iter::once(Polygon::new(
            band,
            BLACK.mix(0.12).filled(),
        )))?
        .label("GMR +/- 1 sigma")
        .legend(|(x, y)| Rectangle::new([(x, y - 5), (x + 20, y + 5)], BLACK.mix(0.2).filled()));
    for (i, s) in series.iter().enumerate() {
        let color = DEMO_COLORS[i % DEMO_COLORS.len()];
        chart
            .draw_series(DashedLineSeries::new(
                s.iter().copied(),
                4,
                3,
                color.stroke_width(1),
            ))?
            .label(format!("demo {}", i + 1))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color));
    }
    let mean: Vec<(f64, f64)> = times
        .iter()
        .zip(regression)
        .map(|(t, r)| (*t, r.mean[j]))
        .collect();
    chart
        .draw_series(LineSeries::new(mean, BLACK.stroke_width(3)))?
        .label("GMR mean")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(3)));
    if j == 0 {
        legend(&mut chart, 13, None)?;
    }
    Ok(())
}

/// The series' legend as every figure draws it: a white box with a black border, text of
/// `font_px`, at `position` (plotters' default place if `None`).
fn legend<'a, 'b: 'a>(
    chart: &mut Chart<'a, 'b>,
    font_px: u32,
    position: Option<SeriesLabelPosition>,
) -> DrawResult {
    let mut labels = chart.configure_series_labels();
    if let Some(p) = position {
        labels.position(p);
    }
    labels
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", font_px))
        .draw()?;
    Ok(())
}

/// The states: the (t, signal `j`) block of each GMR component, 1 sigma.
fn draw_states(chart: &mut Chart, model: &crate::learn::TaskModel, j: usize) -> DrawResult {
    for (k, (m, c)) in model
        .gmr
        .means
        .iter()
        .zip(&model.gmr.covariances)
        .enumerate()
    {
        let pts = ellipse(m[0], m[j + 1], c[0][0], c[0][j + 1], c[j + 1][j + 1]);
        let color = DEMO_COLORS[k % DEMO_COLORS.len()];
        chart.draw_series(std::iter::once(Polygon::new(pts, color.mix(0.15).filled())))?;
    }
    Ok(())
}

fn bic_figure(root: &Area, a: &Artifacts) -> DrawResult {
    let (top, body) = root.split_vertically(50);
    top.titled(
        "Model selection: BIC over the number of states",
        ("sans-serif", 28),
    )?;
    let panels = body.split_evenly((1, 2));
    for (panel, (name, model)) in panels.iter().zip([
        ("joint angles (theta)", &a.models.theta),
        ("hand path (x)", &a.models.x),
    ]) {
        let pts: Vec<(f64, f64)> = model
            .selection
            .iter()
            .map(|c| (c.states as f64, c.bic))
            .collect();
        let (lo, hi) = pts
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                (a.min(p.1), b.max(p.1))
            });
        let pad = 0.08 * (hi - lo).max(1.0);
        let kmax = pts.iter().map(|p| p.0).fold(1.0, f64::max);
        let mut chart = ChartBuilder::on(panel)
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(80)
            .caption(name, ("sans-serif", 20))
            .build_cartesian_2d(0.5..kmax + 0.5, lo - pad..hi + pad)?;
        chart
            .configure_mesh()
            .x_desc("states K")
            .y_desc("S_BIC = -L + n/2 ln N")
            .x_labels(kmax as usize)
            .x_label_formatter(&|k| format!("{k:.0}"))
            .y_label_formatter(&|v| format!("{v:.0}"))
            .label_style(("sans-serif", 14))
            .draw()?;
        chart
            .draw_series(LineSeries::new(pts.clone(), BLUE.stroke_width(2)))?
            .label("BIC")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE));
        chart.draw_series(pts.iter().map(|p| Circle::new(*p, 4, BLUE.filled())))?;
        let best = model
            .selection
            .iter()
            .find(|c| c.states == model.states)
            .map(|c| (c.states as f64, c.bic));
        if let Some(b) = best {
            chart
                .draw_series(std::iter::once(Circle::new(b, 9, RED.stroke_width(3))))?
                .label(format!("chosen K = {}", model.states))
                .legend(|(x, y)| Circle::new((x + 10, y), 5, RED.stroke_width(2)));
        }
        legend(&mut chart, 14, None)?;
    }
    Ok(())
}

/// Paper Figs. 8 and 9: the map of `method`'s mean H with its colour scale (log) and the named
/// contexts, beside three example hand paths.
fn costmap_figure(root: &Area, a: &Artifacts, method: Method) -> DrawResult {
    let map = &a.costmap;
    let (top, body) = root.split_vertically(50);
    let title = map.task.map_title();
    let title = match method {
        Method::Avoid => format!("{title}, collision-aware"),
        _ => title.to_string(),
    };
    top.titled(&title, ("sans-serif", 28))?;
    let outcome = |c: &crate::reproduce::CostMapCell| c.outcome(method);
    let (left, right) = body.split_horizontally(620);
    let (map_area, scale_area) = left.split_horizontally(530);
    let (lo, hi) = map
        .cells
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), c| {
            (a.min(outcome(c).mean_cost), b.max(outcome(c).mean_cost))
        });
    let metric: Vec<_> = a
        .reproductions
        .iter()
        .map(|r| &r.reproduction)
        .filter(|r| r.method == method)
        .collect();
    map_panel(&map_area, map, method, &metric, (lo, hi))?;
    cost_scale(&scale_area, lo, hi)?;
    example_paths(&right, &map.task, &metric)
}

/// The map: a cell per context coloured by mean H, cells out of reach veiled, cells ending off
/// or colliding marked, the named contexts circled and labelled.
fn map_panel(
    map_area: &Area,
    map: &crate::reproduce::CostMap,
    method: Method,
    metric: &[&Reproduction],
    (lo, hi): (f64, f64),
) -> DrawResult {
    let step = |v: &[f64]| {
        if v.len() > 1 {
            (v[1] - v[0]).abs()
        } else {
            0.01
        }
    };
    let (s1, s2) = (step(&map.first) / 2.0, step(&map.second) / 2.0);
    let (x0, x1) = (map.first[0] - s1, map.first[map.first.len() - 1] + s1);
    let (y0, y1) = (map.second[0] - s2, map.second[map.second.len() - 1] + s2);
    let [xd, yd] = map.task.map_axis_labels();
    let mut chart = ChartBuilder::on(map_area)
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(xd)
        .y_desc(yd)
        .label_style(("sans-serif", 14))
        .draw()?;
    draw_cells(&mut chart, map, method, (s1, s2), (lo, hi))?;
    // Where the map's axes are the goal's place from above, the obstacles that stay where they
    // are while the goal moves stand on it too.
    if map.task.def.context.vary == crate::task::Vary::Goal
        && let Some(r) = metric.first()
    {
        let layout = &r.layout;
        let still = |i: usize| !layout.task.def.objects[i].follows_goal() && i != layout.task.moved;
        draw_objects(&mut chart, layout, crate::task::Plane::Xy, still)?;
    }
    legend(&mut chart, 13, Some(SeriesLabelPosition::UpperLeft))?;
    mark_contexts(&mut chart, metric)
}

/// The map's cells (half sizes `s1` x `s2`) coloured by `method`'s mean H on the log scale from
/// `lo` to `hi`; cells out of reach veiled, reachable cells ending more than 10 mm off dotted,
/// colliding cells crossed.
fn draw_cells(
    chart: &mut Chart,
    map: &crate::reproduce::CostMap,
    method: Method,
    (s1, s2): (f64, f64),
    (lo, hi): (f64, f64),
) -> DrawResult {
    let outcome = |c: &crate::reproduce::CostMapCell| c.outcome(method);
    let cell = |c: &crate::reproduce::CostMapCell| {
        [
            (c.coords[0] - s1, c.coords[1] - s2),
            (c.coords[0] + s1, c.coords[1] + s2),
        ]
    };
    chart.draw_series(map.cells.iter().map(|c| {
        let [r, g, b] = cost_color(outcome(c).mean_cost, lo, hi);
        Rectangle::new(cell(c), RGBColor(r, g, b).filled())
    }))?;
    // Cells the reachability reference finds out of reach: veiled, whatever the method does.
    chart
        .draw_series(
            map.cells
                .iter()
                .filter(|c| !c.reachable)
                .map(|c| Rectangle::new(cell(c), WHITE.mix(super::OUT_OF_REACH_VEIL).filled())),
        )?
        .label("out of reach (no collision-free posture)")
        .legend(|(x, y)| {
            Rectangle::new(
                [(x + 4, y - 5), (x + 16, y + 5)],
                RGBColor(200, 200, 200).filled(),
            )
        });
    // Reachable cells where the reproduction ends farther off than a solved one.
    chart
        .draw_series(
            map.cells
                .iter()
                .filter(|c| c.reachable && outcome(c).final_error > map.solved_m)
                .map(|c| Circle::new((c.coords[0], c.coords[1]), 3, BLACK.filled())),
        )?
        .label(format!(
            "reachable, ends > {:.0} mm off",
            map.solved_m * 1000.0
        ))
        .legend(|(x, y)| Circle::new((x + 10, y), 3, BLACK.filled()));
    // Cells where the arm collides in the kinematic reproduction.
    chart
        .draw_series(
            map.cells
                .iter()
                .filter(|c| outcome(c).collisions > 0)
                .map(|c| Cross::new((c.coords[0], c.coords[1]), 4, BLACK.mix(0.6))),
        )?
        .label("the arm collides")
        .legend(|(x, y)| Cross::new((x + 10, y), 5, BLACK.stroke_width(2)));
    Ok(())
}

/// The named contexts' reproductions circled on the map and labelled where the labels fit.
fn mark_contexts(chart: &mut Chart, metric: &[&Reproduction]) -> DrawResult {
    let mark = |r: &crate::reproduce::Reproduction| {
        let [a, b] = r.layout.context_coords();
        (a, b)
    };
    chart.draw_series(
        metric
            .iter()
            .map(|r| Circle::new(mark(r), 6, RED.stroke_width(2))),
    )?;
    let area = chart.plotting_area().strip_coord_spec();
    let (bx, by) = chart.plotting_area().get_base_pixel();
    let (w, h) = area.dim_in_pixel();
    let markers: Vec<(i32, i32)> = metric
        .iter()
        .map(|r| {
            let (x, y) = chart.backend_coord(&mark(r));
            (x - bx, y - by)
        })
        .collect();
    let widths: Vec<i32> = metric
        .iter()
        .map(|r| r.context.chars().count() as i32 * 8)
        .collect();
    for (r, at) in metric
        .iter()
        .zip(label_positions(&markers, &widths, (w as i32, h as i32)))
    {
        area.draw(&Text::new(
            r.context.clone(),
            at,
            ("sans-serif", 14).into_font().color(&WHITE),
        ))?;
    }
    Ok(())
}

/// Where each label (16 px high, `widths[i]` wide) of the markers at `markers` (pixels) goes:
/// the first of right, left, above and below its marker that stays inside `(w, h)` and clear
/// of every marker and of the labels placed before it (else right of it).
fn label_positions(markers: &[(i32, i32)], widths: &[i32], (w, h): (i32, i32)) -> Vec<(i32, i32)> {
    let th = 16;
    let mut taken: Vec<[i32; 4]> = markers
        .iter()
        .map(|&(x, y)| [x - 8, y - 8, x + 8, y + 8])
        .collect();
    let overlaps =
        |a: &[i32; 4], b: &[i32; 4]| a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3];
    let mut out = Vec::with_capacity(markers.len());
    for (&(x, y), &tw) in markers.iter().zip(widths) {
        let candidates = [
            (x + 10, y - th / 2),
            (x - 10 - tw, y - th / 2),
            (x - tw / 2, y - 10 - th),
            (x - tw / 2, y + 10),
        ];
        let rect = |(cx, cy): (i32, i32)| [cx, cy, cx + tw, cy + th];
        let fits = |c: &(i32, i32)| {
            let b = rect(*c);
            b[0] >= 0
                && b[1] >= 0
                && b[2] <= w
                && b[3] <= h
                && !taken.iter().any(|t| overlaps(t, &b))
        };
        let at = candidates
            .iter()
            .copied()
            .find(fits)
            .unwrap_or(candidates[0]);
        taken.push(rect(at));
        out.push(at);
    }
    out
}

/// The colour scale of the map: log10 of mean H from `lo` to `hi`.
fn cost_scale(scale_area: &Area, lo: f64, hi: f64) -> DrawResult {
    // Colour scale (log).
    let mut scale = ChartBuilder::on(scale_area)
        .margin_top(15)
        .margin_bottom(60)
        .margin_right(10)
        .y_label_area_size(55)
        .build_cartesian_2d(
            0.0..1.0,
            lo.max(1e-9).log10()..hi.max(lo * 1.001).max(1e-9).log10(),
        )?;
    scale
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc("log10 mean H")
        .label_style(("sans-serif", 12))
        .draw()?;
    let (l, h) = (lo.max(1e-9).log10(), hi.max(lo * 1.001).max(1e-9).log10());
    scale.draw_series((0..100).map(|i| {
        let a = l + (h - l) * i as f64 / 100.0;
        let b = l + (h - l) * (i + 1) as f64 / 100.0;
        let [r, g, bl] = cost_color(10f64.powf(a), lo, hi);
        Rectangle::new([(0.0, a), (1.0, b)], RGBColor(r, g, bl).filled())
    }))?;
    Ok(())
}

/// Up to three example hand paths of the named contexts (the demonstrated one left out): the
/// reproduced x', x_d placed at the goal and f(theta_d).
fn example_paths(right: &Area, task: &Task, metric: &[&Reproduction]) -> DrawResult {
    // Three example paths.
    let examples: Vec<_> = metric
        .iter()
        .filter(|r| r.context != crate::reproduce::DEMONSTRATED)
        .take(3)
        .collect();
    let panels = right.split_evenly((examples.len().max(1), 1));
    for (panel, r) in panels.iter().zip(&examples) {
        let proj = |v: &nalgebra::Vector3<f64>| task.path_plane().project(v);
        let objects = (0..task.def.objects.len())
            .filter(|&i| task.is_obstacle(i) || i == task.moved)
            .flat_map(|i| object_outline(&r.layout, i, task.path_plane()));
        let all: Vec<(f64, f64)> = r
            .hand_world
            .iter()
            .chain(&r.desired_hand_world)
            .chain(&r.desired_joints_hand_world)
            .map(proj)
            .chain(objects)
            .collect();
        let (ax0, ax1) = all
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                (a.min(p.0), b.max(p.0))
            });
        let (ay0, ay1) = all
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                (a.min(p.1), b.max(p.1))
            });
        let (px, py) = (0.1 * (ax1 - ax0).max(0.01), 0.1 * (ay1 - ay0).max(0.01));
        let mut c = ChartBuilder::on(panel)
            .margin(8)
            .x_label_area_size(32)
            .y_label_area_size(55)
            .caption(
                format!("{}: mean H {:.2}", r.context, r.mean_cost),
                ("sans-serif", 15),
            )
            .build_cartesian_2d(ax0 - px..ax1 + px, ay0 - py..ay1 + py)?;
        let [pxd, pyd] = task.path_plane().labels();
        c.configure_mesh()
            .x_desc(pxd)
            .y_desc(pyd)
            .label_style(("sans-serif", 11))
            .draw()?;
        c.draw_series(LineSeries::new(
            r.hand_world.iter().map(proj),
            BLUE.stroke_width(2),
        ))?
        .label("reproduced x'")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], BLUE.stroke_width(2)));
        c.draw_series(DashedLineSeries::new(
            r.desired_hand_world.iter().map(proj),
            6,
            4,
            GREEN.stroke_width(2),
        ))?
        .label("x_d at the goal")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], GREEN));
        c.draw_series(DashedLineSeries::new(
            r.desired_joints_hand_world.iter().map(proj),
            2,
            3,
            RGBColor(255, 127, 14).stroke_width(2),
        ))?
        .label("f(theta_d)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], RGBColor(255, 127, 14)));
        draw_objects(&mut c, &r.layout, task.path_plane(), |_| true)?;
        c.draw_series(std::iter::once(Circle::new(proj(&r.goal), 5, RED.filled())))?;
        legend(&mut c, 11, None)?;
    }
    Ok(())
}

/// The outline of object `i` of `layout` as `plane` sees it: a cylinder or sphere from above a
/// circle, from the side a rectangle; a box a rectangle; a marker nothing.
fn object_outline(
    layout: &crate::scene::SceneLayout,
    i: usize,
    plane: crate::task::Plane,
) -> Vec<(f64, f64)> {
    use crate::task::{Plane, ShapeKind};
    let o = &layout.task.def.objects[i];
    let c = layout.object_center(i);
    let (cx, cy) = plane.project(&c);
    let rect = |hw: f64, hh: f64| {
        vec![
            (cx - hw, cy - hh),
            (cx + hw, cy - hh),
            (cx + hw, cy + hh),
            (cx - hw, cy + hh),
        ]
    };
    let circle = |r: f64| {
        (0..32)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / 32.0;
                (cx + r * a.cos(), cy + r * a.sin())
            })
            .collect()
    };
    let h = o.height_m() / 2.0;
    match (o.shape, plane) {
        (Some(ShapeKind::Box), _) => {
            let s = o.size.unwrap_or([0.0; 3]);
            match plane {
                Plane::Xy => rect(s[0] / 2.0, s[1] / 2.0),
                Plane::Xz => rect(s[0] / 2.0, s[2] / 2.0),
                Plane::Yz => rect(s[1] / 2.0, s[2] / 2.0),
            }
        }
        (Some(ShapeKind::Cylinder), Plane::Xy) | (Some(ShapeKind::Sphere), _) => {
            circle(o.radius.unwrap_or(0.0))
        }
        (Some(ShapeKind::Cylinder), _) => rect(o.radius.unwrap_or(0.0), h),
        (None, _) => Vec::new(),
    }
}

/// The obstacles of `layout` (filled) and the moved object where it starts (outlined), as
/// `plane` sees them.
fn draw_objects(
    chart: &mut Chart,
    layout: &crate::scene::SceneLayout,
    plane: crate::task::Plane,
    only: impl Fn(usize) -> bool,
) -> DrawResult {
    let task = &layout.task;
    let grey = RGBColor(110, 110, 110);
    let obstacles: Vec<Vec<(f64, f64)>> = (0..task.def.objects.len())
        .filter(|&i| task.is_obstacle(i) && only(i))
        .map(|i| object_outline(layout, i, plane))
        .filter(|o| !o.is_empty())
        .collect();
    if !obstacles.is_empty() {
        chart
            .draw_series(
                obstacles
                    .into_iter()
                    .map(|o| Polygon::new(o, grey.mix(0.45).filled())),
            )?
            .label("obstacles")
            .legend(move |(x, y)| {
                Rectangle::new([(x + 4, y - 5), (x + 16, y + 5)], grey.mix(0.45).filled())
            });
    }
    let moved = task.moved;
    if only(moved) {
        let mut outline = object_outline(layout, moved, plane);
        if let Some(&first) = outline.first() {
            outline.push(first);
            chart
                .draw_series(std::iter::once(PathElement::new(
                    outline,
                    grey.stroke_width(2),
                )))?
                .label(format!("`{}` at its start", task.def.objects[moved].name))
                .legend(move |(x, y)| {
                    Rectangle::new([(x + 4, y - 5), (x + 16, y + 5)], grey.stroke_width(2))
                });
        }
    }
    Ok(())
}

/// Writes the four figures into `dir`.
pub fn write_figures(dir: &Path, a: &Artifacts) -> Result<(), FigureError> {
    for m in Modality::ALL {
        figure(&dir.join(format!("fig_demos_{m}.png")), |area| {
            demos_figure(area, a, m)
        })?;
    }
    figure(&dir.join("fig_costmap.png"), |area| {
        costmap_figure(area, a, Method::Metric)
    })?;
    figure(&dir.join("fig_costmap_avoid.png"), |area| {
        costmap_figure(area, a, Method::Avoid)
    })?;
    figure(&dir.join("fig_bic.png"), |area| bic_figure(area, a))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::label_positions;

    #[test]
    fn a_label_goes_right_of_its_marker_unless_it_would_cover_something() {
        // Alone in the middle: right of the marker, centred on it.
        assert_eq!(
            label_positions(&[(100, 100)], &[40], (400, 300)),
            [(110, 92)]
        );
        // At the right edge: left of the marker.
        assert_eq!(
            label_positions(&[(390, 100)], &[40], (400, 300)),
            [(340, 92)]
        );
        // A second marker just right of the first: the first label goes left, and the second,
        // whose right is free, right.
        assert_eq!(
            label_positions(&[(100, 100), (125, 100)], &[40, 40], (400, 300)),
            [(50, 92), (135, 92)]
        );
    }
}
