//! The `pumpsph` binary: parse arguments, build the runtime, report errors.

use clap::Parser;

fn main() {
    let cli = pumpsph_node::cli::Cli::parse();
    // RUST_LOG as given, else the node's own messages with third-party warnings summarised.
    let third_party = pumpsph_node::logging::init();
    let runtime = match tokio::runtime::Builder::new_multi_thread().worker_threads(2).enable_all().build() {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: cannot start the async runtime: {e}");
            std::process::exit(1);
        }
    };
    let code = match runtime.block_on(pumpsph_node::cli::execute(cli)) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            1
        }
    };
    runtime.shutdown_timeout(std::time::Duration::from_secs(2));
    for line in third_party.iter().flat_map(pumpsph_node::logging::ThirdPartySummary::lines) {
        eprintln!("{line}");
    }
    std::process::exit(code);
}
