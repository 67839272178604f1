//! Outcome maps: a grid of runs over two parameters, each cell coloured by
//! how its run ended and labelled with a short note (such as the step at
//! which it failed).

use std::path::Path;

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::canvas::{self, Area, LegendEntry, Swatch};
use super::{ChartText, DrawError, PlotError, font, font::FAMILY};

/// How a run ended, as an outcome map shows it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum OutcomeKind {
    /// Ran to the end: green.
    Stable,
    /// Went wrong and recovered (e.g. with a smaller time step): amber.
    Recovered,
    /// Stopped as unstable: red.
    Unstable,
    /// Not run, taken to be stable (a longer step held): pale green.
    InferredStable,
    /// Not run, taken to be unstable (a shorter step failed): pale red.
    InferredUnstable,
    /// Not run: grey (a little blue, so that no grey of anti-aliased text
    /// matches it).
    NotRun,
}

impl OutcomeKind {
    /// Every kind, in the order of the legend.
    pub const ALL: [OutcomeKind; 6] = [
        OutcomeKind::Stable,
        OutcomeKind::Recovered,
        OutcomeKind::Unstable,
        OutcomeKind::InferredStable,
        OutcomeKind::InferredUnstable,
        OutcomeKind::NotRun,
    ];

    /// The colour of a cell of this kind.
    pub fn colour(self) -> RGBColor {
        match self {
            OutcomeKind::Stable => RGBColor(44, 160, 44),
            OutcomeKind::Recovered => RGBColor(255, 191, 0),
            OutcomeKind::Unstable => RGBColor(214, 39, 40),
            OutcomeKind::InferredStable => RGBColor(178, 223, 178),
            OutcomeKind::InferredUnstable => RGBColor(240, 178, 178),
            OutcomeKind::NotRun => RGBColor(168, 170, 180),
        }
    }

    /// The colour of a label on a cell of this kind.
    fn text_colour(self) -> RGBColor {
        match self {
            OutcomeKind::Unstable => WHITE,
            _ => BLACK,
        }
    }

    /// The name in the legend.
    fn name(self) -> &'static str {
        match self {
            OutcomeKind::Stable => "stable",
            OutcomeKind::Recovered => "recovered",
            OutcomeKind::Unstable => "unstable",
            OutcomeKind::InferredStable => "stable (not run)",
            OutcomeKind::InferredUnstable => "unstable (not run)",
            OutcomeKind::NotRun => "not run",
        }
    }
}

/// One run on an outcome map: its column `x` (an index into the x labels),
/// its row `y` (an index into the y labels, row 0 at the bottom), how it
/// ended and a short label drawn in the cell (may be empty).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OutcomeCell {
    pub x: usize,
    pub y: usize,
    pub kind: OutcomeKind,
    pub label: String,
}

/// The colour of the outline of every cell, given or not.
const OUTLINE: RGBColor = RGBColor(225, 225, 225);

/// The colour of the boundary line.
const BOUNDARY: RGBColor = BLACK;

/// Draws an outcome map into the PNG at `path`: one column per x label
/// (left to right), one row per y label (bottom to top), each cell of
/// `cells` filled with its kind's colour and its label in the middle, a
/// legend of the kinds. Cells not given stay white; a cell given twice is
/// drawn as the later one. `boundary` (one entry per row, or empty) marks a
/// position along each row, in column units (column i's centre at i), as
/// a thick black line through the rows: where a row's outcome changes.
/// Fails with [`PlotError::NoData`] when there are no x or no y labels,
/// and with [`PlotError::CellOutside`] when a cell's column or row has no label.
pub fn outcome_map(
    path: &Path,
    text: &ChartText,
    x_labels: &[String],
    y_labels: &[String],
    cells: &[OutcomeCell],
    boundary: &[Option<f64>],
) -> Result<(), PlotError> {
    draw(path, font::text_available().then_some(text), x_labels, y_labels, cells, boundary)
}

