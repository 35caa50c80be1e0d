//! What Ctrl-C on a batch prints: how to finish it. The batch's finished runs are on disk as
//! they complete (`.DIR.partial/`), so an interrupted batch loses only the runs under way; the
//! handler says so, then lets the signal end the process as it would have.

use std::sync::OnceLock;

/// The hint, set once before the batch starts (the handler only reads it).
static HINT: OnceLock<Vec<u8>> = OnceLock::new();

#[cfg(unix)]
extern "C" fn on_interrupt(signal: libc::c_int) {
    if let Some(h) = HINT.get() {
        // SAFETY: write(2), signal(2) and raise(3) are async-signal-safe; `h` is a static
        // buffer that is never changed once set.
        unsafe {
            libc::write(2, h.as_ptr().cast(), h.len());
        }
    }
    // SAFETY: as above: the default action ends the process with the signal's status.
    unsafe {
        libc::signal(signal, libc::SIG_DFL);
        libc::raise(signal);
    }
}

/// On SIGINT or SIGTERM, print `hint` (a line, on stderr) before the process ends. Only the
/// first call sets the hint.
pub fn hint_on_interrupt(hint: String) {
    if HINT
        .set(format!("\ninterrupted: {hint}\n").into_bytes())
        .is_err()
    {
        return;
    }
    #[cfg(unix)]
    // SAFETY: installs a handler that does only async-signal-safe work.
    unsafe {
        let handler = on_interrupt as extern "C" fn(libc::c_int) as *const () as libc::sighandler_t;
        libc::signal(libc::SIGINT, handler);
        libc::signal(libc::SIGTERM, handler);
    }
}

/// The command line as typed (the program as invoked), with `--resume` added and `--force`
/// dropped, quoted for a POSIX shell where needed.
pub fn resume_command() -> String {
    let mut words: Vec<String> = std::env::args()
        .enumerate()
        .filter(|(i, a)| *i == 0 || (a != "--force" && a != "--resume"))
        .map(|(_, a)| quote(&a))
        .collect();
    words.push("--resume".into());
    words.join(" ")
}

fn quote(word: &str) -> String {
    let plain = !word.is_empty()
        && word
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./=,:+@%".contains(c));
    if plain {
        word.to_string()
    } else {
        format!("'{}'", word.replace('\'', r"'\''"))
    }
}
