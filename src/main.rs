//! The `semgrasp` command line. With no subcommand it inspects the embedded default object
//! (the headless main job); `inspect FILE` reports an object's physical properties.

mod cli;

fn main() -> std::process::ExitCode {
    cli::run()
}
