//! The `diveplane` command line: `analyze` (Eq. 40-43), `run` and `paper` (the paper's
//! simulations and beyond), `calibrate`, `sweep` and `sweep-merge`, `tune`, and `time` and
//! `export-model` for bench/, and `export-autopilot` for the vehicle computer's C
//! interface. This file only parses and dispatches; every command is in
//! `diveplane_cli::commands`, and every folder it writes goes through `diveplane_cli::outdir`.

use clap::Parser;
use diveplane_cli::args::{Cli, Command};
use diveplane_cli::commands::{self, analyze::PitchFlags, sweep::SweepFlags};
use std::process::ExitCode;

fn main() -> ExitCode {
    match dispatch(Cli::parse().into_command()) {
        Ok(()) => ExitCode::SUCCESS,
        // A reader that stopped early (`| head`) is not a failure of ours.
        Err(e) if e.downcast_ref::<std::io::Error>().is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe) => {
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn dispatch(command: Command) -> anyhow::Result<()> {
    match command {
        Command::Analyze { vehicle, closed_loop: true, json, bode, .. } => {
            commands::analyze::closed_loop(&vehicle, json, bode.as_deref())
        }
        Command::Analyze { vehicle, json, pitch_model, frequency_hz, st_star, mode, theta_star_deg, .. } => {
            let flags = PitchFlags { pitch_model, frequency_hz, st_star, mode, theta_star_deg };
            commands::analyze::command(&vehicle, json, flags)
        }
        Command::Run { scenario, out, force, set } => commands::run::command(&scenario, &out, force, &set),
        Command::Paper { out, scenarios, combined, physical, tradeoff, comparison, vehicle_computer, force } => {
            let sections = commands::paper::Sections { combined, physical, tradeoff, comparison, vehicle_computer };
            commands::paper::command(out, scenarios, sections, force)
        }
        Command::Tune { scenario, spec, all, out, budget, seed, threads } => {
            commands::tune::command(scenario.as_deref(), &spec, all, &out, budget as usize, seed, threads as usize)
        }
        Command::Calibrate { scenario, target_camber_mm, set } => {
            commands::calibrate::command(&scenario, target_camber_mm, &set)
        }
        Command::ExportModel { scenario } => commands::export_model::command(&scenario),
        Command::ExportFmu { scenario, out, controller } => commands::export_fmu::command(&scenario, &out, controller),
        Command::ExportAutopilot { scenario, out, period_s, set } => {
            commands::export_autopilot::command(&scenario, &out, period_s, &set)
        }
        Command::Time { scenario, repeat, rtol, atol, method, locate_kinks, outputs, timeseries, set } => {
            let run = commands::time::Timing { repeat, rtol: rtol.map(|r| (r, method)), atol, locate_kinks, outputs };
            commands::time::command(&scenario, run, timeseries.as_deref(), &set)
        }
        Command::Sweep { sweep, out, threads, shard, resume, csv, force, stop_after_batches } => {
            let flags = SweepFlags { threads, shard, resume, csv, force, stop_after_batches };
            commands::sweep::command(&sweep, &out, flags)
        }
        Command::Compare { runs, out, force } => commands::compare::command(&runs, &out, force),
        Command::SweepMerge { dirs, out, force } => commands::sweep_merge::command(&dirs, &out, force),
    }
}
