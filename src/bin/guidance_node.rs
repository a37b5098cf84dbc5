//! `guidance_node` (node `los_guidance`): adaptive LOS guidance with ocean
//! current estimation over ROS 2. See the README for topics and parameters.

fn main() {
    env_logger::Builder::from_env(
        env_logger::Env::default().default_filter_or(adaptive_los::shell::DEFAULT_LOG_FILTER),
    )
    .init();
    if let Err(e) = adaptive_los::shell::guidance_main(std::env::args()) {
        eprintln!("guidance_node: {e}");
        std::process::exit(e.exit_code());
    }
}
