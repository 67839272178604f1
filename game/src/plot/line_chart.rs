//! Line charts: series of (x, y) points as polylines or markers over shared
//! axes, y linear or logarithmic.

use std::path::Path;

use plotters::prelude::*;

use super::axes::{self, Axis, Scale, XyChart};
use super::canvas::{self, LegendEntry, Swatch};
use super::series::{self, Series, SeriesStyle};
use super::{ChartText, DrawError, PlotError, font};

/// Which axes of a line chart are logarithmic.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Axes {
    Linear,
    LogY,
    /// Both (a power law is a straight line).
    LogLog,
}

/// Draws `series` over shared axes into the PNG at `path`: lines as
/// polylines, markers as circles, coloured by index from
/// [`PALETTE`](super::PALETTE), with a legend of their names. The axes cover
/// every plotted point with a 5% margin; a logarithmic axis leaves out
/// points at or below 0 on it. Points that are not finite are left out.
/// Fails with [`PlotError::NoData`] when no point at all can be plotted.
pub fn line_chart(path: &Path, text: &ChartText, series: &[Series], axes: Axes) -> Result<(), PlotError> {
    draw(path, font::text_available().then_some(text), series, axes)
}

/// [`line_chart`], with text only when `text` is given.
fn draw(path: &Path, text: Option<&ChartText>, series: &[Series], axes: Axes) -> Result<(), PlotError> {
    let (x_scale, y_scale) = (Scale::log_if(axes == Axes::LogLog), Scale::log_if(axes != Axes::Linear));
    let plotted: Vec<Vec<(f64, f64)>> = series
        .iter()
        .map(|s| s.points.iter().filter_map(|&(x, y)| Some((x_scale.position(x)?, y_scale.position(y)?))).collect())
        .collect();
    let all = || plotted.iter().flatten();
    let (Some(x), Some(y)) = (Axis::covering(x_scale, all().map(|p| p.0)), Axis::covering(y_scale, all().map(|p| p.1)))
    else {
        let what = match axes {
            Axes::Linear => "no finite point",
            Axes::LogY => "no finite point with y > 0",
            Axes::LogLog => "no finite point with x > 0 and y > 0",
        };
        return Err(PlotError::NoData { path: path.to_path_buf(), what: what.to_string() });
    };
    canvas::render(path, text.map(|t| t.footer.as_str()), |plot, legend| {
        let mut chart = axes::frame(plot, text, &x, &y)?;
        for (i, (s, points)) in series.iter().zip(&plotted).enumerate() {
            draw_series(&mut chart, s.style, points, series::colour(i))?;
        }
        if text.is_some() {
            let entries: Vec<LegendEntry> = series
                .iter()
                .enumerate()
                .map(|(i, s)| LegendEntry { name: &s.name, colour: series::colour(i), swatch: swatch(s.style) })
                .collect();
            canvas::legend(legend, &entries)?;
        }
        Ok(())
    })
}

/// Draws `points` (axis positions) in `style` and `colour`.
pub(crate) fn draw_series(
    chart: &mut XyChart,
    style: SeriesStyle,
    points: &[(f64, f64)],
    colour: RGBColor,
) -> Result<(), DrawError> {
    match style {
        // one path per segment: plotters 0.3's joins of a thick polyline
        // overshoot far out of the chart at sharp spikes (plotters issue 549),
        // which an impact's pressure series is full of
        SeriesStyle::Line => {
            chart.draw_series(points.windows(2).map(|w| PathElement::new(vec![w[0], w[1]], colour.stroke_width(2))))?
        }
        SeriesStyle::Markers => chart.draw_series(points.iter().map(|&p| Circle::new(p, 4, colour.filled())))?,
    };
    Ok(())
}

