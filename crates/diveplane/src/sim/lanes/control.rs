//! The two step-size controls of the lanes: per-lane (each lane its own Dormand-Prince
//! controller, refilled as runs end) and lockstep (one step for four runs).

use super::{error_norm, report_ended, Lane, LaneLaw, Runner, States, N};
use crate::scenario::Summary;
use crate::sim::driver::STEP_BUDGET;
use crate::sim::integrator::step_end;
use diveplane_core::math::lanes::{F64x4, Lanes, LANES};

impl Runner<'_> {
    /// Runs `runs` under per-lane control, `T::COUNT` at a time (one for `f64`).
    pub(super) fn per_lane<T: LaneLaw>(&mut self, runs: &[usize]) -> Vec<Result<Summary, f64>> {
        let sh = self.shared;
        let (tol, t_end) = (sh.tol, sh.sampling.t_end);
        let mut out: Vec<Option<Result<Summary, f64>>> = vec![None; runs.len()];
        let mut queue = runs.iter().copied().enumerate();
        let mut lanes: Vec<Option<(usize, Lane)>> = (0..T::COUNT).map(|_| None).collect();
        // Fills an idle lane with the next run that starts.
        let mut refill =
            |me: &mut Self, slot: &mut Option<(usize, Lane)>, out: &mut Vec<Option<Result<Summary, f64>>>| {
                for (k, run) in queue.by_ref() {
                    match me.start(run) {
                        Ok(lane) => {
                            *slot = Some((k, lane));
                            return;
                        }
                        Err(t) => out[k] = Some(Err(t)),
                    }
                }
                *slot = None;
            };
        for slot in lanes.iter_mut() {
            refill(self, slot, &mut out);
        }
        let mut seen = 0;
        while lanes.iter().any(Option::is_some) {
            report_ended(self.progress, &out, &mut seen);
            let mut t = [0.0; LANES];
            let (mut hh, mut t1) = ([0.0; LANES], [0.0; LANES]);
            let mut run = [None; LANES];
            let mut stuck = None;
            for (i, slot) in lanes.iter().enumerate() {
                let Some((_, l)) = slot else { continue };
                // The scalar driver's failures (its run gives the error).
                // (The driver checks the budget before each step, not before each retry.)
                let budget = !l.rejected_here && l.stats.accepted + l.stats.rejected >= STEP_BUDGET;
                if l.h < tol.h_min || budget {
                    stuck = Some(i);
                }
                t[i] = l.t;
                t1[i] = step_end(l.t, l.h, t_end);
                hh[i] = t1[i] - l.t;
                run[i] = l.run;
            }
            if let Some(i) = stuck {
                let Some((k, mut l)) = lanes[i].take() else { continue };
                let at = l.t;
                out[k] = Some(Err(self.failure(&mut l, at)));
                refill(self, &mut lanes[i], &mut out);
                continue;
            }
            // An idle lane holds the first live one's state (with no step), which its law
            // has passed: it cannot fail.
            let donor = lanes.iter().position(Option::is_some).unwrap_or(0);
            let of = |i: usize| lanes[i].as_ref().or(lanes[donor].as_ref()).map(|(_, l)| l);
            let x: States<T> = core::array::from_fn(|c| T::from_fn(|i| of(i).map_or(0.0, |l| l.x[c])));
            let k1: States<T> = core::array::from_fn(|c| T::from_fn(|i| of(i).map_or(0.0, |l| l.f[c])));
            let a = match self.attempt(t, (hh, t1), &x, &k1, &run) {
                Ok(a) => a,
                Err((i, at)) => {
                    if let Some((k, mut l)) = lanes[i].take() {
                        out[k] = Some(Err(self.failure(&mut l, at)));
                    }
                    refill(self, &mut lanes[i], &mut out);
                    continue;
                }
            };
            for i in 0..T::COUNT {
                let Some((k, l)) = &mut lanes[i] else { continue };
                let k = *k;
                l.stats.rhs_evals += 6;
                let lane = |v: &States<T>| -> [f64; N] { core::array::from_fn(|c| v[c].lane(i)) };
                let en = error_norm(&tol, i, &x, &a.x1, &a.err);
                let factor = if en == 0.0 { 5.0 } else { (0.9 * en.powf(-0.2)).clamp(0.2, 5.0) };
                if !(en <= 1.0 && en.is_finite()) {
                    l.stats.rejected += 1;
                    l.rejected_here = true;
                    l.h = hh[i] * if en.is_finite() { factor.min(1.0) } else { 0.2 };
                    continue;
                }
                l.stats.accepted += 1;
                let factor = if l.rejected_here { factor.min(1.0) } else { factor };
                let base = if t1[i] == t_end && hh[i] < l.h { l.h } else { hh[i] };
                l.h = (base * factor).min(tol.h_max);
                l.rejected_here = false;
                let (t0, x0) = (l.t, lane(&x));
                (l.t, l.x, l.f) = (t1[i], lane(&a.x1), lane(&a.k7));
                let ended = if self.diverged(l.run.unwrap_or(0), &l.x) {
                    Some(Err(self.failure(l, t1[i])))
                } else {
                    let dense = [lane(&a.dense[0]), lane(&a.dense[1]), lane(&a.dense[2]), lane(&a.dense[3])];
                    match self.after_step(l, (t0, x0), &dense) {
                        Ok(false) => None,
                        Ok(true) => Some(Ok(self.summary(l))),
                        Err(ts) => Some(Err(ts)),
                    }
                };
                if let Some(result) = ended {
                    out[k] = Some(result);
                    refill(self, &mut lanes[i], &mut out);
                }
            }
        }
        report_ended(self.progress, &out, &mut seen);
        out.into_iter().map(|o| o.unwrap_or(Err(f64::NAN))).collect()
    }

    /// Runs up to four `runs` in lockstep: one time and step size, from the largest error.
    pub(super) fn lockstep(&mut self, runs: &[usize]) -> Vec<Result<Summary, f64>> {
        let sh = self.shared;
        let (tol, t_end) = (sh.tol, sh.sampling.t_end);
        let mut out: Vec<Option<Result<Summary, f64>>> = vec![None; runs.len()];
        let mut lanes: Vec<Option<Lane>> = vec![];
        for (k, &r) in runs.iter().enumerate() {
            match self.start(r) {
                Ok(l) => lanes.push(Some(l)),
                Err(t) => {
                    out[k] = Some(Err(t));
                    lanes.push(None);
                }
            }
        }
        lanes.resize_with(LANES, || None);
        let mut h = lanes.iter().flatten().map(|l| l.h).fold(f64::INFINITY, f64::min);
        let (mut t, mut rejected_here) = (0.0, false);
        let mut seen = 0;
        while lanes.iter().any(Option::is_some) {
            report_ended(self.progress, &out, &mut seen);
            let steps = lanes.iter().flatten().map(|l| l.stats.accepted + l.stats.rejected).max().unwrap_or(0);
            if h < tol.h_min || (!rejected_here && steps >= STEP_BUDGET) {
                for (k, l) in lanes.iter_mut().enumerate() {
                    if let Some(mut l) = l.take() {
                        out[k] = Some(Err(self.failure(&mut l, t)));
                    }
                }
                break;
            }
            let t1 = step_end(t, h, t_end);
            let hh = t1 - t;
            // An idle lane repeats the first live one, so that it fails only with it.
            let donor = lanes.iter().position(Option::is_some).unwrap_or(0);
            let of = |i: usize| lanes[i].as_ref().or(lanes[donor].as_ref());
            let run: [Option<usize>; LANES] = core::array::from_fn(|i| of(i).and_then(|l| l.run));
            let x: States<F64x4> = core::array::from_fn(|c| F64x4::from_fn(|i| of(i).map_or(0.0, |l| l.x[c])));
            let k1: States<F64x4> = core::array::from_fn(|c| F64x4::from_fn(|i| of(i).map_or(0.0, |l| l.f[c])));
            let a = match self.attempt([t; LANES], ([hh; LANES], [t1; LANES]), &x, &k1, &run) {
                Ok(a) => a,
                Err((i, at)) => {
                    let i = if lanes[i].is_some() { i } else { donor };
                    if let Some(mut l) = lanes[i].take() {
                        out[i] = Some(Err(self.failure(&mut l, at)));
                    }
                    continue;
                }
            };
            let mut en: f64 = 0.0;
            for (i, l) in lanes.iter_mut().enumerate() {
                let Some(l) = l else { continue };
                l.stats.rhs_evals += 6;
                let e = error_norm(&tol, i, &x, &a.x1, &a.err);
                en = en.max(if e.is_finite() { e } else { f64::INFINITY });
            }
            let factor = if en == 0.0 { 5.0 } else { (0.9 * en.powf(-0.2)).clamp(0.2, 5.0) };
            if en <= 1.0 && en.is_finite() {
                let factor = if rejected_here { factor.min(1.0) } else { factor };
                let base = if t1 == t_end && hh < h { h } else { hh };
                h = (base * factor).min(tol.h_max);
                rejected_here = false;
                for i in 0..LANES {
                    let Some(mut l) = lanes[i].take() else { continue };
                    l.stats.accepted += 1;
                    let lane = |v: &States<F64x4>| -> [f64; N] { core::array::from_fn(|c| v[c].lane(i)) };
                    let x0 = lane(&x);
                    (l.t, l.x, l.f) = (t1, lane(&a.x1), lane(&a.k7));
                    if self.diverged(l.run.unwrap_or(0), &l.x) {
                        out[i] = Some(Err(self.failure(&mut l, t1)));
                        continue;
                    }
                    let dense = [lane(&a.dense[0]), lane(&a.dense[1]), lane(&a.dense[2]), lane(&a.dense[3])];
                    // In lockstep a run's samples are evaluated at once: a run whose sample
                    // fails must leave the group before the next shared step.
                    match self.after_step(&mut l, (t, x0), &dense).and_then(|ended| self.flush(&mut l).map(|()| ended))
                    {
                        Ok(false) => lanes[i] = Some(l),
                        Ok(true) => out[i] = Some(Ok(self.summary(&l))),
                        Err(ts) => out[i] = Some(Err(ts)),
                    }
                }
                t = t1;
            } else {
                for l in lanes.iter_mut().flatten() {
                    l.stats.rejected += 1;
                }
                rejected_here = true;
                h = hh * if en.is_finite() { factor.min(1.0) } else { 0.2 };
            }
        }
        report_ended(self.progress, &out, &mut seen);
        out.into_iter().map(|o| o.unwrap_or(Err(f64::NAN))).collect()
    }
}