/// [`outcome_map`], with text only when `text` is given.
fn draw(
    path: &Path,
    text: Option<&ChartText>,
    x_labels: &[String],
    y_labels: &[String],
    cells: &[OutcomeCell],
    boundary: &[Option<f64>],
) -> Result<(), PlotError> {
    let (columns, rows) = (x_labels.len(), y_labels.len());
    if columns == 0 || rows == 0 {
        let what = format!("a grid of {columns} x {rows} cells");
        return Err(PlotError::NoData { path: path.to_path_buf(), what });
    }
    if let Some(cell) = cells.iter().find(|c| c.x >= columns || c.y >= rows) {
        return Err(PlotError::CellOutside { path: path.to_path_buf(), x: cell.x, y: cell.y, columns, rows });
    }
    let grid = Grid::new(columns, rows, text.is_some());
    canvas::render(path, text.map(|t| t.footer.as_str()), |plot, legend| {
        for x in 0..columns {
            for y in 0..rows {
                plot.draw(&Rectangle::new(grid.cell(x, y), OUTLINE.stroke_width(1)))?;
            }
        }
        for cell in cells {
            let [a, b] = grid.cell(cell.x, cell.y);
            plot.draw(&Rectangle::new([(a.0 + 1, a.1 + 1), (b.0 - 1, b.1 - 1)], cell.kind.colour().filled()))?;
        }
        let line: Vec<(i32, i32)> = boundary
            .iter()
            .enumerate()
            .filter_map(|(y, x)| x.map(|x| (grid.at(x), y)))
            .flat_map(|(px, y)| {
                let [top, bottom] = grid.cell(0, y);
                [(px, bottom.1), (px, top.1)]
            })
            .collect();
        plot.draw(&PathElement::new(line, BOUNDARY.stroke_width(4)))?;
        if let Some(text) = text {
            for cell in cells.iter().filter(|c| !c.label.is_empty()) {
                let style = text_style(14, cell.kind.text_colour(), HPos::Center, VPos::Center);
                let line = boundary.get(cell.y).copied().flatten().map(|x| grid.at(x));
                let (centre, width) = grid.label_place(cell.x, cell.y, line);
                let label = canvas::fit(plot, &cell.label, &style, width - 6)?;
                plot.draw_text(&label, &style, centre)?;
            }
            draw_axis_text(plot, &grid, text, x_labels, y_labels)?;
            let entries: Vec<LegendEntry> = OutcomeKind::ALL
                .iter()
                .map(|k| LegendEntry { name: k.name(), colour: k.colour(), swatch: Swatch::Square })
                .collect();
            canvas::legend(legend, &entries)?;
        }
        Ok(())
    })
}

/// The title, the labels of the columns and rows and the axis descriptions.
fn draw_axis_text(
    plot: &Area,
    grid: &Grid,
    text: &ChartText,
    x_labels: &[String],
    y_labels: &[String],
) -> Result<(), DrawError> {
    let (width, _) = plot.dim_in_pixel();
    let bottom = grid.top + grid.rows as i32 * grid.cell_height;
    let (middle_x, middle_y) = (grid.left + grid.columns as i32 * grid.cell_width / 2, (grid.top + bottom) / 2);
    let title = text_style(28, BLACK, HPos::Center, VPos::Center);
    plot.draw_text(&text.title, &title, (width as i32 / 2, 30))?;

    let column = text_style(16, BLACK, HPos::Center, VPos::Top);
    for (x, label) in x_labels.iter().enumerate() {
        let label = canvas::fit(plot, label, &column, grid.cell_width - 4)?;
        plot.draw_text(&label, &column, (grid.centre(x, 0).0, bottom + 8))?;
    }
    let row = text_style(16, BLACK, HPos::Right, VPos::Center);
    for (y, label) in y_labels.iter().enumerate() {
        let label = canvas::fit(plot, label, &row, grid.left - 48)?;
        plot.draw_text(&label, &row, (grid.left - 8, grid.centre(0, y).1))?;
    }
    plot.draw_text(&text.x_label, &text_style(20, BLACK, HPos::Center, VPos::Bottom), (middle_x, bottom + 62))?;
    let y_desc = text_style(20, BLACK, HPos::Center, VPos::Top).transform(FontTransform::Rotate270);
    plot.draw_text(&text.y_label, &y_desc, (10, middle_y))?;
    Ok(())
}

