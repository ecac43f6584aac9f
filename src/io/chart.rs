//! SVG charts: the set-up every chart shares ([`svg`]: the white canvas, the one
//! mapping of drawing errors to [`Error::Plot`], the legend and the labelled line),
//! and the line charts of run histories (the style of the paper's Figs. 3-4 and 6-7).

use crate::error::{Error, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// The result of drawing on an SVG canvas; [`svg`] maps its error once.
pub(crate) type Drawn<T = ()> = std::result::Result<T, DrawingAreaErrorKind<std::io::Error>>;

/// The SVG canvas of one chart.
pub(crate) type Canvas<'a> = DrawingArea<SVGBackend<'a>, Shift>;

/// Writes the chart `draw` draws on a white `size` canvas to `path`; any drawing or
/// writing error becomes [`Error::Plot`] naming `path`.
pub fn svg(path: &Path, size: (u32, u32), draw: impl FnOnce(&Canvas<'_>) -> Drawn) -> Result<()> {
    let root = SVGBackend::new(path, size).into_drawing_area();
    root.fill(&WHITE)
        .and_then(|()| draw(&root))
        .and_then(|()| root.present())
        .map_err(|e| Error::Plot {
            file: path.to_path_buf(),
            message: e.to_string(),
        })
}

/// Draws `points` as curve number `k` (2 px, the palette's k-th colour) with a
/// legend entry `label`; returns the colour.
pub fn labelled_line<'a, CT>(
    chart: &mut ChartContext<'a, SVGBackend<'a>, CT>,
    k: usize,
    label: String,
    points: impl IntoIterator<Item = (f64, f64)>,
) -> Drawn<RGBAColor>
where
    CT: CoordTranslate<From = (f64, f64)>,
{
    let color = Palette99::pick(k).to_rgba();
    chart
        .draw_series(LineSeries::new(points, color.stroke_width(2)))?
        .label(label)
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color));
    Ok(color)
}

/// The legend of the labelled curves, on a translucent white box.
pub fn legend<'a, CT: CoordTranslate>(chart: &mut ChartContext<'a, SVGBackend<'a>, CT>) -> Drawn {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
}

/// One named curve.
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
}

/// At most this many points per curve are drawn (evenly thinned).
const MAX_POINTS: usize = 4000;

/// Writes a line chart of `series` against time to `path` (nothing when the
/// series span no time).
pub fn line_chart(path: &Path, title: &str, y_label: &str, series: &[Series]) -> Result<()> {
    let (mut t0, mut t1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for s in series {
        for &(t, y) in &s.points {
            t0 = t0.min(t);
            t1 = t1.max(t);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
    }
    if t1.partial_cmp(&t0) != Some(std::cmp::Ordering::Greater) {
        return Ok(());
    }
    let pad = 0.05 * (y1 - y0).max(1e-300);
    let (y0, y1) = (y0 - pad, y1 + pad);
    svg(path, (900, 520), |root| {
        let mut chart = ChartBuilder::on(root)
            .caption(title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(80)
            .build_cartesian_2d(t0..t1, y0..y1)?;
        chart.configure_mesh().x_desc("t").y_desc(y_label).draw()?;
        for (k, s) in series.iter().enumerate() {
            let stride = s.points.len().div_ceil(MAX_POINTS).max(1);
            let points = s.points.iter().step_by(stride).copied();
            labelled_line(&mut chart, k, s.name.clone(), points)?;
        }
        legend(&mut chart)
    })
}
