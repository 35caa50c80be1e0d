//! The `swarmsearch` command line: thin, it parses, calls the library and prints.

mod cli;

fn main() {
    // Die quietly on a closed pipe (`swarmsearch ... | head`) like other Unix tools, instead of
    // panicking in println!.
    #[cfg(unix)]
    // SAFETY: restoring the default disposition of SIGPIPE before any thread starts.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    std::process::exit(cli::main());
}
