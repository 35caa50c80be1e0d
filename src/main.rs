//! The `swarmsearch` command line: thin, it parses, calls the library and prints.

mod cli;

fn main() {
    std::process::exit(cli::main());
}
