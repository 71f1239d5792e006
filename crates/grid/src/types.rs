//! Plain input and output types: [`BeamSample`], [`GridStats`].

/// One range beam at the current step, in the body frame FLU (x forward, y left).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BeamSample {
    /// Beam direction from body x, radians, counter-clockwise (front 0, left +pi/2, right -pi/2).
    pub angle: f64,
    /// Sensor mount point, body x, metres.
    pub mount_x: f64,
    /// Sensor mount point, body y, metres.
    pub mount_y: f64,
    /// Measured distance from the mount point, metres; `None` = no return (nothing is marked).
    pub range: Option<f64>,
}

impl BeamSample {
    /// Body-frame hit point (metres) if the beam returned.
    pub fn hit_body(&self) -> Option<(f64, f64)> {
        let d = self.range?;
        if !d.is_finite() || d < 0.0 {
            return None;
        }
        Some((self.mount_x + d * libm::cos(self.angle), self.mount_y + d * libm::sin(self.angle)))
    }
}

/// Summary of G for the reward (SPEC 8), consistent with the mode in use.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridStats {
    /// min over the cells of G (negative when the target valley is in the grid).
    pub min: f32,
    /// max over the cells of G (positive when an obstacle mark is in the grid).
    pub max: f32,
    /// Body-frame position (x forward, y left), metres, of the centre of the cell holding
    /// `max` (the first such cell in row-major order; the centre cell's corner when G is empty).
    pub argmax_body: (f64, f64),
}

/// Running min and max over rows of G, and the cell of the first max (row-major), for
/// [`GridStats`] in both modes.
pub(crate) struct Extremes {
    pub(crate) min: f32,
    pub(crate) max: f32,
    /// (row, column) of the first max.
    pub(crate) arg: (i64, i64),
}

impl Extremes {
    pub(crate) fn new() -> Self {
        Extremes { min: f32::INFINITY, max: f32::NEG_INFINITY, arg: (0, 0) }
    }

    /// Folds in `row`, whose cells lie in row `x` from column `y0` on.
    #[inline]
    pub(crate) fn add_row(&mut self, row: &[f32], x: i64, y0: i64) {
        let (rmin, rmax) =
            row.iter().fold((f32::INFINITY, f32::NEG_INFINITY), |(a, z), &v| (a.min(v), z.max(v)));
        self.min = self.min.min(rmin);
        if rmax > self.max {
            self.max = rmax;
            let j = row.iter().position(|&v| v == rmax).unwrap_or(0);
            self.arg = (x, y0 + j as i64);
        }
    }
}

impl Default for GridStats {
    fn default() -> Self {
        GridStats { min: 0.0, max: 0.0, argmax_body: (0.0, 0.0) }
    }
}
