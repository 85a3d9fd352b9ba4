//! The comparison spec (`sweeps/comparison.toml`): the laws, the conditions (calm, the
//! Section C wave of Eq. 2, irregular seas) and the plants (nominal, +-25 % as in Section B)
//! that `diveplane tune` trains and holds out on, and that `diveplane paper` compares the
//! laws over; and the parallel, order-keeping runner both use.

use crate::config::set_toml_path;
use serde::Deserialize;
use std::path::PathBuf;

/// The comparison spec (`sweeps/comparison.toml`).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Spec {
    /// Law scenario files, relative to the spec.
    pub laws: Vec<PathBuf>,
    /// The same laws after `diveplane tune`, relative to the spec (default none).
    #[serde(default)]
    pub tuned: Vec<PathBuf>,
    /// Seeds of the sea conditions.
    pub seeds: Vec<u64>,
    /// The conditions (`[[condition]]`), in order.
    #[serde(rename = "condition")]
    pub conditions: Vec<Condition>,
    /// The plants (`[[plant]]`), in order; the first is the nominal one.
    #[serde(rename = "plant")]
    pub plants: Vec<Plant>,
}

/// A sea condition: calm water (neither table), a `[waves]` wave or a `[sea]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Condition {
    /// Its name in tables and labels.
    pub name: String,
    /// The scenario's `[waves]` table, when given.
    #[serde(default)]
    pub waves: Option<toml::Value>,
    /// The scenario's `[sea]` table, when given.
    #[serde(default)]
    pub sea: Option<toml::Value>,
}

impl Condition {
    /// The sea seeds this condition runs with: every seed for a random sea, none (one run)
    /// for calm water, a `[waves]` wave or a regular train, which have no random phases.
    pub fn seeds(&self, seeds: &[u64]) -> Vec<Option<u64>> {
        let random = self.sea.as_ref().is_some_and(|s| s.get("spectrum").and_then(|k| k.as_str()) != Some("regular"));
        if random {
            seeds.iter().map(|&s| Some(s)).collect()
        } else {
            vec![None]
        }
    }
}

/// A plant: the law file's vehicle, its coefficients scaled by `[plant.scale]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Plant {
    /// Its name in tables and labels.
    pub name: String,
    /// The scenario's `plant.scale` table, when given.
    #[serde(default)]
    pub scale: Option<toml::Value>,
}

/// A law's scenario (as TOML) in condition `c` on plant `p`, with sea seed `seed`.
pub fn variant(base: &toml::Value, c: &Condition, p: &Plant, seed: Option<u64>) -> Result<toml::Value, String> {
    let mut v = base.clone();
    if let Some(w) = &c.waves {
        set_toml_path(&mut v, "waves", w.clone(), true)?;
    }
    if let Some(s) = &c.sea {
        set_toml_path(&mut v, "sea", s.clone(), true)?;
        if let Some(seed) = seed {
            set_toml_path(&mut v, "sea.seed", toml::Value::Integer(seed as i64), true)?;
        }
    }
    if let Some(scale) = &p.scale {
        set_toml_path(&mut v, "plant.scale", scale.clone(), true)?;
    }
    Ok(v)
}

/// `f` on every job on `threads` threads, calling `done` after each; the results keep the
/// jobs' order whatever the thread count.
pub fn in_parallel<T: Sync, R: Send>(
    jobs: &[T],
    threads: usize,
    f: impl Fn(&T) -> R + Sync,
    done: &(dyn Fn() + Sync),
) -> Vec<R> {
    let chunk = jobs.len().div_ceil(threads.max(1)).max(1);
    let f = &|job: &T| {
        let r = f(job);
        done();
        r
    };
    std::thread::scope(|scope| {
        let handles: Vec<_> =
            jobs.chunks(chunk).map(|part| scope.spawn(move || part.iter().map(f).collect::<Vec<_>>())).collect();
        handles.into_iter().flat_map(|h| h.join().expect("a comparison run panicked")).collect()
    })
}

/// RMS of the applied camber over a run's samples (m): the camber effort of the tuning
/// objective and of the report.
pub fn camber_rms(samples: &[crate::sim::Sample]) -> f64 {
    if samples.is_empty() {
        return 0.0;
    }
    (samples.iter().map(|s| s.delta * s.delta).sum::<f64>() / samples.len() as f64).sqrt()
}