/// The legend swatch of a series drawn in `style`.
pub(crate) fn swatch(style: SeriesStyle) -> Swatch {
    match style {
        SeriesStyle::Line => Swatch::Line,
        SeriesStyle::Markers => Swatch::Dot,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::PALETTE;
    use crate::plot::test_png::{legend_pixels, mean_y, plot_pixels, read_chart, temp_path};

    const PLOT_WIDTH: u32 = crate::plot::WIDTH - crate::plot::LEGEND_WIDTH;
    const THIRD: u32 = PLOT_WIDTH / 3;

    fn text() -> ChartText {
        ChartText { title: "Dam front".into(), x_label: "t (s)".into(), y_label: "Z".into(), ..ChartText::default() }
    }

    /// A rising curve with a wobble, a falling one, and scattered
    /// measurements along the rising one.
    fn rising_and_falling() -> Vec<Series> {
        let rising = (0..60).map(|i| i as f64 * 0.05).map(|t| (t, t * t + 0.1 * (7.0 * t).sin())).collect();
        let falling = (0..60).map(|i| i as f64 * 0.05).map(|t| (t, 9.0 - 3.0 * t)).collect();
        let measured = [0.3, 0.9, 1.4, 2.2, 2.8].iter().map(|&t| (t, t * t * 1.05)).collect();
        vec![Series::line("rising", rising), Series::line("falling", falling), Series::markers("measured", measured)]
    }

    fn check_directions(image: &image::RgbImage) {
        let rising = plot_pixels(image, PALETTE[0]);
        let falling = plot_pixels(image, PALETTE[1]);
        let measured = plot_pixels(image, PALETTE[2]);
        // y grows downwards: a rising line is low (large y) on the left.
        assert!(mean_y(&rising, 0..THIRD) > mean_y(&rising, 2 * THIRD..PLOT_WIDTH) + 200.0);
        assert!(mean_y(&falling, 0..THIRD) + 200.0 < mean_y(&falling, 2 * THIRD..PLOT_WIDTH));
        assert!(
            !rising.iter().any(|&(x, y)| x < THIRD && y < crate::plot::HEIGHT / 3),
            "rising line in the upper left"
        );
        assert!(!falling.iter().any(|&(x, y)| x < THIRD && y > 2 * crate::plot::HEIGHT / 3), "falling line lower left");
        assert!(mean_y(&measured, 0..THIRD) > mean_y(&measured, 2 * THIRD..PLOT_WIDTH) + 200.0);
    }

    #[test]
    fn lines_and_markers_go_where_their_data_goes() {
        let path = temp_path("line_directions.png");
        line_chart(&path, &text(), &rising_and_falling(), Axes::Linear).unwrap();
        let image = read_chart(&path);
        check_directions(&image);
        if font::text_available() {
            for colour in &PALETTE[..3] {
                assert!(legend_pixels(&image, *colour) > 20, "no legend swatch in {colour:?}");
            }
        }
    }

    #[test]
    fn spikes_stay_inside_the_plot_area() {
        // an impact pressure series: zero, then one-sample spikes to 50 kPa
        // (samples closer than a pixel, as SPHERIC's probes every 5 ms over 6 s)
        let spiky = (0..1200).map(|i| (i as f64 * 0.005, if i % 7 == 3 { 1e4 * (1.0 + (i % 5) as f64) } else { 0.0 }));
        let path = temp_path("line_spikes.png");
        line_chart(&path, &text(), &[Series::line("P1", spiky.collect())], Axes::Linear).unwrap();
        let pixels = plot_pixels(&read_chart(&path), PALETTE[0]);
        let (top, bottom) = (pixels.iter().map(|p| p.1).min().unwrap(), pixels.iter().map(|p| p.1).max().unwrap());
        // the plot area lies inside the margin (20 px), below the caption and
        // above the x labels
        assert!(top > 40 && bottom < crate::plot::HEIGHT - 60, "line from y = {top} to {bottom}");
    }

    #[test]
    fn a_title_wider_than_the_plot_is_drawn_smaller_and_whole_inside_the_image() {
        let long = "dam_break_3d: wall time per step (NVIDIA CUDA / NVIDIA H100 80GB HBM3), both searches, every size";
        let path = temp_path("line_long_title.png");
        let text = ChartText { title: long.into(), ..text() };
        line_chart(&path, &text, &rising_and_falling(), Axes::Linear).unwrap();
        let image = read_chart(&path);
        // the title's row: dark text pixels, none in the left margin (a cut title overflows there)
        let dark = |x: u32, y: u32| image.get_pixel(x, y).0.iter().take(3).all(|&c| c < 100);
        let in_title = |x: u32| (5..45).any(|y| dark(x, y));
        assert!((0..PLOT_WIDTH).any(in_title), "no title drawn");
        assert!(!(0..15).any(in_title), "the title runs into the left margin");
    }

    #[test]
    fn without_a_font_the_chart_is_drawn_without_text() {
        let path = temp_path("line_no_font.png");
        draw(&path, None, &rising_and_falling(), Axes::Linear).unwrap();
        let image = read_chart(&path);
        check_directions(&image);
        assert!(image.enumerate_pixels().filter(|(x, ..)| *x >= PLOT_WIDTH).all(|(.., p)| p.0 == [255, 255, 255]));
    }

    #[test]
    fn log_y_straightens_an_exponential() {
        let exponential: Vec<(f64, f64)> =
            (0..=50).map(|i| i as f64 / 50.0).map(|x| (x, 10f64.powf(6.0 * x))).collect();
        let series = [Series::line("exp", exponential)];
        let middle = PLOT_WIDTH / 2 - 20..PLOT_WIDTH / 2 + 20;
        let height = crate::plot::HEIGHT as f64;

        let path = temp_path("line_log.png");
        line_chart(&path, &text(), &series, Axes::LogY).unwrap();
        let log_middle = mean_y(&plot_pixels(&read_chart(&path), PALETTE[0]), middle.clone());
        assert!((0.35 * height..0.65 * height).contains(&log_middle), "log: middle at y = {log_middle}");

        let path = temp_path("line_linear.png");
        line_chart(&path, &text(), &series, Axes::Linear).unwrap();
        let linear_middle = mean_y(&plot_pixels(&read_chart(&path), PALETTE[0]), middle);
        assert!(linear_middle > 0.8 * height, "linear: middle at y = {linear_middle}");
    }

    #[test]
    fn log_log_straightens_a_power_law() {
        // y = x^2 over four decades: on log-log axes a straight line, whose
        // middle lies halfway up
        let power: Vec<(f64, f64)> = (0..=40).map(|i| 10f64.powf(i as f64 / 10.0)).map(|x| (x, x * x)).collect();
        let path = temp_path("line_log_log.png");
        line_chart(&path, &text(), &[Series::line("x^2", power)], Axes::LogLog).unwrap();
        let middle = PLOT_WIDTH / 2 - 20..PLOT_WIDTH / 2 + 20;
        let height = crate::plot::HEIGHT as f64;
        let y = mean_y(&plot_pixels(&read_chart(&path), PALETTE[0]), middle);
        assert!((0.35 * height..0.65 * height).contains(&y), "log-log: middle at y = {y}");
    }

    #[test]
    fn points_that_cannot_be_plotted_are_left_out() {
        let mut rising = rising_and_falling();
        for s in &mut rising {
            s.points.insert(3, (f64::NAN, 1.0));
            s.points.insert(s.points.len() / 2, (1.0, f64::INFINITY));
            s.points.push((f64::NEG_INFINITY, f64::NAN));
        }
        rising.push(Series::line("empty", vec![]));
        let path = temp_path("line_non_finite.png");
        line_chart(&path, &text(), &rising, Axes::Linear).unwrap();
        check_directions(&read_chart(&path));

        // On a log axis, y <= 0 cannot be shown either; what is left still is.
        let with_zeros = vec![Series::markers("some", vec![(0.0, 0.0), (1.0, -3.0), (2.0, 5.0), (3.0, 50.0)])];
        let path = temp_path("line_log_zeros.png");
        line_chart(&path, &text(), &with_zeros, Axes::LogY).unwrap();
        assert!(!plot_pixels(&read_chart(&path), PALETTE[0]).is_empty());
    }

    #[test]
    fn nothing_to_plot_is_an_error_naming_the_file() {
        let path = temp_path("line_nothing.png");
        let cases = [
            (vec![], Axes::Linear),
            (vec![Series::line("empty", vec![])], Axes::Linear),
            (vec![Series::line("nan", vec![(f64::NAN, 1.0), (2.0, f64::NAN)])], Axes::Linear),
            (vec![Series::markers("not positive", vec![(1.0, 0.0), (2.0, -1.0)])], Axes::LogY),
            (vec![Series::markers("x not positive", vec![(0.0, 1.0), (-2.0, 3.0)])], Axes::LogLog),
        ];
        for (series, axes) in cases {
            let error = line_chart(&path, &text(), &series, axes).unwrap_err();
            assert!(matches!(error, PlotError::NoData { .. }), "{error}");
            assert!(error.to_string().contains(&path.display().to_string()), "{error}");
            assert!(!path.exists());
        }
    }
}
