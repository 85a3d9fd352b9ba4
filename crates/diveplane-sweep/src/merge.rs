//! `sweep-merge`: shard folders of one sweep (`--shard K/N`) checked and streamed, in id
//! order, into one `runs.parquet` and `summary.json`.

use super::*;

/// Merges shard directories into `out`: checks that they come from one sweep, sharded one
/// way, that every shard appears exactly once and that each table holds exactly its
/// shard's runs (fingerprint, id range, checksum), then streams them in id order into
/// `runs.parquet` (one row group at a time per shard, so memory does not grow with the
/// sweep) and writes `summary.json`. A refused merge leaves no `runs.parquet`.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<SweepSummary, SweepError> {
    if dirs.is_empty() {
        return Err(SweepError::Options("sweep-merge needs at least one directory".into()));
    }
    if out.join("runs.parquet").exists() {
        return Err(SweepError::OutputExists {
            dir: out.to_path_buf(),
            what: "runs.parquet",
            hint: "choose another --out",
        });
    }
    let mut shards: Vec<(Manifest, PathBuf)> = Vec::with_capacity(dirs.len());
    for d in dirs {
        let mp = d.join("sweep.json");
        let text = std::fs::read_to_string(&mp).map_err(|e| io_err(&mp, format!("{e}; {MERGE_HINT}")))?;
        let m: Manifest =
            serde_json::from_str(&text).map_err(|e| io_err(&mp, format!("{e}; {MANIFEST_HINT}; {MERGE_HINT}")))?;
        if let Some((f, _)) = shards.first() {
            let same = Manifest { shard: f.shard, ..m.clone() } == *f;
            if !same {
                return Err(SweepError::DifferentSweep {
                    dir: d.clone(),
                    problem: format!("comes from a different sweep than {}", dirs[0].display()),
                });
            }
            if m.shard.count != f.shard.count {
                return Err(SweepError::DifferentSweep {
                    dir: d.clone(),
                    problem: format!(
                        "is shard {}/{}, but {} is one of {} shards",
                        m.shard.index,
                        m.shard.count,
                        dirs[0].display(),
                        f.shard.count
                    ),
                });
            }
        }
        let batch_ok = (1..=plan::MAX_BATCH_SIZE).contains(&m.batch_size);
        if m.total > plan::MAX_RUNS || m.shard.count == 0 || m.shard.index >= m.shard.count || !batch_ok {
            return Err(SweepError::DifferentSweep {
                dir: d.clone(),
                problem: format!(
                    "sweep.json is not a valid manifest (total {}, shard {}/{}, batch size {}; at most {} runs, batches of 1 to {})",
                    m.total,
                    m.shard.index,
                    m.shard.count,
                    m.batch_size,
                    plan::MAX_RUNS,
                    plan::MAX_BATCH_SIZE
                ),
            });
        }
        shards.push((m, d.clone()));
    }
    shards.sort_by_key(|(m, _)| m.shard.index);
    let (m, _) = shards[0].clone();
    let count = m.shard.count;
    // Every shard exactly once: then the shards' ids are 0..total, each once.
    if let Some(w) = shards.windows(2).find(|w| w[0].0.shard.index == w[1].0.shard.index) {
        return Err(SweepError::DifferentSweep {
            dir: w[1].1.clone(),
            problem: format!(
                "is shard {}/{count}, as {} is: its runs would appear more than once",
                w[1].0.shard.index,
                w[0].1.display()
            ),
        });
    }
    // Every shard that holds runs (index below the total) and is not among the folders given.
    let given: std::collections::BTreeSet<u64> = shards.iter().map(|s| s.0.shard.index).collect();
    let missing: Vec<u64> = (0..count.min(m.total)).filter(|i| !given.contains(i)).collect();
    if let Some(first) = missing.first() {
        // Named by a folder given: `sweep-merge m/s1` alone once said only that ids were missing.
        let list: Vec<String> = missing.iter().map(|i| format!("{i}/{count}")).collect();
        let given: Vec<String> = given.iter().map(u64::to_string).collect();
        return Err(SweepError::DifferentSweep {
            dir: shards[0].1.clone(),
            problem: format!(
                "is shard {}/{count}, but shard {} {} not among the folders given (shards given: {}): sweep-merge needs every shard's folder (sample ids are missing, first {first} of 0..{})",
                shards[0].0.shard.index,
                list.join(", "),
                if missing.len() == 1 { "is" } else { "are" },
                given.join(", "),
                m.total
            ),
        });
    }
    let layout = layout_of(&m);
    let runs: Vec<PathBuf> = shards.iter().map(|(_, d)| d.join("runs.parquet")).collect();
    let mut readers = Vec::with_capacity(shards.len());
    for ((shard, d), path) in shards.iter().zip(&runs) {
        if !path.exists() {
            // A folder with its sweep.json but no table is a shard that has not finished.
            let k = shard.shard.index;
            return Err(SweepError::DifferentSweep {
                dir: d.clone(),
                problem: format!(
                    "holds shard {k}/{count} but no runs.parquet: the shard has not finished; finish it with `diveplane sweep SWEEP --shard {k}/{count} --resume --out {}`",
                    d.display()
                ),
            });
        }
        let reader = store::TableReader::open(path, &layout, &fingerprint_of(shard))?;
        // Exactly this shard's ids, by the table's own record (the rows are checked against it
        // as they stream): a table of another shard, or of a truncated or extended run, is
        // refused here, by name.
        let k = shard.shard.index;
        let expected = if k < m.total { (m.total - k).div_ceil(count) } else { 0 };
        let last = (expected > 0).then(|| k + (expected - 1) * count);
        let rec = reader.record();
        if rec.rows != expected || rec.first_id != (expected > 0).then_some(k) || rec.last_id != last {
            return Err(SweepError::DifferentSweep {
                dir: d.clone(),
                problem: format!(
                    "runs.parquet does not hold exactly the runs of shard {k}/{count} ({} rows)",
                    rec.rows
                ),
            });
        }
        readers.push(reader);
    }
    let created = !out.exists();
    std::fs::create_dir_all(out).map_err(|e| io_err(out, e))?;
    let merged = Manifest { shard: Shard { index: 0, count: 1 }, ..m };
    let mut writer = store::TableWriter::create(&out.join("runs.parquet"), &layout, &fingerprint_of(&merged))?;
    let streamed = (|| -> Result<(), SweepError> {
        let mut chunk = Vec::with_capacity(merged.batch_size.min(1 << 16));
        for id in 0..merged.total {
            let shard = (id % count) as usize;
            let row = readers[shard].next_row()?.filter(|r| r.id == id).ok_or_else(|| SweepError::DifferentSweep {
                dir: shards[shard].1.clone(),
                problem: format!("runs.parquet does not hold run {id} where its shard's runs put it"),
            })?;
            chunk.push(row);
            if chunk.len() == merged.batch_size {
                writer.write(&chunk)?;
                chunk.clear();
            }
        }
        if !chunk.is_empty() {
            writer.write(&chunk)?;
        }
        for (reader, (_, d)) in readers.iter_mut().zip(&shards) {
            if reader.next_row()?.is_some() {
                return Err(SweepError::DifferentSweep {
                    dir: d.clone(),
                    problem: "runs.parquet holds more runs than its shard".into(),
                });
            }
        }
        Ok(())
    })();
    if let Err(e) = streamed {
        writer.abandon();
        if created {
            let _ = std::fs::remove_dir(out);
        }
        return Err(e);
    }
    writer.finish()?;
    let mp = out.join("sweep.json");
    let json = serde_json::to_vec_pretty(&merged).map_err(|e| io_err(&mp, e))?;
    diveplane::output::write_atomic(&mp, &json).map_err(|e| io_err(&mp, e))?;
    summarize_table(out, &merged.name, &layout)
}
