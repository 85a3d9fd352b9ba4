//! The `diveplane` command line as a library: the clap definitions ([`args`]), one module
//! per subcommand ([`commands`]), the output-folder lock and atomic replacement
//! ([`outdir`]), the figure renderer ([`render`]) and progress on stderr (`progress`). The
//! binary only parses and dispatches.

#![warn(missing_docs)]
// `!(x > 0.0)` is used on purpose: it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

/// `println!` that returns a closed or full stdout (`| head`, `> /dev/full`) as an error
/// instead of panicking.
macro_rules! outln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        writeln!(std::io::stdout(), $($arg)*)?
    }};
}

pub mod args;
pub mod commands;
pub(crate) mod comparison;
pub mod outdir;
pub(crate) mod progress;
pub mod render;
pub(crate) mod report;
pub(crate) mod vehicle_study;
