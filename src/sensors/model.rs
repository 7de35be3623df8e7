//! The analytic sensor model behind the default tables, and its fit to real `.sam` tables.
//!
//! One model per object kind: sensor `s` reads
//! `clamp(gain_s * exp(-((gap - initdist) / decay_mm) ^ shape) * exp(-delta^2 / (2 lobe^2)) - offset, 0, ceiling)`
//! where `delta` is the angle between the object and the sensor's direction `direction_s`.
//! Gains above 1 give the real tables' saturation close up, `offset` their clean zero past range.

use serde::{Deserialize, Serialize};

use super::sam::{RAW_MAX, SamTable};
use crate::spec::NUM_SENSORS;

/// The sensor model of one object kind, with the dimensions of the table it predicts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KindModel {
    /// The number of angle bins of its table.
    pub nangles: usize,
    /// The number of sampled distances of its table.
    pub ndistances: usize,
    /// `initdist`: the first sampled gap.
    pub init_dist_mm: f32,
    /// The gap between two sampled distances.
    pub interval_mm: f32,
    /// Counter-clockwise from the heading.
    pub direction_deg: [f64; NUM_SENSORS],
    /// `gain_s`, per sensor.
    pub gain: [f64; NUM_SENSORS],
    /// `decay`: how fast the activation falls with the gap.
    pub decay_mm: f64,
    /// `shape`: the exponent of the fall with the gap.
    pub shape: f64,
    /// `lobe`: the width of a sensor's angular response.
    pub lobe_deg: f64,
    /// Subtracted after the product: the tables' clean zero past their range.
    pub offset: f64,
    /// The largest activation.
    pub ceiling: f64,
}

impl KindModel {
    /// Activation in [0, 1] of sensor `s` for an object at `gap_mm`, `angle_deg` ccw.
    pub fn activation(&self, s: usize, gap_mm: f64, angle_deg: f64) -> f64 {
        let x = ((gap_mm - f64::from(self.init_dist_mm)).max(0.0) / self.decay_mm).powf(self.shape);
        let delta = wrap_deg(angle_deg - self.direction_deg[s]);
        let lobe = (-delta * delta / (2.0 * self.lobe_deg * self.lobe_deg)).exp();
        (self.gain[s] * (-x).exp() * lobe - self.offset).clamp(0.0, self.ceiling)
    }

    fn bin_angle_deg(&self, ccw_bin: usize) -> f64 {
        (ccw_bin as f64 + 0.5) * 360.0 / self.nangles as f64
    }

    /// The table this model predicts, in the Evorobot* (clockwise) file order.
    pub fn to_table(&self) -> SamTable {
        let mut raw = vec![0u16; self.ndistances * self.nangles * NUM_SENSORS];
        for k in 0..self.ndistances {
            let gap = f64::from(self.init_dist_mm) + k as f64 * f64::from(self.interval_mm);
            for a in 0..self.nangles {
                let file_a = self.nangles - 1 - a;
                for s in 0..NUM_SENSORS {
                    let v = (self.activation(s, gap, self.bin_angle_deg(a)) * f64::from(RAW_MAX)).round();
                    raw[(k * self.nangles + file_a) * NUM_SENSORS + s] = v as u16;
                }
            }
        }
        SamTable {
            nsensors: NUM_SENSORS,
            nangles: self.nangles,
            ndistances: self.ndistances,
            init_dist_mm: self.init_dist_mm,
            interval_mm: self.interval_mm,
            raw,
            warnings: Vec::new(),
        }
    }

    /// Root-mean-square error against a real table, in raw units (0..1023).
    pub fn rms_error(&self, real: &SamTable) -> f64 {
        let predicted = self.to_table();
        let sum: f64 =
            predicted.raw.iter().zip(&real.raw).map(|(p, r)| (f64::from(*p) - f64::from(*r)).powi(2)).sum();
        (sum / real.raw.len() as f64).sqrt()
    }

    /// Fits the model to a real table (8 sensors, clockwise file order) by Nelder-Mead.
    pub fn fit(real: &SamTable) -> KindModel {
        let nangles = real.nangles;
        // Start each sensor's direction at its activation-weighted circular mean.
        let mut direction_deg = [0.0; NUM_SENSORS];
        let mut gain = [1.0; NUM_SENSORS];
        for s in 0..NUM_SENSORS {
            let (mut sx, mut sy) = (0.0, 0.0);
            for k in 0..real.ndistances {
                for a in 0..nangles {
                    let w = f64::from(real.get(k, nangles - 1 - a, s));
                    let th = ((a as f64 + 0.5) * 360.0 / nangles as f64).to_radians();
                    sx += w * th.cos();
                    sy += w * th.sin();
                }
            }
            direction_deg[s] = sy.atan2(sx).to_degrees();
            gain[s] = 5.0;
        }
        let base = KindModel {
            nangles,
            ndistances: real.ndistances,
            init_dist_mm: real.init_dist_mm,
            interval_mm: real.interval_mm,
            direction_deg,
            gain,
            decay_mm: f64::from(real.interval_mm) * real.ndistances as f64 / 4.0,
            shape: 1.0,
            lobe_deg: 30.0,
            offset: 0.02,
            ceiling: 1.0,
        };
        // Targets, ccw order, normalised.
        let mut target = Vec::with_capacity(real.raw.len());
        for k in 0..real.ndistances {
            for a in 0..nangles {
                for s in 0..NUM_SENSORS {
                    target.push(f64::from(real.get(k, nangles - 1 - a, s)) / f64::from(RAW_MAX));
                }
            }
        }
        let cost = |p: &[f64]| -> f64 {
            let m = Self::from_params(&base, p);
            let mut sum = 0.0;
            let mut i = 0;
            for k in 0..m.ndistances {
                let gap = f64::from(m.init_dist_mm) + k as f64 * f64::from(m.interval_mm);
                for a in 0..m.nangles {
                    let th = m.bin_angle_deg(a);
                    for s in 0..NUM_SENSORS {
                        let d = m.activation(s, gap, th) - target[i];
                        sum += d * d;
                        i += 1;
                    }
                }
            }
            sum
        };
        let mut p = base.params();
        for _ in 0..6 {
            p = nelder_mead(&cost, &p, 4000);
        }
        Self::from_params(&base, &p)
    }