fn text_style(size: u32, colour: RGBColor, h: HPos, v: VPos) -> TextStyle<'static> {
    TextStyle { font: (FAMILY, size).into_font(), color: colour.to_backend_color(), pos: Pos::new(h, v) }
}

/// Where the cells lie in the plot area, in pixels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Grid {
    left: i32,
    top: i32,
    cell_width: i32,
    cell_height: i32,
    columns: usize,
    rows: usize,
}

impl Grid {
    /// The grid filling the plot area, leaving room for the title and the
    /// labels when there is text.
    fn new(columns: usize, rows: usize, with_text: bool) -> Grid {
        let (left, top, right, bottom) = if with_text { (160, 70, 20, 80) } else { (20, 20, 20, 20) };
        let width = (canvas::WIDTH - canvas::LEGEND_WIDTH) as i32 - left - right;
        let height = canvas::HEIGHT as i32 - top - bottom;
        Grid {
            left,
            top,
            cell_width: (width / columns as i32).max(1),
            cell_height: (height / rows as i32).max(1),
            columns,
            rows,
        }
    }

    /// The corners of the cell in column `x`, row `y` (row 0 at the bottom).
    fn cell(&self, x: usize, y: usize) -> [(i32, i32); 2] {
        let x0 = self.left + x as i32 * self.cell_width;
        let y0 = self.top + (self.rows - 1 - y) as i32 * self.cell_height;
        [(x0, y0), (x0 + self.cell_width - 1, y0 + self.cell_height - 1)]
    }

    /// The pixel column of position `x` along the rows (column i's centre at i).
    fn at(&self, x: f64) -> i32 {
        self.left + ((x + 0.5) * self.cell_width as f64).round() as i32
    }

    /// The middle of the cell in column `x`, row `y`.
    fn centre(&self, x: usize, y: usize) -> (i32, i32) {
        let [a, b] = self.cell(x, y);
        ((a.0 + b.0) / 2, (a.1 + b.1) / 2)
    }

