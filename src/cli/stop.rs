//! Stop requests: one process-wide handler, installed first in `main`, for Ctrl-C (SIGINT), SIGTERM
//! and a closed terminal (SIGHUP) — on Windows, Ctrl-C and a closed console. The first sets a flag
//! every command's loop reads (the twin, the arm, a plan being written, a served page, an
//! experiment), which then ends the way a stop should: the arm told to stop first, files
//! finished, exit status 3. A second ends the process at once (status 130).

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

static STOP: AtomicBool = AtomicBool::new(false);
/// The signal that asked (its number on Unix; 0 for Windows' Ctrl-C or close).
static WHICH: AtomicUsize = AtomicUsize::new(usize::MAX);
/// The handler is in place: without it Ctrl-C would kill the process without a Stop to the arm.
static INSTALLED: AtomicBool = AtomicBool::new(false);

/// The flag the loops read.
pub fn flag() -> &'static AtomicBool {
    &STOP
}

/// A run stopped by a stop request says which: "stopped by SIGTERM at t = …".
pub fn name_the_cause(report: &mut armc_runtime::report::RunReport) {
    if let Some(f) = report.fault.as_mut().filter(|f| f.kind == armc_runtime::report::FaultKind::StopRequested) {
        for said in ["stopped by a stop request", "stopped by Ctrl-C"] {
            if f.message.starts_with(said) {
                f.message = f.message.replacen(said, &format!("stopped by {}", cause()), 1);
                break;
            }
        }
    }
}

/// Whether a stop was asked for.
pub fn requested() -> bool {
    STOP.load(Ordering::SeqCst)
}

/// Whether the handler is in place.
pub fn installed() -> bool {
    INSTALLED.load(Ordering::SeqCst)
}

/// What asked for the stop, for messages: "Ctrl-C", "SIGTERM", "a closed terminal (SIGHUP)".
pub fn cause() -> &'static str {
    #[cfg(unix)]
    {
        use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
        match WHICH.load(Ordering::SeqCst) as i32 {
            s if s == SIGTERM => "SIGTERM",
            s if s == SIGHUP => "a closed terminal (SIGHUP)",
            s if s == SIGINT => "Ctrl-C",
            _ => "a stop request",
        }
    }
    #[cfg(not(unix))]
    {
        match WHICH.load(Ordering::SeqCst) {
            0 => "Ctrl-C",
            _ => "a stop request",
        }
    }
}

/// Installs the handler; why not, if it cannot be.
pub fn install() -> Result<(), String> {
    #[cfg(unix)]
    {
        use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
        use signal_hook::flag;
        for sig in [SIGINT, SIGTERM, SIGHUP] {
            // The second signal finds the flag set and ends the process: registered first.
            flag::register_conditional_shutdown(sig, 130, &STOP).map_err(|e| e.to_string())?;
            flag::register_usize(sig, &WHICH, sig as usize).map_err(|e| e.to_string())?;
            flag::register(sig, &STOP).map_err(|e| e.to_string())?;
        }
    }
    #[cfg(windows)]
    {
        ctrlc::set_handler(|| {
            if STOP.swap(true, Ordering::SeqCst) {
                std::process::exit(130);
            }
            WHICH.store(0, Ordering::SeqCst);
        })
        .map_err(|e| e.to_string())?;
    }
    INSTALLED.store(true, Ordering::SeqCst);
    Ok(())
}
