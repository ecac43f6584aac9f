//! Log-log charts of the reports: errors against a refinement parameter with the
//! fitted slope drawn through the points, and work-precision charts.

use plotters::prelude::*;
use pqcontact::error::Result;
use pqcontact::io::chart::{labelled_line, legend, svg};
use std::path::Path;

/// One curve of a log-log chart; `slope` draws the least-squares line of that slope
/// through the points' geometric mean, labelled with its value.
pub struct LogSeries {
    pub name: String,
    pub points: Vec<(f64, f64)>,
    pub slope: Option<f64>,
}

/// Writes a log-log chart of `series` (non-positive values are left out) to `path`.
pub fn log_log(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[LogSeries],
) -> Result<()> {
    let valid = |p: &&(f64, f64)| p.0 > 0.0 && p.1 > 0.0 && p.0.is_finite() && p.1.is_finite();
    let all: Vec<(f64, f64)> = series
        .iter()
        .flat_map(|s| s.points.iter().filter(valid).copied())
        .collect();
    if all.is_empty() {
        return Ok(());
    }
    let (x0, x1) = all.iter().fold((f64::INFINITY, 0.0f64), |(a, b), p| {
        (a.min(p.0), b.max(p.0))
    });
    let (y0, y1) = all.iter().fold((f64::INFINITY, 0.0f64), |(a, b), p| {
        (a.min(p.1), b.max(p.1))
    });
    svg(path, (760, 480), |root| {
        let mut chart = ChartBuilder::on(root)
            .caption(title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(
                (x0 / 1.5..x1 * 1.5).log_scale(),
                (y0 / 2.0..y1 * 2.0).log_scale(),
            )?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .x_label_formatter(&|x| format!("{x:.0e}"))
            .y_label_formatter(&|y| format!("{y:.0e}"))
            .draw()?;
        for (k, s) in series.iter().enumerate() {
            let pts: Vec<(f64, f64)> = s.points.iter().filter(valid).copied().collect();
            let label = match s.slope {
                Some(p) => format!("{} (slope {p:.2})", s.name),
                None => s.name.clone(),
            };
            let color = labelled_line(&mut chart, k, label, pts.iter().copied())?;
            chart.draw_series(pts.iter().map(|&p| Circle::new(p, 3, color.filled())))?;
            if let (Some(p), false) = (s.slope, pts.is_empty()) {
                let n = pts.len() as f64;
                let mx = pts.iter().map(|q| q.0.ln()).sum::<f64>() / n;
                let my = pts.iter().map(|q| q.1.ln()).sum::<f64>() / n;
                let line = |x: f64| (x, (my + p * (x.ln() - mx)).exp());
                let (a, b) = pts.iter().fold((f64::INFINITY, 0.0f64), |(a, b), q| {
                    (a.min(q.0), b.max(q.0))
                });
                chart.draw_series(DashedLineSeries::new(
                    [line(a), line(b)],
                    6,
                    4,
                    color.stroke_width(1),
                ))?;
            }
        }
        legend(&mut chart)
    })
}

/// One panel of [`cell_maps`]: `cells[row][column]` = (fill colour, text), row 0 at the
/// bottom, labelled by `rows` (y axis) and `columns` (x axis).
pub struct CellPanel {
    pub title: String,
    pub columns: Vec<String>,
    pub rows: Vec<String>,
    pub cells: Vec<Vec<(RGBColor, String)>>,
}

/// Writes a grid of categorical cell maps (`panels[r][c]`, a panel per row and column of
/// the figure) with the axis names `x_label`, `y_label` and a legend of `(colour, meaning)`
/// entries under the title.
pub fn cell_maps(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    panels: &[Vec<CellPanel>],
    key: &[(RGBColor, &str)],
) -> Result<()> {
    let (rows, cols) = (panels.len(), panels.first().map_or(0, Vec::len));
    let (pw, ph) = (250i32, 230i32);
    let (top, left) = (70i32, 10i32);
    let size = (
        (left + pw * cols as i32 + 10) as u32,
        (top + ph * rows as i32 + 10) as u32,
    );
    svg(path, size, |root| {
        root.draw(&Text::new(title, (left, 8), ("sans-serif", 18)))?;
        let mut x = left;
        for (color, meaning) in key {
            root.draw(&Rectangle::new([(x, 38), (x + 14, 52)], color.filled()))?;
            root.draw(&Text::new(*meaning, (x + 18, 38), ("sans-serif", 13)))?;
            x += 24 + 7 * meaning.len() as i32;
        }
        for (r, row) in panels.iter().enumerate() {
            for (c, p) in row.iter().enumerate() {
                let (x0, y0) = (left + c as i32 * pw, top + r as i32 * ph);
                root.draw(&Text::new(
                    p.title.as_str(),
                    (x0 + 50, y0),
                    ("sans-serif", 13),
                ))?;
                let (gx, gy) = (x0 + 50, y0 + 20);
                let n_c = p.columns.len().max(1) as i32;
                let n_r = p.rows.len().max(1) as i32;
                let (cw, ch) = ((pw - 70) / n_c, (ph - 70) / n_r);
                for (k, cells) in p.cells.iter().enumerate() {
                    let yk = gy + (n_r - 1 - k as i32) * ch;
                    for (j, (color, text)) in cells.iter().enumerate() {
                        let xj = gx + j as i32 * cw;
                        root.draw(&Rectangle::new(
                            [(xj, yk), (xj + cw - 2, yk + ch - 2)],
                            color.filled(),
                        ))?;
                        root.draw(&Text::new(
                            text.as_str(),
                            (xj + 4, yk + ch / 2 - 7),
                            ("sans-serif", 12),
                        ))?;
                    }
                }
                for (j, label) in p.columns.iter().enumerate() {
                    let xj = gx + j as i32 * cw + 4;
                    root.draw(&Text::new(
                        label.as_str(),
                        (xj, gy + n_r * ch + 2),
                        ("sans-serif", 11),
                    ))?;
                }
                for (k, label) in p.rows.iter().enumerate() {
                    let yk = gy + (n_r - 1 - k as i32) * ch + ch / 2 - 6;
                    root.draw(&Text::new(
                        label.as_str(),
                        (x0 + 18, yk),
                        ("sans-serif", 11),
                    ))?;
                }
                root.draw(&Text::new(
                    x_label,
                    (gx, gy + n_r * ch + 16),
                    ("sans-serif", 11),
                ))?;
                root.draw(&Text::new(y_label, (x0, gy - 14), ("sans-serif", 11)))?;
            }
        }
        Ok(())
    })
}
