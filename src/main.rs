fn main() {
    if let Err(e) = spikenav::cli::main() {
        eprintln!("error: {e:#}");
        std::process::exit(2);
    }
}
