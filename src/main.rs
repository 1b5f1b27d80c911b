//! The `contactline` command line.
mod cli;

/// Restores the default action of SIGPIPE (the Rust runtime ignores it, so a write to a closed
/// pipe, as in `contactline run --json | head -1`, fails with EPIPE and `println!` panics): like
/// any Unix filter, the process then ends quietly when the reader goes away.
#[cfg(unix)]
fn default_sigpipe() {
    // SAFETY: signal(2) with SIG_DFL installs no handler; it runs before any other thread exists.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

fn main() -> std::process::ExitCode {
    #[cfg(unix)]
    default_sigpipe();
    cli::main()
}