    /// Free parameters in a space without bounds: logs of positive ones, logit of the ceiling.
    fn params(&self) -> Vec<f64> {
        let mut p = Vec::with_capacity(21);
        p.extend(self.direction_deg);
        p.extend(self.gain.iter().map(|g| g.ln()));
        p.push(self.decay_mm.ln());
        p.push(self.shape.ln());
        p.push(self.lobe_deg.ln());
        p.push(self.offset);
        p.push(logit(self.ceiling.clamp(1e-6, 1.0 - 1e-6).min(0.999)));
        p
    }

    fn from_params(base: &KindModel, p: &[f64]) -> KindModel {
        let mut m = base.clone();
        for s in 0..NUM_SENSORS {
            m.direction_deg[s] = wrap_deg(p[s]);
            m.gain[s] = p[NUM_SENSORS + s].exp();
        }
        let q = &p[2 * NUM_SENSORS..];
        m.decay_mm = q[0].exp();
        m.shape = q[1].exp().clamp(0.2, 5.0);
        m.lobe_deg = q[2].exp().clamp(1.0, 180.0);
        m.offset = q[3].clamp(-0.5, 0.5);
        m.ceiling = 1.0 / (1.0 + (-q[4]).exp());
        if m.ceiling > 0.995 {
            m.ceiling = 1.0;
        }
        m
    }
}

fn logit(x: f64) -> f64 {
    (x / (1.0 - x)).ln()
}

fn wrap_deg(d: f64) -> f64 {
    (d + 180.0).rem_euclid(360.0) - 180.0
}

/// Nelder-Mead simplex minimisation from `start`, with a step of 10 % (at least 0.1) per axis.
fn nelder_mead(f: &dyn Fn(&[f64]) -> f64, start: &[f64], max_evals: usize) -> Vec<f64> {
    let n = start.len();
    let mut simplex: Vec<(Vec<f64>, f64)> = Vec::with_capacity(n + 1);
    simplex.push((start.to_vec(), f(start)));
    for i in 0..n {
        let mut x = start.to_vec();
        x[i] += (0.1 * x[i].abs()).max(0.1);
        let fx = f(&x);
        simplex.push((x, fx));
    }
    let mut evals = n + 1;
    while evals < max_evals {
        simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
        let best = simplex[0].1;
        let worst = simplex[n].1;
        if (worst - best).abs() <= 1e-12 * (1.0 + best.abs()) {
            break;
        }
        let centroid: Vec<f64> =
            (0..n).map(|j| simplex[..n].iter().map(|(x, _)| x[j]).sum::<f64>() / n as f64).collect();
        let along = |t: f64| -> Vec<f64> {
            centroid.iter().zip(&simplex[n].0).map(|(c, w)| c + t * (w - c)).collect()
        };
        let xr = along(-1.0);
        let fr = f(&xr);
        evals += 1;
        if fr < simplex[0].1 {
            let xe = along(-2.0);
            let fe = f(&xe);
            evals += 1;
            simplex[n] = if fe < fr { (xe, fe) } else { (xr, fr) };
        } else if fr < simplex[n - 1].1 {
            simplex[n] = (xr, fr);
        } else {
            let xc = if fr < worst { along(-0.5) } else { along(0.5) };
            let fc = f(&xc);
            evals += 1;
            if fc < worst.min(fr) {
                simplex[n] = (xc, fc);
            } else {
                let x0 = simplex[0].0.clone();
                for (x, fx) in simplex.iter_mut().skip(1) {
                    for j in 0..n {
                        x[j] = x0[j] + 0.5 * (x[j] - x0[j]);
                    }
                    *fx = f(x);
                }
                evals += n;
            }
        }
    }
    simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
    simplex.swap_remove(0).0
}

/// The fitted models of every kind, as `assets/sensors/model.toml` stores them.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorModel {
    /// Walls.
    pub wall: KindModel,
    /// Large cylinders.
    pub round: KindModel,
    /// Small cylinders.
    pub small: KindModel,
    /// The lamp, as the ambient light sensors see it.
    pub light: KindModel,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fit_recovers_a_model_it_generated() {
        let truth = KindModel {
            nangles: 36,
            ndistances: 10,
            init_dist_mm: 5.0,
            interval_mm: 4.0,
            direction_deg: [90.0, 45.0, 10.0, -10.0, -45.0, -90.0, -170.0, 170.0],
            gain: [8.0, 8.0, 9.0, 6.0, 8.0, 8.0, 7.0, 7.0],
            decay_mm: 5.0,
            shape: 1.0,
            lobe_deg: 25.0,
            offset: 0.03,
            ceiling: 1.0,
        };
        let table = truth.to_table();
        let fitted = KindModel::fit(&table);
        let err = fitted.rms_error(&table);
        assert!(err < 8.0, "rms error {err} of 1023");
        for s in 0..NUM_SENSORS {
            assert!(wrap_deg(fitted.direction_deg[s] - truth.direction_deg[s]).abs() < 6.0, "sensor {s}");
        }
    }
}