    /// Where a cell's label goes, and how wide it may be: the cell's middle,
    /// or, where the row's boundary line (pixel column `line`) crosses the
    /// cell, the middle of the wider side of it, so the line does not run
    /// through the text.
    fn label_place(&self, x: usize, y: usize, line: Option<i32>) -> ((i32, i32), i32) {
        let [a, b] = self.cell(x, y);
        let middle = (a.1 + b.1) / 2;
        match line.filter(|&px| px > a.0 && px < b.0) {
            None => (self.centre(x, y), self.cell_width),
            Some(px) => {
                // the line is 4 pixels wide, centred on px
                let (left, right) = ((a.0, px - 3), (px + 3, b.0));
                let (from, to) = if left.1 - left.0 >= right.1 - right.0 { left } else { right };
                (((from + to) / 2, middle), to - from)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use image::RgbImage;

    use super::*;
    use crate::plot::test_png::{legend_pixels, plot_pixels, read_chart, temp_path};

    fn labels(prefix: &str, n: usize) -> Vec<String> {
        (0..n).map(|i| format!("{prefix} = {}", 0.01 * (i + 1) as f64)).collect()
    }

    fn cell(x: usize, y: usize, kind: OutcomeKind, label: &str) -> OutcomeCell {
        OutcomeCell { x, y, kind, label: label.to_string() }
    }

    fn text() -> ChartText {
        ChartText {
            title: "Stability".into(),
            x_label: "spacing (m)".into(),
            y_label: "CFL number".into(),
            ..ChartText::default()
        }
    }

    fn pixel(image: &RgbImage, (x, y): (i32, i32)) -> [u8; 3] {
        image.get_pixel(x as u32, y as u32).0
    }

    fn rgb(colour: RGBColor) -> [u8; 3] {
        [colour.0, colour.1, colour.2]
    }

    /// Every pixel of each kind's colour lies in the quadrant of the grid its
    /// one cell is in (row 0 at the bottom).
    fn check_quadrants(image: &RgbImage, grid: &Grid) {
        let [top_left, _] = grid.cell(0, 1);
        let [_, bottom_right] = grid.cell(1, 0);
        let middle = ((top_left.0 + bottom_right.0) as u32 / 2, (top_left.1 + bottom_right.1) as u32 / 2);
        let quadrants = [
            (OutcomeKind::Stable, false, true),
            (OutcomeKind::Unstable, true, true),
            (OutcomeKind::Recovered, false, false),
            (OutcomeKind::NotRun, true, false),
        ];
        for (kind, right, low) in quadrants {
            let pixels = plot_pixels(image, kind.colour());
            assert!(pixels.len() > 10_000, "{kind:?}: {} pixels", pixels.len());
            let misplaced = pixels.iter().filter(|&&(x, y)| (x > middle.0) != right || (y > middle.1) != low).count();
            assert_eq!(misplaced, 0, "{kind:?}");
        }
    }

    fn two_by_two() -> Vec<OutcomeCell> {
        vec![
            cell(0, 0, OutcomeKind::Stable, ""),
            cell(1, 0, OutcomeKind::Unstable, "step 412"),
            cell(0, 1, OutcomeKind::Recovered, "dt / 2"),
            cell(1, 1, OutcomeKind::NotRun, ""),
        ]
    }

    #[test]
    fn each_kind_is_in_its_quadrant() {
        let path = temp_path("outcome_quadrants.png");
        outcome_map(&path, &text(), &labels("dx", 2), &labels("cfl", 2), &two_by_two(), &[]).unwrap();
        let image = read_chart(&path);
        let with_text = font::text_available();
        check_quadrants(&image, &Grid::new(2, 2, with_text));
        if with_text {
            for kind in OutcomeKind::ALL {
                assert!(legend_pixels(&image, kind.colour()) > 100, "{kind:?} not in the legend");
            }
        }
    }

    #[test]
    fn without_a_font_the_map_is_drawn_without_text() {
        let path = temp_path("outcome_no_font.png");
        draw(&path, None, &labels("dx", 2), &labels("cfl", 2), &two_by_two(), &[]).unwrap();
        let image = read_chart(&path);
        check_quadrants(&image, &Grid::new(2, 2, false));
        // Without text the labelled cell is one flat colour.
        let [a, b] = Grid::new(2, 2, false).cell(1, 0);
        let inner = (a.0 + 2..b.0 - 1).flat_map(|x| (a.1 + 2..b.1 - 1).map(move |y| (x, y)));
        assert!(inner.into_iter().all(|p| pixel(&image, p) == rgb(OutcomeKind::Unstable.colour())));
    }

    #[test]
    fn every_cell_has_its_colour_and_its_label() {
        // 5 columns x 3 rows, a pattern of kinds, one cell left out, one
        // given twice (the later wins).
        let kinds = OutcomeKind::ALL;
        let mut cells: Vec<OutcomeCell> = (0..5)
            .flat_map(|x| (0..3).map(move |y| (x, y)))
            .filter(|&(x, y)| (x, y) != (4, 2))
            .map(|(x, y)| cell(x, y, kinds[(x * 3 + y * 2) % 4], &format!("{}", 100 * x + y)))
            .collect();
        cells.push(cell(0, 0, OutcomeKind::Unstable, "again"));
        let path = temp_path("outcome_pattern.png");
        outcome_map(&path, &text(), &labels("dx", 5), &labels("cfl", 3), &cells, &[]).unwrap();
        let image = read_chart(&path);
        let with_text = font::text_available();
        let grid = Grid::new(5, 3, with_text);
        for x in 0..5 {
            for y in 0..3 {
                let [a, b] = grid.cell(x, y);
                let corners = [(a.0 + 3, a.1 + 3), (b.0 - 3, a.1 + 3), (a.0 + 3, b.1 - 3), (b.0 - 3, b.1 - 3)];
                let expected = match (x, y) {
                    (4, 2) => [255, 255, 255],
                    (0, 0) => rgb(OutcomeKind::Unstable.colour()),
                    _ => rgb(kinds[(x * 3 + y * 2) % 4].colour()),
                };
                for corner in corners {
                    assert_eq!(pixel(&image, corner), expected, "cell ({x}, {y}) at {corner:?}");
                }
                if with_text && (x, y) != (4, 2) {
                    let (cx, cy) = grid.centre(x, y);
                    let label = (cx - 20..cx + 20).flat_map(|px| (cy - 8..cy + 8).map(move |py| (px, py)));
                    assert!(label.into_iter().any(|p| pixel(&image, p) != expected), "no label in ({x}, {y})");
                }
            }
        }
    }

    #[test]
    fn the_boundary_line_runs_through_each_row_where_it_is_put() {
        let cells: Vec<OutcomeCell> =
            (0..4).flat_map(|x| (0..2).map(move |y| cell(x, y, OutcomeKind::Stable, ""))).collect();
        let path = temp_path("outcome_boundary.png");
        // row 0 between columns 1 and 2, row 1 at column 0's centre
        outcome_map(&path, &text(), &labels("dt", 4), &labels("c0", 2), &cells, &[Some(1.5), Some(0.0)]).unwrap();
        let image = read_chart(&path);
        let grid = Grid::new(4, 2, font::text_available());
        for (y, x) in [(0, 1.5), (1, 0.0)] {
            let (_, cy) = grid.centre(0, y);
            let px = grid.at(x);
            assert_eq!(pixel(&image, (px, cy)), [0, 0, 0], "row {y} at column {x}");
            assert_eq!(pixel(&image, (px + 20, cy)), rgb(OutcomeKind::Stable.colour()), "a line, not a band");
        }
    }

    #[test]
    fn a_label_moves_beside_the_boundary_line_that_crosses_its_cell() {
        // the line at a third of column 1: the label goes into the wider two thirds right of it
        let cells = vec![cell(0, 0, OutcomeKind::Stable, ""), cell(1, 0, OutcomeKind::Stable, "12.5%")];
        let path = temp_path("outcome_label_beside.png");
        outcome_map(&path, &text(), &labels("dt", 2), &labels("c0", 1), &cells, &[Some(0.83)]).unwrap();
        let image = read_chart(&path);
        let grid = Grid::new(2, 1, font::text_available());
        let (_, cy) = grid.centre(1, 0);
        let px = grid.at(0.83);
        assert_eq!(pixel(&image, (px, cy)), [0, 0, 0], "the line is drawn whole");
        let ((lx, _), width) = grid.label_place(1, 0, Some(px));
        assert!(lx > px + 3 && width < grid.cell_width, "{lx} {width}");
        let [a, b] = grid.cell(1, 0);
        let background = rgb(OutcomeKind::Stable.colour());
        let text = |range: std::ops::Range<i32>| {
            range.flat_map(|x| (cy - 8..cy + 8).map(move |y| (x, y))).any(|p| pixel(&image, p) != background)
        };
        if font::text_available() {
            assert!(text(px + 4..b.0 - 1), "no label right of the line");
        }
        assert!(!text(a.0 + 2..px - 4), "a label left of the line");
    }

    #[test]
    fn bad_grids_are_errors_naming_the_file() {
        let path = temp_path("outcome_bad.png");
        let error = outcome_map(&path, &text(), &[], &labels("cfl", 2), &[], &[]).unwrap_err();
        assert!(matches!(error, PlotError::NoData { .. }) && error.to_string().contains(&path.display().to_string()));
        let outside = [cell(1, 2, OutcomeKind::Stable, "")];
        let error = outcome_map(&path, &text(), &labels("dx", 2), &labels("cfl", 2), &outside, &[]).unwrap_err();
        assert!(matches!(error, PlotError::CellOutside { x: 1, y: 2, columns: 2, rows: 2, .. }), "{error}");
        assert!(!path.exists());
    }
}
