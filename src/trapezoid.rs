//! The rest-to-rest trapezoidal velocity profile of every straight move. Depends on nothing, so
//! the profile validator, the simulation and the motion streamer can all use it.

/// A rest-to-rest trapezoidal (or triangular, if too short) velocity profile over `distance`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trapezoid {
    pub distance: f64,
    pub v_peak: f64,
    pub accel: f64,
    t_ramp: f64,
    t_cruise: f64,
}

impl Trapezoid {
    pub fn new(distance: f64, v_max: f64, accel: f64) -> Trapezoid {
        let distance = distance.abs();
        let t_ramp_full = v_max / accel;
        let d_ramps = v_max * t_ramp_full;
        let (v_peak, t_ramp, t_cruise) = if d_ramps >= distance {
            let t = (distance / accel).sqrt();
            (accel * t, t, 0.0)
        } else {
            (v_max, t_ramp_full, (distance - d_ramps) / v_max)
        };
        Trapezoid {
            distance,
            v_peak,
            accel,
            t_ramp,
            t_cruise,
        }
    }

    pub fn duration(&self) -> f64 {
        2.0 * self.t_ramp + self.t_cruise
    }

    /// Distance covered at time `t` (clamped to the profile).
    pub fn position(&self, t: f64) -> f64 {
        let (a, tr, tc) = (self.accel, self.t_ramp, self.t_cruise);
        if t <= 0.0 {
            0.0
        } else if t < tr {
            0.5 * a * t * t
        } else if t < tr + tc {
            0.5 * a * tr * tr + self.v_peak * (t - tr)
        } else if t < 2.0 * tr + tc {
            let u = 2.0 * tr + tc - t;
            self.distance - 0.5 * a * u * u
        } else {
            self.distance
        }
    }

    pub fn velocity(&self, t: f64) -> f64 {
        let (tr, tc) = (self.t_ramp, self.t_cruise);
        if t <= 0.0 || t >= 2.0 * tr + tc {
            0.0
        } else if t < tr {
            self.accel * t
        } else if t < tr + tc {
            self.v_peak
        } else {
            self.accel * (2.0 * tr + tc - t)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trapezoid_of_the_move_and_stop() {
        // 240 mm/s, 2400 mm/s², 100 mm: 0.1 s ramps (12 mm each), 76 mm cruise in 0.3167 s.
        let p = Trapezoid::new(100.0, 240.0, 2400.0);
        assert!((p.duration() - (0.2 + 76.0 / 240.0)).abs() < 1e-12);
        assert!((p.position(0.1) - 12.0).abs() < 1e-12);
        assert_eq!(p.velocity(0.2), 240.0);
        assert!((p.position(p.duration()) - 100.0).abs() < 1e-12);
        assert!((p.position(p.duration() - 0.05) - (100.0 - 3.0)).abs() < 1e-9);
    }

    #[test]
    fn short_moves_are_triangular() {
        let p = Trapezoid::new(4.0, 240.0, 2400.0);
        // Peak speed sqrt(a·d) = sqrt(9600) ≈ 98 mm/s, below the cap.
        assert!((p.v_peak - 9600f64.sqrt()).abs() < 1e-9);
        assert!((p.position(p.duration() / 2.0) - 2.0).abs() < 1e-9);
    }
}
