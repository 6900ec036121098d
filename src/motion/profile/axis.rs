//! One joint's rest-to-rest profile: the trapezoid and the jerk-limited double S.

use super::LimitKind;

/// One joint's symmetric rest-to-rest profile over a distance `dist ≥ 0`: jerk `+J` for
/// `tj`, acceleration `A` for `ta`, jerk `−J` for `tj`, cruise at `vel` for `tv`, then
/// the mirror image. `tj = 0` is the acceleration-limited trapezoid (`vel = A·ta`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(super) struct Axis {
    pub(super) dist: f64,
    pub(super) jerk: f64,
    pub(super) accel: f64,
    pub(super) vel: f64,
    pub(super) tj: f64,
    pub(super) ta: f64,
    pub(super) tv: f64,
}

impl Axis {
    pub(super) fn duration(&self) -> f64 {
        2.0 * (2.0 * self.tj + self.ta) + self.tv
    }

    /// A profile given its peak speed `v` and limits, with cruise `tv`.
    pub(super) fn from_peak(dist: f64, v: f64, a_max: f64, j_max: Option<f64>, tv: f64) -> Self {
        match j_max {
            None => Self {
                dist,
                jerk: 0.0,
                accel: a_max,
                vel: v,
                tj: 0.0,
                ta: v / a_max,
                tv,
            },
            Some(j) if v * j >= a_max * a_max => Self {
                dist,
                jerk: j,
                accel: a_max,
                vel: v,
                tj: a_max / j,
                ta: v / a_max - a_max / j,
                tv,
            },
            Some(j) => {
                let tj = (v / j).sqrt();
                Self {
                    dist,
                    jerk: j,
                    accel: j * tj,
                    vel: v,
                    tj,
                    ta: 0.0,
                    tv,
                }
            }
        }
    }

    /// The minimum-time profile and which limit sets it.
    pub(super) fn min_time(
        dist: f64,
        v_max: f64,
        a_max: f64,
        j_max: Option<f64>,
    ) -> (Self, LimitKind) {
        if dist <= 0.0 {
            return (Self::default(), LimitKind::Speed);
        }
        // Peak speed reachable without cruising.
        let v_reach = match j_max {
            None => (dist * a_max).sqrt(),
            Some(j) => {
                if dist * j * j >= 2.0 * a_max * a_max * a_max {
                    let r = a_max / j;
                    0.5 * a_max * ((r * r + 4.0 * dist / a_max).sqrt() - r)
                } else {
                    (dist * dist * j / 4.0).cbrt()
                }
            }
        };
        let (v, kind) = if v_max < v_reach {
            (v_max, LimitKind::Speed)
        } else {
            let kind = match j_max {
                Some(j) if v_reach * j < a_max * a_max => LimitKind::Jerk,
                _ => LimitKind::Acceleration,
            };
            (v_reach, kind)
        };
        let mut ax = Self::from_peak(dist, v, a_max, j_max, 0.0);
        let t1 = 2.0 * ax.tj + ax.ta;
        ax.tv = if kind == LimitKind::Speed {
            (dist / v - t1).max(0.0)
        } else {
            0.0
        };
        (ax, kind)
    }

    /// The profile over `dist` lasting exactly `t_s` (≥ the minimum time), keeping the
    /// acceleration and jerk limits and lowering the cruise speed.
    pub(super) fn timed(dist: f64, v_max: f64, a_max: f64, j_max: Option<f64>, t_s: f64) -> Self {
        if dist <= 0.0 {
            return Self::default();
        }
        let v = match j_max {
            None => 2.0 * dist / (t_s + (t_s * t_s - 4.0 * dist / a_max).max(0.0).sqrt()),
            Some(j) => {
                let r = a_max / j;
                let t_star = 2.0 * r + dist * j / (a_max * a_max);
                if dist * j * j >= 2.0 * a_max * a_max * a_max && t_s < t_star {
                    let b = t_s - r;
                    2.0 * dist / (b + (b * b - 4.0 * dist / a_max).max(0.0).sqrt())
                } else {
                    // tj² (T − 2 tj) = d / J on (0, T/4]; the left side increases there.
                    let target = dist / j;
                    let (mut lo, mut hi) = (0.0, 0.25 * t_s);
                    for _ in 0..200 {
                        let mid = 0.5 * (lo + hi);
                        if mid <= lo || mid >= hi {
                            break;
                        }
                        if mid * mid * (t_s - 2.0 * mid) < target {
                            lo = mid;
                        } else {
                            hi = mid;
                        }
                    }
                    let tj = 0.5 * (lo + hi);
                    j * tj * tj
                }
            }
        }
        .min(v_max);
        let mut ax = Self::from_peak(dist, v, a_max, j_max, 0.0);
        ax.tv = (t_s - 2.0 * (2.0 * ax.tj + ax.ta)).max(0.0);
        ax
    }

    /// The same timing over `dist·ratio` (every magnitude scaled).
    pub(super) fn scaled(&self, ratio: f64) -> Self {
        Self {
            dist: self.dist * ratio,
            jerk: self.jerk * ratio,
            accel: self.accel * ratio,
            vel: self.vel * ratio,
            ..*self
        }
    }

    /// Distance, speed, acceleration at `t` into the acceleration phase
    /// (`0 ≤ t ≤ 2 tj + ta`).
    #[inline]
    pub(super) fn accel_phase(&self, t: f64) -> (f64, f64, f64) {
        let (j, a, tj) = (self.jerk, self.accel, self.tj);
        if tj <= 0.0 {
            return (0.5 * a * t * t, a * t, a);
        }
        if t <= tj {
            return (j * t * t * t / 6.0, 0.5 * j * t * t, j * t);
        }
        let v1 = 0.5 * j * tj * tj;
        let x1 = j * tj * tj * tj / 6.0;
        let u = t - tj;
        if u <= self.ta {
            return (x1 + v1 * u + 0.5 * a * u * u, v1 + a * u, a);
        }
        let v2 = v1 + a * self.ta;
        let x2 = x1 + v1 * self.ta + 0.5 * a * self.ta * self.ta;
        let u = u - self.ta;
        (
            x2 + v2 * u + 0.5 * a * u * u - j * u * u * u / 6.0,
            v2 + a * u - 0.5 * j * u * u,
            a - j * u,
        )
    }

    /// Jerk at `t` (rad/s³, unsigned distance direction) within `[0, T/2]`.
    pub(super) fn jerk_at(&self, t: f64) -> f64 {
        if self.tj <= 0.0 || t >= 2.0 * self.tj + self.ta {
            0.0
        } else if t < self.tj {
            self.jerk
        } else if t < self.tj + self.ta {
            0.0
        } else {
            -self.jerk
        }
    }

    /// Distance from the start, speed, acceleration at `t` (clamped to the profile).
    #[inline]
    pub(super) fn eval(&self, t: f64) -> (f64, f64, f64) {
        let total = self.duration();
        if self.dist <= 0.0 || t <= 0.0 {
            return (0.0, 0.0, 0.0);
        }
        if t >= total {
            return (self.dist, 0.0, 0.0);
        }
        let t1 = 2.0 * self.tj + self.ta;
        if t < t1 {
            return self.accel_phase(t);
        }
        if t <= t1 + self.tv {
            return (0.5 * self.vel * t1 + self.vel * (t - t1), self.vel, 0.0);
        }
        let (x, v, a) = self.accel_phase((total - t).min(t1));
        (self.dist - x, v, -a)
    }
}
