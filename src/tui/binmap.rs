//! The Live pane's top view of the bins: the last attempts' start points by outcome, and the
//! geometry that maps both bins (profile `rig.bin`, `rig.output_bin`) onto an undistorted canvas.

use crate::pipeline::AttemptOutcome;
use crate::profile::BinSection;
use std::collections::VecDeque;

/// Start points kept on the map (older ones drop off).
pub const RECENT_ATTEMPTS: usize = 30;

/// Space around the bin on the map, mm (the hand may stand outside it).
const MARGIN_MM: f64 = 10.0;

/// A terminal cell is about twice as tall as it is wide.
const CELL_ASPECT: f64 = 2.0;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mark {
    /// Hand x, y of the attempt's start point (base frame, mm).
    pub xy: [f64; 2],
    pub outcome: AttemptOutcome,
}

/// The last [`RECENT_ATTEMPTS`] attempts, oldest first.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct BinMap {
    pub recent: VecDeque<Mark>,
}

impl BinMap {
    pub fn push(&mut self, xy: [f64; 2], outcome: AttemptOutcome) {
        self.recent.push_back(Mark { xy, outcome });
        while self.recent.len() > RECENT_ATTEMPTS {
            self.recent.pop_front();
        }
    }
}

/// The bin's rim corners in base x, y (mm), counter-clockwise.
pub fn outline(bin: &BinSection) -> [(f64, f64); 4] {
    let (s, c) = bin.yaw_deg.to_radians().sin_cos();
    let (hu, hv) = (bin.size_mm[0] / 2.0, bin.size_mm[1] / 2.0);
    [(-hu, -hv), (hu, -hv), (hu, hv), (-hu, hv)].map(|(u, v)| {
        (
            bin.center_mm[0] + u * c - v * s,
            bin.center_mm[1] + u * s + v * c,
        )
    })
}

/// Base x, y (mm) to canvas coordinates: seen from above with base y to the right and base x
/// down the screen (the bins, side by side along y, then fill a wide terminal).
pub fn view((x, y): (f64, f64)) -> (f64, f64) {
    (y, -x)
}

/// Centre and size (canvas mm) of what the map shows: the bins' footprints plus the margin.
fn extent(bins: &[&BinSection]) -> ((f64, f64), (f64, f64)) {
    let corners: Vec<(f64, f64)> = bins.iter().flat_map(|b| outline(b)).map(view).collect();
    let span = |k: fn(&(f64, f64)) -> f64| {
        let lo = corners.iter().map(k).fold(f64::INFINITY, f64::min);
        let hi = corners.iter().map(k).fold(f64::NEG_INFINITY, f64::max);
        ((lo + hi) / 2.0, hi - lo + 2.0 * MARGIN_MM)
    };
    let ((cx, w), (cy, h)) = (span(|p| p.0), span(|p| p.1));
    ((cx, cy), (w, h))
}

/// Canvas bounds (mm, see [`view`]) that show the whole of the bins plus a margin in `cols` × `rows`
/// cells at the same scale along x and y, centred on them.
pub fn bounds(bins: &[&BinSection], cols: u16, rows: u16) -> ([f64; 2], [f64; 2]) {
    let ((cx, cy), (w, h)) = extent(bins);
    let (cols, rows) = (f64::from(cols.max(1)), f64::from(rows.max(1)));
    // mm per column; a row is CELL_ASPECT columns tall.
    let scale = (w / cols).max(h / (rows * CELL_ASPECT));
    let (hx, hy) = (cols * scale / 2.0, rows * CELL_ASPECT * scale / 2.0);
    ([cx - hx, cx + hx], [cy - hy, cy + hy])
}

/// Columns a map `rows` cells tall needs to show the bins at the same scale along x and y.
pub fn columns_for(bins: &[&BinSection], rows: u16) -> u16 {
    let (_, (w, h)) = extent(bins);
    (f64::from(rows) * CELL_ASPECT * w / h).ceil() as u16
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bin(yaw_deg: f64) -> BinSection {
        BinSection {
            center_mm: [250.0, -60.0, 0.0],
            size_mm: [90.0, 70.0, 40.0],
            yaw_deg,
        }
    }

    #[test]
    fn keeps_the_last_thirty() {
        let mut m = BinMap::default();
        for i in 0..40 {
            m.push([i as f64, 0.0], AttemptOutcome::Held);
        }
        assert_eq!(m.recent.len(), RECENT_ATTEMPTS);
        assert_eq!(m.recent.front().unwrap().xy, [10.0, 0.0]);
        assert_eq!(m.recent.back().unwrap().xy, [39.0, 0.0]);
    }

    #[test]
    fn outline_follows_centre_size_and_yaw() {
        let c = outline(&bin(0.0));
        assert_eq!(c[0], (205.0, -95.0));
        assert_eq!(c[2], (295.0, -25.0));
        let r = outline(&bin(90.0));
        // Turned a quarter: the 90 mm side now runs along y.
        assert!((r[0].0 - 285.0).abs() < 1e-9 && (r[0].1 + 105.0).abs() < 1e-9);
    }

    #[test]
    fn bounds_hold_the_bins_at_one_scale_y_across_x_down() {
        assert_eq!(view((250.0, -60.0)), (-60.0, -250.0));
        // 90 × 70 mm with margins, seen turned: 90 mm (base y) across, 110 mm (base x) down.
        // 20 columns × 9 rows is limited by the height: 110 mm over 18 column widths.
        let (x, y) = bounds(&[&bin(0.0)], 20, 9);
        let per_col = (x[1] - x[0]) / 20.0;
        let per_row = (y[1] - y[0]) / 9.0;
        assert!((per_row - 2.0 * per_col).abs() < 1e-9);
        assert!((y[1] - y[0] - 110.0).abs() < 1e-9, "{y:?}");
        assert_eq!(((x[0] + x[1]) / 2.0, (y[0] + y[1]) / 2.0), (-60.0, -250.0));
        assert_eq!(columns_for(&[&bin(0.0)], 9), 15);
        // Two bins along y: side by side, centred between them, both inside.
        let out = BinSection {
            center_mm: [250.0, 60.0, 0.0],
            ..bin(0.0)
        };
        let (x, y) = bounds(&[&bin(0.0), &out], 40, 10);
        assert_eq!(((x[0] + x[1]) / 2.0, (y[0] + y[1]) / 2.0), (0.0, -250.0));
        assert!(x[0] <= -105.0 && x[1] >= 105.0, "{x:?}");
    }
}
